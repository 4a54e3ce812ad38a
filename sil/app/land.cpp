// In-process landing: the flight library (libfsw.a) and the plant library in one loop, from
// perilune to touchdown. Prints the per-phase table and writes <out>/report.json and
// <out>/trajectory.csv. Exit status: 0 landed with every gate met, 2 landed with a gate missed,
// 3 no touchdown, 1 bad usage or scenario.
//
// The LCM landing (build/bin/sil + build/bin/fsw) runs the same step loop (harness.hpp, fly) with the
// same parameters (harness.hpp); only the transport differs. tests/sil checks that both give the
// same report and trajectory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness.hpp"
#include "hazard/service.hpp"

namespace {

using harness::to_c;
using harness::to_eigen;

/// The flight library, called directly.
class InProcessFsw : public harness::FswLink {
 public:
  InProcessFsw(const fsw_config_t& cfg, const fsw_state_t& st) : cfg_(cfg), st_(st) {}
  bool step(const harness::StepInput& in, harness::StepOutput* out, std::string* why) override;
  const fsw_output_t& last() const { return out_; }

 private:
  fsw_config_t cfg_;
  fsw_state_t st_;
  fsw_output_t out_{};
};

bool InProcessFsw::step(const harness::StepInput& s, harness::StepOutput* o, std::string* why) {
  fsw_input_t in{};
  in.t_s = s.t_s;
  in.contact = s.contact;
  in.raw = s.raw;
  in.uplink = s.uplink;
  if (s.site.any) in.site = s.site.site;
  if (fsw_step(&cfg_, &st_, &in, &out_) != FSW_OK) {
    *why = "fsw_step returned an error";
    return false;
  }
  o->cmd.engine_on = out_.engine_on;
  o->cmd.thrust_N = out_.thrust_N;
  o->cmd.dir_mci = to_eigen(out_.dir_mci);
  o->phase = out_.phase;
  o->pitch_deg = out_.pitch_deg;
  o->nav = harness::nav_report_of(out_);
  o->tgo_s = out_.tgo_s;
  o->law = static_cast<int>(out_.law);
  o->faults = out_.faults;
  o->request.request_id = out_.image_request_id;
  o->request.kind = out_.image_kind;
  o->request.centre_mci_m = to_eigen(out_.image_center_mci_m);
  return true;
}

/// hazard.mode = "process": the camera's map scored by the hazard library, exactly as the hazard
/// process does it over LCM (hazard/src/service.cpp), released after the scenario's latency.
class InProcessHazard : public harness::HazardSource {
 public:
  InProcessHazard(const sil::Scenario& sc, bool quiet)
      : sc_(sc), camera_(sc), cfg_(hazard::default_service_config()), quiet_(quiet) {}
  void on_request(const harness::ImageRequest& r, double t_s, const sil::Plant& plant,
                  sil::LandingMonitor*) override;
  harness::SiteRelease due(double t_s, const sil::Plant& plant, sil::LandingMonitor* mon) override;

 private:
  const sil::Scenario& sc_;
  sil::Camera camera_;
  hazard::ServiceConfig cfg_;
  bool quiet_;
  uint32_t last_request_ = 0;
  harness::PendingImage pending_;
  hazard::Answer answer_;
};

void InProcessHazard::on_request(const harness::ImageRequest& r, double t, const sil::Plant& plant,
                                 sil::LandingMonitor*) {
  if (r.request_id == last_request_) return;
  last_request_ = r.request_id;
  pending_ = harness::capture_for_request(camera_, sc_, r.request_id, r.kind, t, plant);
  const auto stage = r.kind == FSW_IMAGE_COARSE ? hazard::MapStage::kCoarse : hazard::MapStage::kFine;
  answer_ = hazard::answer_map(pending_.map.height_m, pending_.map.grid.res_m, stage, cfg_);
  if (quiet_) return;
  const hazard::Site& b = answer_.best;
  std::printf("t=%8.2f s     hazard: map %u %s, site (%.1f E, %.1f N) m, slope %.2f deg, roughness %.3f m, "
              "clearance %.1f m, %.0f ms\n",
              t, r.request_id, answer_.status == hazard::AnswerStatus::kFound ? "safe" : "NO SAFE SITE", b.x_m, b.y_m,
              b.slope_deg, b.roughness_m, b.clearance_m, answer_.ms_total);
}

harness::SiteRelease InProcessHazard::due(double t, const sil::Plant& plant, sil::LandingMonitor* mon) {
  harness::SiteRelease rel;
  if (!pending_.active || t < pending_.due_s) return rel;
  pending_.active = false;
  rel.any = true;
  if (answer_.status == hazard::AnswerStatus::kFound && answer_.best.safe) {
    rel.site.valid = true;
    rel.site.request_id = pending_.request_id;
    rel.site.east_m = answer_.best.x_m;
    rel.site.north_m = answer_.best.y_m;
    mon->set_site(harness::site_point_of(pending_.map, plant.terrain(), answer_.best.x_m, answer_.best.y_m));
  }
  return rel;
}

void usage() {
  std::fprintf(stderr,
               "usage: land [--scenario FILE] [--out DIR] [--quiet] [--steps-csv FILE] [--fsw-set NAME=VALUE]...\n"
               "            [--hazard scripted|process]   (default: the scenario's hazard.mode)\n"
               "       land --check-config FILE   (fsw defaults equal the scenario's mission numbers?)\n"
               "       land --fsw-keys            (the flight software's parameters, for --fsw-set)\n"
               "       --steps-csv: every step at full precision: time, fsw command, plant truth before\n"
               "                    the step and the applied thrust/axis (for independent physics checks)\n");
}

/// The flight software's built-in mission numbers must equal the default scenario's: one source
/// of truth checked by a test (fsw_config.c and sil/scenarios/default.toml both cite the brief).
int check_config(const std::string& path) {
  sil::Scenario sc;
  try {
    sc = sil::load_scenario(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "land: %s\n", e.what());
    return 1;
  }
  fsw_config_t d;
  fsw_config_default(&d);
  const std::vector<harness::FswParam> params = harness::mission_params(sc, {});
  int bad = 0;
  for (const auto& p : params) {
    // The coast before ignition is how the run starts (orbit.coast_s), not a mission number: the
    // library's default 0 is a start at perilune (the engine lit at once), as its unit tests fly.
    if (std::strcmp(fsw_param_info(p.id)->name, "ignition_window_s") == 0) continue;
    double v = 0;
    (void)fsw_param_get(&d, p.id, &v);
    const double want = p.value;
    if (v != want) {
      std::printf("MISMATCH %s: fsw %.17g, scenario %.17g\n", fsw_param_info(p.id)->name, v, want);
      ++bad;
    }
  }
  std::printf("%s: %d of %zu mission numbers differ from the fsw defaults\n", path.c_str(), bad, params.size());
  return bad == 0 ? 0 : 2;
}

struct Args {
  std::string scenario_path = "sil/scenarios/default.toml";
  std::string out_dir = "build/land";
  bool quiet = false;
  std::string steps_path;
  std::vector<std::string> overrides;
  std::string hazard_mode;
};

/// Parses argv into *a; returns -1 to go on, else the exit status (usage, --check-config, --fsw-keys).
int parse_args(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (!std::strcmp(argv[i], "--scenario") && more) {
      a->scenario_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--out") && more) {
      a->out_dir = argv[++i];
    } else if (!std::strcmp(argv[i], "--check-config") && more) {
      return check_config(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--fsw-keys")) {
      harness::print_fsw_keys();
      return 0;
    } else if (!std::strcmp(argv[i], "--fsw-set") && more) {
      a->overrides.emplace_back(argv[++i]);
    } else if (!std::strcmp(argv[i], "--hazard") && more &&
               (!std::strcmp(argv[i + 1], "scripted") || !std::strcmp(argv[i + 1], "process"))) {
      a->hazard_mode = argv[++i];
    } else if (!std::strcmp(argv[i], "--steps-csv") && more) {
      a->steps_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--quiet")) {
      a->quiet = true;
    } else {
      usage();
      return 1;
    }
  }
  return -1;
}

/// The scenario and the flight software initialised from its parameters; false (message printed) on error.
bool load(const Args& a, sil::Scenario* sc, fsw_config_t* cfg, fsw_state_t* st) {
  try {
    *sc = sil::load_scenario(a.scenario_path);
    if (!a.hazard_mode.empty()) sc->hazard.mode = a.hazard_mode;
    *cfg = harness::config_from_params(harness::mission_params(*sc, a.overrides));
    harness::check_navigation_config(*sc, *cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "land: %s\n", e.what());
    return false;
  }
  const fsw_status_t s = fsw_init(cfg, st);
  if (s != FSW_OK) {
    std::fprintf(stderr, "land: fsw_init failed (%d): configuration or braking table invalid (%s)\n", s,
                 btable_status_name(btable_validate(cfg->braking.table)));
    return false;
  }
  return true;
}

/// The output files; false (message printed) when one cannot be written.
bool open_outputs(const Args& a, harness::TrajectoryWriter* traj, harness::StepsCsv* steps) {
  if (!harness::make_dir(a.out_dir)) {
    std::fprintf(stderr, "land: cannot create %s: %s\n", a.out_dir.c_str(), std::strerror(errno));
    return false;
  }
  if (!traj->open(a.out_dir + "/trajectory.csv")) {
    std::fprintf(stderr, "land: cannot write %s/trajectory.csv: %s\n", a.out_dir.c_str(), std::strerror(errno));
    return false;
  }
  if (!a.steps_path.empty() && !steps->open(a.steps_path)) {
    std::fprintf(stderr, "land: cannot write %s: %s\n", a.steps_path.c_str(), std::strerror(errno));
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  const int rc = parse_args(argc, argv, &a);
  if (rc >= 0) return rc;
  sil::Scenario sc;
  fsw_config_t cfg;
  fsw_state_t st;
  harness::TrajectoryWriter traj;
  harness::StepsCsv steps;
  if (!load(a, &sc, &cfg, &st) || !open_outputs(a, &traj, &steps)) return 1;

  sil::Plant plant(sc);
  sil::LandingMonitor mon(sc, harness::fsw_phase_names());
  InProcessFsw fsw(cfg, st);
  harness::ScriptedSource scripted(sc.hazard);
  InProcessHazard scored(sc, a.quiet);
  harness::HazardSource& hazard = sc.hazard.mode == "process" ? static_cast<harness::HazardSource&>(scored) : scripted;
  harness::LoopOptions opt;
  opt.quiet = a.quiet;
  opt.steps = a.steps_path.empty() ? nullptr : &steps;

  const auto wall0 = harness::Clock::now();
  bool failed = false;
  const std::string end_reason = harness::fly(sc, plant, mon, fsw, hazard, traj, opt, &failed);
  const double wall_s = harness::since(wall0);
  harness::report_landing(sc, a.scenario_path, "", a.out_dir, plant, mon, end_reason, wall_s);
  const fsw_output_t& out = fsw.last();
  std::printf("faults latched: 0x%x  nav rejects %u  site rejects %u\n", out.faults_latched, out.nav_rejects,
              out.site_rejects);
  std::printf("wall time %.3f s for %.1f s simulated; report: %s/report.json, trajectory: %s/trajectory.csv\n", wall_s,
              plant.state().t_s, a.out_dir.c_str(), a.out_dir.c_str());
  return harness::landing_status(mon);
}
