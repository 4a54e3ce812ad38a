"""The in-process landing as a regression test: perilune to touchdown through all six phases,
every gate of the brief asserted on the plant's truth (the report is written by the plant side,
which never trusts the flight software's own numbers)."""
import json
import math
import pathlib
import subprocess
import tomllib

import pytest

from conftest import ROOT, run_land
from tools import fswdefs, land_runner

PHASES = fswdefs.flight_phase_names()  # main_braking ... free_fall, from fsw/include/fsw/phase.h
SCENARIOS = ["sil/scenarios/default.toml", "sil/scenarios/west_light.toml", "sil/scenarios/craters.toml"]

# Every gate of the brief (../shared/docs/brief.md, "The six phases and their gates") with the
# project's tolerance (docs/architecture.md), written here independently of the monitor
# (sil/src/monitor.cpp): name -> (lo, hi, unit). The report must judge exactly these gates with
# exactly these limits, so the monitor can neither drop nor loosen one.
BRIEF_GATES = {
    "main_braking.altitude_at_end": (2970.0, 3030.0, "m"),               # 3 km
    "main_braking.speed_at_3km": (56.0, 58.0, "m/s"),                    # 57 m/s at 3 km
    "fast_adjustment.horizontal_speed_at_2.4km": (0.0, 0.5, "m/s"),      # horizontal speed 0
    "fast_adjustment.thrust_tilt_at_2.4km": (0.0, 1.0, "deg"),           # thrust vertical
    "coarse_avoidance.hover_altitude": (98.0, 102.0, "m"),               # hover 100 m above the site
    "coarse_avoidance.hover_speed": (0.0, 0.2, "m/s"),
    "fine_avoidance.horizontal_speed_at_30m": (0.0, 0.1, "m/s"),         # horizontal speed 0 at 30 m
    "fine_avoidance.altitude_at_end": (29.0, 31.0, "m"),
    "slow_descent.speed_at_4m": (0.0, 0.2, "m/s"),                       # speed 0 at 4 m
    "slow_descent.cutoff_altitude": (3.5, 4.5, "m"),                     # engine off at 4 m
    "touchdown.vertical_speed": (0.0, 4.0, "m/s"),                       # about 3.6 m/s
    "touchdown.horizontal_speed": (0.0, 0.5, "m/s"),
    "touchdown.tilt": (0.0, 2.0, "deg"),
}

# The measured landing (build/bin/land on branch nav-wiring, issue 12: the flight software navigates
# with its own filter from the raw sensors; before, at commit 6671d7b, on the plant's truth plus
# noise: 1161.244 kg / 514.055 s and 1111.984 kg / 496.235 s; issue 13 made the quintic law the
# default descent law of phases 3-5: before, with the coast-brake law, 1161.256 kg / 514.306 s and
# 1111.942 kg / 496.404 s, which --fsw-set descent_law=coast_brake still flies):
# fuel [kg] and duration [s]. The landings are deterministic and, by the project's rule, stay
# bit-identical unless a behaviour change is deliberate and named; so the bounds are tight (0.5 kg,
# 0.04 %; 0.5 s) and a change of guidance that moves them must update these numbers with its new
# measurement, instead of passing unnoticed inside a wide band.
# Named behaviour changes: issue 13 section 3 (quintic descent law by default), issue 12 section 3
# (the rotating Moon, 2.6617e-6 rad/s in plant and fsw; rotation_rate_radps = 0 reproduces the former
# landings bit for bit). issue 12: the filter estimates the velocimeter beams'
# scale factors (docs/navigation.md). issue 13 section 1: main braking re-solves toward
# the target (targeting.c). issue 13 (target-rot): the targeting's predictor flies the inertial
# state and gives the law the ground-relative velocity (before: 1172.857 / 533.447,
# 1125.615 / 515.748, 1173.949 / 534.628). issue 12 (nav): covariance and fusion at 25 Hz, an accelerometer
# z scale-factor state, the plant's IMU noise numbers in the filter (before: 1173.584 / 535.106,
# 1126.188 / 517.048, 1174.750 / 536.987). issue 13 section 4 (gates): main braking's reference
# rate includes the rate of the entry offset and of the targeting's hump, and the hump is
# 16 q^2 (1 - q)^2; main braking ends on its speed gate, its altitude floor 100 m below the safety net
# (before: 1173.451 / 534.728, 1126.235 / 517.145, 1174.561 / 536.811). issue 13 (tgt): the targeting's
# re-solve spread over the fsw steps; the run starts orbit.coast_s = 20 s before the perilune, engine off,
# and the predictor lights the engine (durations + ~20 s; before: 1173.433 / 534.189, 1123.524 / 513.669,
# 1174.326 / 536.468); its predictor stops where the phase does. issue 12 (nav): the relief about the datum learnt on board and in
# the range variance (before: 1173.612 / 553.909, 1122.171 / 543.006, 1174.383 / 556.523); the hump back to
# 4 q (1 - q), its rate kept (16 q^2 (1 - q)^2 lost the targeting's late authority; before: 1173.612 / 553.909,
# 1122.171 / 543.006, 1174.383 / 556.523); slow descent's vertical floor 3 s -> 1 s (slow_law.tgo_min_s: the
# receding cubic overshot 4 m; before: 1173.534 / 553.847, 1122.276 / 543.189, 1174.650 / 556.858). MEASURED: branch slow4m.
MEASURED = {"sil/scenarios/default.toml": (1173.052, 553.192), "sil/scenarios/west_light.toml": (1121.841, 542.572),
            "sil/scenarios/craters.toml": (1174.277, 556.360)}
FUEL_TOL_KG, TIME_TOL_S = 0.5, 0.5


@pytest.fixture(scope="module", params=SCENARIOS)
def landing(request, land_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp(pathlib.Path(request.param).stem)
    proc, report = run_land(land_bin, ROOT / request.param, out)
    return request.param, proc, report, out


def test_lands_with_every_gate(landing):
    name, proc, report, _ = landing
    assert proc.returncode == 0, f"{name}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    assert report["landed"] and report["all_gates_pass"]
    failed = [g for g in report["gates"] if not g["pass"]]
    assert not failed, failed


def test_every_gate_of_the_brief(landing):
    """Each gate of the brief is judged, with the brief's limits, and its measured value lies inside
    them (checked here, not taken from the report's own pass flag)."""
    name, _, report, _ = landing
    gates = {g["name"]: g for g in report["gates"]}
    assert sorted(gates) == sorted(BRIEF_GATES), f"{name}: the report's gates differ from the brief's"
    for gname, (lo, hi, unit) in BRIEF_GATES.items():
        g = gates[gname]
        assert (g["lo"], g["hi"], g["unit"]) == (lo, hi, unit), f"{name}: {gname} judged against {g}"
        assert g["value"] is not None and math.isfinite(g["value"]), f"{name}: {gname} never measured"
        assert lo <= g["value"] <= hi, f"{name}: {gname} = {g['value']} {unit}, brief [{lo}, {hi}]"
        assert g["pass"] is True
    td = report["touchdown"]
    assert td["safe"] is True, f"{name}: touchdown on an unsafe footprint: {td}"


def test_phases_in_order_and_consistent(landing):
    _, _, report, _ = landing
    assert [p["name"] for p in report["phases"]] == PHASES
    t = 0.0
    for p in report["phases"]:
        assert p["t_start_s"] == pytest.approx(t, abs=1e-9)
        assert p["t_end_s"] >= p["t_start_s"]
        assert p["fuel_kg"] >= 0.0
        t = p["t_end_s"]
    assert report["touchdown"]["t_s"] == pytest.approx(t, abs=1e-6)
    assert sum(p["fuel_kg"] for p in report["phases"]) == pytest.approx(report["fuel_kg"], abs=1e-6)
    assert report["phases"][-1]["fuel_kg"] == 0.0  # free fall: engine off


def test_gate_values_directly(landing):
    """The brief's gates read off the phase records themselves, independently of the gate list."""
    _, _, report, _ = landing
    ph = {p["name"]: p for p in report["phases"]}
    mb = ph["main_braking"]
    assert abs(mb["end_altitude_m"] - 3000.0) <= 30.0 and abs(mb["end_speed_mps"] - 57.0) <= 1.0
    assert ph["fast_adjustment"]["end_horizontal_speed_mps"] < 0.5
    assert abs(ph["coarse_avoidance"]["end_altitude_m"] - 100.0) < 2.0
    assert ph["fine_avoidance"]["end_horizontal_speed_mps"] < 0.1
    assert ph["slow_descent"]["end_speed_mps"] < 0.2
    assert abs(ph["slow_descent"]["end_altitude_m"] - 4.0) < 0.5
    td = report["touchdown"]
    assert td["vertical_speed_mps"] < 4.0 and td["horizontal_speed_mps"] < 0.5 and td["tilt_deg"] < 2.0
    # Free fall from rest at 4 m under lunar gravity: about 2.2 s and 3.6 m/s (brief); from the cut-off
    # as flown (its altitude and rate), h = v t + g t^2 / 2, to 0.1 s.
    sd = ph["slow_descent"]
    v0, h0 = -sd["end_vertical_speed_mps"], sd["end_altitude_m"]
    t_fall = (-v0 + math.sqrt(v0 * v0 + 2.0 * 1.62 * h0)) / 1.62
    assert ph["free_fall"]["t_end_s"] - ph["free_fall"]["t_start_s"] == pytest.approx(t_fall, abs=0.1)
    assert ph["free_fall"]["t_end_s"] - ph["free_fall"]["t_start_s"] == pytest.approx(2.2, abs=0.15)
    assert td["vertical_speed_mps"] == pytest.approx(3.6, abs=0.1)
    # 2 m (slow_law.arrive_hpos_m's design); over craters 2.5 m: the filter drags its horizontal
    # position over the relief in fine avoidance (the terrain about the datum modelled as white noise,
    # docs/navigation.md "Open"), so the site, held relative to the estimate, moves under the lander:
    # measured 2.19 m on the merged main of 2026-12-18 (0.2 to 1.6 m on the branches before)
    assert td["distance_to_chosen_site_m"] < (2.5 if "craters" in landing[0] else 2.0)


def test_report_schema(landing):
    _, _, report, _ = landing
    for k in ["fuel_kg", "final_mass_kg", "duration_s", "perilune", "phases", "touchdown"]:
        assert k in report
    for k in ["lat_deg", "lon_deg", "altitude_m", "speed_mps"]:
        assert math.isfinite(report["perilune"][k])
    for k in ["t_start_s", "t_end_s", "fuel_kg", "end_altitude_m", "end_speed_mps", "end_horizontal_speed_mps",
              "end_vertical_speed_mps"]:
        assert all(math.isfinite(p[k]) for p in report["phases"])
    # the law that flew most of each phase's steps (the flight software's FSW_LAWS names)
    laws = {p["name"]: p["law"] for p in report["phases"]}
    assert laws["main_braking"] == "table" and laws["fast_adjustment"] == "fast_adjustment"
    assert [laws[n] for n in ("coarse_avoidance", "fine_avoidance", "slow_descent")] == ["quintic"] * 3
    assert laws["free_fall"] == "engine_off"
    for k in ["t_s", "vertical_speed_mps", "horizontal_speed_mps", "tilt_deg", "lat_deg", "lon_deg",
              "distance_to_chosen_site_m", "safe", "slope_deg", "roughness_m"]:
        assert k in report["touchdown"]


def test_fast_and_fuel_as_measured(landing):
    name, _, report, _ = landing
    # craters: the range and velocimeter ray casts on its terrain cost ~0.35 ms per step (docs/sensors.md)
    limit_s = 30.0 if name.endswith("craters.toml") else 1.0
    assert report["wall_time_s"] < limit_s, f"the in-process landing must take well under {limit_s:g} s"
    fuel, dur = MEASURED[name]
    assert report["fuel_kg"] == pytest.approx(fuel, abs=FUEL_TOL_KG), f"{name}: fuel moved from the measured {fuel} kg"
    assert report["duration_s"] == pytest.approx(dur, abs=TIME_TOL_S), f"{name}: duration moved from {dur} s"
    with open(ROOT / name, "rb") as f:
        mass0 = tomllib.load(f)["vehicle"]["mass_kg"]
    assert report["final_mass_kg"] == pytest.approx(mass0 - report["fuel_kg"], abs=1e-5)
    if name.endswith("default.toml"):
        # Perilune of the designed trajectory: 15 km, vis-viva speed, on the site meridian.
        assert report["perilune"]["altitude_m"] == pytest.approx(15000.0, abs=1e-3)
        assert report["perilune"]["speed_mps"] == pytest.approx(1692.53, abs=0.01)
        assert report["perilune"]["lon_deg"] == pytest.approx(-19.51, abs=1e-9)
        # No landing can beat the fuel optimum for the same gates, hover time and divert.
        optimum = json.loads((ROOT / "tools" / "optimal" / "optimum.json").read_text())
        assert report["fuel_kg"] >= optimum["landing"]["fuel_kg"]


def test_deterministic(land_bin, tmp_path):
    a = run_land(land_bin, ROOT / SCENARIOS[0], tmp_path / "a")[1]
    b = run_land(land_bin, ROOT / SCENARIOS[0], tmp_path / "b")[1]
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    ta = (tmp_path / "a" / "trajectory.csv").read_text()
    tb = (tmp_path / "b" / "trajectory.csv").read_text()
    assert ta == tb


def test_other_seed_still_lands(land_bin, tmp_path):
    text = (ROOT / SCENARIOS[0]).read_text().replace("seed = 1", "seed = 4242")
    assert "seed = 4242" in text
    sc = tmp_path / "seed.toml"
    sc.write_text(text)
    proc, report = run_land(land_bin, sc, tmp_path / "out")
    assert proc.returncode == 0, proc.stdout
    assert report["all_gates_pass"]


def test_fsw_defaults_match_default_scenario(land_bin):
    proc = land_runner.invoke(["--check-config", ROOT / SCENARIOS[0]], land_bin=land_bin)
    assert proc.returncode == 0, proc.stdout
    assert "0 of" in proc.stdout


@pytest.mark.parametrize("content,needle", [
    ("[vehicle]\nmass_kg = -5\n", "mass_kg"),
    ("[vehicle]\nthrust_min_N = 9000\n", "thrust_min_N"),
    ("[nosuch]\n", "nosuch"),
    ("[sim]\ndt_s = nan\n", "non-finite"),
])
def test_bad_scenario_is_a_clear_error(land_bin, tmp_path, content, needle):
    sc = tmp_path / "bad.toml"
    sc.write_text(content)
    proc, report = run_land(land_bin, sc, tmp_path / "out")
    assert proc.returncode == 1
    assert needle in proc.stderr and "bad.toml" in proc.stderr
    assert report is None


def test_missing_scenario_file(land_bin, tmp_path):
    proc, _ = run_land(land_bin, tmp_path / "nope.toml", tmp_path / "out")
    assert proc.returncode == 1 and "cannot open" in proc.stderr


def test_flight_library_has_no_heap_and_no_writable_data():
    lib = ROOT / "build" / "lib" / "libfsw.a"
    out = subprocess.run(["nm", "-A", str(lib)], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[-2] == "U":
            assert parts[-1] not in {"malloc", "calloc", "realloc", "free", "strdup"}, line
        if len(parts) >= 3:
            assert parts[-2] not in {"b", "B", "d", "D", "G", "g", "S", "s", "C"}, line
