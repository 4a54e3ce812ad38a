// Landing monitor: watches the truth state and the phase the flight software reports, closes a
// record at each phase change, checks every gate of the brief on the truth, and writes the
// landing report (report.json schema shared by the in-process and the LCM landing).
// The Moon rotates (moon.rotation_rate_radps): every speed of the records and gates is relative
// to the ground (v - omega z x r), every height is above the Moon-fixed terrain, and every point
// the monitor keeps (site, target, aim point, image centre, contact) is Moon-fixed (MCMF), so
// distances and lat/lon are on the body. Rate 0: the non-rotating Moon, MCMF = MCI.
#pragma once

#include <string>
#include <vector>

#include "sil/plant.hpp"
#include "sil/scenario.hpp"

namespace sil {

/// The phases the monitor's gates judge (the brief's), and the terminal one that ends the records;
/// each must be among the flight software's phase names given to the constructor.
extern const char* const kGatedPhases[6];

struct PhaseRecord {
  int phase = 0;
  std::string name;
  double t_start_s = 0, t_end_s = 0;
  double fuel_start_kg = 0, fuel_kg = 0;
  double end_altitude_m = 0, end_speed_mps = 0;
  double end_horizontal_speed_mps = 0, end_vertical_speed_mps = 0;  // vertical: positive up
  double end_tilt_deg = 0;      ///< [deg] body axis from local up at the end
  bool end_engine_on = false;
  bool closed = false;
  std::vector<std::pair<std::string, long>> law_steps;  ///< steps flown by each law (the flight software's names)
  double thrust_min_N = 0, thrust_max_N = 0;  ///< [N] commanded thrust range while the engine was on
  long thrust_steps = 0;                      ///< steps with the engine commanded on
  /// The law that flew most of the phase's steps ("" when none was reported).
  std::string law() const;
};

struct Gate {
  std::string name;     ///< e.g. "main_braking.speed_at_3km"
  double value = 0;     ///< measured on the truth
  double lo = 0, hi = 0;  ///< pass when lo <= value <= hi
  std::string unit;
  bool pass = false;
};

struct PeriluneInfo {
  double lat_deg = 0, lon_deg = 0, altitude_m = 0, speed_mps = 0;
};

class LandingMonitor {
 public:
  /// `phase_names`: the flight software's phase names by phase number (the harness hands them over
  /// from fsw/include/fsw/phase.h, FSW_PHASES; the plant includes no flight header). Throws
  /// std::invalid_argument when one of kGatedPhases is not among them.
  LandingMonitor(const Scenario& sc, std::vector<std::string> phase_names);
  /// The phase names the gates need, in kGatedPhases order (for tests without a flight software).
  static std::vector<std::string> gated_phase_names();
  /// Call once per step with the phase the fsw reported for the state x (before integrating).
  void observe(int phase, const PlantState& x, const Terrain& terrain);
  /// This step's law (fsw_law_name(), from fsw_output_t or FSW_HK; "" when not known) and engine
  /// command, tallied in the open phase (the law that flew most steps; the commanded thrust range).
  void note_law(const std::string& law, bool engine_on, double thrust_N);
  /// The command of the step at t_s: its first engine-on is the ignition (report.json "ignition").
  void note_engine(double t_s, bool engine_on) {
    if (engine_on && !have_ignition_) {
      ignition_t_s_ = t_s;
      have_ignition_ = true;
    }
  }
  /// The site the hazard avoidance chose (surface point, Moon-fixed MCMF: harness::site_point_of),
  /// for the distance at touchdown; the last one set counts (the fine site after the coarse one).
  void set_site(const Vec3& site_mcmf_m) { site_ = site_mcmf_m; have_site_ = true; }
  /// The centre (MCI at t_s) of a coarse image the flight software requested; the first request
  /// counts (the flight software asks once, on entering coarse avoidance; later calls are ignored).
  void note_coarse_image_request(const Vec3& centre_mci_m, double t_s);
  /// Close the run: the last phase ends at touchdown (or at the last state).
  void finish(const Plant& plant);
  bool landed() const { return td_.happened; }
  /// Slope, roughness and safety of the touchdown footprint (valid after finish() on a landing).
  const FootprintJudgement& touchdown_judgement() const { return judgement_; }
  bool all_gates_pass() const;
  /// [m] contact to the chosen site point (3-D), after finish(); -1 without a touchdown or a site.
  double distance_to_chosen_site_m() const { return distance_to_chosen_site_m_; }
  /// [m] great circle on the site's datum sphere (R + site elevation) from the point below the
  /// contact to the scenario's site, after finish(); -1 without a touchdown.
  double distance_to_target_m() const { return distance_to_target_m_; }
  /// [m] the same from the point below the truth at the end of fast adjustment; -1 if never reached.
  double aim_point_distance_to_target_m() const;
  const std::vector<PhaseRecord>& phases() const { return phases_; }
  const std::vector<Gate>& gates() const { return gates_; }
  std::string phase_table() const;   ///< human-readable per-phase table and gates
  std::string to_json() const;       ///< report.json
  void set_end_reason(const std::string& why) { end_reason_ = why; }
  void set_wall_time(double s) { wall_s_ = s; }
  /// The "navigation" object of report.json (sil/nav_accuracy.hpp), written after the touchdown.
  void set_navigation_json(const std::string& j) { navigation_json_ = j; }

 private:
  void close_phase(const PlantState& x, const Terrain& terrain);
  /// [m] great circle between the points below a and b on the site's datum sphere.
  double surface_distance_m(const Vec3& a, const Vec3& b) const;
  std::string ground_point_json(const Vec3& r, bool have) const;  ///< lat, lon, distance to the target
  void check_gates();
  const PhaseRecord* closed_record(const std::string& name) const;
  Scenario sc_;
  std::vector<std::string> phase_names_;
  PeriluneInfo perilune_;
  std::vector<PhaseRecord> phases_;
  std::vector<Gate> gates_;
  TouchdownState td_;
  FootprintJudgement judgement_;  ///< the touchdown site on the true terrain (brief's criteria)
  double mass0_kg_ = 0, final_mass_kg_ = 0, duration_s_ = 0;
  int last_phase_ = -1;
  double omega_radps_ = 0;  ///< [rad/s] the Moon's rotation (moon.rotation_rate_radps)
  Vec3 site_{0, 0, 0};     ///< [m] MCMF
  bool have_site_ = false;
  double distance_to_chosen_site_m_ = -1;             ///< [m] contact to chosen site point (3-D)
  double horizontal_distance_to_chosen_site_m_ = -1;  ///< [m] the same along the surface
  Vec3 target_{0, 0, 0};   ///< [m] MCMF, the scenario's site on its datum sphere (R + elevation)
  double datum_radius_m_ = 0;
  Vec3 aim_{0, 0, 0};      ///< [m] MCMF truth position at the end of fast adjustment
  bool have_aim_ = false;
  double aim_t_s_ = 0;
  Vec3 coarse_centre_{0, 0, 0};  ///< [m] MCMF, the first coarse image centre requested
  bool have_coarse_centre_ = false;
  double distance_to_target_m_ = -1;  ///< [m] touchdown to target, great circle on the datum sphere
  std::string end_reason_ = "running";
  double wall_s_ = 0;
  double ignition_t_s_ = 0.0;  ///< [s] the first engine-on command (after the coast before ignition)
  bool have_ignition_ = false;
  std::string navigation_json_;
};

}  // namespace sil
