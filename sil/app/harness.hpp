// What the two landing harnesses share, so they cannot drift apart:
//   build/bin/land : in-process (fsw_step called directly);
//   build/bin/sil  : the plant process of the LCM landing (fsw in its own process).
// The step loop (fly), mission parameters (scenario -> fsw parameter table), the scripted hazard
// stand-in, the trajectory file, the report, directories.
#pragma once

#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

extern "C" {
#include "fsw/fsw.h"
#include "fsw/params.h"
}
#include "sil/camera.hpp"
#include "sil/monitor.hpp"
#include "sil/nav_accuracy.hpp"
#include "sil/plant.hpp"
#include "sil/raw_sensors.hpp"
#include "sil/velocimeter.hpp"
#include "sil/scenario.hpp"

namespace harness {

inline vec3_t to_c(const sil::Vec3& v) { return vec3_make(v.x(), v.y(), v.z()); }
inline sil::Vec3 to_eigen(const vec3_t& v) { return sil::Vec3(v.x, v.y, v.z); }

/// One entry of a parameter upload (id of the fsw parameter table, value in its unit).
struct FswParam {
  uint16_t id;
  double value;
};

/// The parameters the ground loads into the flight software for this scenario: the mission's
/// nominal numbers (site, vehicle, Moon, step) and then the user's `name=value` overrides, in order.
/// Throws std::runtime_error naming the bad override (unknown name, not a number, out of range).
std::vector<FswParam> mission_params(const sil::Scenario& sc, const std::vector<std::string>& overrides);

/// fsw_config_default() with the parameters applied; throws if one is refused.
fsw_config_t config_from_params(const std::vector<FswParam>& params);

/// Throws unless the flight software navigates with its filter (the plant gives no solution) and its
/// filter's range and velocimeter beams are the scenario's.
void check_navigation_config(const sil::Scenario& sc, const fsw_config_t& cfg);

/// Prints every parameter of the table with its default, unit and range.
void print_fsw_keys();

/// The flight software's phase names by phase number (fsw/include/fsw/phase.h, FSW_PHASES), for the
/// plant's landing monitor.
std::vector<std::string> fsw_phase_names();

/// Stand-in for the hazard process: answers each imaging request with the scenario's scripted site
/// offset after the scenario's latency (simulated time). Also computes the site point itself (Eigen)
/// for the monitor's distance at touchdown.
class ScriptedHazard {
 public:
  explicit ScriptedHazard(const sil::ScriptedHazardConfig& c) : c_(c) {}
  /// A request seen in the fsw output (id, kind, image centre: Moon-fixed, MCMF) at time t.
  void on_request(uint32_t request_id, int kind, const sil::Vec3& centre_mcmf_m, double t_s, sil::LandingMonitor* mon);
  /// The site due at time t, once (valid = false otherwise).
  fsw_site_t poll(double t_s);
  bool have_site() const { return have_site_; }
  const sil::Vec3& site_mcmf_m() const { return site_mcmf_m_; }

 private:
  bool have_site_ = false;
  sil::Vec3 site_mcmf_m_{0, 0, 0};  ///< [m] Moon-fixed
  sil::ScriptedHazardConfig c_;
  uint32_t seen_id_ = 0;
  bool pending_ = false;
  double due_s_ = 0;
  fsw_site_t site_{};
};

/// An imaging request answered by the camera with a map, waiting for its hazard answer
/// (scenario hazard.mode = "process").
struct PendingImage {
  bool active = false;
  uint32_t request_id = 0;
  int kind = 0;             ///< FSW_IMAGE_COARSE / FSW_IMAGE_FINE
  double t_request_s = 0;   ///< [s]
  double due_s = 0;         ///< [s] the answer is released at the first step at or after this time
  sil::ElevationMap map;
};

/// The camera's map for a request, taken where the lander truly is (over the Moon-fixed terrain);
/// due after the scenario's latency.
PendingImage capture_for_request(sil::Camera& cam, const sil::Scenario& sc, uint32_t request_id, int kind, double t_s,
                                 const sil::Plant& plant);

/// The surface point (Moon-fixed MCMF, on the true terrain) at offsets east/north [m] from a map's
/// centre along the map's axes (the site frame's east/north; sil/camera.hpp).
sil::Vec3 site_point_of(const sil::ElevationMap& map, const sil::Terrain& terrain, double east_m, double north_m);

/// build/<dir>/trajectory.csv at 10 Hz (every 5th step).
class TrajectoryWriter {
 public:
  bool open(const std::string& path);
  void row(double t_s, int phase, const sil::Plant& plant, double pitch_deg, double tgo_s, uint32_t faults);

 private:
  std::ofstream f_;
};

/// mkdir -p; false with errno set on failure.
bool make_dir(const std::string& d);

// ---- The step loop of a landing --------------------------------------------------------------
// Per step k (t = k dt): release a due hazard answer, measure (with the plant's sensor faults),
// step the flight software through the link, hand a new imaging request to the hazard source,
// let the monitor observe the phase, write the trajectory row, integrate the plant under the command.
// The transport (FswLink) is the only difference between the two landings: in process (land.cpp)
// or over LCM in lockstep (lcm_link.cpp). Same steps, same order, same numbers.

/// Plant-side sensor faults (docs/faults.md): each on during [t0, t0 + dur) of simulated time.
struct SensorFaults {
  struct Window {
    double t0 = -1, dur = 0;
    bool on(double t) const { return t0 >= 0 && t >= t0 && t < t0 + dur; }
  };
  Window nav_nan, nav_stuck, nav_invalid, alt_dropout;
};

/// An imaging request of the flight software (request_id 0: none).
struct ImageRequest {
  uint32_t request_id = 0;
  int kind = 0;  ///< FSW_IMAGE_COARSE / FSW_IMAGE_FINE
  sil::Vec3 centre_mci_m{0, 0, 0};
};

/// A hazard answer released to the flight software at a step.
struct SiteRelease {
  bool any = false;         ///< an answer is released at this step
  fsw_site_t site{};        ///< valid = false: the answer holds no usable site
  int64_t bus_seq = 0;      ///< > 0: already on the LCM bus as HAZARD_SITE with this seq (hazard process)
};

/// What the flight software gets at one step.
struct StepInput {
  long k = 0;
  double t_s = 0;
  bool contact = false;
  SiteRelease site;
  fsw_raw_sensors_t raw{};   ///< the raw measurements of the step (sil::RawSensors)
  fsw_uplink_t uplink{};     ///< the uplinked initial state (every step, unchanged)
};

/// The plant's raw measurements in the flight software's types (docs/sensors.md).
fsw_raw_sensors_t raw_to_c(const sil::RawMeasurements& m);
/// The uplink in the flight software's types (the covariance's diagonal).
fsw_uplink_t uplink_to_c(const sil::Uplink& u);

/// What one step of the flight software gave back.
struct StepOutput {
  sil::EngineCommand cmd;
  int phase = 0;
  double pitch_deg = 0, tgo_s = 0;  ///< for the trajectory (NaN when not known)
  int law = -1;  ///< the law flying (fsw_law_t; -1 when not known: LCM without this step's FSW_HK)
  uint32_t faults = 0;
  ImageRequest request;
  sil::NavReport nav;  ///< the flight software's navigation estimate (in process: its output; LCM: FSW_HK)
};

/// The estimate of the flight software's output, for the report.
sil::NavReport nav_report_of(const fsw_output_t& o);

/// The transport to the flight software.
class FswLink {
 public:
  virtual ~FswLink() = default;
  /// Steps the flight software; false ends the landing with *why (silent, interrupted, failed).
  virtual bool step(const StepInput& in, StepOutput* out, std::string* why) = 0;
  /// After the monitor saw step k (before integrating): the link's own telemetry (LCM: SIL_TRUTH).
  virtual void after_observe(long, double, int, const sil::Plant&, bool) {}
};

/// The hazard side: scripted answers, or the camera's maps scored (in process or by the hazard process).
class HazardSource {
 public:
  virtual ~HazardSource() = default;
  /// A request seen in the step's output at time t (repeats of a seen request are ignored).
  virtual void on_request(const ImageRequest& r, double t_s, const sil::Plant& plant, sil::LandingMonitor* mon) = 0;
  /// The answer due at time t, if any (once).
  virtual SiteRelease due(double t_s, const sil::Plant& plant, sil::LandingMonitor* mon) = 0;
};

/// The scenario's scripted answers ([hazard], harness.hpp ScriptedHazard).
class ScriptedSource : public HazardSource {
 public:
  explicit ScriptedSource(const sil::ScriptedHazardConfig& c) : h_(c) {}
  void on_request(const ImageRequest& r, double t_s, const sil::Plant&, sil::LandingMonitor* mon) override;
  SiteRelease due(double t_s, const sil::Plant&, sil::LandingMonitor*) override;

 private:
  ScriptedHazard h_;
};

/// --steps-csv: every step at full precision (fsw command, truth before the step, thrust/axis held).
class StepsCsv {
 public:
  bool open(const std::string& path);
  void row(double t_s, int phase, const sil::EngineCommand& cmd, const sil::PlantState& before,
           const sil::PlantState& after);

 private:
  std::ofstream f_;
};

struct LoopOptions {
  SensorFaults faults;
  bool quiet = false;
  StepsCsv* steps = nullptr;  ///< optional
};

/// Flies the landing from the plant's state to touchdown, the time limit or a link failure.
/// Returns the end reason ("touchdown", "time limit ...", or the link's); *failed: the link failed.
std::string fly(const sil::Scenario& sc, sil::Plant& plant, sil::LandingMonitor& mon, FswLink& fsw,
                HazardSource& hazard, TrajectoryWriter& traj, const LoopOptions& opt, bool* failed);

/// Closes the landing: monitor finished, <out>/report.json written, the phase table printed.
void report_landing(const sil::Scenario& sc, const std::string& scenario_path, const std::string& how,
                    const std::string& out_dir, const sil::Plant& plant, sil::LandingMonitor& mon,
                    const std::string& end_reason, double wall_s);

/// Exit status of a finished landing: 0 every gate met, 2 a gate missed, 3 no touchdown.
int landing_status(const sil::LandingMonitor& mon);

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace harness
