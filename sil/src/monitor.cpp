// Landing monitor and report writer (see monitor.hpp).
#include "sil/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace sil {

const char* const kGatedPhases[6] = {"main_braking", "fast_adjustment", "coarse_avoidance",
                                     "fine_avoidance", "slow_descent",    "touchdown"};

namespace {
constexpr const char* kTouchdown = "touchdown";  ///< terminal: no record of its own
constexpr double kDegPerRad = 57.29577951308232;

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Latitudes and longitudes with 15 digits (1e-13 deg, micrometres): distances recomputed from them
/// agree with the report's to far better than a millimetre.
std::string num_deg(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string quote(const std::string& s) { return "\"" + s + "\""; }
}  // namespace

std::vector<std::string> LandingMonitor::gated_phase_names() {
  return std::vector<std::string>(std::begin(kGatedPhases), std::end(kGatedPhases));
}

LandingMonitor::LandingMonitor(const Scenario& sc, std::vector<std::string> phase_names)
    : sc_(sc), phase_names_(std::move(phase_names)), omega_radps_(sc.moon.rotation_rate_radps) {
  for (const char* need : kGatedPhases) {
    if (std::find(phase_names_.begin(), phase_names_.end(), need) == phase_names_.end())
      throw std::invalid_argument(std::string("landing monitor: the flight software has no phase '") + need +
                                  "' that a gate judges");
  }
  const PlantState x0 = dispersed_initial_state(sc);  // the truth (= initial_state without dispersions)
  Scenario at_perilune = sc;  // the run starts orbit.coast_s before the perilune (issue 13)
  at_perilune.orbit.coast_s = 0.0;
  const PlantState xp = dispersed_initial_state(at_perilune);
  double lat = 0, lon = 0;
  latlon_from_vector(xp.r_mci_m, &lat, &lon);
  perilune_.lat_deg = lat * kDegPerRad;
  perilune_.lon_deg = lon * kDegPerRad;
  perilune_.altitude_m = xp.r_mci_m.norm() - sc.moon.radius_m;
  perilune_.speed_mps = xp.v_mci_mps.norm();
  mass0_kg_ = x0.mass_kg;
  const SiteFrame frame(sc);
  datum_radius_m_ = frame.datum_radius_m;
  target_ = frame.up * frame.datum_radius_m;
}

void LandingMonitor::note_coarse_image_request(const Vec3& centre_mci_m, double t_s) {
  if (have_coarse_centre_) return;
  coarse_centre_ = mcmf_of(omega_radps_, t_s, centre_mci_m);
  have_coarse_centre_ = true;
}

double LandingMonitor::surface_distance_m(const Vec3& a, const Vec3& b) const {
  const Vec3 ua = a.normalized(), ub = b.normalized();
  return datum_radius_m_ * std::atan2(ua.cross(ub).norm(), ua.dot(ub));
}

double LandingMonitor::aim_point_distance_to_target_m() const {
  return have_aim_ ? surface_distance_m(aim_, target_) : -1.0;
}

void LandingMonitor::observe(int phase, const PlantState& x, const Terrain& terrain) {
  if (phase == last_phase_) return;
  last_phase_ = phase;
  const bool known = phase >= 0 && static_cast<size_t>(phase) < phase_names_.size();
  const std::string name = known ? phase_names_[static_cast<size_t>(phase)] : "invalid";
  // Touchdown has no record of its own: the phase before it ends at the contact (finish()).
  if (name == kTouchdown) return;
  close_phase(x, terrain);
  PhaseRecord r;
  r.phase = phase;
  r.name = name;
  r.t_start_s = x.t_s;
  r.fuel_start_kg = x.fuel_used_kg;
  phases_.push_back(r);
}

std::string PhaseRecord::law() const {
  std::string best;
  long n = 0;
  for (const auto& l : law_steps)
    if (l.second > n) {
      best = l.first;
      n = l.second;
    }
  return best;
}

void LandingMonitor::note_law(const std::string& law, bool engine_on, double thrust_N) {
  if (phases_.empty() || phases_.back().closed) return;
  PhaseRecord& r = phases_.back();
  if (engine_on && std::isfinite(thrust_N)) {
    r.thrust_min_N = r.thrust_steps ? std::min(r.thrust_min_N, thrust_N) : thrust_N;
    r.thrust_max_N = r.thrust_steps ? std::max(r.thrust_max_N, thrust_N) : thrust_N;
    ++r.thrust_steps;
  }
  if (law.empty()) return;
  auto& tally = r.law_steps;
  for (auto& l : tally)
    if (l.first == law) {
      ++l.second;
      return;
    }
  tally.emplace_back(law, 1L);
}

void LandingMonitor::close_phase(const PlantState& x, const Terrain& terrain) {
  if (phases_.empty() || phases_.back().closed) return;
  PhaseRecord& r = phases_.back();
  // Speeds relative to the ground (the rotating surface), heights above the Moon-fixed terrain.
  const Vec3 up = terrain.surface_normal(x.r_mci_m);
  const Vec3 v_ground = velocity_relative_to_surface_mci(omega_radps_, x.r_mci_m, x.v_mci_mps);
  const double vz = v_ground.dot(up);
  r.t_end_s = x.t_s;
  r.fuel_kg = x.fuel_used_kg - r.fuel_start_kg;
  r.end_altitude_m = terrain.altitude_m(mcmf_of(omega_radps_, x.t_s, x.r_mci_m));
  r.end_speed_mps = v_ground.norm();
  r.end_vertical_speed_mps = vz;
  r.end_horizontal_speed_mps = (v_ground - vz * up).norm();
  r.end_tilt_deg = std::atan2(x.axis_mci.cross(up).norm(), x.axis_mci.dot(up)) * kDegPerRad;
  r.end_engine_on = x.engine_on;
  r.closed = true;
  if (r.name == "fast_adjustment") {  // the aim point: the ground below the truth as it ends (Moon-fixed)
    aim_ = mcmf_of(omega_radps_, x.t_s, x.r_mci_m);
    aim_t_s_ = x.t_s;
    have_aim_ = true;
  }
}

void LandingMonitor::finish(const Plant& plant) {
  const PlantState& x = plant.state();
  td_ = plant.touchdown();
  if (!phases_.empty() && !phases_.back().closed) {
    if (td_.happened) {
      // The last powered/free-fall phase ends at the contact itself.
      PlantState at = x;
      at.t_s = td_.t_s;
      at.r_mci_m = td_.r_mci_m;
      at.v_mci_mps = td_.v_mci_mps;
      at.mass_kg = td_.mass_kg;
      close_phase(at, plant.terrain());
    } else {
      close_phase(x, plant.terrain());
    }
  }
  final_mass_kg_ = td_.happened ? td_.mass_kg : x.mass_kg;
  duration_s_ = td_.happened ? td_.t_s : x.t_s;
  if (td_.happened && have_site_) {
    // Moon-fixed: the contact point and the site on the ground (MCMF).
    distance_to_chosen_site_m_ = (td_.r_mcmf_m - site_).norm();
    // Along the surface: both points taken to the site's radius (the terrain lifts the contact
    // above or below the datum sphere the site point lies on).
    horizontal_distance_to_chosen_site_m_ = (td_.r_mcmf_m.normalized() - site_.normalized()).norm() * site_.norm();
  }
  if (td_.happened) distance_to_target_m_ = surface_distance_m(td_.r_mcmf_m, target_);
  if (td_.happened) judgement_ = plant.terrain().judge(td_.r_mcmf_m, sc_.safety);
  check_gates();
}

void LandingMonitor::check_gates() {
  gates_.clear();
  auto add = [&](const std::string& n, double v, double lo, double hi, const std::string& unit) {
    Gate g;
    g.name = n;
    g.value = v;
    g.lo = lo;
    g.hi = hi;
    g.unit = unit;
    g.pass = std::isfinite(v) && v >= lo && v <= hi;
    gates_.push_back(g);
  };
  const double nan = std::nan("");
  const PhaseRecord* p1 = closed_record("main_braking");
  const PhaseRecord* p2 = closed_record("fast_adjustment");
  const PhaseRecord* p3 = closed_record("coarse_avoidance");
  const PhaseRecord* p4 = closed_record("fine_avoidance");
  const PhaseRecord* p5 = closed_record("slow_descent");
  // Brief and foundation issue: the gates and their tolerances.
  add("main_braking.altitude_at_end", p1 ? p1->end_altitude_m : nan, 2970, 3030, "m");
  add("main_braking.speed_at_3km", p1 ? p1->end_speed_mps : nan, 56, 58, "m/s");
  add("fast_adjustment.horizontal_speed_at_2.4km", p2 ? p2->end_horizontal_speed_mps : nan, 0, 0.5, "m/s");
  add("fast_adjustment.thrust_tilt_at_2.4km", p2 ? p2->end_tilt_deg : nan, 0, 1.0, "deg");
  add("coarse_avoidance.hover_altitude", p3 ? p3->end_altitude_m : nan, 98, 102, "m");
  add("coarse_avoidance.hover_speed", p3 ? p3->end_speed_mps : nan, 0, 0.2, "m/s");
  add("fine_avoidance.horizontal_speed_at_30m", p4 ? p4->end_horizontal_speed_mps : nan, 0, 0.1, "m/s");
  add("fine_avoidance.altitude_at_end", p4 ? p4->end_altitude_m : nan, 29, 31, "m");
  add("slow_descent.speed_at_4m", p5 ? p5->end_speed_mps : nan, 0, 0.2, "m/s");
  add("slow_descent.cutoff_altitude", p5 ? p5->end_altitude_m : nan, 3.5, 4.5, "m");
  add("touchdown.vertical_speed", td_.happened ? td_.vertical_speed_mps : nan, 0, 4.0, "m/s");
  add("touchdown.horizontal_speed", td_.happened ? td_.horizontal_speed_mps : nan, 0, 0.5, "m/s");
  add("touchdown.tilt", td_.happened ? td_.tilt_deg : nan, 0, 2.0, "deg");
}

const PhaseRecord* LandingMonitor::closed_record(const std::string& name) const {
  for (const auto& r : phases_)
    if (r.name == name && r.closed) return &r;
  return nullptr;
}

bool LandingMonitor::all_gates_pass() const {
  if (!td_.happened || gates_.empty()) return false;
  for (const auto& g : gates_)
    if (!g.pass) return false;
  return true;
}

std::string LandingMonitor::phase_table() const {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "%-17s %8s %8s %8s %9s %9s %9s %9s  %s\n", "phase", "start_s", "dur_s", "fuel_kg",
                "end_alt_m", "end_v", "end_vh", "end_vz", "law");
  o << line;
  for (const auto& r : phases_) {
    std::snprintf(line, sizeof line, "%-17s %8.2f %8.2f %8.2f %9.2f %9.3f %9.3f %9.3f  %s\n", r.name.c_str(), r.t_start_s,
                  r.t_end_s - r.t_start_s, r.fuel_kg, r.end_altitude_m, r.end_speed_mps, r.end_horizontal_speed_mps,
                  r.end_vertical_speed_mps, r.law().empty() ? "-" : r.law().c_str());
    o << line;
  }
  std::snprintf(line, sizeof line, "total fuel %.2f kg, duration %.2f s, final mass %.2f kg\n",
                mass0_kg_ - final_mass_kg_, duration_s_, final_mass_kg_);
  o << line;
  if (td_.happened) {
    std::snprintf(line, sizeof line,
                  "touchdown t=%.2f s  vertical %.3f m/s  horizontal %.4f m/s  tilt %.3f deg  at %.5fN %.5fE\n",
                  td_.t_s, td_.vertical_speed_mps, td_.horizontal_speed_mps, td_.tilt_deg, td_.lat_deg, td_.lon_deg);
    o << line;
    std::snprintf(line, sizeof line,
                  "touchdown %.2f m from the target (the scenario's site %.5fN %.5fE, great circle), "
                  "%.2f m from the chosen site\n",
                  distance_to_target_m_, sc_.site.lat_deg, sc_.site.lon_deg, distance_to_chosen_site_m_);
    o << line;
    std::snprintf(line, sizeof line,
                  "touchdown site %s: slope %.2f deg, roughness %.3f m over the %.1f m footprint (limits %.1f deg, "
                  "%.2f m): %s\n",
                  judgement_.safe ? "SAFE" : "UNSAFE", judgement_.slope_deg, judgement_.roughness_m,
                  sc_.safety.footprint_m, sc_.safety.max_slope_deg, sc_.safety.max_roughness_m,
                  judgement_.reason.c_str());
    o << line;
  } else {
    o << "no touchdown (" << end_reason_ << ")\n";
  }
  if (have_aim_) {
    std::snprintf(line, sizeof line, "aim point (below the truth at the end of fast adjustment, t=%.2f s): %.2f m "
                  "from the target", aim_t_s_, aim_point_distance_to_target_m());
    o << line;
    if (have_coarse_centre_) {
      std::snprintf(line, sizeof line, "; coarse image centre requested %.2f m from the target",
                    surface_distance_m(coarse_centre_, target_));
      o << line;
    }
    o << "\n";
  }
  o << "gates:\n";
  for (const auto& g : gates_) {
    std::snprintf(line, sizeof line, "  %-4s %-42s %12.4f %s  (limits %g..%g)\n", g.pass ? "ok" : "FAIL",
                  g.name.c_str(), g.value, g.unit.c_str(), g.lo, g.hi);
    o << line;
  }
  return o.str();
}

std::string LandingMonitor::ground_point_json(const Vec3& r, bool have) const {
  if (!have) return "null";
  double lat = 0, lon = 0;
  latlon_from_vector(r, &lat, &lon);
  return "{\"lat_deg\": " + num_deg(lat * kDegPerRad) + ", \"lon_deg\": " + num_deg(lon * kDegPerRad) +
         ", \"distance_to_target_m\": " + num(surface_distance_m(r, target_)) + "}";
}

std::string LandingMonitor::to_json() const {
  std::ostringstream o;
  o << "{\n";
  o << "  \"scenario\": " << quote(sc_.name) << ",\n";
  o << "  \"landed\": " << (td_.happened ? "true" : "false") << ",\n";
  o << "  \"all_gates_pass\": " << (all_gates_pass() ? "true" : "false") << ",\n";
  o << "  \"end_reason\": " << quote(end_reason_) << ",\n";
  o << "  \"fuel_kg\": " << num(mass0_kg_ - final_mass_kg_) << ",\n";
  o << "  \"final_mass_kg\": " << num(final_mass_kg_) << ",\n";
  o << "  \"duration_s\": " << num(duration_s_) << ",\n";
  o << "  \"wall_time_s\": " << num(wall_s_) << ",\n";
  o << "  \"perilune\": {\"lat_deg\": " << num(perilune_.lat_deg) << ", \"lon_deg\": " << num(perilune_.lon_deg)
    << ", \"altitude_m\": " << num(perilune_.altitude_m) << ", \"speed_mps\": " << num(perilune_.speed_mps) << "},\n";
  // Distances to the target: great circle on the site's datum sphere (R + site elevation) between
  // the points radially below.
  o << "  \"target\": {\"lat_deg\": " << num_deg(sc_.site.lat_deg) << ", \"lon_deg\": " << num_deg(sc_.site.lon_deg)
    << ", \"datum_radius_m\": " << num(datum_radius_m_) << ", \"distance\": \"great circle on the datum sphere\"},\n";
  o << "  \"aim_point\": " << ground_point_json(aim_, have_aim_)
    << ",\n";
  o << "  \"coarse_image_center\": " << ground_point_json(coarse_centre_, have_coarse_centre_) << ",\n";
  // The engine lit (issue 13): the coast before it is part of main braking's phase time.
  o << "  \"ignition\": {\"t_s\": " << (have_ignition_ ? num(ignition_t_s_) : "null")
    << ", \"coast_s\": " << num(sc_.orbit.coast_s) << "},\n";
  o << "  \"phases\": [\n";
  for (size_t i = 0; i < phases_.size(); ++i) {
    const auto& r = phases_[i];
    o << "    {\"name\": " << quote(r.name) << ", \"t_start_s\": " << num(r.t_start_s) << ", \"t_end_s\": "
      << num(r.t_end_s) << ", \"fuel_kg\": " << num(r.fuel_kg) << ", \"end_altitude_m\": " << num(r.end_altitude_m)
      << ", \"end_speed_mps\": " << num(r.end_speed_mps) << ", \"end_horizontal_speed_mps\": "
      << num(r.end_horizontal_speed_mps) << ", \"end_vertical_speed_mps\": " << num(r.end_vertical_speed_mps)
      << ", \"end_tilt_deg\": " << num(r.end_tilt_deg) << ", \"law\": " << quote(r.law().empty() ? "unknown" : r.law())
      << ", \"thrust_min_N\": " << (r.thrust_steps ? num(r.thrust_min_N) : "null")
      << ", \"thrust_max_N\": " << (r.thrust_steps ? num(r.thrust_max_N) : "null") << "}"
      << (i + 1 < phases_.size() ? "," : "") << "\n";
  }
  o << "  ],\n";
  o << "  \"gates\": [\n";
  for (size_t i = 0; i < gates_.size(); ++i) {
    const auto& g = gates_[i];
    o << "    {\"name\": " << quote(g.name) << ", \"value\": " << num(g.value) << ", \"lo\": " << num(g.lo)
      << ", \"hi\": " << num(g.hi) << ", \"unit\": " << quote(g.unit) << ", \"pass\": " << (g.pass ? "true" : "false")
      << "}" << (i + 1 < gates_.size() ? "," : "") << "\n";
  }
  o << "  ],\n";
  o << "  \"touchdown\": {\"t_s\": " << num(td_.happened ? td_.t_s : std::nan("")) << ", \"vertical_speed_mps\": "
    << num(td_.happened ? td_.vertical_speed_mps : std::nan("")) << ", \"horizontal_speed_mps\": "
    << num(td_.happened ? td_.horizontal_speed_mps : std::nan("")) << ", \"tilt_deg\": "
    << num(td_.happened ? td_.tilt_deg : std::nan("")) << ", \"lat_deg\": " << num_deg(td_.happened ? td_.lat_deg : std::nan(""))
    << ", \"lon_deg\": " << num_deg(td_.happened ? td_.lon_deg : std::nan(""))
    << ", \"distance_to_target_m\": " << num(distance_to_target_m_ >= 0 ? distance_to_target_m_ : std::nan(""))
    << ", \"distance_to_chosen_site_m\": "
    << num(distance_to_chosen_site_m_ >= 0 ? distance_to_chosen_site_m_ : std::nan(""))
    << ", \"horizontal_distance_to_chosen_site_m\": "
    << num(horizontal_distance_to_chosen_site_m_ >= 0 ? horizontal_distance_to_chosen_site_m_ : std::nan(""))
    // The brief's criteria judged on the true terrain at the contact point (Terrain::judge).
    << ", \"safe\": " << (td_.happened && judgement_.safe ? "true" : "false")
    << ", \"slope_deg\": " << num(td_.happened ? judgement_.slope_deg : std::nan(""))
    << ", \"roughness_m\": " << num(td_.happened ? judgement_.roughness_m : std::nan(""))
    << ", \"footprint_known\": " << (td_.happened && judgement_.known ? "true" : "false")
    << ", \"safety_reason\": " << quote(td_.happened ? judgement_.reason : end_reason_)
    << ", \"terrain_model\": " << quote(sc_.terrain.model) << "}";
  if (!navigation_json_.empty()) o << ",\n  \"navigation\": " << navigation_json_;  // sil/nav_accuracy.hpp
  o << "\n}\n";
  return o.str();
}

}  // namespace sil
