"""Question 1: the perilune and apolune of the landing-preparation orbit, derived from the designed
(fuel-optimal) trajectory and the landing site.

The orbit lies in the plane through the Moon's spin axis and the site (the brief), flown south to
north; the powered descent starts at the perilune. The designed trajectory (tools/optimal/
optimum.json, the whole-landing optimum) covers the central angle th_land from the perilune to the
point below the lander at the 2.4 km gate, which is the landing point when no hazard divert is
needed; so the perilune is th_land south of the site on the site's meridian, and the apolune is
the opposite point of the ellipse (180 deg further along the orbit, over the north pole: latitude
-lat_p, longitude lon_p + 180 deg). Speeds by vis-viva; both velocities are horizontal (apsides),
due north at the perilune and due south at the apolune. That is the problem's non-rotating Moon.

The rotating Moon (issue 12 section 3; the plant's default, 2.6617e-6 rad/s about the spin axis):
the orbit is inertial, the site is not. Lat/lon below are Moon-fixed at the time of passage (MCMF
= MCI at ignition, t = 0). The designed descent stays in the orbit plane until the end of fast
adjustment (t_f); after it the lander hovers and descends relative to the ground. For the in-plane
descent to end over the site, the plane must hold the site where it is at t_f, omega t_f east of
where it is at ignition: the perilune moves east by omega t_f (same latitude, the same range,
speeds and shape), and the apolune, passed half a period earlier, is a further omega P/2 east on
the turning Moon. Relative to the ground the perilune velocity gains the surface's
omega R cos(lat) to the west: the track heads slightly west of north. With the non-rotating
answer flown on the rotating Moon the site would lie omega t_f R cos(lat_site) east of the plane
at the end of fast adjustment (the cross-track error guidance must absorb).

    .venv/bin/python -m tools.optimal.orbit [--optimum FILE] [--json FILE]
"""
import argparse
import json
import math
import pathlib
import sys

from . import published
from .mission import ROOT

MOON_ROTATION_RADPS = 2.6617e-6  # IAU: sidereal rotation, 2 pi / 27.321661 d (the scenario's [moon] default)


def wrap180(lon):
    return (lon + 180.0) % 360.0 - 180.0


def ground_velocity(lat_deg, radius_m, v_north_mps, w_radps):
    """Velocity relative to the rotating ground of a horizontal velocity v_north (north positive) at
    (lat, radius): v - w x r, the surface moving east at w r cos(lat). Returns (north, east, speed,
    heading [deg from north toward east])."""
    east = -w_radps * radius_m * math.cos(math.radians(lat_deg))
    return {"north_mps": v_north_mps, "east_mps": east, "speed_mps": math.hypot(v_north_mps, east),
            "heading_deg": math.degrees(math.atan2(east, v_north_mps))}


def rotating_orbit(inp, lat_p, lon_p, rp, ra, vp, va, period, t_f, duration, w=MOON_ROTATION_RADPS):
    """The answer on the Moon rotating at w (module docstring): the perilune omega t_f east."""
    rs = inp["radius_m"] + inp["elevation_m"]
    coslat_s = math.cos(math.radians(inp["site_lat_deg"]))
    lon_rot = wrap180(lon_p + math.degrees(w * t_f))
    lon_apo = wrap180(lon_rot + 180.0 + math.degrees(w * 0.5 * period))
    return {
        "rotation_radps": w, "t_end_of_in_plane_s": t_f, "descent_duration_s": duration,
        "perilune": {"lat_deg": lat_p, "lon_deg": lon_rot, "altitude_m": inp["perilune_alt_m"], "speed_mps": vp,
                     "ground": ground_velocity(lat_p, rp, vp, w),
                     "shift_east_deg": math.degrees(w * t_f),
                     "shift_east_m": w * t_f * rp * math.cos(math.radians(lat_p))},
        "apolune": {"lat_deg": -lat_p, "lon_deg": lon_apo, "altitude_m": inp["apolune_alt_m"], "speed_mps": va,
                    "ground": ground_velocity(-lat_p, ra, -va, w),
                    "passed_before_ignition_s": 0.5 * period},
        "non_rotating_answer_flown": {
            "perilune_ground": ground_velocity(lat_p, rp, vp, w),
            "site_cross_track_at_end_of_in_plane_m": w * t_f * rs * coslat_s,
            "site_drift_east_during_descent_m": w * duration * rs * coslat_s},
    }


def orbit_points(doc):
    inp = doc["inputs"]
    gm, R = inp["gm_m3ps2"], inp["radius_m"]
    rp, ra = R + inp["perilune_alt_m"], R + inp["apolune_alt_m"]
    a = 0.5 * (rp + ra)
    vp = math.sqrt(gm * (2.0 / rp - 1.0 / a))
    va = math.sqrt(gm * (2.0 / ra - 1.0 / a))
    fast = doc["landing"]["trajectory"]["fast"]
    th_land = fast[-1]["theta_rad"]                 # perilune -> point below at 2.4 km
    lat_p = inp["site_lat_deg"] - math.degrees(th_land)
    lon_p = inp["site_lon_deg"]
    period = 2.0 * math.pi * math.sqrt(a ** 3 / gm)
    duration = doc["landing"]["check"]["gates"]["duration_s"]
    t_f = doc["landing"]["trajectory"]["braking"][-1]["t_s"] + fast[-1]["t_s"]  # each segment's clock starts at 0
    rot = rotating_orbit(inp, lat_p, lon_p, rp, ra, vp, va, period, t_f, duration)
    return {
        "rotating": rot,
        "site": {"lat_deg": inp["site_lat_deg"], "lon_deg": inp["site_lon_deg"], "elevation_m": inp["elevation_m"]},
        "descent_range_deg": math.degrees(th_land),
        "descent_range_km": th_land * (R + inp["elevation_m"]) / 1000.0,
        "perilune": {"lat_deg": lat_p, "lon_deg": lon_p, "altitude_m": inp["perilune_alt_m"], "radius_m": rp,
                     "speed_mps": vp, "flight_path_angle_deg": 0.0, "heading_deg": 0.0,
                     "direction": "horizontal, due north (south-to-north pass)"},
        "apolune": {"lat_deg": -lat_p, "lon_deg": wrap180(lon_p + 180.0), "altitude_m": inp["apolune_alt_m"],
                    "radius_m": ra, "speed_mps": va, "flight_path_angle_deg": 0.0, "heading_deg": 180.0,
                    "direction": "horizontal, due south (north-to-south on the far side)"},
        "semi_major_axis_m": a, "eccentricity": (ra - rp) / (ra + rp), "period_s": period,
        "source": "tools/optimal/optimum.json (landing), GM and radii from its inputs",
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--optimum", default=str(ROOT / "tools" / "optimal" / "optimum.json"))
    ap.add_argument("--json", default=None, help="also write the result here")
    args = ap.parse_args()
    try:
        doc = json.loads(pathlib.Path(args.optimum).read_text())
    except FileNotFoundError:
        sys.exit(f"orbit: {args.optimum} not found (make optimum)")
    o = orbit_points(doc)
    p, a = o["perilune"], o["apolune"]
    ns = lambda lat: f"{abs(lat):.4f}{'N' if lat >= 0 else 'S'}"
    ew = lambda lon: f"{abs(lon):.4f}{'E' if lon >= 0 else 'W'}"
    c = published.CONTEST
    print(f"landing site {ns(o['site']['lat_deg'])} {ew(o['site']['lon_deg'])}, elevation {o['site']['elevation_m']:.0f} m")
    print(f"designed descent range (perilune to the 2.4 km gate's ground point): {o['descent_range_deg']:.4f} deg "
          f"= {o['descent_range_km']:.2f} km")
    print(f"perilune: {ns(p['lat_deg'])} {ew(p['lon_deg'])}, altitude {p['altitude_m'] / 1000:.3f} km "
          f"(radius {p['radius_m'] / 1000:.3f} km), speed {p['speed_mps']:.3f} m/s, {p['direction']}")
    print(f"apolune:  {ns(a['lat_deg'])} {ew(a['lon_deg'])}, altitude {a['altitude_m'] / 1000:.3f} km "
          f"(radius {a['radius_m'] / 1000:.3f} km), speed {a['speed_mps']:.3f} m/s, {a['direction']}")
    print(f"orbit: a = {o['semi_major_axis_m'] / 1000:.3f} km, e = {o['eccentricity']:.6f}, "
          f"period {o['period_s'] / 60:.2f} min")
    print(f"published contest solution: perilune {ns(c['perilune_lat_deg'])} {ew(c['perilune_lon_deg'])} at "
          f"{c['perilune_speed_mps']:.0f} m/s")
    print("(above: the problem's non-rotating Moon)")
    r = o["rotating"]
    rp_, ra_ = r["perilune"], r["apolune"]
    g, ga = rp_["ground"], ra_["ground"]
    nr = r["non_rotating_answer_flown"]
    print(f"rotating Moon ({r['rotation_radps']:.4e} rad/s; lat/lon Moon-fixed at passage; in-plane descent to "
          f"t = {r['t_end_of_in_plane_s']:.1f} s):")
    print(f"  perilune: {ns(rp_['lat_deg'])} {ew(rp_['lon_deg'])} ({rp_['shift_east_deg']:.4f} deg = "
          f"{rp_['shift_east_m']:.0f} m east of the non-rotating answer), altitude {rp_['altitude_m'] / 1000:.3f} km, "
          f"inertial speed {rp_['speed_mps']:.3f} m/s; relative to the ground {g['speed_mps']:.3f} m/s heading "
          f"{g['heading_deg']:.4f} deg ({-g['east_mps']:.3f} m/s west)")
    print(f"  apolune:  {ns(ra_['lat_deg'])} {ew(ra_['lon_deg'])} (passed {ra_['passed_before_ignition_s']:.0f} s "
          f"before ignition), altitude {ra_['altitude_m'] / 1000:.3f} km, inertial speed {ra_['speed_mps']:.3f} m/s; "
          f"relative to the ground {ga['speed_mps']:.3f} m/s")
    print(f"  the non-rotating answer flown on the rotating Moon: the site {nr['site_cross_track_at_end_of_in_plane_m']:.0f} m "
          f"east of the plane at the end of the in-plane descent ({nr['site_drift_east_during_descent_m']:.0f} m "
          f"over the {r['descent_duration_s']:.0f} s landing)")
    if args.json:
        pathlib.Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        pathlib.Path(args.json).write_text(json.dumps(o, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
