"""Question 1 (tools/optimal/orbit.py): the perilune and apolune derived from the designed
trajectory and the site, against closed forms."""
import math
import subprocess
import sys

import pytest

from conftest import ROOT
from tools.optimal import orbit


def test_apsides(optimum):
    o = orbit.orbit_points(optimum)
    inp = optimum["inputs"]
    R, gm = inp["radius_m"], inp["gm_m3ps2"]
    rp, ra = R + 15000.0, R + 100000.0
    p, a = o["perilune"], o["apolune"]
    # vis-viva, and the angular momentum rp vp = ra va of the ellipse
    assert p["speed_mps"] == pytest.approx(math.sqrt(gm * (2 / rp - 2 / (rp + ra))), rel=1e-12)
    assert p["speed_mps"] * rp == pytest.approx(a["speed_mps"] * ra, rel=1e-12)
    assert p["speed_mps"] == pytest.approx(1692.53, abs=0.01)
    # on the site's meridian, the designed range south of it; the apolune opposite
    th = optimum["landing"]["trajectory"]["fast"][-1]["theta_rad"]
    assert p["lon_deg"] == inp["site_lon_deg"]
    assert p["lat_deg"] == pytest.approx(inp["site_lat_deg"] - math.degrees(th), abs=1e-12)
    assert a["lat_deg"] == pytest.approx(-p["lat_deg"], abs=1e-12)
    assert a["lon_deg"] == pytest.approx(p["lon_deg"] + 180.0, abs=1e-12)
    assert 10.0 < o["descent_range_deg"] < 15.0
    assert o["period_s"] == pytest.approx(2 * math.pi * math.sqrt(((rp + ra) / 2) ** 3 / gm), rel=1e-12)


def test_command(tmp_path):
    out = tmp_path / "orbit.json"
    p = subprocess.run([sys.executable, "-m", "tools.optimal.orbit", "--json", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "perilune:" in p.stdout and "apolune:" in p.stdout and "19.5100W" in p.stdout
    assert "rotating Moon" in p.stdout and "relative to the ground" in p.stdout
    assert out.exists()


def test_missing_optimum_is_a_clear_error(tmp_path):
    p = subprocess.run([sys.executable, "-m", "tools.optimal.orbit", "--optimum", str(tmp_path / "none.json")],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "not found" in p.stderr


def test_rotating_moon(optimum):
    """The rotating Moon's answer against closed forms: the perilune omega t_f east (t_f: the end of the
    in-plane descent, braking + fast adjustment), the same latitude and inertial speed; relative to the
    ground the perilune velocity gains omega r cos(lat) to the west; the apolune is passed half a period
    earlier, a further omega P / 2 east on the turning Moon."""
    o = orbit.orbit_points(optimum)
    r, p = o["rotating"], o["perilune"]
    w = 2.6617e-6
    assert r["rotation_radps"] == w
    t_f = optimum["landing"]["trajectory"]["braking"][-1]["t_s"] + optimum["landing"]["trajectory"]["fast"][-1]["t_s"]
    assert 400.0 < t_f < 450.0 and r["t_end_of_in_plane_s"] == pytest.approx(t_f, abs=1e-9)
    rp = r["perilune"]
    assert rp["lat_deg"] == p["lat_deg"] and rp["speed_mps"] == p["speed_mps"]
    assert rp["lon_deg"] == pytest.approx(p["lon_deg"] + math.degrees(w * t_f), abs=1e-12)
    ve = w * p["radius_m"] * math.cos(math.radians(p["lat_deg"]))
    assert ve == pytest.approx(3.978, abs=1e-3)
    g = rp["ground"]
    assert g["east_mps"] == pytest.approx(-ve, rel=1e-12) and g["north_mps"] == p["speed_mps"]
    assert g["speed_mps"] == pytest.approx(math.sqrt(p["speed_mps"] ** 2 + ve ** 2), rel=1e-12)
    assert g["heading_deg"] == pytest.approx(-math.degrees(math.atan(ve / p["speed_mps"])), rel=1e-9)
    ra = r["apolune"]
    lon_a = (rp["lon_deg"] + 180.0 + math.degrees(w * o["period_s"] / 2) + 180.0) % 360.0 - 180.0
    assert ra["lon_deg"] == pytest.approx(lon_a, abs=1e-9) and ra["lat_deg"] == -p["lat_deg"]
    inp = optimum["inputs"]
    rs = inp["radius_m"] + inp["elevation_m"]
    nr = r["non_rotating_answer_flown"]
    assert nr["site_cross_track_at_end_of_in_plane_m"] == pytest.approx(
        w * t_f * rs * math.cos(math.radians(inp["site_lat_deg"])), rel=1e-12)
    assert 1000.0 < nr["site_cross_track_at_end_of_in_plane_m"] < 2000.0
    # rotation 0 gives back the non-rotating answer
    r0 = orbit.rotating_orbit(inp, p["lat_deg"], p["lon_deg"], p["radius_m"], o["apolune"]["radius_m"],
                              p["speed_mps"], o["apolune"]["speed_mps"], o["period_s"], t_f, 500.0, w=0.0)
    assert r0["perilune"]["lon_deg"] == pytest.approx(p["lon_deg"], abs=1e-12) and r0["perilune"]["ground"]["speed_mps"] == p["speed_mps"]
