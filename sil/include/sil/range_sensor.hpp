// Laser range sensor (docs/sensors.md): the slant range along each of its two body-fixed beams (long range,
// short range: sil/sensor_config.hpp) to the true terrain, by a
// ray cast (sil/raycast.hpp) in the Moon-fixed frame at the time of the measurement (the terrain
// is fixed to the rotating body; sil/moon_frame.hpp), so craters and DEMs show. Valid when the beam
// hits the ground between min_range_m and max_range_m, outside the dropout window.
// Measurement: rho = rho_true + bias + (t >= fault_time ? fault_bias_step : 0) + sigma(rho) n,
// sigma = sigma_m + sigma_fraction rho_true. One Gaussian per beam per call (long, then short),
// whatever the validity.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>

#include "sil/raycast.hpp"
#include "sil/rng.hpp"
#include "sil/sensor_config.hpp"
#include "sil/terrain.hpp"

namespace sil {

using Quat = Eigen::Quaterniond;

constexpr int kRangeBeams = 2;  ///< 0: long-range beam, 1: short-range beam

struct RangeSample {
  double t_s = 0.0;                                 ///< [s] time of validity
  std::array<double, kRangeBeams> range_m{};        ///< [m] measured slant range along each beam (0 when invalid)
  std::array<bool, kRangeBeams> valid{};
  std::array<double, kRangeBeams> true_range_m{};   ///< [m] truth of the ray cast (0 without a hit), for analysis
};

class RangeSensor {
 public:
  /// Throws std::invalid_argument on a zero/non-finite beam or min/max ranges out of order.
  RangeSensor(const RangeSensorConfig& cfg, double omega_moon_radps);
  RangeSample measure(double t_s, const Vec3& r_mci_m, const Quat& q_mci_b, const Terrain& terrain);
  /// [-] unit beams, body axes (0 long, 1 short).
  const std::array<Vec3, kRangeBeams>& beams_b() const { return beams_b_; }

 private:
  RangeSensorConfig cfg_;
  double omega_radps_;
  std::array<Vec3, kRangeBeams> beams_b_;
  Rng rng_;
};

/// [m] true slant range from r (MCI) along the unit direction u (MCI) at time t to the terrain
/// fixed to the body rotating at omega, and whether the ray hits within max_range_m.
RayHit slant_range(const Terrain& terrain, double omega_radps, double t_s, const Vec3& r_mci_m,
                   const Vec3& u_mci, double max_range_m);

}  // namespace sil
