"""Where the landing came down, reported honestly (issue 13, section 2): report.json's target is the
scenario's site; the touchdown's distance to it is the great circle on the site's datum sphere, recomputed
here from the reported latitude and longitude (haversine); the aim point is the ground below the truth
at the end of fast adjustment, checked against the plant's own step record (land --steps-csv; MCI, taken
to the rotating Moon's fixed frame here); the
distance to the hazard-chosen site carries its new name, the old one is gone; and the printed summary
says both distances."""
import csv
import math
import pathlib
import re
import tomllib

import pytest

from conftest import ROOT, run_land
from tools import fswdefs

SCENARIOS = ["sil/scenarios/default.toml", "sil/scenarios/craters.toml", "sil/scenarios/west_light.toml"]
REL = 1e-6  # relative agreement of a recomputed distance


def haversine_m(lat1_deg, lon1_deg, lat2_deg, lon2_deg, radius_m):
    p1, p2 = math.radians(lat1_deg), math.radians(lat2_deg)
    dp, dl = p2 - p1, math.radians(lon2_deg - lon1_deg)
    h = math.sin(dp / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2.0 * radius_m * math.asin(math.sqrt(h))


def latlon_deg(x, y, z):
    return math.degrees(math.atan2(z, math.hypot(x, y))), math.degrees(math.atan2(y, x))


# The Moon rotates (issue 12 section 3): the default of [moon] rotation_rate_radps (sil/scenario.hpp).
DEFAULT_ROTATION_RADPS = 2.6617e-6


def moon_fixed_latlon_deg(sc, t_s, x, y, z):
    """Lat/lon on the rotating body of the MCI point (x, y, z) at t_s: MCMF = Rz(-omega t) MCI, so the
    longitude is the inertial one less omega t."""
    w = sc.get("moon", {}).get("rotation_rate_radps", DEFAULT_ROTATION_RADPS)
    lat, lon = latlon_deg(x, y, z)
    lon = (lon - math.degrees(w * t_s) + 180.0) % 360.0 - 180.0
    return lat, lon


@pytest.fixture(scope="module", params=SCENARIOS)
def landing(request, land_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp(pathlib.Path(request.param).stem)
    proc, report = run_land(land_bin, ROOT / request.param, out, "--steps-csv", out / "steps.csv")
    # These tests judge the report, not the gates: exit 2 (landed, a gate missed: craters on the filter's
    # navigation since issue 12, see docs/navigation.md) is a landing to report on too.
    assert proc.returncode in (0, 2) and report["landed"], \
        f"{request.param}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    with open(ROOT / request.param, "rb") as f:
        sc = tomllib.load(f)
    return {"scenario": sc, "proc": proc, "report": report, "dir": out}


def _datum_radius(sc):
    return sc["moon"]["radius_m"] + sc["site"]["elevation_m"]


def test_target_is_the_scenario_site(landing):
    sc, rep = landing["scenario"], landing["report"]
    assert rep["target"]["lat_deg"] == sc["site"]["lat_deg"]
    assert rep["target"]["lon_deg"] == sc["site"]["lon_deg"]
    assert rep["target"]["datum_radius_m"] == pytest.approx(_datum_radius(sc), abs=1e-6)


def test_touchdown_distance_to_target_recomputed(landing):
    sc, td = landing["scenario"], landing["report"]["touchdown"]
    d = haversine_m(td["lat_deg"], td["lon_deg"], sc["site"]["lat_deg"], sc["site"]["lon_deg"], _datum_radius(sc))
    assert td["distance_to_target_m"] == pytest.approx(d, rel=REL), (td, d)


def _rows_at_phase_change(path, phase_from, phase_to):
    """The steps.csv row of the first step in phase_to after phase_from (its truth 'before' is the state
    at the end of phase_from, the state the monitor closes the phase with)."""
    prev = None
    with open(path) as f:
        for row in csv.DictReader(f):
            p = int(row["phase"])
            if prev == phase_from and p == phase_to:
                return row
            prev = p
    return None


def test_aim_point_is_below_the_truth_at_the_end_of_fast_adjustment(landing):
    sc, rep = landing["scenario"], landing["report"]
    num = {name: n for n, name in fswdefs.phase_names().items()}
    row = _rows_at_phase_change(landing["dir"] / "steps.csv", num["fast_adjustment"], num["coarse_avoidance"])
    assert row is not None, "no fast_adjustment -> coarse_avoidance change in steps.csv"
    fa = next(p for p in rep["phases"] if p["name"] == "fast_adjustment")
    assert float(row["t_s"]) == pytest.approx(fa["t_end_s"], abs=1e-6)
    lat, lon = moon_fixed_latlon_deg(sc, float(row["t_s"]), float(row["rx_m"]), float(row["ry_m"]), float(row["rz_m"]))
    aim = rep["aim_point"]
    assert aim["lat_deg"] == pytest.approx(lat, abs=1e-11) and aim["lon_deg"] == pytest.approx(lon, abs=1e-11)
    d = haversine_m(lat, lon, sc["site"]["lat_deg"], sc["site"]["lon_deg"], _datum_radius(sc))
    assert aim["distance_to_target_m"] == pytest.approx(d, rel=REL)
    # The coarse image centre the flight software asked for: below its navigated position at the same
    # step, so within the navigation's horizontal error there (report.json "navigation") and the
    # altimeter's error of the aim point (metres more, not tens).
    c = rep["coarse_image_center"]
    sep = haversine_m(c["lat_deg"], c["lon_deg"], lat, lon, _datum_radius(sc))
    nav_err = rep["navigation"]["fast_adjustment"]["horizontal_pos_err_m"]
    assert sep < nav_err + 10.0, (c, aim, sep, nav_err)
    dc = haversine_m(c["lat_deg"], c["lon_deg"], sc["site"]["lat_deg"], sc["site"]["lon_deg"], _datum_radius(sc))
    assert c["distance_to_target_m"] == pytest.approx(dc, rel=REL)


def _keys(v):
    if isinstance(v, dict):
        for k, x in v.items():
            yield k
            yield from _keys(x)
    elif isinstance(v, list):
        for x in v:
            yield from _keys(x)


def test_chosen_site_distance_renamed(landing):
    rep = landing["report"]
    td = rep["touchdown"]
    # every distance of the report, by its exact name (the old ambiguous "to the site" name is gone)
    assert {k for k in _keys(rep) if "distance" in k and k != "distance"} == {
        "distance_to_target_m", "distance_to_chosen_site_m", "horizontal_distance_to_chosen_site_m"}
    # the hazard-chosen (fine) site is where it touched down: the slow descent holds over it
    # 2 m; over craters 2.5 m (tests/sil/test_landing.py test_gate_values_directly says why)
    assert 0.0 <= td["distance_to_chosen_site_m"] < (2.5 if "craters" in rep["scenario"] else 2.0)
    assert 0.0 <= td["horizontal_distance_to_chosen_site_m"] <= td["distance_to_chosen_site_m"] + 1e-6


def test_printed_summary_says_both_distances(landing):
    out, td = landing["proc"].stdout, landing["report"]["touchdown"]
    m = re.search(r"touchdown (\d+\.\d\d) m from the target .*?, (\d+\.\d\d) m from the chosen site", out)
    assert m, out
    assert float(m.group(1)) == pytest.approx(td["distance_to_target_m"], abs=0.006)
    assert float(m.group(2)) == pytest.approx(td["distance_to_chosen_site_m"], abs=0.006)
    m = re.search(r"aim point .*?: (\d+\.\d\d) m from the target", out)
    assert m and float(m.group(1)) == pytest.approx(landing["report"]["aim_point"]["distance_to_target_m"], abs=0.006)
