// Moon-fixed frame (MCMF) helpers (docs/sensors.md, "Frames and the body"): MCMF rotates about MCI z at omega [rad/s] and equals
// MCI at t = 0, so R_mcmf_from_mci(t) = Rz(-omega t). omega = 0 makes the two frames one (the
// problem's non-rotating Moon: every helper below then returns its input exactly, bit for bit). The terrain (sil/terrain.hpp) is defined in MCMF: its MCI
// coordinates at t = 0 are its MCMF coordinates.
#pragma once

#include <Eigen/Dense>

namespace sil {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// The Moon's sidereal rotation rate [rad/s] (2 pi / 27.321661 d, IAU); the scenario's default.
constexpr double kMoonRotationRate_radps = 2.6617e-6;

/// Rotation taking MCI components to MCMF components at time t: Rz(-omega t).
Mat3 mcmf_from_mci(double omega_radps, double t_s);
/// Its inverse (transpose): Rz(+omega t).
Mat3 mci_from_mcmf(double omega_radps, double t_s);
/// [m/s] velocity of the point r (MCI) of the rotating body, in MCI: omega z x r.
Vec3 surface_velocity_mci(double omega_radps, const Vec3& r_mci_m);
/// [m/s] velocity relative to the rotating surface, in MCI axes: v - omega z x r.
Vec3 velocity_relative_to_surface_mci(double omega_radps, const Vec3& r_mci_m, const Vec3& v_mci_mps);
/// MCMF components at time t of the MCI vector `v` (a position or a direction): Rz(-omega t) v;
/// `v` itself when omega t = 0.
Vec3 mcmf_of(double omega_radps, double t_s, const Vec3& v_mci);
/// MCI components at time t of the MCMF vector `v`: Rz(omega t) v; `v` itself when omega t = 0.
Vec3 mci_of(double omega_radps, double t_s, const Vec3& v_mcmf);

}  // namespace sil
