"""Main braking steers to the target (issue 13, section 1): the default scenario with its perilune
displaced (orbit.along_track_offset_deg, orbit.cross_track_offset_m), the vehicle's mass, thrust and
exhaust velocity changed, each flown in-process (tools/land_runner.py) without editing anything else.
Every gate is met in every case; the aim point (the ground below the truth at the end of fast
adjustment, the coarse image centre) is within 20 m of the target in the guidance's own frame, so within
20 m + the navigation's horizontal error there in truth. The downrange cases (DOWNRANGE: several km at
the start, beyond the hump's ~2 km at full thrust) reach it through the ignition time the predictor
chooses during the coast before ignition (orbit.coast_s, docs/architecture.md "Targeting")."""
import pathlib
import re

import pytest

from conftest import ROOT, run_land

BASE = ROOT / "sil/scenarios/default.toml"
AIM_TOL_M = 20.0

# case: {key: value} written into default.toml
REACHED = {
    "nominal": {},
    "cross_track_+2km": {"cross_track_offset_m": 2000.0},
    "cross_track_-2km": {"cross_track_offset_m": -2000.0},
    "exhaust_vel_+0.5%": {"exhaust_vel_mps": 2940.0 * 1.005},
    "exhaust_vel_-0.5%": {"exhaust_vel_mps": 2940.0 * 0.995},
}
# Downrange errors of 1.5..8 km at the start: before the ignition solve (the engine lit at perilune)
# the aim point was 0.7..7 km from the target; measured with it: 11..15 m, the engine lit 14.9 s
# (mass +50 kg) .. 24.9 s (mass -50 kg) after the start, nominal 19.9 s.
DOWNRANGE = {
    "along_track_+0.1deg": {"along_track_offset_deg": 0.1},
    "along_track_-0.1deg": {"along_track_offset_deg": -0.1},
    "mass_+50kg": {"mass_kg": 2450.0},
    "mass_-50kg": {"mass_kg": 2350.0},
    "thrust_+1%": {"thrust_max_N": 7575.0, "thrust_min_N": 1515.0},
    "thrust_-1%": {"thrust_max_N": 7425.0, "thrust_min_N": 1485.0},
}
REACHED.update(DOWNRANGE)


def variant(path: pathlib.Path, subs: dict) -> pathlib.Path:
    text = BASE.read_text()
    for key, value in subs.items():
        text, n = re.subn(rf"(?m)^{re.escape(key)}\s*=\s*[-0-9.e]+", f"{key} = {value!r}", text)
        if n == 0:  # the orbit offsets are not written out in default.toml (default 0)
            assert key.endswith("_offset_deg") or key.endswith("_offset_m"), key
            text = text.replace("[orbit]\n", f"[orbit]\n{key} = {value!r}\n", 1)
    path.write_text(text)
    return path


def fly(land_bin, tmp_path, subs):
    sc = variant(tmp_path / "scenario.toml", subs)
    proc, report = run_land(land_bin, sc, tmp_path / "out")
    assert report is not None, proc.stderr
    return proc, report


def check_gates(proc, report):
    missed = [g["name"] for g in report["gates"] if not g["pass"]]
    assert proc.returncode == 0 and report["all_gates_pass"] and not missed, missed


def aim_within(report):
    aim = report["aim_point"]["distance_to_target_m"]
    nav = report["navigation"]["fast_adjustment"]["horizontal_pos_err_m"]
    return aim, nav, aim <= AIM_TOL_M + nav


@pytest.mark.parametrize("case", list(REACHED))
def test_flies_to_the_target(land_bin, tmp_path, case):
    proc, report = fly(land_bin, tmp_path, REACHED[case])
    check_gates(proc, report)
    aim, nav, ok = aim_within(report)
    assert ok, f"{case}: aim point {aim:.1f} m from the target (navigation error {nav:.1f} m)"


def test_the_engine_is_lit_when_the_descent_ends_over_the_target(land_bin, tmp_path):
    """A heavier vehicle brakes over a longer range: the predictor lights its engine earlier."""
    times = {}
    for case, subs in (("nominal", {}), ("heavy", {"mass_kg": 2450.0}), ("light", {"mass_kg": 2350.0})):
        (tmp_path / case).mkdir()
        _, report = fly(land_bin, tmp_path / case, subs)
        times[case] = report["ignition"]["t_s"]
    assert 17.0 < times["nominal"] < 23.0  # orbit.coast_s = 20 s: lit near the perilune
    assert times["heavy"] < times["nominal"] - 3.0
    assert times["light"] > times["nominal"] + 3.0


def test_orbit_offsets_move_the_perilune(land_bin, tmp_path):
    _, nominal = fly(land_bin, tmp_path / "a", {}) if (tmp_path / "a").mkdir() is None else (None, None)
    (tmp_path / "b").mkdir()
    _, moved = fly(land_bin, tmp_path / "b", {"along_track_offset_deg": 0.1, "cross_track_offset_m": 2000.0})
    assert moved["perilune"]["lat_deg"] == pytest.approx(nominal["perilune"]["lat_deg"] + 0.1, abs=2e-3)
    assert moved["perilune"]["lon_deg"] != pytest.approx(nominal["perilune"]["lon_deg"], abs=1e-3)
    assert moved["perilune"]["altitude_m"] == pytest.approx(nominal["perilune"]["altitude_m"], abs=1e-3)
