#include "harness.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace harness {

namespace {

uint16_t param_id(const char* name) {
  uint16_t id = 0;
  if (!fsw_param_find(name, &id)) throw std::runtime_error(std::string("fsw parameter table lacks ") + name);
  return id;
}

}  // namespace

std::vector<FswParam> mission_params(const sil::Scenario& sc, const std::vector<std::string>& overrides) {
  std::vector<FswParam> p = {
      {param_id("dt_s"), sc.sim.dt_s},
      {param_id("moon_gm_m3ps2"), sc.moon.gm_m3ps2},
      {param_id("moon_radius_m"), sc.moon.radius_m},
      {param_id("site_elevation_m"), sc.site.elevation_m},
      {param_id("mass0_kg"), sc.vehicle.mass_kg},
      {param_id("exhaust_vel_mps"), sc.vehicle.exhaust_vel_mps},
      {param_id("thrust_min_N"), sc.vehicle.thrust_min_N},
      {param_id("thrust_max_N"), sc.vehicle.thrust_max_N},
      {param_id("braking.thrust_N"), sc.vehicle.thrust_max_N},
      {param_id("slew_rate_dps"), sc.vehicle.slew_rate_dps},
      // The landing target (issue 13): the scenario's site.
      {param_id("target.lat_deg"), sc.site.lat_deg},
      {param_id("target.lon_deg"), sc.site.lon_deg},
      {param_id("moon_rotation_radps"), sc.moon.rotation_rate_radps},  // plant and fsw fly one Moon
      // The coast before ignition (issue 13): the fsw may light the engine up to twice the lead.
      {param_id("ignition_window_s"), 2.0 * sc.orbit.coast_s},
  };
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw std::runtime_error("--fsw-set wants NAME=VALUE, got '" + o + "'");
    const std::string name = o.substr(0, eq), val = o.substr(eq + 1);
    uint16_t id = 0;
    if (!fsw_param_find(name.c_str(), &id))
      throw std::runtime_error("--fsw-set: no fsw parameter '" + name + "' (list them with --fsw-keys)");
    // Named values of a switch parameter (param_table.h id 108): descent_law=quintic|coast_brake.
    static const struct { const char* param; const char* value; const char* number; } kNamed[] = {
        {"descent_law", "quintic", "0"}, {"descent_law", "coast_brake", "1"}};
    std::string num = val;
    for (const auto& n : kNamed)
      if (name == n.param && val == n.value) num = n.number;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(num.c_str(), &end);
    if (errno != 0 || end == num.c_str() || *end != '\0' || !std::isfinite(v))
      throw std::runtime_error("--fsw-set: '" + val + "' is not a finite number (for " + name + ")");
    const fsw_param_info_t* info = fsw_param_info(id);
    if (v < info->min || v > info->max) {
      char msg[256];
      std::snprintf(msg, sizeof msg, "--fsw-set: %s = %g outside its range [%g, %g] %s", name.c_str(), v, info->min,
                    info->max, info->unit);
      throw std::runtime_error(msg);
    }
    p.push_back({id, v});
  }
  if (p.size() > 96) throw std::runtime_error("more than 96 fsw parameters in one upload");
  return p;
}

fsw_config_t config_from_params(const std::vector<FswParam>& params) {
  fsw_config_t cfg;
  fsw_config_default(&cfg);
  for (const FswParam& p : params) {
    const fsw_param_status_t s = fsw_param_set(&cfg, p.id, p.value);
    if (s != FSW_PARAM_OK) {
      const fsw_param_info_t* info = fsw_param_info(p.id);
      throw std::runtime_error(std::string("fsw parameter ") + (info ? info->name : "?") + ": " +
                               fsw_param_status_name(s));
    }
  }
  return cfg;
}

void check_navigation_config(const sil::Scenario& sc, const fsw_config_t& cfg) {
  if (cfg.nav_filter_on < 0.5)
    throw std::runtime_error("nav_filter_on = 0: the plant gives no navigation solution, only raw measurements");
  const nav_filter_config_t& n = cfg.nav_filter;
  auto same = [](const sil::Vec3& a, const vec3_t& b) { return (a.normalized() - to_eigen(b)).norm() < 1e-9; };
  const auto& rs = sc.range_sensor;
  const bool range_ok = same(sil::Vec3(rs.long_beam_b[0], rs.long_beam_b[1], rs.long_beam_b[2]), n.range_beam_b[0]) &&
                        same(sil::Vec3(rs.short_beam_b[0], rs.short_beam_b[1], rs.short_beam_b[2]), n.range_beam_b[1]);
  const auto vb = sil::velocimeter_beams(sc.velocimeter);
  bool vel_ok = true;
  for (unsigned i = 0; i < FSW_VEL_BEAMS; ++i) vel_ok = vel_ok && same(vb[i], n.eskf.beam_b[i]);
  if (!range_ok || !vel_ok)
    throw std::runtime_error(std::string("the scenario's ") + (range_ok ? "velocimeter" : "range sensor") +
                             " beams differ from the flight software's (fsw/src/nav_filter.c): its filter would "
                             "model another sensor");
  // One Moon: the plant turns at the scenario's rate, the flight software guides (nav_derive),
  // turns its targets and filters (fsw_step hands its eskf this rate) at moon_rotation_radps,
  // uploaded from the scenario (mission_params); a --fsw-set of another value is refused here.
  const double w = sc.moon.rotation_rate_radps;
  if (cfg.moon_rotation_radps != w) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "the scenario's moon.rotation_rate_radps = %.9g rad/s differs from the flight software's "
                  "moon_rotation_radps = %.9g rad/s: it would guide over another Moon",
                  w, cfg.moon_rotation_radps);
    throw std::runtime_error(msg);
  }
}

void print_fsw_keys() {
  fsw_config_t cfg;
  fsw_config_default(&cfg);
  std::printf("%-4s %-34s %14s %-8s %s\n", "id", "name", "default", "unit", "range");
  for (uint16_t i = 0; i < fsw_param_count(); ++i) {
    const fsw_param_info_t* p = fsw_param_info(i);
    double v = 0;
    (void)fsw_param_get(&cfg, i, &v);
    std::printf("%-4u %-34s %14.6g %-8s [%g, %g]\n", static_cast<unsigned>(i), p->name, v, p->unit, p->min, p->max);
  }
}

std::vector<std::string> fsw_phase_names() {
#define HARNESS_PHASE_NAME_(id, name, summary) name,
  static const char* const names[] = {FSW_PHASES(HARNESS_PHASE_NAME_)};
#undef HARNESS_PHASE_NAME_
  static_assert(sizeof names / sizeof names[0] == PHASE_COUNT, "one name per phase");
  return std::vector<std::string>(std::begin(names), std::end(names));
}

void ScriptedHazard::on_request(uint32_t request_id, int kind, const sil::Vec3& centre_mcmf_m, double t_s,
                                sil::LandingMonitor* mon) {
  if (request_id == 0 || request_id == seen_id_) return;
  seen_id_ = request_id;
  const bool coarse = kind == FSW_IMAGE_COARSE;
  pending_ = true;
  due_s_ = t_s + (coarse ? c_.coarse_latency_s : c_.fine_latency_s);
  site_.valid = true;
  site_.request_id = request_id;
  site_.east_m = coarse ? c_.coarse_east_m : c_.fine_east_m;
  site_.north_m = coarse ? c_.coarse_north_m : c_.fine_north_m;
  // Site point: the image centre moved along its local east/north, back on its sphere (Moon-fixed).
  const sil::Vec3& centre = centre_mcmf_m;
  const sil::Vec3 up = centre.normalized();
  const sil::Vec3 east = sil::Vec3(0, 0, 1).cross(up).normalized();
  const sil::Vec3 north = up.cross(east);
  const sil::Vec3 site = (centre + site_.east_m * east + site_.north_m * north).normalized() * centre.norm();
  site_mcmf_m_ = site;
  have_site_ = true;
  mon->set_site(site);
}

fsw_site_t ScriptedHazard::poll(double t_s) {
  fsw_site_t none{};
  if (pending_ && t_s >= due_s_) {
    pending_ = false;
    return site_;
  }
  return none;
}

PendingImage capture_for_request(sil::Camera& cam, const sil::Scenario& sc, uint32_t request_id, int kind, double t_s,
                                 const sil::Plant& plant) {
  PendingImage p;
  p.active = true;
  p.request_id = request_id;
  p.kind = kind;
  p.t_request_s = t_s;
  const bool coarse = kind == FSW_IMAGE_COARSE;
  p.due_s = t_s + (coarse ? sc.hazard.coarse_latency_s : sc.hazard.fine_latency_s);
  p.map = cam.capture(coarse ? sil::MapKind::Coarse : sil::MapKind::Fine, plant.position_mcmf_m(), plant.terrain());
  return p;
}

sil::Vec3 site_point_of(const sil::ElevationMap& map, const sil::Terrain& terrain, double east_m, double north_m) {
  const double e = map.centre_east_m + east_m, n = map.centre_north_m + north_m;
  return terrain.frame().mci_from_local(e, n, terrain.field().height_m(e, n));
}

bool TrajectoryWriter::open(const std::string& path) {
  f_.open(path);
  if (!f_) return false;
  f_ << "t_s,phase,alt_m,vz_mps,vh_mps,speed_mps,thrust_N,pitch_deg,mass_kg,tgo_s,faults\n";
  return true;
}

void TrajectoryWriter::row(double t, int phase, const sil::Plant& plant, double pitch_deg, double tgo_s,
                           uint32_t faults) {
  const auto& x = plant.state();
  const sil::Vec3 up = x.r_mci_m.normalized();
  const sil::Vec3 v = plant.ground_velocity_mci_mps();  // relative to the rotating ground
  const double vz = v.dot(up);
  char row[256];
  std::snprintf(row, sizeof row, "%.2f,%d,%.3f,%.4f,%.4f,%.4f,%.2f,%.4f,%.3f,%.3f,%u\n", t, phase, plant.altitude_m(),
                vz, (v - vz * up).norm(), v.norm(), x.thrust_N, pitch_deg, x.mass_kg, tgo_s, faults);
  f_ << row;
}

bool make_dir(const std::string& d) {
  std::string acc;
  for (size_t i = 0; i <= d.size(); ++i) {
    if (i == d.size() || d[i] == '/') {
      if (!acc.empty() && mkdir(acc.c_str(), 0755) != 0 && errno != EEXIST) return false;
    }
    if (i < d.size()) acc += d[i];
  }
  return true;
}

// ---- The step loop ----


namespace {

constexpr long kTrajectoryEvery = 5;      ///< trajectory.csv at 10 Hz
constexpr double kProgressEvery_s = 10.0;  ///< [s] wall: a progress line this often

/// The plant's sensor faults on the raw measurements (docs/faults.md): the measurements are drawn as
/// usual (the noise sequences stay the same), then spoiled.
///   nav_nan     : the IMU increments and the star quaternion NaN (the boundary refuses them);
///   nav_stuck   : the whole measurement set of the window's first step repeated, time tags too
///                 (stale after 0.1 s: refused);
///   nav_invalid : every measurement flagged invalid;
///   alt_dropout : both range beams invalid.
class FaultySensor {
 public:
  explicit FaultySensor(const SensorFaults& f) : f_(f) {}
  void spoil(double t, StepInput* in);

 private:
  SensorFaults f_;
  fsw_raw_sensors_t stuck_{};
  bool have_stuck_ = false;
};

void FaultySensor::spoil(double t, StepInput* in) {
  fsw_raw_sensors_t& r = in->raw;
  if (f_.nav_stuck.on(t)) {
    if (!have_stuck_) stuck_ = r;
    have_stuck_ = true;
    r = stuck_;
  } else {
    have_stuck_ = false;
  }
  if (f_.nav_nan.on(t)) {
    r.imu_dv_b_mps.x = r.imu_dtheta_b_rad.y = std::numeric_limits<double>::quiet_NaN();
    r.star_q_mci_b.w = std::numeric_limits<double>::quiet_NaN();
  }
  if (f_.nav_invalid.on(t)) {
    r.imu_valid = r.star_valid = false;
    for (bool& v : r.range_valid) v = false;
    for (bool& v : r.vel_valid) v = false;
  }
  if (f_.alt_dropout.on(t)) {
    for (bool& v : r.range_valid) v = false;
  }
}

/// Phase changes as they happen, and a progress line every kProgressEvery_s of wall time.
class PhasePrinter {
 public:
  explicit PhasePrinter(bool quiet) : quiet_(quiet) {}
  void step(double t, int phase, const sil::Plant& plant) {
    if (quiet_) return;
    const char* name = phase_name(static_cast<fsw_phase_t>(phase));
    if (phase != last_) {
      std::printf("t=%8.2f s  -> %s\n", t, name);
      std::fflush(stdout);
      last_ = phase;
    }
    if (since(last_progress_) > kProgressEvery_s) {
      last_progress_ = Clock::now();
      std::printf("           t=%7.1f s  %s  altitude %.0f m\n", t, name, plant.altitude_m());
      std::fflush(stdout);
    }
  }

 private:
  bool quiet_;
  int last_ = -1;
  Clock::time_point last_progress_ = Clock::now();
};

}  // namespace

void ScriptedSource::on_request(const ImageRequest& r, double t_s, const sil::Plant& plant, sil::LandingMonitor* mon) {
  // The scripted offsets are from the point truly below the lander (where a camera would image), not
  // from the flight software's image centre (its estimate): the site shares the vehicle's position
  // error, as with the camera (harness::capture_for_request).
  (void)r.centre_mci_m;
  const sil::Vec3 x = plant.position_mcmf_m();
  const sil::Vec3 below = x.normalized() * (x.norm() - plant.altitude_m());
  h_.on_request(r.request_id, r.kind, below, t_s, mon);
}

SiteRelease ScriptedSource::due(double t_s, const sil::Plant&, sil::LandingMonitor*) {
  SiteRelease r;
  r.site = h_.poll(t_s);
  r.any = r.site.valid;
  return r;
}

bool StepsCsv::open(const std::string& path) {
  f_.open(path);
  if (!f_) return false;
  f_ << "t_s,phase,cmd_on,cmd_thrust_N,cmd_dx,cmd_dy,cmd_dz,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps,mass_kg,"
        "applied_on,applied_thrust_N,axis_x,axis_y,axis_z\n";
  return true;
}

void StepsCsv::row(double t, int phase, const sil::EngineCommand& cmd, const sil::PlantState& before,
                   const sil::PlantState& after) {
  char row[768];
  std::snprintf(row, sizeof row,
                "%.17g,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g,"
                "%.17g,%.17g\n",
                t, phase, cmd.engine_on ? 1 : 0, cmd.thrust_N, cmd.dir_mci.x(), cmd.dir_mci.y(), cmd.dir_mci.z(),
                before.r_mci_m.x(), before.r_mci_m.y(), before.r_mci_m.z(), before.v_mci_mps.x(),
                before.v_mci_mps.y(), before.v_mci_mps.z(), before.mass_kg, after.engine_on ? 1 : 0,
                after.thrust_N, after.axis_mci.x(), after.axis_mci.y(), after.axis_mci.z());
  f_ << row;
}

fsw_raw_sensors_t raw_to_c(const sil::RawMeasurements& m) {
  fsw_raw_sensors_t r{};
  r.imu_t_s = m.imu.t_s;
  r.imu_dv_b_mps = to_c(m.imu.dv_b_mps);
  r.imu_dtheta_b_rad = to_c(m.imu.dtheta_b_rad);
  r.imu_valid = m.imu.valid;
  r.star_t_s = m.star.t_s;
  r.star_q_mci_b = quat_make(m.star.q_mci_b.w(), m.star.q_mci_b.x(), m.star.q_mci_b.y(), m.star.q_mci_b.z());
  r.star_valid = m.star.valid;
  r.range_t_s = m.range.t_s;
  static_assert(sil::kRangeBeams == FSW_RANGE_BEAMS, "range beams");
  for (unsigned i = 0; i < FSW_RANGE_BEAMS; ++i) {
    r.range_m[i] = m.range.range_m[i];
    r.range_valid[i] = m.range.valid[i];
  }
  r.vel_t_s = m.vel.t_s;
  static_assert(sil::kVelocimeterBeams == FSW_VEL_BEAMS, "velocimeter beams");
  for (unsigned i = 0; i < FSW_VEL_BEAMS; ++i) {
    r.vel_mps[i] = m.vel.vel_mps[i];
    r.vel_valid[i] = m.vel.valid[i];
  }
  return r;
}

fsw_uplink_t uplink_to_c(const sil::Uplink& u) {
  fsw_uplink_t c{};
  c.valid = true;
  c.t_s = u.t_s;
  c.r0_mci_m = to_c(u.r0_mci_m);
  c.v0_mci_mps = to_c(u.v0_mci_mps);
  for (int i = 0; i < 6; ++i) c.p0_diag[i] = u.cov(i, i);
  return c;
}

sil::NavReport nav_report_of(const fsw_output_t& o) {
  sil::NavReport n;
  n.valid = o.nav.running;
  n.r_mci_m = to_eigen(o.nav.r_mci_m);
  n.v_mci_mps = to_eigen(o.nav.v_mci_mps);
  n.p_pos_m2 = sil::Vec3(o.nav.p_pos_m2[0], o.nav.p_pos_m2[1], o.nav.p_pos_m2[2]);
  n.p_vel_m2ps2 = sil::Vec3(o.nav.p_vel_m2ps2[0], o.nav.p_vel_m2ps2[1], o.nav.p_vel_m2ps2[2]);
  n.alt_m = o.alt_m;
  return n;
}

std::string fly(const sil::Scenario& sc, sil::Plant& plant, sil::LandingMonitor& mon, FswLink& fsw,
                HazardSource& hazard, TrajectoryWriter& traj, const LoopOptions& opt, bool* failed) {
  *failed = false;
  FaultySensor sensor(opt.faults);
  sil::RawSensors raw(sc, plant);  // the sensors see the Moon the plant flies
  const fsw_uplink_t uplink = uplink_to_c(raw.uplink());
  sil::RawMeasurements meas = raw.initial(plant);
  sil::NavAccuracy nav_acc(fsw_phase_names());
  PhasePrinter printer(opt.quiet);
  const double dt = sc.sim.dt_s;
  const long n_max = static_cast<long>(sc.sim.t_max_s / dt) + 1;
  for (long k = 0; k < n_max; ++k) {
    StepInput in;
    in.k = k;
    in.t_s = static_cast<double>(k) * dt;
    in.site = hazard.due(in.t_s, plant, &mon);
    in.contact = plant.touchdown().happened;
    in.raw = raw_to_c(meas);
    in.uplink = uplink;
    sensor.spoil(in.t_s, &in);
    StepOutput out;
    std::string why;
    if (!fsw.step(in, &out, &why)) {
      *failed = true;
      mon.set_navigation_json(nav_acc.to_json());
      return why;
    }
    if (out.request.request_id != 0) {
      if (out.request.kind == FSW_IMAGE_COARSE) mon.note_coarse_image_request(out.request.centre_mci_m, in.t_s);
      hazard.on_request(out.request, in.t_s, plant, &mon);
    }
    mon.observe(out.phase, plant.state(), plant.terrain());
    mon.note_law(out.law >= 0 ? fsw_law_name(static_cast<fsw_law_t>(out.law)) : "", out.cmd.engine_on, out.cmd.thrust_N);
    mon.note_engine(in.t_s, out.cmd.engine_on);
    nav_acc.observe(in.t_s, out.phase, out.nav, plant);
    printer.step(in.t_s, out.phase, plant);
    if (k % kTrajectoryEvery == 0) traj.row(in.t_s, out.phase, plant, out.pitch_deg, out.tgo_s, out.faults);
    const bool ending = plant.touchdown().happened && out.phase == PHASE_TOUCHDOWN;
    fsw.after_observe(k, in.t_s, out.phase, plant, ending);
    if (ending) {
      mon.set_navigation_json(nav_acc.to_json());
      return "touchdown";
    }
    const sil::PlantState before = plant.state();
    plant.step(out.cmd, dt);
    meas = raw.step(plant, before, dt);
    if (opt.steps != nullptr) opt.steps->row(in.t_s, out.phase, out.cmd, before, plant.state());
  }
  mon.set_navigation_json(nav_acc.to_json());
  return "time limit reached before touchdown";
}

void report_landing(const sil::Scenario& sc, const std::string& scenario_path, const std::string& how,
                    const std::string& out_dir, const sil::Plant& plant, sil::LandingMonitor& mon,
                    const std::string& end_reason, double wall_s) {
  mon.set_end_reason(end_reason);
  mon.set_wall_time(wall_s);
  mon.finish(plant);
  std::ofstream(out_dir + "/report.json") << mon.to_json();
  std::printf("\nscenario %s (%s)%s\n%s", sc.name.c_str(), scenario_path.c_str(), how.c_str(),
              mon.phase_table().c_str());
}

int landing_status(const sil::LandingMonitor& mon) {
  if (!mon.landed()) return 3;
  return mon.all_gates_pass() ? 0 : 2;
}

}  // namespace harness
