// Scenario of a landing, read from a TOML-subset file (sil/scenarios/*.toml).
// Every field has the brief's case as its default (sil/scenarios/default.toml states the sources).
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "sil/sensor_config.hpp"

namespace sil {

struct DemGrid;  // sil/terrain.hpp: a loaded DEM (shared, immutable)

struct MoonConfig {
  double radius_m = 1737013.0;   ///< [m] mean radius (brief)
  double gm_m3ps2 = 4.9028e12;   ///< [m^3/s^2] GM (brief; LRO-era value, not 6.674e-11*7.3477e22)
  /// [rad/s] sidereal rotation about MCI z (2 pi / 27.321661 d, IAU; docs/sensors.md "Conventions",
  /// issue 12 section 3). The plant's terrain, site, camera, sensors and monitor turn with it
  /// (sil/moon_frame.hpp); the harness uploads it to the flight software (moon_rotation_radps).
  /// 0: the problem's non-rotating Moon.
  double rotation_rate_radps = 2.6617e-6;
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
  double downrange_deg = 12.672;  // design: the flown descent from perilune to the site (`make orbit`)
  /// [deg] perilune displaced along the track (positive: toward the site, so the descent starts
  /// this much closer to it); downrange_deg stays the nominal (issue 13). Default 0.
  double along_track_offset_deg = 0.0;
  /// [m] perilune displaced across the track at its altitude (positive: east), the orbit plane
  /// turned about the perilune velocity (issue 13). Default 0.
  double cross_track_offset_m = 0.0;
  /// [s] the run starts this long before the perilune, engine off: the flight software's coast
  /// before ignition (issue 13), which chooses the ignition time; the harness uploads an ignition
  /// window of twice this (fsw parameter ignition_window_s). Default 0: lit at perilune, t = 0.
  double coast_s = 0.0;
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

/// Who answers the imaging requests. mode "scripted": the scripted offsets below, a stand-in that
/// knows nothing of the terrain (tests of guidance on flat ground); mode "process": the camera's map
/// scored by the hazard library (hazard/: the hazard process over LCM, the same code in process).
/// Either way the answer is released `*_latency_s` of simulated time after the request.
struct ScriptedHazardConfig {
  std::string mode = "scripted";  ///< "scripted" | "process"
  double coarse_east_m = 0.0, coarse_north_m = 0.0, coarse_latency_s = 1.0;
  double fine_east_m = 0.0, fine_north_m = 0.0, fine_latency_s = 1.0;
};

/// The true terrain (docs/terrain.md). Heights are a pure function h(east, north) in the tangent
/// plane at the site (gnomonic projection, sil/terrain.hpp), added to the site elevation.
struct TerrainConfig {
  std::string model = "flat";             ///< "flat" | "craters" | "dem"
  unsigned long long seed = 1;            ///< craters: the world (every feature) from this seed
  // -- craters: size-frequency distribution N(>D) = density_per_m2 * D^-sfd_slope (D in m)
  double crater_density_per_m2 = 0.02;    ///< [1/m^2] cumulative at D = 1 m (equilibrium ~0.079, Gault 1970)
  double sfd_slope = 2.0;                 ///< [-] cumulative power-law exponent (equilibrium: 2)
  double crater_d_min_m = 0.5;            ///< [m] smallest crater
  double crater_d_max_m = 1000.0;         ///< [m] largest crater
  // -- craters: morphology of a fresh simple crater (Pike 1977: d/D ~ 0.2, rim ~ 0.04 D)
  double depth_ratio = 0.2;               ///< [-] rim crest to floor / D, fresh
  double rim_ratio = 0.04;                ///< [-] rim crest above the surroundings / D, fresh
  double ejecta_extent = 2.5;             ///< [crater radii] ejecta falls off as (r/R)^-3 to zero here
  double min_freshness = 0.25;            ///< [-] degraded craters keep this fraction of the fresh depth and rim
  // -- boulders (around fresh craters large enough to excavate blocks)
  double boulder_density_per_m2 = 0.1;    ///< [1/m^2] boulders >= boulder_d_min_m on the walls and rim of a fresh crater
  double boulder_d_min_m = 0.2;           ///< [m]
  double boulder_d_max_m = 2.0;           ///< [m]
  double boulder_crater_min_d_m = 16.0;   ///< [m] only fresh craters at least this wide have boulders
  // -- regional slopes: three seeded undulations
  double regional_slope_deg = 0.5;        ///< [deg] steepest slope of each undulation (sum <= 1.5)
  double regional_wavelength_m = 4000.0;  ///< [m]
  // -- dem: a contest 8-bit TIFF or a float32/int16 GeoTIFF (docs/terrain.md: placement)
  std::string dem_path;                   ///< relative to the scenario file's folder (or absolute)
  double dem_res_m = 1.0;                 ///< [m/px] pixel size
  double dem_unit_m = 1.0;                ///< [m per value] scale of the stored values
  double dem_nodata = std::nan("");       ///< stored value meaning "no data" (NaN: none)
  double dem_edge_taper_m = 500.0;        ///< [m] outside the DEM: edge value blended to the median over this
  std::shared_ptr<const DemGrid> dem;     ///< loaded by load_scenario (else by the Terrain)
};

/// Camera/lidar elevation maps (sil/camera.hpp). Project choices; the sizes are the brief's.
struct CameraConfig {
  unsigned long long seed = 7;            ///< noise and no-data generator seed
  unsigned long long coarse_size_px = 2300;         ///< [px] brief: 2300 m x 2300 m at 1 m/px from 2.4 km
  double coarse_res_m = 1.0;              ///< [m/px]
  double coarse_noise_m = 0.1;            ///< [m] 1-sigma height noise (stereo/lidar DEM at 1 m)
  unsigned long long fine_size_px = 1000;           ///< [px] brief: 100 m x 100 m at 0.1 m/px at 100 m
  double fine_res_m = 0.1;                ///< [m/px]
  double fine_noise_m = 0.02;             ///< [m] 1-sigma height noise (lidar at 100 m)
  double nodata_fraction = 0.0;           ///< [-] isolated pixels without data (NaN)
  unsigned long long nodata_patches = 0;            ///< [-] number of no-data discs per map (shadows, dropouts)
  double nodata_patch_radius_px = 20;     ///< [px] radius of each disc
};

/// The touchdown judgement (brief: Chang'e-3's published limits; keep them configurable).
struct SafetyConfig {
  double footprint_m = 5.0;        ///< [m] diameter of the footprint circle (four pads)
  double max_slope_deg = 8.0;      ///< [deg] plane-fit slope limit
  double max_roughness_m = 0.2;    ///< [m] largest vertical departure from the plane
  double sample_m = 0.05;          ///< [m] grid spacing of the true-terrain samples in the footprint
};

/// Truth dispersions: the plant flies these, the fsw is told the nominal [vehicle]/[orbit].
/// Every default is "none" (a scenario without [dispersion] flies exactly the nominal).
struct DispersionConfig {
  unsigned long long seed = 1;               ///< draws of the sigmas and of the misalignment azimuth
  double thrust_scale = 1.0;                 ///< [-] true thrust / commanded (after the limits)
  double exhaust_vel_scale = 1.0;            ///< [-] true exhaust velocity / nominal
  double mass_offset_kg = 0.0;               ///< [kg] true initial mass - nominal
  double thrust_dir_error_deg = 0.0;         ///< [deg] fixed thrust misalignment from the body axis
  double thrust_dir_azimuth_deg = std::nan("");  ///< [deg] its direction about the axis (NaN: seeded)
  std::array<double, 3> initial_position_error_m{{0, 0, 0}};     ///< [m] east, north, up at perilune
  double initial_position_sigma_m = 0.0;     ///< [m] plus seeded 1-sigma per axis
  std::array<double, 3> initial_velocity_error_mps{{0, 0, 0}};   ///< [m/s] east, north, up
  double initial_velocity_sigma_mps = 0.0;   ///< [m/s] plus seeded 1-sigma per axis
};

struct Scenario {
  std::string name = "default";
  std::string path;  ///< file it was loaded from (empty when built in code)
  MoonConfig moon;
  SiteConfig site;
  OrbitConfig orbit;
  VehicleConfig vehicle;
  SensorConfig sensors;
  SimConfig sim;
  ScriptedHazardConfig hazard;
  TerrainConfig terrain;
  CameraConfig camera;
  SafetyConfig safety;
  DispersionConfig dispersion;
  // Raw sensors (issue 12; sil/sensor_config.hpp has every default with its source).
  ImuConfig imu;
  StarTrackerConfig star_tracker;
  RangeSensorConfig range_sensor;
  VelocimeterConfig velocimeter;
  UplinkConfig uplink;
};

/// Load a scenario file. Throws std::runtime_error with "file:line: message" on a syntax error,
/// an unknown section or key, a value of the wrong type, a non-finite number, or a value out of
/// its physical range (e.g. mass <= 0, thrust_min > thrust_max, dt <= 0, apolune < perilune).
/// A DEM terrain is loaded here (errors at the line of terrain.dem_path).
Scenario load_scenario(const std::string& path);
/// Validate a scenario built in code (same checks as load_scenario); throws std::runtime_error.
void validate_scenario(const Scenario& sc);

}  // namespace sil
