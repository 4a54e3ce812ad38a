// Initial state uplinked at ignition (docs/sensors.md): the ground-tracked orbit, i.e. the true state at
// ignition in error by a draw from the tracking covariance, and that covariance for the filter.
//
// How this relates to the Monte Carlo's truth dispersion (docs/montecarlo.md, [dispersion]
// initial_position_* / initial_velocity_*): the dispersion moves the TRUE start away from the
// nominal orbit (truth - nominal: what guidance must absorb); the uplink error is the ground's
// KNOWLEDGE error (uplink - truth: what navigation must absorb). They are independent draws with
// their own seeds. Until now the flight software was told the nominal orbit with the nav sensor's
// bias, so its knowledge error was the dispersion itself (plus sensors.pos_bias_m); with the
// uplink, the truth dispersion can stay as the delivery error and the knowledge error comes from
// here (the wiring step chooses; docs/sensors.md).
#pragma once

#include <Eigen/Dense>

#include "sil/rng.hpp"
#include "sil/sensor_config.hpp"

namespace sil {

using Vec3 = Eigen::Vector3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct Uplink {
  double t_s = 0.0;                ///< [s] time of validity (ignition)
  Vec3 r0_mci_m = Vec3::Zero();    ///< [m] uplinked position, MCI
  Vec3 v0_mci_mps = Vec3::Zero();  ///< [m/s] uplinked velocity, MCI
  Mat6 cov = Mat6::Zero();         ///< [m^2, m^2/s, m^2/s^2] covariance of (r, v), MCI (diagonal)
};

/// The uplink for the true state (r, v) at t_s: six Gaussians drawn in the order rx ry rz vx vy vz
/// from the seed. Throws std::invalid_argument on negative or non-finite sigmas.
Uplink draw_uplink(const UplinkConfig& cfg, double t_s, const Vec3& r_true_mci_m, const Vec3& v_true_mci_mps);

}  // namespace sil
