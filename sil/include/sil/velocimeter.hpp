// Velocimeter, microwave / Doppler (docs/sensors.md): 4 body-fixed beams e_b[i]; each measures the velocity
// relative to the rotating surface along its beam,
//   m_i = (1 + s_i) e_mci[i] . (v_mci - omega z x r_mci) + sigma_i n,   e_mci[i] = q_mci_b e_b[i],
// positive when the vehicle moves along the beam (the beams point toward the ground, so a descent
// reads positive), sigma_i = sigma_mps + sigma_fraction |true reading|, s_i a turn-on scale error.
// A beam is valid when its slant range to the terrain (ray cast, as the range sensor's) is below
// max_range_m. Faults: one beam stuck (repeats its last valid reading and stays flagged valid
// while its geometry is) or lost (invalid) from fault_time_s.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>

#include "sil/rng.hpp"
#include "sil/sensor_config.hpp"
#include "sil/terrain.hpp"

namespace sil {

using Quat = Eigen::Quaterniond;

constexpr int kVelocimeterBeams = 4;

struct VelocimeterSample {
  double t_s = 0.0;                                ///< [s] time of validity
  std::array<double, kVelocimeterBeams> vel_mps{};  ///< [m/s] along each beam (0 when invalid)
  std::array<bool, kVelocimeterBeams> valid{};
  std::array<double, kVelocimeterBeams> true_vel_mps{};    ///< [m/s] truth, for analysis
  std::array<double, kVelocimeterBeams> true_range_m{};    ///< [m] slant range (0 without a hit)
};

/// The 4 unit beams in body axes: e_k = cos(a) c + sin(a) (cos(az_k) p1 + sin(az_k) p2),
/// c = center_b normalised, p1 = y_B made perpendicular to c (x_B if c is along y_B), p2 = c x p1,
/// az_k = azimuth0 + k 90 deg, a = cone_half_angle. Throws std::invalid_argument on a bad centre.
std::array<Vec3, kVelocimeterBeams> velocimeter_beams(const VelocimeterConfig& cfg);

class Velocimeter {
 public:
  Velocimeter(const VelocimeterConfig& cfg, double omega_moon_radps);
  VelocimeterSample measure(double t_s, const Vec3& r_mci_m, const Vec3& v_mci_mps, const Quat& q_mci_b,
                            const Terrain& terrain);
  const std::array<Vec3, kVelocimeterBeams>& beams_b() const { return beams_b_; }
  const std::array<double, kVelocimeterBeams>& scale_errors() const { return scale_; }

 private:
  VelocimeterConfig cfg_;
  double omega_radps_;
  std::array<Vec3, kVelocimeterBeams> beams_b_;
  std::array<double, kVelocimeterBeams> scale_{};
  std::array<double, kVelocimeterBeams> last_{};  ///< [m/s] last valid reading of each beam
  Rng rng_;
  int fault_beam_ = -1;  ///< -1: none
  bool fault_lost_ = false;
};

}  // namespace sil
