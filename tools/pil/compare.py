#!/usr/bin/env python3
"""PIL landing versus host landing (make pil-test, docs/pil.md).

    tools/pil/compare.py --host build/pil/host --pil build/pil [--out build/pil/agreement.json]

Both directories are landings of the same scenario written by tools/sil_run.sh (the host one with
build/bin/fsw, the PIL one with the bridge and the emulated Cortex-M4F). Checks, each reported:
  - both landed with every gate met (report.json);
  - the same phase sequence;
  - every phase start and end within one step (dt, 0.02 s) of the host's;
  - fuel within 1e-6 relative;
and measures how far the trajectories are apart: the commands as the plant applied them
(commands.csv, 17 significant digits) step by step: the first step that differs in any bit,
the largest thrust and direction differences, and the trajectory (trajectory.csv) differences.
Exit status 0 when every check passes.
"""
import argparse
import csv
import json
import sys

DT_S = 0.02
FUEL_REL = 1e-6


def load_commands(path):
    with open(path) as f:
        return {int(r["step"]): r for r in csv.DictReader(f)}


def load_traj(path):
    with open(path) as f:
        return [r for r in csv.DictReader(f)]


NAV_REL, NAV_ABS = 1e-3, 1e-4


def compare_navigation(nh, np_):
    """The report's navigation section is made by the plant from FSW_HK's nav block and SIL_TRUTH:
    over PIL it must be there and equal the host's (the estimates agree as closely as the commands)."""
    if not isinstance(nh, dict) or not isinstance(np_, dict):
        return False, f"navigation section missing (host {type(nh).__name__}, pil {type(np_).__name__})"
    worst, where = 0.0, ""
    for key, a in nh.items():
        b = np_.get(key)
        pairs = [(key, a, b)] if not isinstance(a, dict) else \
            [(f"{key}.{k}", v, (b or {}).get(k) if isinstance(b, dict) else None) for k, v in a.items()]
        for name, x, y in pairs:
            if not isinstance(x, (int, float)) or not isinstance(y, (int, float)):
                if x != y:
                    return False, f"{name}: host {x!r}, pil {y!r}"
                continue
            d = abs(x - y)
            if d > NAV_ABS + NAV_REL * abs(x):
                return False, f"{name}: host {x:.9g}, pil {y:.9g}"
            if d > worst:
                worst, where = d, name
    return True, f"{len(nh)} entries, largest difference {worst:.3g} ({where or '-'})"


def compare(host, pil):
    rh = json.load(open(f"{host}/report.json"))
    rp = json.load(open(f"{pil}/report.json"))
    checks = []

    def check(name, ok, detail):
        checks.append({"check": name, "pass": bool(ok), "detail": detail})

    for tag, r in (("host", rh), ("pil", rp)):
        failed = [g["name"] for g in r["gates"] if not g["pass"]]
        check(f"{tag} landed, every gate met", r["landed"] and r["all_gates_pass"],
              f"end {r['end_reason']}, {len(r['gates']) - len(failed)}/{len(r['gates'])} gates" +
              (f", failed: {failed}" if failed else ""))
    ph, pp = [p["name"] for p in rh["phases"]], [p["name"] for p in rp["phases"]]
    check("same phase sequence", ph == pp, " -> ".join(pp) if ph == pp else f"host {ph}, pil {pp}")
    worst = 0.0
    if ph == pp:
        for a, b in zip(rh["phases"], rp["phases"]):
            worst = max(worst, abs(a["t_start_s"] - b["t_start_s"]), abs(a["t_end_s"] - b["t_end_s"]))
    check("phase times within one step", ph == pp and worst <= DT_S + 1e-9, f"largest difference {worst:.6f} s (step {DT_S} s)")
    rel = abs(rp["fuel_kg"] - rh["fuel_kg"]) / rh["fuel_kg"]
    check("fuel within 1e-6 relative", rel <= FUEL_REL,
          f"host {rh['fuel_kg']:.9g} kg, pil {rp['fuel_kg']:.9g} kg, relative difference {rel:.3g}")

    nav_ok, nav_detail = compare_navigation(rh.get("navigation"), rp.get("navigation"))
    check("navigation section agrees (FSW_HK nav block over the link)", nav_ok, nav_detail)

    ch, cp = load_commands(f"{host}/commands.csv"), load_commands(f"{pil}/commands.csv")
    keys = ("engine_on", "thrust_N", "dir_x", "dir_y", "dir_z", "phase", "safe")
    common = sorted(set(ch) & set(cp))
    first_diff, identical, d_thrust, d_dir = None, 0, 0.0, 0.0
    for k in common:
        a, b = ch[k], cp[k]
        if all(a[x] == b[x] for x in keys):
            identical += 1
            continue
        if first_diff is None:
            first_diff = k
        d_thrust = max(d_thrust, abs(float(a["thrust_N"]) - float(b["thrust_N"])))
        d_dir = max(d_dir, max(abs(float(a[x]) - float(b[x])) for x in ("dir_x", "dir_y", "dir_z")))
    th, tp = load_traj(f"{host}/trajectory.csv"), load_traj(f"{pil}/trajectory.csv")
    traj = {}
    for col in ("alt_m", "vz_mps", "vh_mps", "mass_kg", "thrust_N", "pitch_deg"):
        traj[col] = max((abs(float(a[col]) - float(b[col])) for a, b in zip(th, tp)), default=0.0)
    drift = {
        "command_steps_compared": len(common),
        "command_steps_bit_identical": identical,
        "first_differing_step": first_diff,
        "max_thrust_difference_N": d_thrust,
        "max_direction_difference": d_dir,
        "trajectory_rows": [len(th), len(tp)],
        "trajectory_max_abs_difference": traj,
        "touchdown_distance_m": [rh["touchdown"]["horizontal_distance_to_chosen_site_m"], rp["touchdown"]["horizontal_distance_to_chosen_site_m"]],
        "touchdown_vertical_speed_mps": [rh["touchdown"]["vertical_speed_mps"], rp["touchdown"]["vertical_speed_mps"]],
    }
    return checks, drift


def check_link(path, faults):
    """The faults injected on the serial link were each detected where they should be, and handled
    without a step twice or a safe command (docs/pil.md). Timeouts and repeats can only be more than
    injected (a slow machine makes a late answer look lost: it is resent and answered from the
    store); CRC errors cannot happen on a socket unless injected, so they must match exactly."""
    L = json.load(open(path))
    h, t = L["host"], L["target"]
    n = {k: 0 for k in ("drop-up", "corrupt-up", "dup-up", "drop-down", "corrupt-down", "dup-down", "cut-up")}
    for f in filter(None, faults.split(",")):
        n[f.split(":")[0]] += 1
    out = []

    def check(name, ok, detail):
        out.append({"check": name, "pass": bool(ok), "detail": detail})

    check("link: every injected fault applied", h["faults_injected"] == sum(n.values()),
          f"{h['faults_injected']} of {sum(n.values())}")
    check("link: lost and corrupted frames detected by the host (timeouts)",
          h["timeouts"] >= n["drop-up"] + n["corrupt-up"] + n["drop-down"] + n["corrupt-down"], f"{h['timeouts']} timeouts")
    check("link: corrupted frames refused by CRC on both ends", t["crc_errors"] == n["corrupt-up"] and h["crc_errors"] == n["corrupt-down"],
          f"target {t['crc_errors']} (injected {n['corrupt-up']}), host {h['crc_errors']} (injected {n['corrupt-down']})")
    check("link: repeats answered by the target from its store",
          t["repeats"] >= n["dup-up"] + n["drop-down"] + n["corrupt-down"], f"{t['repeats']} repeats")
    check("link: repeated answers ignored by the host", h["stale_answers"] >= n["dup-up"] + n["dup-down"],
          f"{h['stale_answers']} stale answers")
    check("link: no step twice, none lost", t["steps"] == L["steps_answered"] and h["gave_up"] == n["cut-up"]
          and L["link_safe_commands"] == n["cut-up"],
          f"target stepped {t['steps']} times for {L['steps_answered']} answered steps; gave up {h['gave_up']}")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", required=True)
    ap.add_argument("--pil", required=True)
    ap.add_argument("--out")
    ap.add_argument("--link", help="link.json of the PIL landing: check the injected link faults (--faults)")
    ap.add_argument("--faults", default="", help="the --link-fault list the PIL landing was flown with")
    a = ap.parse_args()
    try:
        checks, drift = compare(a.host, a.pil)
    except (OSError, KeyError, ValueError) as e:
        print(f"pil compare: cannot compare {a.host} and {a.pil}: {e}", file=sys.stderr)
        return 1
    for c in checks:
        print(f"  {'ok  ' if c['pass'] else 'FAIL'} {c['check']}: {c['detail']}")
    n, same = drift["command_steps_compared"], drift["command_steps_bit_identical"]
    if same == n:
        print(f"  commands: all {n} steps bit-identical (host x86-64 glibc libm, target Cortex-M4F newlib libm)")
    else:
        print(f"  commands: {same} of {n} steps bit-identical; first difference at step {drift['first_differing_step']}; "
              f"largest thrust difference {drift['max_thrust_difference_N']:.3g} N, direction {drift['max_direction_difference']:.3g}")
    print("  trajectory (10 Hz rows): largest differences " +
          ", ".join(f"{k} {v:.3g}" for k, v in drift["trajectory_max_abs_difference"].items()))
    if a.link:
        for c in check_link(a.link, a.faults):
            print(f"  {'ok  ' if c['pass'] else 'FAIL'} {c['check']}: {c['detail']}")
            checks.append(c)
    ok = all(c["pass"] for c in checks)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"pass": ok, "checks": checks, "drift": drift}, f, indent=2)
    print(f"pil compare: {'PIL landing agrees with the host landing' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
