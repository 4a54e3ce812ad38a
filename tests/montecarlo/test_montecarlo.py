"""Tests of the Monte Carlo runner (tools/montecarlo): the random streams and the dispersion table,
the scenario files, the short campaign's outputs, the reproduction of a run from its seed, the
Dask LocalCluster runner against the process pool, and the runner's errors (crash, hang, bad exit
status, bad report).

`make montecarlo-test` runs the short campaign first and points MC_TEST_DIR at it; run alone,
these tests fly their own small campaign.
"""

from __future__ import annotations

import json
import math
import os
import stat
import subprocess
import sys

import pytest

from tools.land_runner import LAND_BIN, ROOT as ROOT_PATH
from tools.montecarlo import dispersions, runs, scenario_file, summary as mc_summary

ROOT = str(ROOT_PATH)
PY = sys.executable
TOOL = ["-m", "tools.montecarlo"]
LAND = str(LAND_BIN)
N_GATES = 13  # sil/src/monitor.cpp: the brief's gates and the touchdown limits


def _campaign(out_rel: str, *extra: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([PY, *TOOL, "campaign", "--out", out_rel, *extra], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    if check:
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return p


@pytest.fixture(scope="session")
def short_campaign():
    """The short campaign's folder: MC_TEST_DIR (made by make montecarlo-test), else our own."""
    d = os.environ.get("MC_TEST_DIR")
    if d:
        d = os.path.join(ROOT, d)
        assert os.path.exists(os.path.join(d, "summary.json")), f"MC_TEST_DIR={d} has no summary.json"
        summary = json.load(open(os.path.join(d, "summary.json")))
    else:
        rel = "build/montecarlo/pytest-short"
        _campaign(rel, "--n", "12", "--seed", "7", "--base", "mix", "--craters-fraction", "0.2")
        d = os.path.join(ROOT, rel)
        summary = json.load(open(os.path.join(d, "summary.json")))
    records = json.load(open(os.path.join(d, "records.json")))
    return d, summary, records


# ----------------------------------------------------------------------------- random streams


def test_splitmix64_reference_values():
    # Reference outputs of SplitMix64 seeded with 0 (Vigna's splitmix64.c).
    st, a = dispersions.splitmix64(0)
    _, b = dispersions.splitmix64(st)
    assert (a, b) == (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4)


def test_run_seeds_distinct_and_prefix_stable():
    s50 = dispersions.run_seeds(7, 50)
    assert len(set(s50)) == 50
    assert dispersions.run_seeds(7, 10) == s50[:10]
    assert dispersions.run_seeds(8, 10) != s50[:10]
    assert all(1 <= s < 2 ** 32 for s in s50)


def test_base_of_run_interleave():
    bases = [dispersions.base_of_run(i, "mix", 0.2) for i in range(50)]
    assert bases.count("craters") == 10
    assert bases[:5] == ["flat"] * 4 + ["craters"]
    assert all(dispersions.base_of_run(i, "craters", 0.2) == "craters" for i in range(5))
    with pytest.raises(ValueError):
        dispersions.base_of_run(0, "moon", 0.2)
    with pytest.raises(ValueError):
        dispersions.base_of_run(0, "mix", 1.5)


def _base_numbers(base):
    return scenario_file.numbers_of(runs.base_text(ROOT, base))


def test_draw_is_a_function_of_the_seed():
    nums = _base_numbers("craters")
    a = dispersions.draw(123456, "craters", nums)
    b = dispersions.draw(123456, "craters", nums)
    c = dispersions.draw(123457, "craters", nums)
    assert a.overrides == b.overrides and a.values == b.values
    assert a.values["thrust_scale"] != c.values["thrust_scale"]
    # Each dispersion has its own stream: the thrust scale is the first uniform of its stream.
    s = dispersions.Stream(123456, "thrust_scale")
    assert a.values["thrust_scale"] == 1.0 + dispersions.THRUST_SCALE_HALF_WIDTH * (2.0 * s.uniform() - 1.0)
    # Flat runs draw no terrain or camera; their other draws equal the crater run's.
    f = dispersions.draw(123456, "flat", _base_numbers("flat"))
    assert "terrain.seed" not in f.overrides and "camera.seed" not in f.overrides
    assert {k: v for k, v in a.values.items() if k in f.values} == f.values


def test_a_subset_keeps_its_values():
    # DISPERSE=...: a dispersion drawn alone takes the value it has in the full run; the rest stay.
    nums = _base_numbers("craters")
    full = dispersions.draw(424242, "craters", nums)
    part = dispersions.draw(424242, "craters", nums, only=("thrust_scale", "terrain_seed"))
    assert set(part.values) == {"thrust_scale", "terrain_seed"}
    assert set(part.overrides) == {"dispersion.thrust_scale", "terrain.seed", "dispersion.seed"}
    assert all(part.values[k] == full.values[k] for k in part.values)
    assert runs.reproduce_command(5, "flat", ("a", "b")) == "make montecarlo-run RUN_SEED=5 BASE=flat DISPERSE=a,b"
    with pytest.raises(ValueError):
        dispersions.draw(1, "craters", nums, only=("thrust",))


def test_distributions_match_the_table():
    nums = _base_numbers("craters")
    n = 4000
    draws = [dispersions.draw(s, "craters", nums).values for s in dispersions.run_seeds(99, n)]

    def mean_sd(key):
        xs = [d[key] for d in draws]
        m = sum(xs) / n
        return m, math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))

    tol = 4.0 / math.sqrt(n)  # 4-sigma sampling tolerance of a mean, in units of sd
    for key, sigma in (("initial_position_error_m_e", dispersions.INITIAL_POS_SIGMA_M),
                       ("initial_position_error_m_u", dispersions.INITIAL_POS_SIGMA_M),
                       ("initial_velocity_error_mps_n", dispersions.INITIAL_VEL_SIGMA_MPS)):
        m, sd = mean_sd(key)
        assert abs(m) < tol * sigma, key
        assert abs(sd / sigma - 1.0) < 0.05, key
    # issue 13: a vehicle +-50 kg, uniform
    ms = [d["mass_offset_kg"] for d in draws]
    w = dispersions.MASS_HALF_WIDTH_KG
    assert -w <= min(ms) < -0.99 * w and 0.99 * w < max(ms) <= w
    m, sd = mean_sd("mass_offset_kg")
    assert abs(m) < tol * w and abs(sd / (w / math.sqrt(3.0)) - 1.0) < 0.05
    # the raw sensors' and the uplink's generators: a new seed per run, each its own
    for key in ("uplink_seed", "imu_seed", "star_tracker_seed", "range_sensor_seed", "velocimeter_seed"):
        assert len({d[key] for d in draws}) > n - 5, key
    assert not any(d["uplink_seed"] == d["imu_seed"] for d in draws)  # separate streams
    # the old plant navigation solution's draws are gone (the [sensors] keys feed no flight code)
    assert not any(k.startswith(("pos_bias", "vel_bias", "alt_bias", "sensors")) for k in draws[0])
    ts = [d["thrust_scale"] for d in draws]
    assert 0.99 <= min(ts) < 0.9905 and 1.0095 < max(ts) <= 1.01
    m, sd = mean_sd("thrust_scale")
    assert abs(sd - 0.01 / math.sqrt(3.0)) < 0.0003  # uniform on +-1 %
    ev = [d["exhaust_vel_scale"] for d in draws]
    assert 0.995 <= min(ev) and max(ev) <= 1.005
    az = [d["thrust_dir_azimuth_deg"] for d in draws]
    assert 0.0 <= min(az) and max(az) < 360.0
    m, _ = mean_sd("thrust_dir_error_deg")  # Rayleigh mean = sigma sqrt(pi / 2)
    assert abs(m / (dispersions.THRUST_DIR_SIGMA_DEG * math.sqrt(math.pi / 2)) - 1.0) < 0.03
    cs = [d["camera_noise_scale"] for d in draws]
    assert dispersions.CAMERA_NOISE_SCALE[0] <= min(cs) and max(cs) <= dispersions.CAMERA_NOISE_SCALE[1]
    for d in draws[:50]:
        assert d["coarse_noise_m"] == nums["camera.coarse_noise_m"] * d["camera_noise_scale"]
        assert d["fine_noise_m"] == nums["camera.fine_noise_m"] * d["camera_noise_scale"]
    assert len({d["terrain_seed"] for d in draws}) > n - 5


def test_optional_dispersions_only_where_asked():
    """issue 13's perilune offsets: left out unless named in `optional`; their own streams, so the
    other draws are the same with or without them; uniform in their bands."""
    nums = _base_numbers("flat")
    assert set(dispersions.OPTIONAL_NAMES) == {"perilune_along_track", "perilune_cross_track"}
    plain = dispersions.draw(77, "flat", nums)
    assert "orbit.along_track_offset_deg" not in plain.overrides and "orbit.cross_track_offset_m" not in plain.overrides
    full = dispersions.draw(77, "flat", nums, optional=dispersions.OPTIONAL_NAMES)
    assert {k: v for k, v in full.values.items() if k in plain.values} == plain.values
    assert set(full.values) - set(plain.values) == {"along_track_offset_deg", "cross_track_offset_m"}
    draws = [dispersions.draw(s, "flat", nums, optional=dispersions.OPTIONAL_NAMES).values
             for s in dispersions.run_seeds(5, 2000)]
    for key, w in (("along_track_offset_deg", dispersions.ALONG_TRACK_HALF_WIDTH_DEG),
                   ("cross_track_offset_m", dispersions.CROSS_TRACK_HALF_WIDTH_M)):
        xs = [d[key] for d in draws]
        assert -w <= min(xs) < -0.99 * w and 0.99 * w < max(xs) <= w, key
    with pytest.raises(ValueError):
        dispersions.resolve_optional("sometimes", LAND)


def test_the_plant_is_asked_which_optional_keys_it_accepts():
    assert dispersions.plant_accepts(LAND, "orbit.downrange_deg") is True
    assert dispersions.plant_accepts(LAND, "orbit.no_such_key_xyz") is False
    accepted = tuple(d.name for d in dispersions.DISPERSIONS
                     if d.optional and all(dispersions.plant_accepts(LAND, k) for k in d.keys))
    assert dispersions.resolve_optional("auto", LAND) == accepted
    assert dispersions.resolve_optional("off", LAND) == ()
    if accepted == dispersions.OPTIONAL_NAMES:
        assert dispersions.resolve_optional("on", LAND) == accepted
    else:  # today's plant: the keys are not there yet, and "on" says so
        with pytest.raises(ValueError, match="does not accept"):
            dispersions.resolve_optional("on", LAND)
    assert runs.reproduce_command(5, "flat", None, "off") == "make montecarlo-run RUN_SEED=5 BASE=flat PERILUNE=off"


def test_every_dispersion_is_documented():
    doc = open(os.path.join(ROOT, "docs", "montecarlo.md"), encoding="utf-8").read()
    for d in dispersions.DISPERSIONS:
        assert f"`{d.name}`" in doc, f"docs/montecarlo.md does not document the dispersion {d.name}"
        for key in d.keys:
            assert f"`{key}`" in doc, f"docs/montecarlo.md does not name the scenario key {key}"


# ----------------------------------------------------------------------------- scenario files


def test_scenario_file_overrides_in_place_and_appended():
    text = runs.base_text(ROOT, "flat")
    ov = {"name": "x", "sensors.seed": 42, "sensors.pos_bias_m": -1.25e-3, "dispersion.thrust_scale": 1.0 / 3.0,
          "dispersion.initial_position_error_m": [1.0, -2.5, 0.1], "camera.fine_noise_m": 0.03}
    out = scenario_file.apply_overrides(text, ov, ["hello"])
    keys = scenario_file.parse_keys(out)
    assert out.startswith("# hello\n")
    assert keys["name"][1] == '"x"'
    assert keys["sensors.seed"][1] == "42"
    assert float(keys["sensors.pos_bias_m"][1]) == -1.25e-3
    assert float(keys["dispersion.thrust_scale"][1]) == 1.0 / 3.0  # repr: the same double
    assert keys["dispersion.initial_position_error_m"][1] == "[1.0, -2.5, 0.1]"
    assert float(keys["camera.fine_noise_m"][1]) == 0.03
    # Nothing else changed, and every key and section appears once.
    base = scenario_file.parse_keys(text)
    for k, (_, v) in base.items():
        if k not in ov:
            assert keys[k][1] == v, k
    sections = [ln.strip() for ln in out.splitlines() if ln.strip().startswith("[")]
    assert len(sections) == len(set(sections))
    with pytest.raises(ValueError):
        scenario_file.format_value(-1)
    with pytest.raises(ValueError):
        scenario_file.format_value(float("nan"))


def test_generated_scenario_is_accepted_and_flown(tmp_path):
    # The plant's loader is strict (duplicate keys, ranges): land must accept the file and fly it.
    seed = dispersions.run_seeds(3, 1)[0]
    spec = runs.RunSpec(0, seed, "flat", ROOT, str(tmp_path / "run"), LAND)
    rec = runs.run_one(spec)
    assert rec["error"] is None, rec["error"]
    assert rec["landed"] is True and len(rec["gates"]) == N_GATES
    scen = scenario_file.parse_keys(open(tmp_path / "run" / "scenario.toml").read())
    assert float(scen["dispersion.thrust_scale"][1]) == rec["values"]["thrust_scale"]
    assert "run seed %d" % seed in open(tmp_path / "run" / "scenario.toml").read()


# ----------------------------------------------------------------------------- the short campaign


# The success floor of the short campaign (50 runs of make montecarlo-test, or the 12 of a lone pytest
# run, seed 7): the rate it reached when the floor was set (50/50 = 100 %, every criterion, commit
# 6671d7b), which is also the target of docs/montecarlo.md. A guidance change that loses one of these
# landings fails here; the campaign itself (make montecarlo) still reports rather than fails.
SUCCESS_FLOOR = 1.0


def test_short_campaign_meets_the_success_floor(short_campaign):
    _, s, records = short_campaign
    sc = s["success"]
    assert sc["n"] == len(records) >= 12
    failed = [f"seed {f['run_seed']} ({f['base']}): {f['cause']}; {f['reproduce']}" for f in s["failures"]]
    assert sc["rate"] >= SUCCESS_FLOOR, f"success {sc['pass']}/{sc['n']} below the floor {SUCCESS_FLOOR:.0%}:\n" + \
        "\n".join(failed)


def test_short_campaign_outputs(short_campaign):
    d, s, records = short_campaign
    n = s["params"]["n"]
    assert s["runs"] == n == len(records)
    assert s["runner_errors"] == 0, s["errors"]
    assert [r["index"] for r in records] == list(range(n))
    assert set(s["runs_by_base"]) == {"flat", "craters"}
    crit = s["criteria"]
    gates = [k for k in crit if "." in k and k != "touchdown.safe"]
    assert len(gates) == N_GATES
    for k in ("landed", "all_gates", "touchdown.safe", "fuel_within_tank", "success"):
        assert k in crit
        assert crit[k]["all"]["n"] == n
    # The rates are the records' own: recount success.
    ok = sum(1 for r in records if mc_summary.criteria_of(r, s["params"]["tank_kg"])["success"])
    assert crit["success"]["all"]["pass"] == ok
    assert len(s["failures"]) == n - ok
    for f in s["failures"]:
        assert f["cause"] and f["reproduce"].startswith("make montecarlo-run RUN_SEED=")
    for k, rows in s["worst"].items():
        for w in rows:
            assert w["reproduce"] == runs.reproduce_command(w["run_seed"], w["base"]), k
    assert s["nominal"]["flat"]["error"] is None and s["nominal"]["craters"]["error"] is None
    fu = s["fuel"]["used"]
    assert fu["n"] == sum(1 for r in records if r["landed"]) and 1100 < fu["mean"] < 1400
    for name in s["params"]["plots"]:
        with open(os.path.join(d, name), "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name
    assert {"fuel.png", "gates.png", "touchdown.png", "landing_points.png", "site_safety.png",
            "scatter_margin.png", "scatter_fuel.png"} <= set(s["params"]["plots"])
    md = open(os.path.join(d, "summary.md"), encoding="utf-8").read()
    assert "## Success rate by criterion" in md and "## Worst cases" in md
    # Crater runs really scored hazard maps (coarse and fine) on different worlds.
    craters = [r for r in records if r["base"] == "craters"]
    assert craters and all(len(r["hazard_maps"]) == 2 for r in craters)
    assert len({r["values"]["terrain_seed"] for r in craters}) == len(craters)
    # Each run has its own uplink error (uplink.seed): the navigation's error at ignition differs.
    ign = [r["navigation"]["ignition"]["pos_err_m"] for r in records]
    assert len(set(ign)) == n, "every run starts from the same uplinked error"
    print(f"\nshort campaign: success {crit['success']['all']['pass']}/{n}")


def test_short_campaign_reports_distances_to_the_target(short_campaign):
    """summary.json's target section: aim-point and touchdown distance to the target and the fuel (mean,
    p99, max), recomputed here from every run's report (records.json), and the same numbers in
    summary.md."""
    d, s, records = short_campaign
    tg = s["target"]
    landed = [r for r in records if not r.get("error") and r["landed"]]
    cases = {"aim_point_distance_to_target_m": [r["aim_point"]["distance_to_target_m"] for r in records
                                                if not r.get("error") and r.get("aim_point")],
             "touchdown_distance_to_target_m": [r["touchdown"]["distance_to_target_m"] for r in landed],
             "fuel_kg": [r["fuel_kg"] for r in landed]}
    md = open(os.path.join(d, "summary.md"), encoding="utf-8").read()
    assert "## Where it landed" in md
    for k, xs in cases.items():
        st = tg[k]
        assert st["n"] == len(xs) > 0, k
        assert k.startswith("aim") or len(xs) == len(landed), k
        assert st["mean"] == pytest.approx(sum(xs) / len(xs), rel=1e-12), k
        assert st["max"] == max(xs) and st["p99"] <= st["max"], k
        assert all(x >= 0.0 for x in xs), k
        assert f"| {st['n']} | {st['mean']:.2f} | {st['p99']:.2f} | {st['max']:.2f} |" in md, k
    # every run's target is its scenario's site, and the old key is gone
    for r in records:
        if not r.get("error"):
            assert {k for k in r["touchdown"] if "distance" in k} == {
                "distance_to_target_m", "distance_to_chosen_site_m", "horizontal_distance_to_chosen_site_m"}
            assert r["target"]["lat_deg"] is not None
    print(f"\nshort campaign: aim point to target mean {tg['aim_point_distance_to_target_m']['mean']:.1f} m, "
          f"max {tg['aim_point_distance_to_target_m']['max']:.1f} m; touchdown mean "
          f"{tg['touchdown_distance_to_target_m']['mean']:.1f} m, max {tg['touchdown_distance_to_target_m']['max']:.1f} m")


def test_reproduce_a_run_from_its_seed(short_campaign, tmp_path):
    _, s, records = short_campaign
    rec = next(r for r in records if r["base"] == "craters")
    out = tmp_path / "repro"
    p = subprocess.run([PY, *TOOL, "run", "--run-seed", str(rec["run_seed"]), "--base", "craters", "--out", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode in (0, 2, 3), p.stdout[-2000:] + p.stderr[-2000:]
    rep = json.load(open(out / "report.json"))
    assert rep["fuel_kg"] == rec["fuel_kg"]
    assert {g["name"]: g["value"] for g in rep["gates"]} == {k: g["value"] for k, g in rec["gates"].items()}
    assert rep["touchdown"] == rec["touchdown"]
    # The scenario file is byte for byte the campaign's.
    camp = open(os.path.join(ROOT, rec["run_dir"], "scenario.toml")).read()
    assert open(out / "scenario.toml").read() == camp


def test_dask_local_cluster_gives_the_pool_results(short_campaign):
    pytest.importorskip("dask.distributed")
    _, s, records = short_campaign
    p = s["params"]
    n = 5  # the first five runs of the short campaign: four flat, one on craters
    rel = "build/montecarlo/test-dask"
    _campaign(rel, "--n", str(n), "--seed", str(p["seed"]), "--base", p["base"], "--craters-fraction",
              str(p["craters_fraction"]), "--runner", "dask", "--jobs", "2")
    dk = json.load(open(os.path.join(ROOT, rel, "records.json")))
    summary = json.load(open(os.path.join(ROOT, rel, "summary.json")))
    assert summary["params"]["runner"] == "dask" and summary["runner_errors"] == 0
    assert [r["base"] for r in dk].count("craters") == 1
    for a, b in zip(dk, records[:n]):
        assert (a["run_seed"], a["base"]) == (b["run_seed"], b["base"])
        assert a["fuel_kg"] == b["fuel_kg"] and a["gates"] == b["gates"] and a["touchdown"] == b["touchdown"]


# ----------------------------------------------------------------------------- runner errors


def _fake_land(tmp_path, name, body):
    path = tmp_path / name
    path.write_text("#!/bin/sh\n" + body + "\n")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(path)


GOOD_REPORT = {"landed": True, "all_gates_pass": True, "end_reason": "touchdown", "fuel_kg": 1.0,
               "final_mass_kg": 1.0, "duration_s": 1.0, "wall_time_s": 0.0, "phases": [], "touchdown": {},
               "gates": [{"name": "g", "value": 1.0, "lo": 0, "hi": 2, "unit": "m", "pass": True}]}


@pytest.mark.parametrize("case, body, timeout, expect", [
    ("crash", "kill -SEGV $$", 10, "signal 11"),
    ("hang", "exec sleep 60", 1, "did not end"),
    ("bad-usage", "echo 'land: bad scenario' >&2; exit 1", 10, "land exit 1: land: bad scenario"),
    ("no-report", "exit 0", 10, "report.json unreadable"),
    ("partial-report", 'echo \'{"landed": true}\' > "$4/report.json"; exit 0', 10, "lacks"),
    ("disagrees", "echo '%s' > \"$4/report.json\"; exit 2" % json.dumps(GOOD_REPORT), 10, "disagrees"),
    ("consistent", "echo '%s' > \"$4/report.json\"; exit 0" % json.dumps(GOOD_REPORT), 10, None),
])
def test_runner_errors_are_caught(tmp_path, case, body, timeout, expect):
    land = _fake_land(tmp_path, f"land-{case}", body)
    spec = runs.RunSpec(0, 5, "flat", ROOT, str(tmp_path / "run"), land, timeout_s=timeout)
    rec = runs.run_one(spec)
    if expect is None:
        assert rec["error"] is None and rec["landed"] is True
    else:
        assert rec["error"] and expect in rec["error"], rec["error"]


def test_campaign_fails_on_a_crashing_landing(tmp_path):
    land = _fake_land(tmp_path, "land-crash", "kill -SEGV $$")
    p = _campaign("build/montecarlo/test-crash", "--n", "3", "--base", "flat", "--land", land, "--jobs", "2",
                  check=False)
    assert p.returncode == 1, p.stdout[-2000:]
    assert "RUNNER ERROR" in p.stdout and "signal 11" in p.stdout
    assert "runner error(s)" in p.stdout


def test_campaign_refuses_an_output_outside_build():
    p = subprocess.run([PY, *TOOL, "campaign", "--n", "1", "--out", "docs"], cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert p.returncode != 0 and "must lie under build/" in p.stderr
