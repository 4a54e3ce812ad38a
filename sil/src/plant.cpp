// Lander translational dynamics: central gravity, variable mass, engine limits, a slew-rate
// limited thrust axis, RK4 with the command held over the step, touchdown detection.
//
// Plant conventions (beyond the header):
// - The thrust axis is slewed first, then held over the whole step.
// - A non-finite commanded direction (or one of ~zero norm) keeps the current axis.
// - A non-finite commanded thrust with engine_on is treated as engine off for that step.
// - Guard: a step whose burn would leave less than kMinMass_kg is flown engine off. The
//   scenario has no dry mass; the guard only keeps m > 0 so the dynamics stay finite.
// - Touchdown: the first step that ends with altitude <= 0 (having started above 0) is
//   re-integrated with a shorter RK4 step found by bisection to get the contact. A step that
//   starts at or below the terrain is a touchdown at the start of the step. A dip below the
//   terrain that recovers inside one step is not seen (steps are 0.02 s, the terrain flat).
// - After touchdown the vehicle stays on its contact point of the (rotating) ground: step()
//   advances t and, with a rotating Moon, carries r and v with the surface.
// - The Moon rotates (moon.rotation_rate_radps): the dynamics are inertial (MCI); each terrain
//   query takes the position to the Moon-fixed frame at its own time (the bisection's too).
// - Truth dispersions ([dispersion]): the engine delivers thrust_scale x the limited command
//   (the limits apply to the command), the mass flow is that thrust over the true exhaust
//   velocity (exhaust_vel_scale x ve), and the thrust leaves the body axis at the fixed
//   misalignment (misaligned_thrust_direction). With the defaults each of these is skipped, so
//   a scenario without [dispersion] is computed exactly as before.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sil/plant.hpp"
#include "sil/rng.hpp"

namespace sil {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;      ///< [rad/deg]
constexpr double kMinMass_kg = 1.0;       ///< [kg] plant guard, see the file comment
constexpr int kBisectIterations = 40;     ///< contact time to dt * 2^-40
constexpr double kParallelEps = 1e-12;    ///< [-] |a x b| below this: (anti)parallel

/// Integrated part of the state.
struct Dyn {
  Vec3 r;    ///< [m] MCI
  Vec3 v;    ///< [m/s] MCI
  double m;  ///< [kg]
};

/// Forces held over a step.
struct Forcing {
  double gm_m3ps2;   ///< [m^3/s^2]
  double thrust_N;   ///< [N]
  double ve_mps;     ///< [m/s] effective exhaust velocity
  Vec3 axis;         ///< [-] unit thrust direction, MCI (the body axis, misaligned if dispersed)
};

Dyn derivative(const Dyn& x, const Forcing& f) {
  const double rn = x.r.norm();
  const Vec3 a = -f.gm_m3ps2 / (rn * rn * rn) * x.r + (f.thrust_N / x.m) * f.axis;
  return Dyn{x.v, a, -f.thrust_N / f.ve_mps};
}

/// x + h * d
Dyn add(const Dyn& x, const Dyn& d, double h) {
  return Dyn{x.r + h * d.r, x.v + h * d.v, x.m + h * d.m};
}

/// One classical RK4 step of length h [s].
Dyn rk4(const Dyn& x, const Forcing& f, double h) {
  const Dyn k1 = derivative(x, f);
  const Dyn k2 = derivative(add(x, k1, 0.5 * h), f);
  const Dyn k3 = derivative(add(x, k2, 0.5 * h), f);
  const Dyn k4 = derivative(add(x, k3, h), f);
  return Dyn{x.r + (h / 6.0) * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r),
             x.v + (h / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
             x.m + (h / 6.0) * (k1.m + 2.0 * k2.m + 2.0 * k3.m + k4.m)};
}

bool finite(const Vec3& v) { return v.allFinite(); }

/// [rad] angle between two vectors (robust near 0 and pi).
double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// A unit vector perpendicular to the unit `a`, chosen deterministically (the MCI basis vector
/// least aligned with `a`, crossed with it).
Vec3 perpendicular(const Vec3& a) {
  Eigen::Index i = 0;
  a.cwiseAbs().minCoeff(&i);
  return a.cross(Vec3::Unit(i)).normalized();
}

/// Rotates the unit `axis` toward `cmd` by at most `max_rad` along the great circle.
Vec3 slew(const Vec3& axis, const Vec3& cmd, double max_rad) {
  const double cn = cmd.norm();
  if (!finite(cmd) || !(cn > kParallelEps)) return axis;
  const Vec3 target = cmd / cn;
  const double ang = angle_between(axis, target);
  if (ang <= max_rad) return target;
  const Vec3 c = axis.cross(target);
  const double cnorm = c.norm();
  // k: unit rotation axis, perpendicular to `axis`; antiparallel -> a fixed perpendicular.
  const Vec3 k = cnorm > kParallelEps ? Vec3(c / cnorm) : perpendicular(axis);
  // Rodrigues with k . axis = 0.
  return (std::cos(max_rad) * axis + std::sin(max_rad) * k.cross(axis)).normalized();
}

/// [N] thrust of the step after limits; 0 when off (or when the command is not finite).
double engine_thrust(const EngineCommand& cmd, const VehicleConfig& veh) {
  if (!cmd.engine_on || !std::isfinite(cmd.thrust_N)) return 0.0;
  return std::clamp(cmd.thrust_N, veh.thrust_min_N, veh.thrust_max_N);
}

/// Current axis as a unit vector; an unusable one (zero, NaN) is replaced by the command's.
Vec3 current_axis(const Vec3& axis, const Vec3& cmd) {
  const double n = axis.norm();
  if (finite(axis) && n > kParallelEps) return axis / n;
  const double cn = cmd.norm();
  if (finite(cmd) && cn > kParallelEps) return cmd / cn;
  return Vec3(0, 0, 1);
}

/// Stores an integrated state into the plant state (fuel used from the mass change).
void store(PlantState& x, const Dyn& d, double t_s) {
  x.fuel_used_kg += x.mass_kg - d.m;
  x.r_mci_m = d.r;
  x.v_mci_mps = d.v;
  x.mass_kg = d.m;
  x.t_s = t_s;
}

/// [m] height above the terrain of the MCI position r at time t: the terrain is Moon-fixed.
double altitude_at(const Terrain& terrain, double omega_radps, double t_s, const Vec3& r_mci_m) {
  return terrain.altitude_m(mcmf_of(omega_radps, t_s, r_mci_m));
}

/// Touchdown record of the contact state `xc` at `t_s` with body axis `axis`: the speeds relative
/// to the ground, the contact point and its lat/lon in the Moon-fixed frame.
TouchdownState contact(const Terrain& terrain, double omega_radps, const Dyn& xc, const Vec3& axis, double t_s) {
  const Vec3 r_mcmf = mcmf_of(omega_radps, t_s, xc.r);
  const Vec3 up = terrain.surface_normal(xc.r);  // radial: the same direction in either frame's axes
  const Vec3 v_ground = velocity_relative_to_surface_mci(omega_radps, xc.r, xc.v);
  const double v_up_mps = v_ground.dot(up);
  TouchdownState td;
  td.happened = true;
  td.t_s = t_s;
  td.r_mcmf_m = r_mcmf - terrain.altitude_m(r_mcmf) * terrain.surface_normal(r_mcmf);  // on the terrain, below
  td.r_mci_m = mci_of(omega_radps, t_s, td.r_mcmf_m);
  td.v_mci_mps = xc.v;
  td.vertical_speed_mps = -v_up_mps;
  td.horizontal_speed_mps = (v_ground - v_up_mps * up).norm();
  td.tilt_deg = angle_between(axis, up) / kDeg;
  td.mass_kg = xc.m;
  double lat = 0.0, lon = 0.0;
  latlon_from_vector(td.r_mcmf_m, &lat, &lon);
  td.lat_deg = lat / kDeg;
  td.lon_deg = lon / kDeg;
  return td;
}

/// [-] fraction of the step h from t0 at which the RK4 solution from x0 (above the terrain)
/// reaches it, by bisection; `xc` receives the state there (at or just below the terrain).
double contact_fraction(const Terrain& terrain, double omega_radps, double t0_s, const Dyn& x0, const Forcing& f,
                        double h, Dyn* xc) {
  double lo = 0.0, hi = 1.0;
  *xc = rk4(x0, f, h);
  for (int i = 0; i < kBisectIterations; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Dyn xm = rk4(x0, f, mid * h);
    if (altitude_at(terrain, omega_radps, t0_s + mid * h, xm.r) > 0.0) {
      lo = mid;
    } else {
      hi = mid;
      *xc = xm;
    }
  }
  return hi;
}

/// On the ground at t: the vehicle rides the surface point r_mcmf (position and velocity, MCI).
void ride_surface(PlantState& x, const TouchdownState& td, double omega_radps, double t_s) {
  x.t_s = t_s;
  if (omega_radps == 0.0) return;  // the non-rotating Moon: frozen where it landed
  x.r_mci_m = mci_of(omega_radps, t_s, td.r_mcmf_m);
  x.v_mci_mps = surface_velocity_mci(omega_radps, x.r_mci_m);
}

}  // namespace

Plant::Plant(const Scenario& sc) : sc_(sc), terrain_(sc), omega_radps_(sc.moon.rotation_rate_radps) {
  validate_scenario(sc);
  x_ = dispersed_initial_state(sc);
  misalign_azimuth_rad_ = misalignment_azimuth_rad(sc);
}

double misalignment_azimuth_rad(const Scenario& sc) {
  const DispersionConfig& d = sc.dispersion;
  if (std::isfinite(d.thrust_dir_azimuth_deg)) return d.thrust_dir_azimuth_deg * kDeg;
  Rng rng(hash_keys(d.seed, 0xA217ULL));
  return 2.0 * kPi * rng.uniform();
}

Vec3 misaligned_thrust_direction(const Vec3& axis, const Vec3& site_east, double error_rad, double azimuth_rad) {
  if (error_rad == 0.0) return axis;
  Vec3 y = site_east - site_east.dot(axis) * axis;
  const double yn = y.norm();
  y = yn > kParallelEps ? Vec3(y / yn) : perpendicular(axis);
  const Vec3 z = axis.cross(y);
  const Vec3 tilt = std::cos(azimuth_rad) * y + std::sin(azimuth_rad) * z;
  return (std::cos(error_rad) * axis + std::sin(error_rad) * tilt).normalized();
}

Vec3 Plant::thrust_direction(const Vec3& axis) const {
  const double err = sc_.dispersion.thrust_dir_error_deg;
  if (err == 0.0) return axis;
  return misaligned_thrust_direction(axis, terrain_.frame().east, err * kDeg, misalign_azimuth_rad_);
}

PlantState dispersed_initial_state(const Scenario& sc) {
  PlantState x = initial_state(sc);
  const DispersionConfig& d = sc.dispersion;
  x.mass_kg += d.mass_offset_kg;
  const bool pos = d.initial_position_sigma_m > 0.0 || d.initial_position_error_m != std::array<double, 3>{{0, 0, 0}};
  const bool vel = d.initial_velocity_sigma_mps > 0.0 || d.initial_velocity_error_mps != std::array<double, 3>{{0, 0, 0}};
  if (!pos && !vel) return x;
  // East, north, up at the initial point; six Gaussians always drawn in this order.
  const Vec3 up = x.r_mci_m.normalized();
  Vec3 east = Vec3(0, 0, 1).cross(up);
  east = east.norm() > kParallelEps ? Vec3(east.normalized()) : perpendicular(up);
  const Vec3 north = up.cross(east);
  Rng rng(hash_keys(d.seed, 0x1217ULL));
  double g[6];
  for (double& gi : g) gi = rng.gauss();
  const auto& p = d.initial_position_error_m;
  const auto& v = d.initial_velocity_error_mps;
  const double ps = d.initial_position_sigma_m, vs = d.initial_velocity_sigma_mps;
  x.r_mci_m += (p[0] + ps * g[0]) * east + (p[1] + ps * g[1]) * north + (p[2] + ps * g[2]) * up;
  x.v_mci_mps += (v[0] + vs * g[3]) * east + (v[1] + vs * g[4]) * north + (v[2] + vs * g[5]) * up;
  return x;
}

PlantState initial_state(const Scenario& sc) {
  validate_scenario(sc);
  const double rp_m = sc.moon.radius_m + sc.orbit.perilune_alt_m;
  const double ra_m = sc.moon.radius_m + sc.orbit.apolune_alt_m;
  const double a_m = 0.5 * (rp_m + ra_m);
  const double vp_mps = std::sqrt(sc.moon.gm_m3ps2 * (2.0 / rp_m - 1.0 / a_m));  // vis-viva
  const double lat = (sc.site.lat_deg - sc.orbit.downrange_deg + sc.orbit.along_track_offset_deg) * kDeg;
  const double lon = sc.site.lon_deg * kDeg;
  // d(unit_from_latlon)/d(lat): local north, the direction of a south-to-north meridian pass.
  const Vec3 north(-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat));
  // Across the track: the perilune turned about its velocity (north) by offset / rp; north x up = east.
  const Vec3 up = unit_from_latlon(lat, lon);
  const double cross_rad = sc.orbit.cross_track_offset_m / rp_m;
  PlantState x;
  x.t_s = 0.0;
  x.r_mci_m = rp_m * (std::cos(cross_rad) * up + std::sin(cross_rad) * north.cross(up));
  x.v_mci_mps = vp_mps * north;
  if (sc.orbit.coast_s > 0.0) {  // the start orbit.coast_s before the perilune: its orbit flown back (RK4, <= 0.02 s)
    const int n = static_cast<int>(std::ceil(sc.orbit.coast_s / 0.02));
    const Forcing f{sc.moon.gm_m3ps2, 0.0, sc.vehicle.exhaust_vel_mps, -north};
    Dyn d{x.r_mci_m, x.v_mci_mps, sc.vehicle.mass_kg};
    for (int i = 0; i < n; ++i) d = rk4(d, f, -sc.orbit.coast_s / n);
    x.r_mci_m = d.r;
    x.v_mci_mps = d.v;
  }
  x.mass_kg = sc.vehicle.mass_kg;
  x.axis_mci = -north;
  x.engine_on = false;
  x.thrust_N = 0.0;
  x.fuel_used_kg = 0.0;
  return x;
}

void Plant::step(const EngineCommand& cmd, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("Plant::step: dt_s must be finite and > 0");
  }
  const double t0_s = x_.t_s;
  if (td_.happened) {  // on the ground: the clock runs, the vehicle turns with the Moon
    ride_surface(x_, td_, omega_radps_, t0_s + dt_s);
    x_.engine_on = false;
    x_.thrust_N = 0.0;
    return;
  }
  // (a) pointing, then (b) engine; both held over the step.
  const Vec3 axis0 = current_axis(x_.axis_mci, cmd.dir_mci);
  x_.axis_mci = slew(axis0, cmd.dir_mci, sc_.vehicle.slew_rate_dps * kDeg * dt_s);
  const DispersionConfig& disp = sc_.dispersion;
  const double ve_mps =
      disp.exhaust_vel_scale == 1.0 ? sc_.vehicle.exhaust_vel_mps : sc_.vehicle.exhaust_vel_mps * disp.exhaust_vel_scale;
  double thrust_N = engine_thrust(cmd, sc_.vehicle);
  if (disp.thrust_scale != 1.0) thrust_N *= disp.thrust_scale;
  if (x_.mass_kg - thrust_N / ve_mps * dt_s < kMinMass_kg) thrust_N = 0.0;  // plant guard
  x_.thrust_N = thrust_N;
  x_.engine_on = thrust_N > 0.0;
  const Forcing f{sc_.moon.gm_m3ps2, thrust_N, ve_mps, thrust_direction(x_.axis_mci)};

  // (c) RK4, (d) touchdown.
  const Dyn x0{x_.r_mci_m, x_.v_mci_mps, x_.mass_kg};
  double t_contact_s = t0_s;
  Dyn xc = x0;
  if (altitude_at(terrain_, omega_radps_, t0_s, x0.r) > 0.0) {
    const Dyn x1 = rk4(x0, f, dt_s);
    if (altitude_at(terrain_, omega_radps_, t0_s + dt_s, x1.r) > 0.0) {
      store(x_, x1, t0_s + dt_s);
      return;
    }
    t_contact_s = t0_s + contact_fraction(terrain_, omega_radps_, t0_s, x0, f, dt_s, &xc) * dt_s;
  }
  td_ = contact(terrain_, omega_radps_, xc, x_.axis_mci, t_contact_s);
  store(x_, Dyn{td_.r_mci_m, Vec3::Zero(), xc.m}, t0_s + dt_s);  // on the ground
  ride_surface(x_, td_, omega_radps_, t0_s + dt_s);
}

}  // namespace sil
