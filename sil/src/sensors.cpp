// Navigation sensor: truth + bias + white Gaussian noise.
//
// Generator: SplitMix64 (Vigna's reference constants) seeded with sensors.seed. Uniforms from the
// top 53 bits: u1 = (k + 1) * 2^-53 in (0, 1] (so log(u1) is finite), u2 = k * 2^-53 in [0, 1).
// Gaussians by Box-Muller in pairs: z0 = sqrt(-2 ln u1) cos(2 pi u2) first, then the spare
// z1 = sqrt(-2 ln u1) sin(2 pi u2). Integer arithmetic is bit-exact everywhere; the Gaussians
// depend only on the platform's log/cos/sin (last-ulp differences at most).
//
// Each measure() draws exactly 7 Gaussians (3 position, 3 velocity, 1 altimeter), in that order,
// whatever the sigmas and validity flags, so a seed always gives the same stream.
#include <cmath>

#include "sil/plant.hpp"

namespace sil {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kTwoPow53 = 9007199254740992.0;  // 2^53

uint64_t splitmix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

NavSensor::NavSensor(const Scenario& sc) : cfg_(sc.sensors), rng_state_(sc.sensors.seed) {}

double NavSensor::gauss() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = static_cast<double>((splitmix64(&rng_state_) >> 11) + 1) / kTwoPow53;
  const double u2 = static_cast<double>(splitmix64(&rng_state_) >> 11) / kTwoPow53;
  const double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(kTwoPi * u2);
  have_spare_ = true;
  return rad * std::cos(kTwoPi * u2);
}

NavMeasurement NavSensor::measure(const PlantState& x, const Terrain& terrain) {
  // Drawn in a loop for a fixed order (the order of function arguments is unspecified).
  double n[7];
  for (double& ni : n) ni = gauss();
  const Vec3 n_pos(n[0], n[1], n[2]);
  const Vec3 n_vel(n[3], n[4], n[5]);
  const double n_alt = n[6];
  const double alt_true_m = terrain.altitude_m(x.r_mci_m);
  NavMeasurement m;
  m.t_s = x.t_s;
  m.r_mci_m = x.r_mci_m + Vec3::Constant(cfg_.pos_bias_m) + cfg_.pos_sigma_m * n_pos;
  m.v_mci_mps = x.v_mci_mps + Vec3::Constant(cfg_.vel_bias_mps) + cfg_.vel_sigma_mps * n_vel;
  m.nav_valid = true;
  m.altimeter_m = alt_true_m + cfg_.alt_bias_m + cfg_.alt_sigma_m * n_alt;
  m.altimeter_valid = alt_true_m <= cfg_.alt_max_range_m;
  return m;
}

}  // namespace sil
