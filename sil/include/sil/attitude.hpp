// The vehicle's true attitude q_mci_b (docs/sensors.md: Hamilton, scalar first, v_mci = q v_b q*), observed
// from the plant's slew-limited thrust axis. The plant (sil/plant.hpp) turns PlantState::axis_mci
// by a minimal (great-circle) rotation at the start of each step and holds it over the step; this
// observer applies the same minimal rotation to the whole body, which defines the roll: the body
// never turns about the thrust axis. +z_B = the thrust axis; at ignition +x_B is the nadir direction
// made perpendicular to the axis (docs/sensors.md's range-beam geometry, sil/sensor_config.hpp), so y_B is
// across the descent plane (site east for the nominal south-to-north pass).
//
// Rate over a step: the rotation of a step is about one fixed axis, so its rotation vector is the
// exact delta-angle of the step (no coning within a step) and rate = delta-angle / dt. Because the
// plant turns the axis at the start of the step, the body frame is constant while the thrust acts:
// the specific force of the step lies along one body direction (sil/imu.hpp).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace sil {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// Rotation vector (axis x angle, MCI) of the minimal rotation taking the unit `a` to the unit `b`.
/// Antiparallel a, b: a rotation by pi about `fallback_perp` (unit, perpendicular to a).
Vec3 minimal_rotation_vector(const Vec3& a, const Vec3& b, const Vec3& fallback_perp);
/// Unit quaternion of a rotation vector (exact exponential map; the identity for 0).
Quat quat_from_rotation_vector(const Vec3& theta_rad);
/// Rotation vector of a unit quaternion (angle in [0, pi]).
Vec3 rotation_vector_from_quat(const Quat& q);
/// Attitude with +z_B = `axis_mci` and +x_B = `nadir_mci` made perpendicular to the axis (when the
/// two are (anti)parallel, x_B is any fixed perpendicular).
Quat attitude_from_axis(const Vec3& axis_mci, const Vec3& nadir_mci);

/// Follows the plant's thrust axis step by step.
class AttitudeObserver {
 public:
  /// Initial attitude from the plant's initial axis and its position (nadir = -r).
  AttitudeObserver(const Vec3& axis_mci, const Vec3& r_mci_m);
  /// One plant step: the axis before and after Plant::step, and the step length. The rotation
  /// applied is the minimal one from the observer's own z_B to `axis_after` (the same as from
  /// `axis_before` whenever the observer is fed every step); a z_B that has drifted from
  /// `axis_before` by more than 1e-9 rad (a missed step, or the plant replacing an unusable axis)
  /// is counted in resyncs().
  void step(const Vec3& axis_before, const Vec3& axis_after, double dt_s);
  const Quat& q_mci_b() const { return q_; }
  /// [rad] rotation vector of the last step in body axes (the true delta-angle); zero before any.
  const Vec3& dtheta_b_rad() const { return dtheta_b_; }
  /// [rad/s] mean body rate over the last step.
  const Vec3& rate_b_radps() const { return rate_b_; }
  /// Body z axis in MCI (the thrust axis).
  Vec3 z_mci() const { return q_ * Vec3::UnitZ(); }
  int resyncs() const { return resyncs_; }

 private:
  Quat q_;
  Vec3 dtheta_b_ = Vec3::Zero();
  Vec3 rate_b_ = Vec3::Zero();
  int resyncs_ = 0;
};

}  // namespace sil
