// Scenario of a landing, read from a TOML-subset file (sil/scenarios/*.toml).
// Every field has the brief's case as its default (sil/scenarios/default.toml states the sources).
#pragma once

#include <string>

namespace sil {

struct MoonConfig {
  double radius_m = 1737013.0;   ///< [m] mean radius (brief)
  double gm_m3ps2 = 4.9028e12;   ///< [m^3/s^2] GM (brief; LRO-era value, not 6.674e-11*7.3477e22)
};

struct SiteConfig {
  double lat_deg = 44.12;        ///< [deg] north
  double lon_deg = -19.51;       ///< [deg] east (19.51 W)
  double elevation_m = -2641.0;  ///< [m] above the mean radius
};

struct OrbitConfig {
  double perilune_alt_m = 15000.0;   ///< [m] above the mean radius
  double apolune_alt_m = 100000.0;   ///< [m] above the mean radius
  /// [deg] central angle from perilune to the site along the track (south to north). The start
  /// of powered descent (= perilune) is at site latitude minus this, at the site longitude.
  double downrange_deg = 12.73;  // design: the braking range of fsw/tables/braking_table.c (12.7178 deg) + fast adjustment
};

struct VehicleConfig {
  double mass_kg = 2400.0;          ///< [kg] at the start of powered descent
  double exhaust_vel_mps = 2940.0;  ///< [m/s] effective exhaust velocity; mdot = F / ve
  double thrust_min_N = 1500.0;     ///< [N]
  double thrust_max_N = 7500.0;     ///< [N]
  double slew_rate_dps = 10.0;      ///< [deg/s] max rate of the thrust axis
};

struct SensorConfig {
  unsigned long long seed = 1;      ///< noise generator seed
  double pos_sigma_m = 0.0;         ///< [m] 1-sigma white noise per MCI axis
  double vel_sigma_mps = 0.0;       ///< [m/s] 1-sigma white noise per MCI axis
  double pos_bias_m = 0.0;          ///< [m] constant bias added to every MCI axis
  double vel_bias_mps = 0.0;        ///< [m/s] constant bias added to every MCI axis
  double alt_sigma_m = 0.0;         ///< [m] altimeter 1-sigma noise
  double alt_bias_m = 0.0;          ///< [m] altimeter bias
  double alt_max_range_m = 20000.0; ///< [m] altimeter invalid above this height
};

struct SimConfig {
  double dt_s = 0.02;      ///< [s] lockstep period (fsw step = plant step)
  double t_max_s = 1500.0; ///< [s] run ends (failure) if no touchdown by then
};

/// Stand-in for the hazard process until it exists: sites answered after a latency, as offsets
/// from the image centre in the image's east/north frame.
struct ScriptedHazardConfig {
  double coarse_east_m = 0.0, coarse_north_m = 0.0, coarse_latency_s = 1.0;
  double fine_east_m = 0.0, fine_north_m = 0.0, fine_latency_s = 1.0;
};

struct Scenario {
  std::string name = "default";
  MoonConfig moon;
  SiteConfig site;
  OrbitConfig orbit;
  VehicleConfig vehicle;
  SensorConfig sensors;
  SimConfig sim;
  ScriptedHazardConfig hazard;
};

/// Load a scenario file. Throws std::runtime_error with "file:line: message" on a syntax error,
/// an unknown section or key, a value of the wrong type, a non-finite number, or a value out of
/// its physical range (e.g. mass <= 0, thrust_min > thrust_max, dt <= 0, apolune < perilune).
Scenario load_scenario(const std::string& path);
/// Validate a scenario built in code (same checks as load_scenario); throws std::runtime_error.
void validate_scenario(const Scenario& sc);

}  // namespace sil
