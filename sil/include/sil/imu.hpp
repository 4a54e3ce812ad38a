// Strapdown IMU of the plant (docs/sensors.md): per step, delta-v dv_b [m/s] = the integral of the specific
// force (non-gravitational acceleration) in body axes over (t_{k-1}, t_k], and delta-angle dtheta_b
// [rad] = the integral of the body rate over the same interval, with the errors of ImuConfig.
//
// The truth of a step is exact, so there is no higher internal rate: the plant holds the thrust
// (magnitude, and direction fixed in the body: the axis turns at the start of the step) over the
// step, the mass falls linearly (mdot = F / ve), and the step's rotation is about one fixed axis.
// In flight the specific-force integral is then the rocket equation, F dt ln(m0/m1) / (m0 - m1)
// along the true thrust direction (misalignment included); on the ground it is (v1 - v0) - g dt,
// the support (and, in the touchdown step, the impact) in one sum. Coning: none (see above).
//
// Error model, each axis of the measurement (body axes), over a step of dt:
//   dv_meas     = (I + S_a + M_a) dv_true     + b_a dt + vrw sqrt(dt) n
//   dtheta_meas = (I + S_g + M_g) dtheta_true + b_g dt + arw sqrt(dt) n
// S diagonal scale factors, M off-diagonal misalignments (fixed at turn-on), b the bias of the
// interval, then b += rw sqrt(dt) n (random walk). Fault: the configured spike is added to the
// sample whose interval holds spike_time_s (the "IMU spike" of issue 12). n: independent standard normals from the
// seeded generator, always drawn in the same order (a seed always gives the same stream).
#pragma once

#include <Eigen/Dense>

#include "sil/rng.hpp"
#include "sil/sensor_config.hpp"

namespace sil {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// [m/s] specific-force integral over a burn of constant thrust `thrust_N` along the unit
/// `dir` (any frame) while the mass goes linearly from m0 to m1 over dt: F dt ln(m0/m1)/(m0-m1).
Vec3 burn_delta_v(double thrust_N, double m0_kg, double m1_kg, const Vec3& dir, double dt_s);
/// [m/s] specific-force integral from the velocity change and central gravity at r (MCI):
/// (v1 - v0) - g(r) dt, g = -gm r / |r|^3. Exact for the support on the ground (v0 = v1 = 0).
Vec3 kinematic_delta_v(const Vec3& v0_mps, const Vec3& v1_mps, const Vec3& r_m, double gm_m3ps2, double dt_s);

struct ImuSample {
  double t_s = 0.0;                 ///< [s] end of the interval (time of validity)
  Vec3 dv_b_mps = Vec3::Zero();     ///< [m/s] body axes
  Vec3 dtheta_b_rad = Vec3::Zero(); ///< [rad] body axes
  bool valid = true;
};

class Imu {
 public:
  explicit Imu(const ImuConfig& cfg);
  /// Measures one interval ending at t_s from the true dv_b and dtheta_b of the step.
  ImuSample measure(double t_s, const Vec3& dv_true_b_mps, const Vec3& dtheta_true_b_rad, double dt_s);
  // The realised errors (truth for analysis and tests).
  const Vec3& accel_bias_mps2() const { return ba_; }
  const Vec3& gyro_bias_radps() const { return bg_; }
  const Mat3& accel_error_matrix() const { return ma_; }  ///< I + S_a + M_a
  const Mat3& gyro_error_matrix() const { return mg_; }   ///< I + S_g + M_g

 private:
  Vec3 gauss3();
  ImuConfig cfg_;
  Rng rng_;
  Vec3 ba_, bg_;
  Mat3 ma_, mg_;
};

}  // namespace sil
