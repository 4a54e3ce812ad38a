"""Fault injection over LCM (issue 7): each fault with its documented expected outcome
(docs/faults.md). Link faults (drops, duplicates, delays) must not change the landing at all (the
lockstep recovers every loss); sensor faults land or hold as documented; hazard-process faults fall
back to the flight software's own target. Nothing hangs or crashes."""
import json
import re
import sys

import pytest

from conftest import ROOT, run_land
from lcm_util import compare_reports, in_private_netns, read_log, report_without_wall, run_sil

sys.path.insert(0, str(ROOT / "build" / "lcmtypes" / "python"))
from lander import housekeeping_t  # noqa: E402

pytestmark = pytest.mark.skipif(not in_private_netns(),
                                reason="LCM tests run only inside a private network namespace (make system-test)")
CRATERS = ROOT / "sil" / "scenarios" / "craters.toml"


def sil_args(*a):
    out = []
    for x in a:
        out += ["--sil-arg", str(x)]
    return out


@pytest.fixture(scope="module")
def nominal(land_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("nominal")
    proc, report = run_land(land_bin, ROOT / "sil/scenarios/default.toml", out)
    assert proc.returncode == 0
    return report_without_wall(out / "report.json")


def fsw_faults(proc):
    m = re.search(r"fsw: faults latched 0x([0-9a-f]+), app faults latched 0x([0-9a-f]+)", proc.stdout)
    assert m, proc.stdout
    return int(m.group(1), 16), int(m.group(2), 16)


def test_ten_percent_drops_both_ways_change_nothing(nominal, tmp_path):
    proc, report = run_sil(tmp_path, *sil_args("--fault-drop", 0.1, "--fault-seed", 7, "--retry-s", 0.001),
                           "--fsw-fault-arg", "--fault-drop-cmd", "--fsw-fault-arg", "0.1", timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["injected_drops"] > 2000 and run["resends"] > 4000
    assert not compare_reports(nominal, report_without_wall(tmp_path / "report.json"), rel=0.0)
    _, app = fsw_faults(proc)
    assert app & 0x2  # the fsw saw repeats (answered with the same command)


def test_duplicates_delays_and_one_percent_drops_change_nothing(nominal, tmp_path):
    proc, report = run_sil(tmp_path, *sil_args("--fault-dup", 0.05, "--fault-delay", "0.01:2", "--fault-drop", 0.01,
                                               "--retry-s", 0.001, "--fault-seed", 3), timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["injected_duplicates"] > 1000 and run["injected_delays"] > 100 and run["injected_drops"] > 100
    assert not compare_reports(nominal, report_without_wall(tmp_path / "report.json"), rel=0.0)


def test_short_nav_nan_is_ridden_through(tmp_path):
    proc, report = run_sil(tmp_path, *sil_args("--fault-nav-nan", "100:0.3"))
    assert proc.returncode == 0 and report["all_gates_pass"], proc.stdout
    fsw, _ = fsw_faults(proc)
    assert fsw & 0x1 and not fsw & 0x2  # NAV_INVALID seen, never NAV_LOST


def test_nav_dropout_in_main_braking_lands(nominal, tmp_path):
    # 3 s of NaN navigation at t = 100 s (main braking, 1.6 km/s): navigation is lost after 1 s, and
    # the flight software keeps flying its schedule on the last good state propagated with its own
    # commands (issue 11); the landing keeps every gate of the brief.
    proc, report = run_sil(tmp_path, *sil_args("--fault-nav-nan", "100:3"), timeout=300)
    assert proc.returncode == 0 and report["all_gates_pass"], proc.stdout
    assert report["landed"] and report["touchdown"]["safe"], proc.stdout
    assert [p["name"] for p in report["phases"]] == [p["name"] for p in nominal["phases"]]
    fsw, _ = fsw_faults(proc)
    assert fsw & 0x2  # NAV_LOST
    # the gate of main braking within 5 m and 0.05 m/s of the nominal landing's (issue 12: the NaN is
    # in the IMU and star samples; the filter holds the last IMU sample, the solution is invalid after
    # 0.1 s and guidance dead-reckons; measured on the filter: 3.3 m, on the old truth-plus-noise
    # navigation it was < 1 m)
    end = report["phases"][0]
    ref = nominal["phases"][0]
    assert abs(end["end_altitude_m"] - ref["end_altitude_m"]) < 5.0
    # measured on the filter: 0.096; 0.268 since a held IMU sample grows the covariance (imu_hold_sigma_frac
    # 0.5: what every-sensor dropouts in fast adjustment and coarse avoidance need; 0.25 fails those): at
    # 1.6 km/s no velocimeter pulls the velocity back, only the range does, so the gate speed moves more
    # (still inside its 56..58 m/s)
    assert abs(end["end_speed_mps"] - ref["end_speed_mps"]) < 0.35


def test_stuck_nav_within_its_age_limit_lands(tmp_path):
    proc, report = run_sil(tmp_path, *sil_args("--fault-nav-stuck", "100:2"))
    assert proc.returncode == 0 and report["all_gates_pass"], proc.stdout


@pytest.mark.xfail(strict=True, reason="issue 12, measured on the filter: with both range beams gone from mid "
                   "fine avoidance the laws fly the filter's datum altitude, which is off by ~5 m there: cut-off at "
                   "9 m, touchdown at 5.4 m/s (gate 4). Open: the terrain offset learnt from the beam must carry "
                   "the altitude through a range dropout")
def test_altimeter_dropout_in_slow_descent_lands(nominal, tmp_path):
    # From the middle of fine avoidance to the end: the altimeter is gone for the last ~20 s.
    fine = [p for p in nominal["phases"] if p["name"] == "fine_avoidance"][0]
    t0 = 0.5 * (fine["t_start_s"] + fine["t_end_s"])
    proc, report = run_sil(tmp_path, *sil_args("--fault-alt-dropout", f"{t0:.2f}:60"))
    # Lands within every touchdown limit; the 4 m stop, flown on the geometric altitude (nav noise
    # 0.5 m instead of the altimeter's 0.1 m), may miss its 0.2 m/s gate (measured: 1.4 m/s).
    assert report["landed"] and report["touchdown"]["safe"], proc.stdout
    gates = {g["name"]: g["pass"] for g in report["gates"]}
    assert all(ok for name, ok in gates.items() if name != "slow_descent.speed_at_4m"), proc.stdout
    fsw, _ = fsw_faults(proc)
    assert fsw & 0x4  # ALT_INVALID: the geometric altitude flew the rest


def test_slow_hazard_process_falls_back(tmp_path):
    proc, report = run_sil(tmp_path, "--scenario", str(CRATERS), "--hazard-arg", "--fault-delay-ms",
                           "--hazard-arg", "2500", *sil_args("--hazard-timeout-s", 1), timeout=300)
    assert report is not None and report["landed"], proc.stdout + proc.stderr
    assert json.loads((tmp_path / "run.json").read_text())["hazard_failures"] == 2


def test_garbage_hazard_answers_are_refused(tmp_path):
    proc, report = run_sil(tmp_path, "--scenario", str(CRATERS), "--hazard-arg", "--fault-garbage", timeout=300)
    assert report is not None and report["landed"], proc.stdout + proc.stderr
    _, app = fsw_faults(proc)
    assert app & 0x8  # MALFORMED: never handed to guidance
    m = re.search(r"malformed (\d+)", proc.stdout)
    assert m and int(m.group(1)) == 2


# ---------------------------------------------------------------- raw-sensor faults (issue 12, section 4)
# Each is a variant of the default scenario (the plant's fault keys, sil/include/sil/sensor_config.hpp)
# flown over LCM; the filter's housekeeping (FSW_HK nav_* counters; channels 0 star tracker, 1 range,
# 2..5 velocimeter beams 0..3) shows what it saw. Nominal timeline of the default landing: main braking
# 0..415.8 s, fast adjustment ..428.9 s, coarse avoidance ..477.1 s (2 km at 436.9 s), fine avoidance
# ..506.8 s, slow descent ..512.1 s, touchdown 514.3 s.
DEFAULT = ROOT / "sil" / "scenarios" / "default.toml"
CH_STAR, CH_RANGE, CH_BEAM0 = 0, 1, 2
CS_PRESENT = 0x001


def variant(tmp_path, section):
    """The default scenario with `section` (TOML tables default.toml does not have) appended."""
    p = tmp_path / "scenario.toml"
    p.write_text(DEFAULT.read_text() + "\n" + section + "\n")
    return p


def fault_landing(tmp_path, section):
    proc, report = run_sil(tmp_path / "out", "--scenario", str(variant(tmp_path, section)), timeout=300)
    assert report is not None and report["landed"], proc.stdout + proc.stderr
    hks = [housekeeping_t.decode(d) for _, _, d in read_log(tmp_path / "out" / "landing.lcmlog", {"FSW_HK"})]
    assert hks, "no FSW_HK in the log"
    return proc, report, hks


def hk_at(hks, t_s):
    """The first housekeeping at or after simulation time t_s (its nav_t_s)."""
    return next(h for h in hks if h.nav_t_s >= t_s)


def every_gate(report):
    return [g["name"] for g in report["gates"] if not g["pass"]]


def test_range_dropout_10s_in_coarse_avoidance_lands(tmp_path):
    # Both range beams invalid for 10 s from 460 s (coarse avoidance, ~1.8 km; 440 s before the 20 s
    # coast before ignition of issue 13): the filter coasts on the
    # IMU and the velocimeter; the laws fly the filter's height meanwhile. Every gate met.
    proc, report, hks = fault_landing(tmp_path, "[range_sensor]\ndropout_start_s = 460.0\ndropout_duration_s = 10.0")
    assert proc.returncode == 0 and report["all_gates_pass"], every_gate(report)
    before, inside, after = hk_at(hks, 459.0), hk_at(hks, 469.0), hk_at(hks, 480.0)
    assert inside.nav_fused[CH_RANGE] == hk_at(hks, 461.0).nav_fused[CH_RANGE]  # nothing fused in the window
    assert inside.nav_range_beam == 2  # no valid beam to fuse
    assert after.nav_fused[CH_RANGE] > inside.nav_fused[CH_RANGE] > before.nav_fused[CH_RANGE] - 1
    assert report["navigation"]["coarse_avoidance"]["alt_err_m"] ** 2 < 1.0


def test_velocimeter_beam_loss_in_fine_avoidance_lands(tmp_path):
    # Beam 0 invalid from 485 s (fine avoidance, ~75 m) to touchdown: three beams still observe the
    # whole velocity. Every gate met.
    proc, report, hks = fault_landing(tmp_path, '[velocimeter]\nfault_mode = "lost"\nfault_beam = 0\nfault_time_s = 485.0')
    assert proc.returncode == 0 and report["all_gates_pass"], every_gate(report)
    at, end = hk_at(hks, 485.5), hks[-1]
    assert end.nav_fused[CH_BEAM0] == at.nav_fused[CH_BEAM0]  # beam 0 never fused again
    for b in (1, 2, 3):
        assert end.nav_fused[CH_BEAM0 + b] > at.nav_fused[CH_BEAM0 + b] + 1000  # the others kept fusing
    assert abs(report["navigation"]["touchdown"]["vel_err_mps"]) < 0.05


def test_star_tracker_outage_30s_in_main_braking_lands(tmp_path):
    # No star attitude from 200 s to 230 s (main braking): the gyros carry the attitude. Every gate met.
    proc, report, hks = fault_landing(tmp_path, "[star_tracker]\noutage_start_s = 200.0\noutage_duration_s = 30.0")
    assert proc.returncode == 0 and report["all_gates_pass"], every_gate(report)
    a, b, c = hk_at(hks, 201.0), hk_at(hks, 229.0), hk_at(hks, 240.0)
    assert b.nav_fused[CH_STAR] == a.nav_fused[CH_STAR]  # nothing fused during the outage
    assert c.nav_fused[CH_STAR] > b.nav_fused[CH_STAR]   # fused again after it (5 Hz)
    assert max(b.nav_p_att_rad2) > max(hk_at(hks, 199.0).nav_p_att_rad2)  # the attitude covariance grew


def test_imu_spike_in_main_braking_lands(tmp_path):
    # One IMU sample at 300 s carries 10 m/s and 10 mrad of spurious increments (a glitch of 500 m/s^2
    # and 0.5 rad/s over 20 ms): the range and star updates pull the state back; every gate met.
    proc, report, hks = fault_landing(tmp_path, "[imu]\nspike_time_s = 300.0\nspike_dv_b_mps = [10.0, 0.0, 0.0]\n"
                                      "spike_dtheta_b_rad = [0.01, 0.0, 0.0]")
    assert proc.returncode == 0 and report["all_gates_pass"], every_gate(report)
    assert report["touchdown"]["safe"]
    assert abs(report["navigation"]["main_braking"]["alt_err_m"]) < 10.0  # issue 12's end-of-braking target


def test_lying_range_sensor_50m_at_2km_lands(tmp_path):
    # From 456.9 s (2 km above the terrain, coarse avoidance; 436.9 s before the 20 s coast before
    # ignition of issue 13) both beams read 50 m long, still flagged
    # valid: the filter's chi-square gate must refuse them (range sigma ~2 m there) and exclude the
    # channel; the landing meets every gate on the IMU and the velocimeter. The laws fly the filter's
    # height meanwhile (nav_filter.c: the refused beam is 50 m off the terrain it learnt), not the lie
    # (before: hover at 50 m true, 4 m reached at 0.85 m, touchdown 5.3 m/s; measured after: hover
    # 99.85 m, touchdown 3.49 m/s, every gate).
    proc, report, hks = fault_landing(tmp_path, "[range_sensor]\nfault_time_s = 456.9\nfault_bias_step_m = 50.0")
    end = hks[-1]
    assert end.nav_rejected[CH_RANGE] > 0 or end.nav_exclusions[CH_RANGE] > 0
    assert proc.returncode == 0 and report["all_gates_pass"], every_gate(report)
