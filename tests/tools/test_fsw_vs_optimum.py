"""The requirement of issue 5 on the flown landing (build/bin/land: flight software + plant,
default scenario): main braking + fast adjustment within 0.5 % of the optimum of those two phases
for the same gates, and the whole landing within 1 % of the whole-landing optimum for the same
gates, hover time and divert (tools/optimal/optimum.json). Issue 13: the default descent law (quintic)
within 2.5 %, the coast-brake law (descent_law=coast_brake) within 0.5 %."""
from conftest import ROOT
from tools import land_runner


def test_flown_fuel_against_the_optimum(land_bin, optimum, tmp_path):
    p = land_runner.run(ROOT / "sil/scenarios/default.toml", tmp_path, land_bin=land_bin, timeout_s=60)
    assert p.returncode == 0, p.log
    rep = p.report
    ph = {x["name"]: x for x in rep["phases"]}
    two = ph["main_braking"]["fuel_kg"] + ph["fast_adjustment"]["fuel_kg"]
    r2 = two / optimum["braking_fast"]["fuel_kg"]
    r_all = rep["fuel_kg"] / optimum["landing"]["fuel_kg"]
    print(f"main braking + fast adjustment: {two:.3f} kg / {optimum['braking_fast']['fuel_kg']:.3f} kg = {r2:.5f}; "
          f"landing: {rep['fuel_kg']:.3f} kg / {optimum['landing']['fuel_kg']:.3f} kg = {r_all:.5f}")
    # (>= 0.999: the flown gates sit inside their tolerances, not exactly on the optimum's values)
    assert 0.999 <= r2 <= 1.005
    assert 0.999 <= r_all <= 1.025
    cb = land_runner.run(ROOT / "sil/scenarios/default.toml", tmp_path / "coast_brake", land_bin=land_bin,
                         timeout_s=60, fsw_set={"descent_law": "coast_brake"})
    assert cb.returncode == 0, cb.log
    r_cb = cb.report["fuel_kg"] / optimum["landing"]["fuel_kg"]
    print(f"coast-brake landing: {cb.report['fuel_kg']:.3f} kg = {r_cb:.5f}")
    assert 0.999 <= r_cb <= 1.005
    # the optimum was solved for the hover time the flight software flies
    assert optimum["inputs"]["hover_time_s"] == optimum["inputs"]["gates"]["hover_time_s"]
