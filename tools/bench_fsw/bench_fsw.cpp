// Benchmark driver of `make bench-fsw`: flies one landing of a scenario with the flight library
// (libfsw.a, built as for flight: the core build's -O2) against the plant (libplant.a), exactly as
// sil/app/land.cpp does (same inputs, same scripted hazard answers), and brackets every fsw_step
// for valgrind's callgrind:
//   - callgrind runs with --collect-atstart=no --toggle-collect=fsw_step, so only instructions
//     executed inside fsw_step (and what it calls) are counted;
//   - after each step CALLGRIND_DUMP_STATS_AT("step K") writes that step's counts as one part
//     of the (combined) profile and zeroes the counters;
//   - --steps FILE gets one line per step (step, time, phase after the step) so that the report
//     (tools/bench_fsw/bench_report.py) can give the phase of every count;
//   - --no-dumps leaves the per-step dumps out (one profile of the whole landing, for
//     callgrind_annotate);
//   - --max-steps N stops after N steps (a quick look; the benchmark flies the whole landing).
// The binary is linked with -z now, so that no lazy symbol binding of the dynamic linker lands
// in the first calls of fsw_step (it would add ~3000 instructions of ld.so to the first step).
// Outside valgrind the client requests are no-ops and the program just lands.
// Exit status: 0 touchdown, 3 no touchdown, 1 bad usage / scenario / fsw_init.
#include <valgrind/callgrind.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

extern "C" {
#include "fsw/fsw.h"
}
#include "harness.hpp"
#include "sil/plant.hpp"
#include "sil/scenario.hpp"

namespace {

/// The scripted hazard answer of sil/app/land.cpp: the scenario's offset after its latency.
struct ScriptedSites {
  explicit ScriptedSites(const sil::ScriptedHazardConfig& c) : c_(c) {}
  void on_output(const fsw_output_t& out, double t_s) {
    if (out.image_request_id == 0 || out.image_request_id == seen_) return;
    seen_ = out.image_request_id;
    const bool coarse = out.image_kind == FSW_IMAGE_COARSE;
    pending_ = true;
    due_s_ = t_s + (coarse ? c_.coarse_latency_s : c_.fine_latency_s);
    site_.valid = true;
    site_.request_id = out.image_request_id;
    site_.east_m = coarse ? c_.coarse_east_m : c_.fine_east_m;
    site_.north_m = coarse ? c_.coarse_north_m : c_.fine_north_m;
  }
  fsw_site_t poll(double t_s) {
    if (pending_ && t_s >= due_s_) {
      pending_ = false;
      return site_;
    }
    return fsw_site_t{};
  }

 private:
  sil::ScriptedHazardConfig c_;
  uint32_t seen_ = 0;
  bool pending_ = false;
  double due_s_ = 0.0;
  fsw_site_t site_{};
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path = "sil/scenarios/default.toml";
  std::string steps_path;
  long max_steps = -1;
  bool dumps = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--no-dumps")) {
      dumps = false;
    } else if (!std::strcmp(argv[i], "--max-steps") && i + 1 < argc) {
      max_steps = std::atol(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_fsw [--scenario FILE] [--steps FILE] [--max-steps N] [--no-dumps]\n");
      return 1;
    }
  }
  sil::Scenario sc;
  try {
    sc = sil::load_scenario(scenario_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fsw: %s\n", e.what());
    return 1;
  }
  fsw_config_t cfg;
  fsw_config_default(&cfg);
  cfg.dt_s = sc.sim.dt_s;
  cfg.moon_gm_m3ps2 = sc.moon.gm_m3ps2;
  cfg.moon_radius_m = sc.moon.radius_m;
  cfg.site_elevation_m = sc.site.elevation_m;
  cfg.mass0_kg = sc.vehicle.mass_kg;
  cfg.exhaust_vel_mps = sc.vehicle.exhaust_vel_mps;
  cfg.thrust_min_N = sc.vehicle.thrust_min_N;
  cfg.thrust_max_N = sc.vehicle.thrust_max_N;
  cfg.ignition_window_s = 2.0 * sc.orbit.coast_s;  // the coast before ignition (issue 13), as the harness uploads it
  cfg.braking.thrust_N = sc.vehicle.thrust_max_N;
  cfg.slew_rate_dps = sc.vehicle.slew_rate_dps;
  fsw_state_t st;
  if (fsw_init(&cfg, &st) != FSW_OK) {
    std::fprintf(stderr, "bench_fsw: fsw_init failed\n");
    return 1;
  }
  FILE* steps = nullptr;
  if (!steps_path.empty()) {
    steps = std::fopen(steps_path.c_str(), "w");
    if (steps == nullptr) {
      std::fprintf(stderr, "bench_fsw: cannot write %s: %s\n", steps_path.c_str(), std::strerror(errno));
      return 1;
    }
    std::fprintf(steps, "step,t_s,phase\n");
  }
  sil::Plant plant(sc);
  // the raw sensors exactly as the landing harness makes them (sil/app/harness.cpp)
  sil::RawSensors raw(sc, plant);
  const fsw_uplink_t uplink = harness::uplink_to_c(raw.uplink());
  sil::RawMeasurements meas = raw.initial(plant);
  ScriptedSites sites(sc.hazard);
  const double dt = sc.sim.dt_s;
  long n_max = static_cast<long>(sc.sim.t_max_s / dt) + 1;
  if (max_steps >= 0 && max_steps < n_max) n_max = max_steps;
  fsw_output_t out{};
  bool landed = false;
  long k = 0;
  CALLGRIND_ZERO_STATS;
  for (; k < n_max; ++k) {
    const double t = static_cast<double>(k) * dt;
    fsw_input_t in{};
    in.t_s = t;
    in.raw = harness::raw_to_c(meas);
    in.uplink = uplink;
    in.contact = plant.touchdown().happened;
    in.site = sites.poll(t);
    const fsw_status_t s = fsw_step(&cfg, &st, &in, &out);
    if (dumps) CALLGRIND_DUMP_STATS_AT("fsw_step");
    if (s != FSW_OK) {
      std::fprintf(stderr, "bench_fsw: fsw_step returned %d at t = %.2f s\n", static_cast<int>(s), t);
      break;
    }
    if (steps != nullptr) std::fprintf(steps, "%ld,%.2f,%s\n", k, t, phase_name(out.phase));
    sites.on_output(out, t);
    if (plant.touchdown().happened && out.phase == PHASE_TOUCHDOWN) {
      landed = true;
      ++k;
      break;
    }
    sil::EngineCommand cmd;
    cmd.engine_on = out.engine_on;
    cmd.thrust_N = out.thrust_N;
    cmd.dir_mci = sil::Vec3(out.dir_mci.x, out.dir_mci.y, out.dir_mci.z);
    const sil::PlantState before = plant.state();
    plant.step(cmd, dt);
    meas = raw.step(plant, before, dt);
  }
  if (steps != nullptr && std::fclose(steps) != 0) {
    std::fprintf(stderr, "bench_fsw: cannot write %s\n", steps_path.c_str());
    return 1;
  }
  std::printf("bench_fsw: %ld fsw_step calls, %s at t = %.2f s\n", k, landed ? "touchdown" : "no touchdown",
              plant.state().t_s);
  return landed ? 0 : 3;
}
