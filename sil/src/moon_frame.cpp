// MCI <-> MCMF rotation about the spin axis (sil/moon_frame.hpp).
#include "sil/moon_frame.hpp"

#include <cmath>

namespace sil {
namespace {

/// Rz(angle): the rotation matrix by `angle_rad` about z (active, right-handed).
Mat3 rz(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Mat3 m;
  m << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

}  // namespace

Mat3 mcmf_from_mci(double omega_radps, double t_s) { return rz(-omega_radps * t_s); }

Mat3 mci_from_mcmf(double omega_radps, double t_s) { return rz(omega_radps * t_s); }

Vec3 surface_velocity_mci(double omega_radps, const Vec3& r_mci_m) {
  if (omega_radps == 0.0) return Vec3::Zero();
  return Vec3(0.0, 0.0, omega_radps).cross(r_mci_m);
}

Vec3 velocity_relative_to_surface_mci(double omega_radps, const Vec3& r_mci_m, const Vec3& v_mci_mps) {
  if (omega_radps == 0.0) return v_mci_mps;
  return v_mci_mps - surface_velocity_mci(omega_radps, r_mci_m);
}

Vec3 mcmf_of(double omega_radps, double t_s, const Vec3& v_mci) {
  if (omega_radps * t_s == 0.0) return v_mci;
  return mcmf_from_mci(omega_radps, t_s) * v_mci;
}

Vec3 mci_of(double omega_radps, double t_s, const Vec3& v_mcmf) {
  if (omega_radps * t_s == 0.0) return v_mcmf;
  return mci_from_mcmf(omega_radps, t_s) * v_mcmf;
}

}  // namespace sil
