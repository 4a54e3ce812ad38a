"""Tests of the navigation accuracy campaign (tools/montecarlo/navigation.py, `make nav-campaign`):
its schema and numbers recomputed from the runs' report.json navigation sections, the analysis on
made-up records (pass and fail of each target), and issue 12's targets as measured on the short
campaign (`make montecarlo-test`: 10 flat runs, seed 7; NAV_TEST_DIR points at it; run alone, these
tests fly their own 4 runs).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest

from tools.land_runner import ROOT as ROOT_PATH
from tools.montecarlo import navigation

ROOT = str(ROOT_PATH)
PY = sys.executable


@pytest.fixture(scope="module")
def nav_campaign():
    d = os.environ.get("NAV_TEST_DIR")
    if d:
        d = os.path.join(ROOT, d)
    else:
        rel = "build/nav_campaign/pytest-short"
        p = subprocess.run([PY, "-m", "tools.montecarlo.navigation", "--n", "4", "--seed", "7", "--jobs", "2",
                            "--out", rel], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        d = os.path.join(ROOT, rel)
    s = json.load(open(os.path.join(d, "summary.json")))
    records = json.load(open(os.path.join(d, "records.json")))
    return d, s, records


def _finite_numbers(o, path="summary"):
    if isinstance(o, dict):
        for k, v in o.items():
            _finite_numbers(v, f"{path}.{k}")
    elif isinstance(o, list):
        for i, v in enumerate(o):
            _finite_numbers(v, f"{path}[{i}]")
    elif isinstance(o, float):
        assert math.isfinite(o), path
    else:
        assert o is None or isinstance(o, (int, str, bool)), path


def test_schema_and_finite_numbers(nav_campaign):
    d, s, records = nav_campaign
    n = s["params"]["n"]
    assert s["runs"] == n == len(records) == s["runs_with_navigation"]
    assert s["runner_errors"] == 0 and s["missing_navigation"] == []
    stats_of_runs = [s["errors_abs"][p][q] for p in navigation.POINTS for q in navigation.QUANTITIES]
    for st in stats_of_runs:
        assert st["n"] == n and 0.0 <= st["p50"] <= st["p99.7"] <= st["max"]
    assert {t["name"] for t in s["targets"]} == {
        "cutoff_alt_err_m", "cutoff_vel_err_mps", "main_braking_alt_err_m", "main_braking_vel_err_mps",
        "nees_in_band", "outside_3sigma_fraction"}
    for t in s["targets"]:
        assert isinstance(t["pass"], bool) and math.isfinite(t["value"]) and math.isfinite(t["limit"]), t["name"]
    assert s["all_targets_pass"] == all(t["pass"] for t in s["targets"])
    _finite_numbers({k: v for k, v in s.items() if k != "params"})
    md = open(os.path.join(d, "summary.md"), encoding="utf-8").read()
    assert md.startswith("# Navigation accuracy campaign") and s["params"]["command"] in md
    assert md.count("| pass |") + md.count("| FAIL |") == len(s["targets"])
    # a table row has as many cells as its header (no stray '|' in a cell)
    rows = [ln for ln in md.splitlines() if ln.startswith("|")]
    assert len({ln.count("|") for ln in rows[:2 + len(s["targets"])]}) == 1


def test_figures_are_the_reports_own(nav_campaign):
    """Recompute the cut-off, end-of-braking, NEES and outside-3-sigma figures from each run's
    report.json (not the records: the files land wrote)."""
    d, s, records = nav_campaign
    reps = [json.load(open(os.path.join(ROOT, r["run_dir"], "report.json")))["navigation"] for r in records]
    for t in s["targets"]:
        if t["op"] != "<=":
            continue
        xs = sorted(abs(rep[t["point"]][t["quantity"]]) for rep in reps)
        assert t["max"] == xs[-1], t["name"]
        k = (len(xs) - 1) * navigation.THREE_SIGMA_P / 100.0
        lo = int(k)
        hi = min(lo + 1, len(xs) - 1)
        assert t["value"] == pytest.approx(xs[lo] + (xs[hi] - xs[lo]) * (k - lo), rel=1e-12), t["name"]
    nees = [rep["nees_mean"] for rep in reps]
    t = next(t for t in s["targets"] if t["name"] == "nees_in_band")
    assert t["value"] == pytest.approx(sum(nees) / len(nees), rel=1e-12)
    dof = reps[0]["nees_dof"]
    from scipy.stats import chi2
    m = len(nees)
    assert t["lo"] == pytest.approx(chi2.ppf(0.025, m * dof) / m) and t["limit"] == pytest.approx(chi2.ppf(0.975, m * dof) / m)
    t = next(t for t in s["targets"] if t["name"] == "outside_3sigma_fraction")
    pooled = sum(rep["outside_3sigma_fraction"] * rep["steps"] for rep in reps) / sum(rep["steps"] for rep in reps)
    assert t["value"] == pytest.approx(pooled, rel=1e-12)


def _record(alt_cut=0.1, vel_cut=0.01, alt_mb=2.0, vel_mb=0.1, nees=6.0, outside=0.001, seed=1):
    point = {"t_s": 0.0, "pos_err_m": 50.0, "horizontal_pos_err_m": 40.0, "alt_err_m": 1.0, "vel_err_mps": 0.02,
             "vertical_vel_err_mps": 0.01, "pos_3sigma_m": 150.0, "vel_3sigma_mps": 0.1}
    nav = {p: dict(point) for p in navigation.POINTS}
    nav["slow_descent"].update(alt_err_m=-alt_cut, vel_err_mps=vel_cut)
    nav["main_braking"].update(alt_err_m=alt_mb, vel_err_mps=vel_mb)
    nav.update(nees_mean=nees, nees_dof=6, outside_3sigma_fraction=outside, steps=1000)
    return {"index": seed, "run_seed": seed, "base": "flat", "error": None, "landed": True, "all_gates_pass": True,
            "navigation": nav}


@pytest.mark.parametrize("change, failing", [
    ({}, set()),
    ({"alt_cut": 0.31}, {"cutoff_alt_err_m"}),
    ({"vel_cut": 0.051}, {"cutoff_vel_err_mps"}),
    ({"alt_mb": -10.5}, {"main_braking_alt_err_m"}),
    ({"vel_mb": 0.35}, {"main_braking_vel_err_mps"}),
    ({"nees": 22.0}, {"nees_in_band"}),
    ({"nees": 1.0}, {"nees_in_band"}),
    ({"outside": 0.05}, {"outside_3sigma_fraction"}),
])
def test_each_target_fails_on_its_own(change, failing):
    # 200 runs of which one is bad in the given way: the 3-sigma (p99.7) figures take the worst two,
    # so make the bad value the last two runs' for the error targets, every run's for the others.
    recs = [_record(seed=i) for i in range(198)]
    bad = {"alt_cut", "vel_cut", "alt_mb", "vel_mb"} & set(change)
    recs += [_record(seed=198 + i, **change) for i in range(2)]
    if not bad:
        recs = [_record(seed=i, **change) for i in range(200)]
    s = navigation.analyse(recs)
    assert {t["name"] for t in s["targets"] if not t["pass"]} == failing
    assert s["errors_abs"]["slow_descent"]["alt_err_m"]["max"] == pytest.approx(max(0.1, change.get("alt_cut", 0.1)))


def test_runner_errors_and_missing_sections_are_counted():
    recs = [_record(seed=1), {"index": 2, "run_seed": 2, "base": "flat", "error": "land exit 1"},
            {**_record(seed=3), "navigation": None}]
    s = navigation.analyse(recs)
    assert s["runner_errors"] == 1 and s["missing_navigation"] == [3] and s["runs_with_navigation"] == 1


# ----------------------------------------------------------------------------- issue 12's targets, measured

# Measured on the short campaign (10 flat runs, seed 7, commit a6bff2a + the per-run uplink and
# sensor seeds): cut-off altitude 0.19 m, velocity 0.017 m/s; end of braking 3.99 m, 0.139 m/s; NEES
# 4.88 in [4.05, 8.33]; 5.4 % of the steps outside 3-sigma (the filter's overconfidence when the
# velocimeter arrives, docs/navigation.md "Open"). A filter change that meets the last target turns
# its strict xfail into a failure here: then drop the mark.
# issue 12 (nav branch: the plant's IMU numbers, the accelerometer z scale-factor state, 25 Hz fusion): NEES
# 4.46 in its band on these 4 runs (it was 2.8, a strict xfail); the share outside 3-sigma is 1.38 %, all of
# it in run 1750853773 (5.5 % of its steps), whose uplink velocity error is a 3.4-sigma draw of the
# plant's own 0.03 m/s (vertical 0.101 m/s at ignition) and stays outside until the range corrects it;
# on the 200-run campaign (make nav-campaign) the pooled share is 0.13 %.
KNOWN_FAILING = {"outside_3sigma_fraction": "issue 12: 4 runs only; one starts from a 3.4-sigma uplink velocity draw "
                                            "(1.38 % pooled; 0.13 % over the 200-run campaign)"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=KNOWN_FAILING[n]))
                                  if n in KNOWN_FAILING else n
                                  for n in ("cutoff_alt_err_m", "cutoff_vel_err_mps", "main_braking_alt_err_m",
                                            "main_braking_vel_err_mps", "nees_in_band", "outside_3sigma_fraction")])
def test_issue12_target_on_the_short_campaign(nav_campaign, name):
    _, s, _ = nav_campaign
    t = next(t for t in s["targets"] if t["name"] == name)
    assert t["pass"], f"{name}: {t['value']:.4g} against {t.get('lo', '')} {t['op']} {t['limit']:g}"


def test_docs_block_is_rendered_from_the_record(tmp_path):
    """docs/navigation.md's [navigation-campaign] block is the campaign's own table, rendered from
    docs/data/nav_campaign.json: a hand-edited number fails make docs-check, make docs puts it back."""
    import re
    import shutil

    (tmp_path / "docs").mkdir()
    shutil.copy(os.path.join(ROOT, "README.md"), tmp_path / "README.md")
    for f in ("results.md", "montecarlo.md", "navigation.md"):
        shutil.copy(os.path.join(ROOT, "docs", f), tmp_path / "docs" / f)
    shutil.copytree(os.path.join(ROOT, "docs", "data"), tmp_path / "docs" / "data")
    rec = json.load(open(tmp_path / "docs" / "data" / "nav_campaign.json"))
    doc = tmp_path / "docs" / "navigation.md"
    text = doc.read_text()
    assert navigation.markdown_table(rec) in text
    t = next(t for t in rec["targets"] if t["name"] == "cutoff_alt_err_m")
    old = f"| {t['value']:.3f} | {t['max']:.3f} | <= 0.3 |"
    assert old in text
    doc.write_text(text.replace(old, f"| {t['value'] - 0.1:.3f} | {t['max']:.3f} | <= 0.3 |"))

    def gendocs(mode):
        return subprocess.run([PY, "-m", "tools.docs.gendocs", mode, "--root", ROOT, "--docs-root", str(tmp_path),
                               "--only", "docs/navigation.md"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    p = gendocs("check")
    assert p.returncode == 1 and "docs/navigation.md [navigation-campaign]" in p.stdout + p.stderr, p.stdout + p.stderr
    assert gendocs("render").returncode == 0
    assert doc.read_text() == text
    assert re.search(r"`make nav-campaign N=\d+ SEED=\d+ BASE=\w+`", text)
