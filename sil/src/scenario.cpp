// Scenario files: a TOML subset, one `key = value` per line.
//
//   # comment                    (also after a value)
//   name = "text"                top level, before any section
//   [section]                    moon, site, orbit, vehicle, sensors, sim, hazard, terrain,
//                                camera, safety, dispersion, and the raw sensors' imu,
//                                star_tracker, range_sensor, velocimeter, uplink
//   key = 1.5e3                  number (int or float, optional exponent)
//   key = [1.0, -2, 3e1]         three numbers (east, north, up vectors of [dispersion]; x, y, z
//                                body-axis vectors of the raw sensors)
//   key = true                   boolean (no field uses one yet; accepted by the grammar)
//   key = "text"                 double-quoted string, escapes \" \\ \n \t
//
// Keys are the struct field names of sil/scenario.hpp. Missing keys keep their defaults. Every
// error is a std::runtime_error "path:line: message"; line 0 means the file as a whole. A DEM
// terrain (terrain.model = "dem") is loaded at the end, its path relative to the file's folder.
#include "sil/scenario.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sil/terrain.hpp"

namespace sil {
namespace {

// ---------------------------------------------------------------- field table

enum class FieldType { Number, Integer, String, Triple, BodyTriple };

/// One assignable field: "section.key" and where it lives in a Scenario.
struct Field {
  FieldType type;
  double* number = nullptr;
  unsigned long long* integer = nullptr;
  std::string* text = nullptr;
  std::array<double, 3>* triple = nullptr;
};

Field num(double* p) { return Field{FieldType::Number, p, nullptr, nullptr, nullptr}; }
Field uint(unsigned long long* p) { return Field{FieldType::Integer, nullptr, p, nullptr, nullptr}; }
Field str(std::string* p) { return Field{FieldType::String, nullptr, nullptr, p, nullptr}; }
Field tri(std::array<double, 3>* p) { return Field{FieldType::Triple, nullptr, nullptr, nullptr, p}; }
Field body(std::array<double, 3>* p) { return Field{FieldType::BodyTriple, nullptr, nullptr, nullptr, p}; }

/// Every key of the file format, "section.key" (top-level keys have no section: "name").
std::map<std::string, Field> field_table(Scenario& sc) {
  return {
      {"name", str(&sc.name)},
      {"moon.radius_m", num(&sc.moon.radius_m)},
      {"moon.gm_m3ps2", num(&sc.moon.gm_m3ps2)},
      {"moon.rotation_rate_radps", num(&sc.moon.rotation_rate_radps)},
      {"site.lat_deg", num(&sc.site.lat_deg)},
      {"site.lon_deg", num(&sc.site.lon_deg)},
      {"site.elevation_m", num(&sc.site.elevation_m)},
      {"orbit.perilune_alt_m", num(&sc.orbit.perilune_alt_m)},
      {"orbit.apolune_alt_m", num(&sc.orbit.apolune_alt_m)},
      {"orbit.downrange_deg", num(&sc.orbit.downrange_deg)},
      {"orbit.along_track_offset_deg", num(&sc.orbit.along_track_offset_deg)},
      {"orbit.cross_track_offset_m", num(&sc.orbit.cross_track_offset_m)},
      {"orbit.coast_s", num(&sc.orbit.coast_s)},
      {"vehicle.mass_kg", num(&sc.vehicle.mass_kg)},
      {"vehicle.exhaust_vel_mps", num(&sc.vehicle.exhaust_vel_mps)},
      {"vehicle.thrust_min_N", num(&sc.vehicle.thrust_min_N)},
      {"vehicle.thrust_max_N", num(&sc.vehicle.thrust_max_N)},
      {"vehicle.slew_rate_dps", num(&sc.vehicle.slew_rate_dps)},
      {"sensors.seed", uint(&sc.sensors.seed)},
      {"sensors.pos_sigma_m", num(&sc.sensors.pos_sigma_m)},
      {"sensors.vel_sigma_mps", num(&sc.sensors.vel_sigma_mps)},
      {"sensors.pos_bias_m", num(&sc.sensors.pos_bias_m)},
      {"sensors.vel_bias_mps", num(&sc.sensors.vel_bias_mps)},
      {"sensors.alt_sigma_m", num(&sc.sensors.alt_sigma_m)},
      {"sensors.alt_bias_m", num(&sc.sensors.alt_bias_m)},
      {"sensors.alt_max_range_m", num(&sc.sensors.alt_max_range_m)},
      {"sim.dt_s", num(&sc.sim.dt_s)},
      {"sim.t_max_s", num(&sc.sim.t_max_s)},
      {"hazard.mode", str(&sc.hazard.mode)},
      {"hazard.coarse_east_m", num(&sc.hazard.coarse_east_m)},
      {"hazard.coarse_north_m", num(&sc.hazard.coarse_north_m)},
      {"hazard.coarse_latency_s", num(&sc.hazard.coarse_latency_s)},
      {"hazard.fine_east_m", num(&sc.hazard.fine_east_m)},
      {"hazard.fine_north_m", num(&sc.hazard.fine_north_m)},
      {"hazard.fine_latency_s", num(&sc.hazard.fine_latency_s)},
      {"terrain.model", str(&sc.terrain.model)},
      {"terrain.seed", uint(&sc.terrain.seed)},
      {"terrain.crater_density_per_m2", num(&sc.terrain.crater_density_per_m2)},
      {"terrain.sfd_slope", num(&sc.terrain.sfd_slope)},
      {"terrain.crater_d_min_m", num(&sc.terrain.crater_d_min_m)},
      {"terrain.crater_d_max_m", num(&sc.terrain.crater_d_max_m)},
      {"terrain.depth_ratio", num(&sc.terrain.depth_ratio)},
      {"terrain.rim_ratio", num(&sc.terrain.rim_ratio)},
      {"terrain.ejecta_extent", num(&sc.terrain.ejecta_extent)},
      {"terrain.min_freshness", num(&sc.terrain.min_freshness)},
      {"terrain.boulder_density_per_m2", num(&sc.terrain.boulder_density_per_m2)},
      {"terrain.boulder_d_min_m", num(&sc.terrain.boulder_d_min_m)},
      {"terrain.boulder_d_max_m", num(&sc.terrain.boulder_d_max_m)},
      {"terrain.boulder_crater_min_d_m", num(&sc.terrain.boulder_crater_min_d_m)},
      {"terrain.regional_slope_deg", num(&sc.terrain.regional_slope_deg)},
      {"terrain.regional_wavelength_m", num(&sc.terrain.regional_wavelength_m)},
      {"terrain.dem_path", str(&sc.terrain.dem_path)},
      {"terrain.dem_res_m", num(&sc.terrain.dem_res_m)},
      {"terrain.dem_unit_m", num(&sc.terrain.dem_unit_m)},
      {"terrain.dem_nodata", num(&sc.terrain.dem_nodata)},
      {"terrain.dem_edge_taper_m", num(&sc.terrain.dem_edge_taper_m)},
      {"camera.seed", uint(&sc.camera.seed)},
      {"camera.coarse_size_px", uint(&sc.camera.coarse_size_px)},
      {"camera.coarse_res_m", num(&sc.camera.coarse_res_m)},
      {"camera.coarse_noise_m", num(&sc.camera.coarse_noise_m)},
      {"camera.fine_size_px", uint(&sc.camera.fine_size_px)},
      {"camera.fine_res_m", num(&sc.camera.fine_res_m)},
      {"camera.fine_noise_m", num(&sc.camera.fine_noise_m)},
      {"camera.nodata_fraction", num(&sc.camera.nodata_fraction)},
      {"camera.nodata_patches", uint(&sc.camera.nodata_patches)},
      {"camera.nodata_patch_radius_px", num(&sc.camera.nodata_patch_radius_px)},
      {"safety.footprint_m", num(&sc.safety.footprint_m)},
      {"safety.max_slope_deg", num(&sc.safety.max_slope_deg)},
      {"safety.max_roughness_m", num(&sc.safety.max_roughness_m)},
      {"safety.sample_m", num(&sc.safety.sample_m)},
      {"dispersion.seed", uint(&sc.dispersion.seed)},
      {"dispersion.thrust_scale", num(&sc.dispersion.thrust_scale)},
      {"dispersion.exhaust_vel_scale", num(&sc.dispersion.exhaust_vel_scale)},
      {"dispersion.mass_offset_kg", num(&sc.dispersion.mass_offset_kg)},
      {"dispersion.thrust_dir_error_deg", num(&sc.dispersion.thrust_dir_error_deg)},
      {"dispersion.thrust_dir_azimuth_deg", num(&sc.dispersion.thrust_dir_azimuth_deg)},
      {"dispersion.initial_position_error_m", tri(&sc.dispersion.initial_position_error_m)},
      {"dispersion.initial_position_sigma_m", num(&sc.dispersion.initial_position_sigma_m)},
      {"dispersion.initial_velocity_error_mps", tri(&sc.dispersion.initial_velocity_error_mps)},
      {"dispersion.initial_velocity_sigma_mps", num(&sc.dispersion.initial_velocity_sigma_mps)},
      {"imu.seed", uint(&sc.imu.seed)},
      {"imu.accel_bias_sigma_mps2", num(&sc.imu.accel_bias_sigma_mps2)},
      {"imu.accel_bias_mps2", body(&sc.imu.accel_bias_mps2)},
      {"imu.accel_bias_rw_mps2_rts", num(&sc.imu.accel_bias_rw_mps2_rts)},
      {"imu.accel_scale_sigma_ppm", num(&sc.imu.accel_scale_sigma_ppm)},
      {"imu.accel_scale_ppm", body(&sc.imu.accel_scale_ppm)},
      {"imu.accel_misalign_sigma_rad", num(&sc.imu.accel_misalign_sigma_rad)},
      {"imu.vrw_mps_rts", num(&sc.imu.vrw_mps_rts)},
      {"imu.gyro_bias_sigma_radps", num(&sc.imu.gyro_bias_sigma_radps)},
      {"imu.gyro_bias_radps", body(&sc.imu.gyro_bias_radps)},
      {"imu.gyro_bias_rw_radps_rts", num(&sc.imu.gyro_bias_rw_radps_rts)},
      {"imu.gyro_scale_sigma_ppm", num(&sc.imu.gyro_scale_sigma_ppm)},
      {"imu.gyro_scale_ppm", body(&sc.imu.gyro_scale_ppm)},
      {"imu.gyro_misalign_sigma_rad", num(&sc.imu.gyro_misalign_sigma_rad)},
      {"imu.arw_rad_rts", num(&sc.imu.arw_rad_rts)},
      {"imu.spike_time_s", num(&sc.imu.spike_time_s)},
      {"imu.spike_dv_b_mps", body(&sc.imu.spike_dv_b_mps)},
      {"imu.spike_dtheta_b_rad", body(&sc.imu.spike_dtheta_b_rad)},
      {"star_tracker.seed", uint(&sc.star_tracker.seed)},
      {"star_tracker.rate_hz", num(&sc.star_tracker.rate_hz)},
      {"star_tracker.sigma_arcsec", num(&sc.star_tracker.sigma_arcsec)},
      {"star_tracker.roll_sigma_arcsec", num(&sc.star_tracker.roll_sigma_arcsec)},
      {"star_tracker.outage_start_s", num(&sc.star_tracker.outage.start_s)},
      {"star_tracker.outage_duration_s", num(&sc.star_tracker.outage.duration_s)},
      {"range_sensor.seed", uint(&sc.range_sensor.seed)},
      {"range_sensor.long_beam_b", body(&sc.range_sensor.long_beam_b)},
      {"range_sensor.short_beam_b", body(&sc.range_sensor.short_beam_b)},
      {"range_sensor.min_range_m", num(&sc.range_sensor.min_range_m)},
      {"range_sensor.max_range_m", num(&sc.range_sensor.max_range_m)},
      {"range_sensor.sigma_fraction", num(&sc.range_sensor.sigma_fraction)},
      {"range_sensor.sigma_m", num(&sc.range_sensor.sigma_m)},
      {"range_sensor.bias_m", num(&sc.range_sensor.bias_m)},
      {"range_sensor.fault_time_s", num(&sc.range_sensor.fault_time_s)},
      {"range_sensor.fault_bias_step_m", num(&sc.range_sensor.fault_bias_step_m)},
      {"range_sensor.dropout_start_s", num(&sc.range_sensor.dropout.start_s)},
      {"range_sensor.dropout_duration_s", num(&sc.range_sensor.dropout.duration_s)},
      {"velocimeter.seed", uint(&sc.velocimeter.seed)},
      {"velocimeter.center_b", body(&sc.velocimeter.center_b)},
      {"velocimeter.cone_half_angle_deg", num(&sc.velocimeter.cone_half_angle_deg)},
      {"velocimeter.azimuth0_deg", num(&sc.velocimeter.azimuth0_deg)},
      {"velocimeter.max_range_m", num(&sc.velocimeter.max_range_m)},
      {"velocimeter.sigma_mps", num(&sc.velocimeter.sigma_mps)},
      {"velocimeter.sigma_fraction", num(&sc.velocimeter.sigma_fraction)},
      {"velocimeter.scale_sigma", num(&sc.velocimeter.scale_sigma)},
      {"velocimeter.fault_mode", str(&sc.velocimeter.fault_mode)},
      {"velocimeter.fault_beam", uint(&sc.velocimeter.fault_beam)},
      {"velocimeter.fault_time_s", num(&sc.velocimeter.fault_time_s)},
      {"uplink.seed", uint(&sc.uplink.seed)},
      {"uplink.pos_sigma_m", num(&sc.uplink.pos_sigma_m)},
      {"uplink.vel_sigma_mps", num(&sc.uplink.vel_sigma_mps)},
  };
}

bool known_section(const std::string& s) {
  static const char* const kSections[] = {"moon",   "site",    "orbit",  "vehicle", "sensors",   "sim",
                                          "hazard", "terrain", "camera", "safety",  "dispersion",
                                          "imu",    "star_tracker", "range_sensor", "velocimeter", "uplink"};
  for (const char* k : kSections) {
    if (s == k) return true;
  }
  return false;
}

// ---------------------------------------------------------------- range checks

/// A failed range check: the message and the keys it concerns (to find the line in a file).
struct RangeError {
  std::string message;
  std::vector<std::string> keys;
};

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

/// Appends an error when `ok` is false. Comparisons are written so that NaN fails them.
void require(std::vector<RangeError>& errs, bool ok, const std::string& key, double value,
             const std::string& rule, std::vector<std::string> also = {}) {
  if (ok) return;
  also.insert(also.begin(), key);
  errs.push_back({key + " = " + fmt(value) + " out of range: must be " + rule, also});
}

void check_moon_site(const Scenario& sc, std::vector<RangeError>& e) {
  const auto& m = sc.moon;
  const auto& s = sc.site;
  require(e, m.radius_m > 0 && std::isfinite(m.radius_m), "moon.radius_m", m.radius_m, "> 0");
  require(e, m.gm_m3ps2 > 0 && std::isfinite(m.gm_m3ps2), "moon.gm_m3ps2", m.gm_m3ps2, "> 0");
  require(e, m.rotation_rate_radps >= -1e-4 && m.rotation_rate_radps <= 1e-4, "moon.rotation_rate_radps",
          m.rotation_rate_radps, "in [-1e-4, 1e-4] rad/s");
  require(e, std::fabs(s.lat_deg) <= 90.0, "site.lat_deg", s.lat_deg, "in [-90, 90]");
  require(e, std::fabs(s.lon_deg) <= 180.0, "site.lon_deg", s.lon_deg, "in [-180, 180]");
  require(e, std::fabs(s.elevation_m) <= 20000.0, "site.elevation_m", s.elevation_m,
          "in [-20000, 20000] m");
}

void check_orbit(const Scenario& sc, std::vector<RangeError>& e) {
  const auto& o = sc.orbit;
  require(e, o.perilune_alt_m > 0 && std::isfinite(o.perilune_alt_m), "orbit.perilune_alt_m",
          o.perilune_alt_m, "> 0");
  require(e, o.apolune_alt_m >= o.perilune_alt_m && std::isfinite(o.apolune_alt_m),
          "orbit.apolune_alt_m", o.apolune_alt_m,
          ">= orbit.perilune_alt_m (" + fmt(o.perilune_alt_m) + ")", {"orbit.perilune_alt_m"});
  require(e, o.downrange_deg >= 0 && o.downrange_deg < 90.0, "orbit.downrange_deg",
          o.downrange_deg, "in [0, 90) deg");
  require(e, std::fabs(o.along_track_offset_deg) <= 5.0, "orbit.along_track_offset_deg", o.along_track_offset_deg,
          "in [-5, 5] deg");
  require(e, std::fabs(o.cross_track_offset_m) <= 50000.0, "orbit.cross_track_offset_m", o.cross_track_offset_m,
          "in [-50000, 50000] m");
  require(e, o.coast_s >= 0.0 && o.coast_s <= 60.0, "orbit.coast_s", o.coast_s, "in [0, 60] s");
}

void check_vehicle(const Scenario& sc, std::vector<RangeError>& e) {
  const auto& v = sc.vehicle;
  require(e, v.mass_kg > 0 && std::isfinite(v.mass_kg), "vehicle.mass_kg", v.mass_kg, "> 0");
  require(e, v.exhaust_vel_mps > 0 && std::isfinite(v.exhaust_vel_mps), "vehicle.exhaust_vel_mps",
          v.exhaust_vel_mps, "> 0");
  require(e, v.thrust_min_N > 0, "vehicle.thrust_min_N", v.thrust_min_N, "> 0");
  require(e, v.thrust_min_N <= v.thrust_max_N && std::isfinite(v.thrust_max_N),
          "vehicle.thrust_min_N", v.thrust_min_N,
          "<= vehicle.thrust_max_N (" + fmt(v.thrust_max_N) + ")", {"vehicle.thrust_max_N"});
  require(e, v.slew_rate_dps > 0 && std::isfinite(v.slew_rate_dps), "vehicle.slew_rate_dps",
          v.slew_rate_dps, "> 0");
}

void check_sensors(const Scenario& sc, std::vector<RangeError>& e) {
  const auto& s = sc.sensors;
  const char* kNonNeg = ">= 0";
  require(e, s.pos_sigma_m >= 0 && std::isfinite(s.pos_sigma_m), "sensors.pos_sigma_m",
          s.pos_sigma_m, kNonNeg);
  require(e, s.vel_sigma_mps >= 0 && std::isfinite(s.vel_sigma_mps), "sensors.vel_sigma_mps",
          s.vel_sigma_mps, kNonNeg);
  require(e, s.alt_sigma_m >= 0 && std::isfinite(s.alt_sigma_m), "sensors.alt_sigma_m",
          s.alt_sigma_m, kNonNeg);
  require(e, s.alt_max_range_m >= 0 && std::isfinite(s.alt_max_range_m),
          "sensors.alt_max_range_m", s.alt_max_range_m, kNonNeg);
  require(e, std::isfinite(s.pos_bias_m), "sensors.pos_bias_m", s.pos_bias_m, "finite");
  require(e, std::isfinite(s.vel_bias_mps), "sensors.vel_bias_mps", s.vel_bias_mps, "finite");
  require(e, std::isfinite(s.alt_bias_m), "sensors.alt_bias_m", s.alt_bias_m, "finite");
}

void check_sim_hazard(const Scenario& sc, std::vector<RangeError>& e) {
  const auto& s = sc.sim;
  const auto& h = sc.hazard;
  if (h.mode != "scripted" && h.mode != "process")
    e.push_back({"hazard.mode = \"" + h.mode + "\" unknown: must be \"scripted\" or \"process\"", {"hazard.mode"}});
  require(e, s.dt_s > 0 && s.dt_s <= 1.0, "sim.dt_s", s.dt_s, "in (0, 1] s");
  require(e, s.t_max_s > 0 && std::isfinite(s.t_max_s), "sim.t_max_s", s.t_max_s, "> 0");
  require(e, h.coarse_latency_s >= 0 && std::isfinite(h.coarse_latency_s),
          "hazard.coarse_latency_s", h.coarse_latency_s, ">= 0");
  require(e, h.fine_latency_s >= 0 && std::isfinite(h.fine_latency_s), "hazard.fine_latency_s",
          h.fine_latency_s, ">= 0");
  require(e, std::isfinite(h.coarse_east_m), "hazard.coarse_east_m", h.coarse_east_m, "finite");
  require(e, std::isfinite(h.coarse_north_m), "hazard.coarse_north_m", h.coarse_north_m,
          "finite");
  require(e, std::isfinite(h.fine_east_m), "hazard.fine_east_m", h.fine_east_m, "finite");
  require(e, std::isfinite(h.fine_north_m), "hazard.fine_north_m", h.fine_north_m, "finite");
}

/// lo <= x <= hi (NaN fails).
bool within(double x, double lo, double hi) { return x >= lo && x <= hi; }

std::string range_rule(double lo, double hi) { return "in [" + fmt(lo) + ", " + fmt(hi) + "]"; }

void check_terrain(const Scenario& sc, std::vector<RangeError>& e) {
  const TerrainConfig& t = sc.terrain;
  if (t.model != "flat" && t.model != "craters" && t.model != "dem") {
    e.push_back({"terrain.model = \"" + t.model + "\" unknown: must be \"flat\", \"craters\" or \"dem\"",
                 {"terrain.model"}});
    return;
  }
  struct R {
    const char* key;
    double value, lo, hi;
  };
  if (t.model == "craters") {
    const R rs[] = {
        {"terrain.crater_density_per_m2", t.crater_density_per_m2, 0.0, 1.0},
        {"terrain.sfd_slope", t.sfd_slope, 1.0, 4.0},
        {"terrain.crater_d_min_m", t.crater_d_min_m, 0.05, 1.0e4},
        {"terrain.crater_d_max_m", t.crater_d_max_m, 0.05, 2.0e4},
        {"terrain.depth_ratio", t.depth_ratio, 0.0, 0.5},
        {"terrain.rim_ratio", t.rim_ratio, 0.0, 0.2},
        {"terrain.ejecta_extent", t.ejecta_extent, 1.2, 5.0},
        {"terrain.min_freshness", t.min_freshness, 0.0, 1.0},
        {"terrain.boulder_density_per_m2", t.boulder_density_per_m2, 0.0, 1.0},
        {"terrain.boulder_d_min_m", t.boulder_d_min_m, 0.01, 4.0},
        {"terrain.boulder_d_max_m", t.boulder_d_max_m, 0.01, 4.0},
        {"terrain.boulder_crater_min_d_m", t.boulder_crater_min_d_m, 1.0, 2.0e4},
        {"terrain.regional_slope_deg", t.regional_slope_deg, 0.0, 10.0},
        {"terrain.regional_wavelength_m", t.regional_wavelength_m, 10.0, 1.0e6},
    };
    for (const R& r : rs) require(e, within(r.value, r.lo, r.hi), r.key, r.value, range_rule(r.lo, r.hi));
    require(e, t.crater_d_max_m > t.crater_d_min_m, "terrain.crater_d_max_m", t.crater_d_max_m,
            "> terrain.crater_d_min_m (" + fmt(t.crater_d_min_m) + ")", {"terrain.crater_d_min_m"});
    require(e, t.boulder_d_max_m > t.boulder_d_min_m, "terrain.boulder_d_max_m", t.boulder_d_max_m,
            "> terrain.boulder_d_min_m (" + fmt(t.boulder_d_min_m) + ")", {"terrain.boulder_d_min_m"});
  }
  if (t.model == "dem") {
    if (t.dem_path.empty() && !t.dem) e.push_back({"terrain.dem_path is required for terrain.model = \"dem\"", {"terrain.model"}});
    require(e, t.dem_res_m > 0 && t.dem_res_m <= 1.0e4, "terrain.dem_res_m", t.dem_res_m, "in (0, 10000] m");
    require(e, t.dem_unit_m > 0 && t.dem_unit_m <= 1.0e4, "terrain.dem_unit_m", t.dem_unit_m, "in (0, 10000] m");
    require(e, within(t.dem_edge_taper_m, 0.0, 1.0e6), "terrain.dem_edge_taper_m", t.dem_edge_taper_m,
            range_rule(0.0, 1.0e6));
  }
}

void check_camera_safety(const Scenario& sc, std::vector<RangeError>& e) {
  const CameraConfig& c = sc.camera;
  require(e, c.coarse_size_px >= 1 && c.coarse_size_px <= 20000, "camera.coarse_size_px",
          static_cast<double>(c.coarse_size_px), "in [1, 20000]");
  require(e, c.fine_size_px >= 1 && c.fine_size_px <= 20000, "camera.fine_size_px", static_cast<double>(c.fine_size_px),
          "in [1, 20000]");
  require(e, c.coarse_res_m > 0 && c.coarse_res_m <= 1000, "camera.coarse_res_m", c.coarse_res_m, "in (0, 1000] m");
  require(e, c.fine_res_m > 0 && c.fine_res_m <= 1000, "camera.fine_res_m", c.fine_res_m, "in (0, 1000] m");
  require(e, within(c.coarse_noise_m, 0, 100), "camera.coarse_noise_m", c.coarse_noise_m, range_rule(0, 100));
  require(e, within(c.fine_noise_m, 0, 100), "camera.fine_noise_m", c.fine_noise_m, range_rule(0, 100));
  require(e, within(c.nodata_fraction, 0, 1), "camera.nodata_fraction", c.nodata_fraction, range_rule(0, 1));
  require(e, c.nodata_patches <= 10000, "camera.nodata_patches", static_cast<double>(c.nodata_patches), "<= 10000");
  require(e, within(c.nodata_patch_radius_px, 0, 20000), "camera.nodata_patch_radius_px", c.nodata_patch_radius_px,
          range_rule(0, 20000));
  const SafetyConfig& s = sc.safety;
  require(e, s.footprint_m > 0 && s.footprint_m <= 100, "safety.footprint_m", s.footprint_m, "in (0, 100] m");
  require(e, within(s.max_slope_deg, 0, 89), "safety.max_slope_deg", s.max_slope_deg, range_rule(0, 89));
  require(e, within(s.max_roughness_m, 0, 100), "safety.max_roughness_m", s.max_roughness_m, range_rule(0, 100));
  require(e, s.sample_m > 0 && s.sample_m * 400 >= 0.5 * s.footprint_m && s.sample_m <= s.footprint_m,
          "safety.sample_m", s.sample_m, "in [footprint / 800, footprint] (at most 400 samples per radius)",
          {"safety.footprint_m"});
}

void check_dispersion(const Scenario& sc, std::vector<RangeError>& e) {
  const DispersionConfig& d = sc.dispersion;
  require(e, within(d.thrust_scale, 0.5, 1.5), "dispersion.thrust_scale", d.thrust_scale, range_rule(0.5, 1.5));
  require(e, within(d.exhaust_vel_scale, 0.5, 1.5), "dispersion.exhaust_vel_scale", d.exhaust_vel_scale,
          range_rule(0.5, 1.5));
  require(e, std::isfinite(d.mass_offset_kg) && sc.vehicle.mass_kg + d.mass_offset_kg > 1.0, "dispersion.mass_offset_kg",
          d.mass_offset_kg, "finite, with vehicle.mass_kg + offset > 1 kg", {"vehicle.mass_kg"});
  require(e, within(d.thrust_dir_error_deg, 0, 10), "dispersion.thrust_dir_error_deg", d.thrust_dir_error_deg,
          range_rule(0, 10));
  require(e, std::isnan(d.thrust_dir_azimuth_deg) || within(d.thrust_dir_azimuth_deg, -360, 360),
          "dispersion.thrust_dir_azimuth_deg", d.thrust_dir_azimuth_deg, "in [-360, 360] (or unset: seeded)");
  for (int k = 0; k < 3; ++k) {
    require(e, within(d.initial_position_error_m[static_cast<size_t>(k)], -1e5, 1e5), "dispersion.initial_position_error_m",
            d.initial_position_error_m[static_cast<size_t>(k)], "with each component in [-1e5, 1e5] m");
    require(e, within(d.initial_velocity_error_mps[static_cast<size_t>(k)], -1e3, 1e3),
            "dispersion.initial_velocity_error_mps", d.initial_velocity_error_mps[static_cast<size_t>(k)],
            "with each component in [-1000, 1000] m/s");
  }
  require(e, within(d.initial_position_sigma_m, 0, 1e4), "dispersion.initial_position_sigma_m",
          d.initial_position_sigma_m, range_rule(0, 1e4));
  require(e, within(d.initial_velocity_sigma_mps, 0, 100), "dispersion.initial_velocity_sigma_mps",
          d.initial_velocity_sigma_mps, range_rule(0, 100));
}

/// A key, its value and its closed range [lo, hi] (NaN fails).
struct Bound {
  const char* key;
  double value, lo, hi;
};

void require_bounds(std::vector<RangeError>& e, std::initializer_list<Bound> bounds) {
  for (const Bound& b : bounds) require(e, within(b.value, b.lo, b.hi), b.key, b.value, range_rule(b.lo, b.hi));
}

/// Each component of a body-axis vector in [lo, hi]; `nonzero`: the vector must not be 0.
void require_body_vector(std::vector<RangeError>& e, const char* key, const std::array<double, 3>& v, double lo,
                         double hi, bool nonzero) {
  for (double x : v) require(e, within(x, lo, hi), key, x, "with each component " + range_rule(lo, hi));
  if (nonzero) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    require(e, n > 1e-6, key, n, "a non-zero direction (norm > 1e-6; it is normalised)");
  }
}

/// A time window: start >= 0, duration >= 0, both finite.
void require_window(std::vector<RangeError>& e, const std::string& prefix, const TimeWindow& w) {
  require(e, within(w.start_s, 0, 1e6), (prefix + "_start_s").c_str(), w.start_s, range_rule(0, 1e6));
  require(e, within(w.duration_s, 0, 1e6), (prefix + "_duration_s").c_str(), w.duration_s, range_rule(0, 1e6));
}

void check_imu(const Scenario& sc, std::vector<RangeError>& e) {
  const ImuConfig& m = sc.imu;
  require_bounds(e, {{"imu.accel_bias_sigma_mps2", m.accel_bias_sigma_mps2, 0, 1},
                     {"imu.accel_bias_rw_mps2_rts", m.accel_bias_rw_mps2_rts, 0, 0.1},
                     {"imu.accel_scale_sigma_ppm", m.accel_scale_sigma_ppm, 0, 1e5},
                     {"imu.accel_misalign_sigma_rad", m.accel_misalign_sigma_rad, 0, 0.1},
                     {"imu.vrw_mps_rts", m.vrw_mps_rts, 0, 1},
                     {"imu.gyro_bias_sigma_radps", m.gyro_bias_sigma_radps, 0, 0.1},
                     {"imu.gyro_bias_rw_radps_rts", m.gyro_bias_rw_radps_rts, 0, 0.01},
                     {"imu.gyro_scale_sigma_ppm", m.gyro_scale_sigma_ppm, 0, 1e5},
                     {"imu.gyro_misalign_sigma_rad", m.gyro_misalign_sigma_rad, 0, 0.1},
                     {"imu.arw_rad_rts", m.arw_rad_rts, 0, 0.1},
                     {"imu.spike_time_s", m.spike_time_s, 0, 1e6}});
  require_body_vector(e, "imu.spike_dv_b_mps", m.spike_dv_b_mps, -1e3, 1e3, false);
  require_body_vector(e, "imu.spike_dtheta_b_rad", m.spike_dtheta_b_rad, -10, 10, false);
  require_body_vector(e, "imu.accel_bias_mps2", m.accel_bias_mps2, -1, 1, false);
  require_body_vector(e, "imu.accel_scale_ppm", m.accel_scale_ppm, -1e5, 1e5, false);
  require_body_vector(e, "imu.gyro_bias_radps", m.gyro_bias_radps, -0.1, 0.1, false);
  require_body_vector(e, "imu.gyro_scale_ppm", m.gyro_scale_ppm, -1e5, 1e5, false);
}

void check_star_range(const Scenario& sc, std::vector<RangeError>& e) {
  const StarTrackerConfig& st = sc.star_tracker;
  require(e, st.rate_hz > 0 && st.rate_hz <= 1000, "star_tracker.rate_hz", st.rate_hz, "in (0, 1000] Hz");
  require_bounds(e, {{"star_tracker.sigma_arcsec", st.sigma_arcsec, 0, 3600},
                     {"star_tracker.roll_sigma_arcsec", st.roll_sigma_arcsec, 0, 3600}});
  require_window(e, "star_tracker.outage", st.outage);
  const RangeSensorConfig& r = sc.range_sensor;
  require_body_vector(e, "range_sensor.long_beam_b", r.long_beam_b, -1e3, 1e3, true);
  require_body_vector(e, "range_sensor.short_beam_b", r.short_beam_b, -1e3, 1e3, true);
  require(e, r.max_range_m > 0 && r.max_range_m <= 1e6, "range_sensor.max_range_m", r.max_range_m, "in (0, 1e6] m");
  require(e, r.min_range_m >= 0 && r.min_range_m < r.max_range_m, "range_sensor.min_range_m", r.min_range_m,
          ">= 0 and < range_sensor.max_range_m (" + fmt(r.max_range_m) + ")", {"range_sensor.max_range_m"});
  require_bounds(e, {{"range_sensor.sigma_fraction", r.sigma_fraction, 0, 0.1},
                     {"range_sensor.sigma_m", r.sigma_m, 0, 1000},
                     {"range_sensor.bias_m", r.bias_m, -1e4, 1e4},
                     {"range_sensor.fault_time_s", r.fault_time_s, 0, 1e6},
                     {"range_sensor.fault_bias_step_m", r.fault_bias_step_m, -1e5, 1e5}});
  require_window(e, "range_sensor.dropout", r.dropout);
}

void check_velocimeter_uplink(const Scenario& sc, std::vector<RangeError>& e) {
  const VelocimeterConfig& v = sc.velocimeter;
  require_body_vector(e, "velocimeter.center_b", v.center_b, -1e3, 1e3, true);
  require(e, v.max_range_m > 0 && v.max_range_m <= 1e6, "velocimeter.max_range_m", v.max_range_m, "in (0, 1e6] m");
  require_bounds(e, {{"velocimeter.cone_half_angle_deg", v.cone_half_angle_deg, 0, 80},
                     {"velocimeter.azimuth0_deg", v.azimuth0_deg, -360, 360},
                     {"velocimeter.sigma_mps", v.sigma_mps, 0, 100},
                     {"velocimeter.sigma_fraction", v.sigma_fraction, 0, 0.1},
                     {"velocimeter.scale_sigma", v.scale_sigma, 0, 0.1},
                     {"velocimeter.fault_time_s", v.fault_time_s, 0, 1e6}});
  if (v.fault_mode != "none" && v.fault_mode != "stuck" && v.fault_mode != "lost") {
    e.push_back({"velocimeter.fault_mode = \"" + v.fault_mode + "\" unknown: must be \"none\", \"stuck\" or \"lost\"",
                 {"velocimeter.fault_mode"}});
  }
  require(e, v.fault_beam <= 3, "velocimeter.fault_beam", static_cast<double>(v.fault_beam), "in [0, 3]");
  const UplinkConfig& u = sc.uplink;
  require_bounds(e, {{"uplink.pos_sigma_m", u.pos_sigma_m, 0, 1e5}, {"uplink.vel_sigma_mps", u.vel_sigma_mps, 0, 100}});
}

std::vector<RangeError> range_errors(const Scenario& sc) {
  std::vector<RangeError> e;
  check_moon_site(sc, e);
  check_orbit(sc, e);
  check_vehicle(sc, e);
  check_sensors(sc, e);
  check_sim_hazard(sc, e);
  check_terrain(sc, e);
  check_camera_safety(sc, e);
  check_dispersion(sc, e);
  check_imu(sc, e);
  check_star_range(sc, e);
  check_velocimeter_uplink(sc, e);
  return e;
}

// ---------------------------------------------------------------- lexical helpers

std::string trim(const std::string& s) {
  const char* ws = " \t\r";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

/// Text up to an unquoted '#', trimmed (for lines that are not `key = "string"`).
std::string strip_comment(const std::string& s) {
  const size_t h = s.find('#');
  return trim(h == std::string::npos ? s : s.substr(0, h));
}

bool is_bare_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

/// A parsed right-hand side.
struct Value {
  enum Kind { Number, Bool, String, Array } kind = Number;
  std::string token;  ///< number token (Number), the text (String), "true"/"false" (Bool)
  std::vector<std::string> items;  ///< number tokens of an Array
  const char* kind_name() const {
    return kind == Number ? "a number" : kind == Bool ? "a boolean" : kind == String ? "a string" : "an array";
  }
};

/// Parses the quoted string starting at rhs[0] == '"'; the rest of the line must be a comment.
Value parse_string(const std::string& rhs) {
  Value v;
  v.kind = Value::String;
  size_t i = 1;
  for (; i < rhs.size() && rhs[i] != '"'; ++i) {
    char c = rhs[i];
    if (c == '\\') {
      if (++i >= rhs.size()) break;
      switch (rhs[i]) {
        case '"': c = '"'; break;
        case '\\': c = '\\'; break;
        case 'n': c = '\n'; break;
        case 't': c = '\t'; break;
        default: throw std::runtime_error(std::string("unknown escape \\") + rhs[i] + " in string");
      }
    }
    v.token += c;
  }
  if (i >= rhs.size()) throw std::runtime_error("unterminated string");
  const std::string rest = trim(rhs.substr(i + 1));
  if (!rest.empty() && rest[0] != '#') {
    throw std::runtime_error("unexpected text after the string: '" + rest + "'");
  }
  return v;
}

/// "[a, b, c]" (then only a comment): the item tokens, trimmed.
Value parse_array(const std::string& rhs) {
  Value v;
  v.kind = Value::Array;
  const size_t close = rhs.find(']');
  if (close == std::string::npos) throw std::runtime_error("unterminated array (no ']')");
  const std::string rest = trim(rhs.substr(close + 1));
  if (!rest.empty() && rest[0] != '#') throw std::runtime_error("unexpected text after the array: '" + rest + "'");
  std::stringstream body(rhs.substr(1, close - 1));
  std::string item;
  while (std::getline(body, item, ',')) v.items.push_back(trim(item));
  return v;
}

Value parse_value(const std::string& rhs_raw) {
  const std::string rhs = trim(rhs_raw);
  if (!rhs.empty() && rhs[0] == '"') return parse_string(rhs);
  if (!rhs.empty() && rhs[0] == '[') return parse_array(rhs);
  Value v;
  v.token = strip_comment(rhs);
  if (v.token.empty()) throw std::runtime_error("missing value");
  if (v.token == "true" || v.token == "false") v.kind = Value::Bool;
  return v;
}

bool is_nonfinite_word(std::string t) {
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return t == "nan" || t == "inf" || t == "infinity";
}

/// Decimal number token: strtod must consume all of it and the result must be finite.
double to_number(const std::string& t) {
  if (is_nonfinite_word(t)) throw std::runtime_error("non-finite number '" + t + "'");
  for (char c : t) {
    const bool ok = (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' ||
                    c == 'E';
    if (!ok) throw std::runtime_error("bad number '" + t + "'");
  }
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || *end != '\0') throw std::runtime_error("bad number '" + t + "'");
  if (!std::isfinite(x)) throw std::runtime_error("non-finite number '" + t + "' (overflow)");
  return x;
}

/// Non-negative decimal integer token (digits only), within unsigned long long.
unsigned long long to_integer(const std::string& t) {
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("expects a non-negative integer, got '" + t + "'");
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long x = std::strtoull(t.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE) throw std::runtime_error("integer '" + t + "' out of range");
  return x;
}

void assign(const std::string& key, const Field& f, const Value& v) {
  if (f.type == FieldType::Triple || f.type == FieldType::BodyTriple) {
    if (v.kind != Value::Array) throw std::runtime_error(key + " expects an array of 3 numbers, got " + v.kind_name());
    if (v.items.size() != 3) {
      const char* names = f.type == FieldType::Triple ? "[east, north, up]" : "[x, y, z] (body axes)";
      throw std::runtime_error(key + " expects 3 numbers " + names + ", got " + std::to_string(v.items.size()));
    }
    for (size_t k = 0; k < 3; ++k) (*f.triple)[k] = to_number(v.items[k]);
    return;
  }
  if (v.kind == Value::Array) throw std::runtime_error(key + " expects a single value, got an array");
  const bool want_string = f.type == FieldType::String;
  if ((v.kind == Value::String) != want_string || v.kind == Value::Bool) {
    throw std::runtime_error(key + " expects " + (want_string ? "a string" : "a number") +
                             ", got " + v.kind_name());
  }
  switch (f.type) {
    case FieldType::String: *f.text = v.token; break;
    case FieldType::Number: *f.number = to_number(v.token); break;
    case FieldType::Integer: *f.integer = to_integer(v.token); break;
    case FieldType::Triple:
    case FieldType::BodyTriple: break;  // handled above
  }
}

// ---------------------------------------------------------------- parser

class Parser {
 public:
  Parser(const std::string& path, Scenario& sc) : path_(path), fields_(field_table(sc)) {}

  void line(int lineno, const std::string& raw) {
    lineno_ = lineno;
    try {
      parse_line(raw);
    } catch (const std::runtime_error& e) {
      fail(lineno, e.what());
    }
  }

  /// Line of the first of `keys` set in the file, 0 if none was.
  int line_of(const std::vector<std::string>& keys) const {
    for (const auto& k : keys) {
      auto it = key_lines_.find(k);
      if (it != key_lines_.end()) return it->second;
    }
    return 0;
  }

  [[noreturn]] void fail(int lineno, const std::string& msg) const {
    throw std::runtime_error(path_ + ":" + std::to_string(lineno) + ": " + msg);
  }

 private:
  void parse_line(const std::string& raw) {
    const std::string s = trim(raw);
    if (s.empty() || s[0] == '#') return;
    if (s[0] == '[') return section(s);
    const size_t eq = s.find('=');
    if (eq == std::string::npos) throw std::runtime_error("malformed line (expected key = value)");
    const std::string key = trim(s.substr(0, eq));
    if (!is_bare_key(key)) throw std::runtime_error("malformed key '" + key + "'");
    const std::string full = section_.empty() ? key : section_ + "." + key;
    auto it = fields_.find(full);
    if (it == fields_.end()) {
      throw std::runtime_error("unknown key '" + key + "' in " +
                               (section_.empty() ? std::string("the top level")
                                                 : "section [" + section_ + "]"));
    }
    auto seen = key_lines_.find(full);
    if (seen != key_lines_.end()) {
      throw std::runtime_error("duplicate key '" + full + "' (first set on line " +
                               std::to_string(seen->second) + ")");
    }
    assign(full, it->second, parse_value(s.substr(eq + 1)));
    key_lines_[full] = lineno_;
  }

  void section(const std::string& s) {
    const size_t close = s.find(']');
    if (close == std::string::npos) throw std::runtime_error("malformed section header (no ']')");
    const std::string rest = trim(s.substr(close + 1));
    if (!rest.empty() && rest[0] != '#') {
      throw std::runtime_error("unexpected text after the section header: '" + rest + "'");
    }
    const std::string name = trim(s.substr(1, close - 1));
    if (!known_section(name)) throw std::runtime_error("unknown section [" + name + "]");
    auto seen = section_lines_.find(name);
    if (seen != section_lines_.end()) {
      throw std::runtime_error("duplicate section [" + name + "] (first on line " +
                               std::to_string(seen->second) + ")");
    }
    section_lines_[name] = lineno_;
    section_ = name;
  }

  std::string path_;
  std::map<std::string, Field> fields_;
  std::map<std::string, int> key_lines_;
  std::map<std::string, int> section_lines_;
  std::string section_;
  int lineno_ = 0;
};

}  // namespace

Scenario load_scenario(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw std::runtime_error(path + ":0: cannot open scenario file (it is a directory)");
  }
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ":0: cannot open scenario file (" + std::strerror(errno) + ")");
  }
  Scenario sc;
  Parser parser(path, sc);
  std::string raw;
  int lineno = 0;
  while (std::getline(in, raw)) parser.line(++lineno, raw);
  if (in.bad()) parser.fail(lineno, "cannot read scenario file (read error)");
  const std::vector<RangeError> errs = range_errors(sc);
  if (!errs.empty()) parser.fail(parser.line_of(errs.front().keys), errs.front().message);
  sc.path = path;
  if (sc.terrain.model == "dem") {
    // Relative DEM paths are relative to the scenario file's folder.
    std::string dem = sc.terrain.dem_path;
    const size_t slash = path.find_last_of('/');
    if (!dem.empty() && dem[0] != '/' && slash != std::string::npos) dem = path.substr(0, slash + 1) + dem;
    try {
      sc.terrain.dem = load_dem(dem, sc.terrain.dem_res_m, sc.terrain.dem_unit_m, sc.terrain.dem_nodata);
    } catch (const std::exception& e) {
      parser.fail(parser.line_of({"terrain.dem_path", "terrain.model"}), e.what());
    }
    sc.terrain.dem_path = dem;
  }
  return sc;
}

void validate_scenario(const Scenario& sc) {
  const std::vector<RangeError> errs = range_errors(sc);
  if (errs.empty()) return;
  std::string msg = "invalid scenario '" + sc.name + "': " + errs.front().message;
  if (errs.size() > 1) msg += " (and " + std::to_string(errs.size() - 1) + " more)";
  throw std::runtime_error(msg);
}

}  // namespace sil
