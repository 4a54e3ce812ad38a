"""The flight software's safety reactions over LCM (issue 11, item 3), each against the real processes:
contact cuts the engine in every phase and navigation state; navigation loss is a transition of the
phase table (safe hold in the terminal descent, left again when navigation is good for 1 s; dead
reckoning in main braking and fast adjustment, where the landing must keep every gate). The
unit tests of the same reactions are in tests/unit/test_fsw_phases.c and test_fsw.c; the 3 s
dropout in main braking is tests/sil/test_faults.py::test_nav_dropout_in_main_braking_lands."""
import re

import pytest

from lcm_util import FswDriver, in_private_netns, replay_landing, run_sil, withheld

pytestmark = pytest.mark.skipif(not in_private_netns(),
                                reason="LCM tests run only inside a private network namespace (make system-test)")

PHASES = {"main_braking": 0, "fast_adjustment": 1, "coarse_avoidance": 2, "safe_hold": 7, "touchdown": 6}


def sil_args(*a):
    out = []
    for x in a:
        out += ["--sil-arg", str(x)]
    return out


def fsw_faults(proc):
    m = re.search(r"fsw: faults latched 0x([0-9a-f]+)", proc.stdout)
    assert m, proc.stdout
    return int(m.group(1), 16)


@pytest.fixture(scope="module")
def landing_log(tmp_path_factory):
    """The default LCM landing's log: the raw SIL_SENSORS stream the raw-sensor tests replay."""
    out = tmp_path_factory.mktemp("replayed")
    proc, report = run_sil(out, timeout=300)
    assert proc.returncode == 0 and report["landed"], proc.stdout + proc.stderr
    return out / "landing.lcmlog"


@pytest.fixture
def bare_fsw():
    """A flight app that gets its parameters from the replayed log."""
    d = FswDriver("--site-wait-s", "0.3", "--idle-exit-s", "60")
    try:
        yield d
    finally:
        rc = d.stop()
    assert rc == 0


def contact_withheld(d, last, step0):
    """The leg switches close with every raw measurement withheld for 50 steps: the engine is cut at once."""
    for k in range(50):
        c = d.step(withheld(last, step0 + k, contact=True))
        assert c is not None, f"no command for step {step0 + k}"
        assert c.phase == PHASES["touchdown"], (k, c.phase)
        assert not c.engine_on and c.thrust_N == 0.0, (k, c.engine_on, c.thrust_N)


def test_contact_in_safe_hold_without_nav_cuts_the_engine(bare_fsw, landing_log):
    # The case of the issue: safe hold (navigation lost in coarse avoidance), the engine at the
    # weight (~3900 N); then contact with the navigation still lost. The raw sensors of a real
    # landing up to 460 s (coarse avoidance, ~1.8 km; the run starts 20 s before ignition, issue 13),
    # then nothing for 60 steps.
    last, c = replay_landing(bare_fsw, landing_log, 460.0)
    assert c.phase == PHASES["coarse_avoidance"] and c.engine_on
    for k in range(1, 61):
        c = bare_fsw.step(withheld(last, last.step + k))
        assert c is not None
    assert c.phase == PHASES["safe_hold"] and c.engine_on and c.thrust_N > 1500.0, (c.phase, c.thrust_N)
    contact_withheld(bare_fsw, last, last.step + 61)


def test_contact_in_main_braking_without_nav_cuts_the_engine(bare_fsw, landing_log):
    # 2 s of a real landing's raw sensors after ignition (main braking at full thrust; lit at ~19.9 s
    # after the coast of issue 13), then contact with every measurement withheld.
    last, c = replay_landing(bare_fsw, landing_log, 22.0)
    assert c.phase == PHASES["main_braking"] and c.engine_on
    for k in range(1, 11):  # withheld alone: main braking dead-reckons at full thrust (no cut)
        c = bare_fsw.step(withheld(last, last.step + k))
        assert c is not None and c.phase == PHASES["main_braking"] and c.engine_on and c.thrust_N > 7000.0
    contact_withheld(bare_fsw, last, last.step + 11)


# Passes since the filter's covariance grows while it flies on a held IMU sample (eskf_add_q_held):
# before, the sensors that came back were gated out against an estimate that had drifted.
def test_nav_loss_in_coarse_avoidance_holds_then_resumes_and_lands(tmp_path):
    # 2.5 s without navigation in the middle of coarse avoidance (t = 429 .. 477 s): safe hold after
    # the 1 s timeout, left after 1 s of good navigation, coarse avoidance resumed; the landing is safe.
    proc, report = run_sil(tmp_path, *sil_args("--fault-nav-invalid", "450:2.5"), timeout=300)
    assert report is not None and report["landed"] and report["touchdown"]["safe"], proc.stdout + proc.stderr
    names = [p["name"] for p in report["phases"]]
    assert names == ["main_braking", "fast_adjustment", "coarse_avoidance", "safe_hold", "coarse_avoidance",
                     "fine_avoidance", "slow_descent", "free_fall"], names
    hold = report["phases"][3]
    assert 0.9 < hold["t_start_s"] - 450.0 < 1.2  # entered when the 1 s timeout ran out
    assert 2.9 < hold["t_end_s"] - 450.0 < 3.7    # left 1 s after navigation came back at 452.5 s
    # The monitor judges the hover gates at the first end of coarse avoidance (the safe hold, at
    # 1.1 km); every gate after the resumed phase passes.
    gates = {g["name"]: g["pass"] for g in report["gates"]}
    later = [n for n in gates if not n.startswith(("main_braking", "fast_adjustment", "coarse_avoidance"))]
    assert later and all(gates[n] for n in later), report["gates"]
    assert fsw_faults(proc) & 0x2  # NAV_LOST


def test_nav_dropout_in_fast_adjustment_dead_reckons_and_lands(tmp_path):
    # 3 s without navigation in fast adjustment (t = 416 .. 429 s): no safe hold, the law flies on
    # the dead-reckoned state, and every gate of the brief passes (horizontal speed and thrust tilt
    # at 2.4 km included).
    proc, report = run_sil(tmp_path, *sil_args("--fault-nav-invalid", "418:3"), timeout=300)
    assert proc.returncode == 0 and report["all_gates_pass"], proc.stdout
    assert "safe_hold" not in [p["name"] for p in report["phases"]]
    assert fsw_faults(proc) & 0x3 == 0x3  # NAV_INVALID and NAV_LOST seen
