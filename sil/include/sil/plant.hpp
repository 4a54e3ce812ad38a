// Plant library of the SIL harness: the lander's translational dynamics, engine and pointing,
// the terrain under it and its navigation sensors. Used by the in-process landing (sil/app/land)
// and by the SIL process, so the two can never disagree.
//
// Frame: MCI, Moon-centred inertial, right-handed. z along the spin axis (north), x through
// (lat 0, lon 0) at t = 0. The Moon turns about z at the scenario's moon.rotation_rate_radps
// (sil/moon_frame.hpp): the terrain, the site and the touchdown judgement live in the Moon-fixed
// frame MCMF (= MCI at t = 0; docs/sensors.md, "Frames and the body"). Rate 0: MCI is Moon-fixed.
// Units: SI throughout (m, s, kg, N, rad) unless a name says otherwise (_deg).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "sil/moon_frame.hpp"
#include "sil/scenario.hpp"
#include "sil/terrain.hpp"

namespace sil {

/// Engine command as the flight software gives it (one per step, held over the step).
struct EngineCommand {
  bool engine_on = false;   ///< main engine on/off
  double thrust_N = 0.0;    ///< [N] commanded magnitude; the engine clamps it to its limits
  Vec3 dir_mci{0, 0, 1};    ///< [-] commanded thrust direction (unit), MCI
};

/// Truth state of the lander.
struct PlantState {
  double t_s = 0.0;           ///< [s] simulation time since the start of powered descent
  Vec3 r_mci_m{0, 0, 0};      ///< [m] position, MCI
  Vec3 v_mci_mps{0, 0, 0};    ///< [m/s] velocity, MCI
  double mass_kg = 0.0;       ///< [kg] total mass
  Vec3 axis_mci{0, 0, 1};     ///< [-] engine thrust axis = lander body axis (unit), MCI
  bool engine_on = false;     ///< engine firing during the last step
  double thrust_N = 0.0;      ///< [N] thrust applied during the last step (after limits)
  double fuel_used_kg = 0.0;  ///< [kg] propellant used since t = 0
};

// The terrain (sil/terrain.hpp): class Terrain, height_m / altitude_m / surface_normal.

/// State at first contact with the terrain.
struct TouchdownState {
  bool happened = false;
  double t_s = 0.0;                  ///< [s] time of contact (interpolated inside the step)
  Vec3 r_mci_m{0, 0, 0};             ///< [m] contact position (on the terrain), MCI at t_s
  Vec3 r_mcmf_m{0, 0, 0};            ///< [m] the same point, Moon-fixed (MCMF)
  Vec3 v_mci_mps{0, 0, 0};           ///< [m/s] inertial velocity at contact, MCI
  double vertical_speed_mps = 0.0;   ///< [m/s] downward speed relative to the ground (positive down)
  double horizontal_speed_mps = 0.0; ///< [m/s] speed along the local surface, relative to the ground
  double tilt_deg = 0.0;             ///< [deg] angle between the body axis and the surface normal
  double mass_kg = 0.0;              ///< [kg] mass at contact
  double lat_deg = 0.0, lon_deg = 0.0;  ///< [deg] of the contact, Moon-fixed
};

/// Translational dynamics with variable mass, engine limits and a slew-rate-limited thrust axis.
/// Central gravity; fixed-step RK4 in MCI with the command held over the step (zero-order hold).
/// The terrain turns with the Moon: every height query takes the position to MCMF at its time,
/// and after touchdown the vehicle rides the surface (r = Rz(omega t) r_mcmf, v = omega z x r).
/// The truth dispersions of the scenario ([dispersion]) apply: true thrust = thrust_scale x the
/// limited command, mass flow = true thrust / (exhaust_vel_scale x ve), the thrust misaligned
/// from the body axis by thrust_dir_error_deg, and the dispersed initial state.
class Plant {
 public:
  explicit Plant(const Scenario& sc);
  /// Advance one step of `dt_s` under `cmd`. Slews the body axis toward `cmd.dir_mci` by at most
  /// slew_rate * dt (held during the step), clamps thrust to [thrust_min, thrust_max] when on,
  /// integrates r, v, m by RK4. Detects the first crossing of the terrain inside the step, records
  /// the touchdown state there and freezes the vehicle on the ground.
  void step(const EngineCommand& cmd, double dt_s);
  const PlantState& state() const { return x_; }
  const TouchdownState& touchdown() const { return td_; }
  const Terrain& terrain() const { return terrain_; }
  /// [m] current height above the terrain.
  double altitude_m() const { return terrain_.altitude_m(position_mcmf_m()); }
  /// [m] current position in the Moon-fixed frame (the terrain's), MCMF.
  Vec3 position_mcmf_m() const { return mcmf_of(omega_radps_, x_.t_s, x_.r_mci_m); }
  /// [m/s] current velocity relative to the ground (v - omega z x r), MCI axes.
  Vec3 ground_velocity_mci_mps() const {
    return velocity_relative_to_surface_mci(omega_radps_, x_.r_mci_m, x_.v_mci_mps);
  }
  /// [rad/s] the Moon's rotation rate the plant flies (the scenario's).
  double omega_radps() const { return omega_radps_; }
  /// Set the state directly (tests, e.g. a Kepler orbit).
  void set_state(const PlantState& x) { x_ = x; }

 private:
  Vec3 thrust_direction(const Vec3& axis) const;
  Scenario sc_;
  Terrain terrain_;
  PlantState x_;
  TouchdownState td_;
  double misalign_azimuth_rad_ = 0.0;  ///< [rad] of the thrust misalignment about the axis
  double omega_radps_ = 0.0;           ///< [rad/s] moon.rotation_rate_radps
};

/// Initial state from the scenario: at perilune of the landing-preparation orbit, in the plane of
/// the site meridian, flying south to north, body axis opposite to the velocity, engine off.
PlantState initial_state(const Scenario& sc);
/// The true initial state: initial_state() with the mass offset and the initial position and
/// velocity errors of [dispersion] (east/north/up at perilune, fixed plus seeded sigma draws).
PlantState dispersed_initial_state(const Scenario& sc);
/// [rad] the misalignment azimuth: the scenario's, or drawn from the dispersion seed.
double misalignment_azimuth_rad(const Scenario& sc);
/// Unit thrust direction for the body axis `axis` under a misalignment of `error_rad` toward
/// azimuth `azimuth_rad` in the body frame x = axis, y = site east made perpendicular to the
/// axis (the roll the lander holds: y across the descent plane), z = x cross y. Azimuth 0 tilts
/// the thrust toward y, 90 deg toward z. error 0 returns `axis` itself.
Vec3 misaligned_thrust_direction(const Vec3& axis, const Vec3& site_east, double error_rad,
                                 double azimuth_rad);

/// Navigation measurement (what the flight software receives).
struct NavMeasurement {
  double t_s = 0.0;
  Vec3 r_mci_m{0, 0, 0};
  Vec3 v_mci_mps{0, 0, 0};
  bool nav_valid = true;
  double altimeter_m = 0.0;   ///< [m] height above the terrain below (laser/radar altimeter)
  bool altimeter_valid = true;
};

/// Navigation sensor: truth plus a constant bias and white Gaussian noise from a seeded,
/// platform-independent generator (SplitMix64 + Box-Muller), so a seed always gives the same run.
class NavSensor {
 public:
  explicit NavSensor(const Scenario& sc);
  NavMeasurement measure(const PlantState& x, const Terrain& terrain);

 private:
  double gauss();
  SensorConfig cfg_;
  uint64_t rng_state_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace sil
