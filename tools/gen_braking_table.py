#!/usr/bin/env python3
"""Generate the main-braking thrust-angle table of the flight software (fsw/tables/braking_table.c).

Method (sound, not yet fuel-optimal; the optimal-control tool of a later issue replaces it):
  * exact planar dynamics of a point mass over a spherical, non-rotating Moon, in polar
    coordinates (radial and transverse equations keep the centripetal and Coriolis terms):
        r' = vr,  th' = vt/r,  vr' = vt^2/r - GM/r^2 + (F/m) sin(p),
        vt' = -vr vt / r - (F/m) cos(p),  m' = -F/ve
  * full thrust (F = thrust_max) all the way (minimum time = minimum fuel at fixed thrust),
  * linear-tangent steering tan(p) = A + B t (the optimal form for a uniform field),
  * the end event is the gate speed (57 m/s); A is solved so that the altitude there is the gate
    altitude (3000 m) and B minimises the burn time, the altitude staying above the gate before.
The table samples the nominal trajectory at equal time steps and lists, against the inertial speed
(the schedule variable), the thrust angle and the nominal altitude and vertical rate, which the
flight code's closed-loop correction tracks.

The vehicle, Moon, orbit and site numbers are read from the scenario (default
sil/scenarios/default.toml) so that they live in one place. The output is deterministic: running
the tool twice gives the same file byte for byte (`make table-check` verifies the committed one).
"""
import argparse
import math
import sys
import tomllib

import numpy as np
from scipy.optimize import brentq, minimize_scalar


def load_constants(path):
    with open(path, "rb") as f:
        sc = tomllib.load(f)
    c = {
        "gm": sc["moon"]["gm_m3ps2"],
        "radius": sc["moon"]["radius_m"],
        "elev": sc["site"]["elevation_m"],
        "peri_alt": sc["orbit"]["perilune_alt_m"],
        "apo_alt": sc["orbit"]["apolune_alt_m"],
        "mass": sc["vehicle"]["mass_kg"],
        "ve": sc["vehicle"]["exhaust_vel_mps"],
        "thrust": sc["vehicle"]["thrust_max_N"],
    }
    return c


class Braking:
    def __init__(self, c, gate_alt, gate_speed, dt):
        self.c = c
        self.rs = c["radius"] + c["elev"]          # local surface radius [m]
        rp = c["radius"] + c["peri_alt"]
        ra = c["radius"] + c["apo_alt"]
        a = 0.5 * (rp + ra)
        self.rp = rp
        self.vp = math.sqrt(c["gm"] * (2.0 / rp - 1.0 / a))  # vis-viva at perilune
        self.gate_alt = gate_alt
        self.gate_speed = gate_speed
        self.dt = dt

    def deriv(self, s, pitch):
        r, th, vr, vt, m = s
        c = self.c
        at = c["thrust"] / m
        return (vr, vt / r,
                vt * vt / r - c["gm"] / (r * r) + at * math.sin(pitch),
                -vr * vt / r - at * math.cos(pitch),
                -c["thrust"] / c["ve"])

    @staticmethod
    def axpy(s, h, k):
        return tuple(si + h * ki for si, ki in zip(s, k))

    def simulate(self, A, B, record=False):
        """Integrate to the gate speed. Returns (t_end, state_end, min_alt_before, rows)."""
        s = (self.rp, 0.0, 0.0, self.vp, self.c["mass"])
        t, dt = 0.0, self.dt
        rows, min_alt = [], float("inf")
        pitch = lambda tt: math.atan(A + B * tt)
        for _ in range(200000):
            if record:
                rows.append((t, np.array(s), pitch(t)))
            pm = pitch(t + 0.5 * dt)
            k1 = self.deriv(s, pitch(t))
            k2 = self.deriv(self.axpy(s, 0.5 * dt, k1), pm)
            k3 = self.deriv(self.axpy(s, 0.5 * dt, k2), pm)
            k4 = self.deriv(self.axpy(s, dt, k3), pitch(t + dt))
            sn = tuple(si + dt / 6.0 * (a + 2.0 * b + 2.0 * cc + d)
                       for si, a, b, cc, d in zip(s, k1, k2, k3, k4))
            v, vn = math.hypot(s[2], s[3]), math.hypot(sn[2], sn[3])
            if vn <= self.gate_speed:
                f = (v - self.gate_speed) / (v - vn)
                se = np.array(s) + f * (np.array(sn) - np.array(s))
                te = t + f * dt
                if record:
                    rows.append((te, se.copy(), pitch(te)))
                return te, se, min_alt, rows
            min_alt = min(min_alt, s[0] - self.rs)
            s, t = sn, t + dt
            if t > 2000.0 or s[0] - self.rs < 0.0 or s[3] < 0.0:
                break
        return None, np.array(s), min_alt, rows

    def alt_error(self, A, B):
        """Altitude above the gate when the gate speed is reached (a failed run that crashed is
        far below, one that climbed away far above), for the root finder."""
        t, s, _, _ = self.simulate(A, B)
        if t is None:
            return -1e6 if s[0] - self.rs <= 0.0 else 1e6
        return s[0] - self.rs - self.gate_alt

    def solve_A(self, B):
        return brentq(lambda A: self.alt_error(A, B), -0.3, 0.1, xtol=1e-12, maxiter=200)

    def cost(self, B):
        try:
            A = self.solve_A(B)
        except ValueError:
            return 1e9
        t, s, min_alt, _ = self.simulate(A, B)
        if t is None or min_alt < self.gate_alt - 1.0 or s[2] >= 0.0:
            return 1e9
        return t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="sil/scenarios/default.toml")
    ap.add_argument("--gate-alt", type=float, default=3000.0, help="[m] end of main braking (brief)")
    ap.add_argument("--gate-speed", type=float, default=57.0, help="[m/s] speed at the gate (brief)")
    ap.add_argument("--rows", type=int, default=100)
    ap.add_argument("--dt", type=float, default=0.1, help="[s] RK4 step of the design integration")
    ap.add_argument("--out", default="fsw/tables/braking_table.c")
    args = ap.parse_args()

    c = load_constants(args.scenario)
    br = Braking(c, args.gate_alt, args.gate_speed, args.dt)
    # Coarse scan for the feasible basin, then a bounded scalar minimisation inside it.
    grid = np.linspace(0.0008, 0.0020, 25)
    costs = [br.cost(b) for b in grid]
    k = int(np.argmin(costs))
    if costs[k] >= 1e9:
        sys.exit("gen_braking_table: no feasible steering found on the scan")
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(br.cost, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-10, "maxiter": 200})
    B = float(res.x)
    A = br.solve_A(B)
    t_end, s_end, min_alt, rows = br.simulate(A, B, record=True)
    if t_end is None:
        sys.exit("gen_braking_table: no trajectory reaches the gate")
    fuel = c["mass"] - s_end[4]
    range_m = s_end[1] * br.rs
    # Sample at equal time steps, then order by speed (ascending breakpoints).
    ts = np.linspace(0.0, t_end, args.rows)
    tr = np.array([r[0] for r in rows])
    samples = []
    for tq in ts:
        i = min(int(np.searchsorted(tr, tq)), len(rows) - 1)
        if i > 0 and tr[i] != tq:
            # linear interpolation between the recorded states
            t0, s0, _ = rows[i - 1]
            t1, s1, _ = rows[i]
            f = (tq - t0) / (t1 - t0)
            s = s0 + f * (s1 - s0)
        else:
            s = rows[i][1]
        speed = math.hypot(s[2], s[3])
        pitch = math.degrees(math.atan(A + B * tq))
        samples.append((speed, pitch, s[0] - br.rs, s[2], tq))
    samples.sort(key=lambda r: r[0])
    # Exact end row at the gate speed.
    samples[0] = (args.gate_speed, math.degrees(math.atan(A + B * t_end)), s_end[0] - br.rs, s_end[2], t_end)

    lines = []
    w = lines.append
    w("/* GENERATED FILE - DO NOT EDIT. Regenerate with `make table` (tools/gen_braking_table.py). */")
    w("/*")
    w(" * Main-braking schedule: thrust angle above local horizontal vs inertial speed, with the")
    w(" * nominal altitude and vertical rate that the closed-loop correction tracks.")
    w(f" * Inputs: scenario {args.scenario}: GM {c['gm']:.6g} m^3/s^2, radius {c['radius']:.1f} m,")
    w(f" *   site elevation {c['elev']:.1f} m, orbit {c['peri_alt']:.0f} x {c['apo_alt']:.0f} m,")
    w(f" *   mass {c['mass']:.1f} kg, ve {c['ve']:.1f} m/s, thrust {c['thrust']:.1f} N (full throughout).")
    w(f" * Gate: {args.gate_alt:.1f} m at {args.gate_speed:.2f} m/s. Steering: tan(p) = A + B t,")
    w(f" *   A = {A:.12f}, B = {B:.12f} 1/s (B minimises the burn time; A meets the gate).")
    w(f" * Nominal: perilune speed {br.vp:.4f} m/s, burn {t_end:.3f} s, fuel {fuel:.3f} kg,")
    w(f" *   downrange {range_m:.1f} m ({math.degrees(s_end[1]):.6f} deg), end vr {s_end[2]:.3f} m/s,")
    w(f" *   end vt {s_end[3]:.3f} m/s, lowest altitude before the gate {min_alt:.1f} m.")
    w(f" * Rows: {args.rows}, equal time steps; RK4 design step {args.dt} s.")
    w(" */")
    w('#include "fsw/table.h"')
    w("")
    w("const btable_t btable_default = {")
    w(f"    {len(samples)}u,")
    w("    {")
    w("        /* speed_mps, pitch_deg, alt_m, vz_mps   (t_s on the nominal) */")
    for sp, p, h, vz, tq in samples:
        w(f"        {{{sp:.6f}, {p:.6f}, {h:.3f}, {vz:.6f}}}, /* {tq:.3f} */")
    w("    }")
    w("};")
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as f:
        f.write(text)
    print(f"gen_braking_table: wrote {args.out}: {len(samples)} rows; burn {t_end:.2f} s, "
          f"fuel {fuel:.2f} kg, downrange {range_m/1000:.3f} km ({math.degrees(s_end[1]):.4f} deg), "
          f"end vr {s_end[2]:.2f} vt {s_end[3]:.2f} m/s")


if __name__ == "__main__":
    main()
