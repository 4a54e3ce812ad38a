#!/usr/bin/env python3
"""Navigation accuracy campaign (issue 12 section 4; docs/navigation.md, docs/montecarlo.md).

  python -m tools.montecarlo.navigation --n 200 --seed 2014 [--base flat|craters|mix] [--jobs 2]
                                        [--out build/nav_campaign] [--perilune auto|on|off] [--strict]

N dispersed landings (the Monte Carlo's dispersions and run seeds, tools/montecarlo/dispersions.py,
flown by its runner), and from each report.json "navigation" section (estimate minus truth at the
end of each phase and at the last step before contact, the filter's NEES and the share of steps
outside its 3-sigma bound) the campaign's figures against issue 12's targets:

- at the 4 m cut-off (the end of slow descent, the engine's cut): altitude error <= 0.3 m and
  velocity error <= 0.05 m/s, 3-sigma: the 99.7th percentile of |error| over the runs (max beside);
- at the end of main braking: altitude error <= 10 m and velocity error <= 0.3 m/s (the same way);
- the time-averaged NEES inside its 95 % chi-square band: each run's time average counted as one
  chi-square(dof) sample (conservative: time averaging only narrows the spread, docs/navigation.md),
  the campaign's mean of the M runs inside [chi2(0.025, M dof), chi2(0.975, M dof)] / M;
- the truth outside the filter's 3-sigma bound on < 1 % of the steps (all runs' steps pooled).

Horizontal position error and the touchdown's errors are reported (no target: the orbit knowledge
sets the first). Writes summary.json, summary.md and records.json into --out; prints the table.
Exit status: 1 on a runner error (as the Monte Carlo), 3 with --strict when a target is missed, else 0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Dict, List, Optional, Sequence

from .. import land_runner
from . import dispersions, runs

ROOT = str(land_runner.ROOT)

# The cut-off: slow descent ends at the engine's cut (4 m above the ground, fsw param cutoff height).
CUTOFF_PHASE = "slow_descent"
BRAKING_PHASE = "main_braking"
POINTS = ("ignition", "main_braking", "fast_adjustment", "coarse_avoidance", "fine_avoidance", "slow_descent",
          "touchdown")
QUANTITIES = ("alt_err_m", "vel_err_mps", "vertical_vel_err_mps", "horizontal_pos_err_m", "pos_err_m")
THREE_SIGMA_P = 99.73  # two-sided 3-sigma share of a Gaussian, in per cent

# Issue 12 section 4's targets: (name, point, quantity, limit, words).
ERROR_TARGETS = (
    ("cutoff_alt_err_m", CUTOFF_PHASE, "alt_err_m", 0.3, "altitude error at the 4 m cut-off"),
    ("cutoff_vel_err_mps", CUTOFF_PHASE, "vel_err_mps", 0.05, "velocity error at the 4 m cut-off"),
    ("main_braking_alt_err_m", BRAKING_PHASE, "alt_err_m", 10.0, "altitude error at the end of main braking"),
    ("main_braking_vel_err_mps", BRAKING_PHASE, "vel_err_mps", 0.3, "velocity error at the end of main braking"),
)
OUTSIDE_3SIGMA_LIMIT = 0.01  # issue 12: the truth outside 3-sigma on less than 1 % of the steps
NEES_BAND_P = 0.95


def percentile(xs: Sequence[float], p: float) -> float:
    """Linear interpolation between order statistics (numpy's default), p in per cent."""
    s = sorted(xs)
    if not s:
        return math.nan
    k = (len(s) - 1) * p / 100.0
    lo = int(math.floor(k))
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def stats(xs: Sequence[float]) -> Dict[str, float]:
    xs = [float(x) for x in xs if x is not None and math.isfinite(float(x))]
    if not xs:
        return {"n": 0}
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else 0.0
    return {"n": n, "mean": m, "sd": sd, "p50": percentile(xs, 50.0), "p99.7": percentile(xs, THREE_SIGMA_P),
            "max": max(xs)}


def chi2_band(dof: int, p: float = NEES_BAND_P) -> List[float]:
    """The two-sided p band of chi-square(dof)."""
    from scipy.stats import chi2

    a = (1.0 - p) / 2.0
    return [float(chi2.ppf(a, dof)), float(chi2.ppf(1.0 - a, dof))]


def nav_of(rec: Dict[str, object]) -> Optional[Dict[str, object]]:
    nav = rec.get("navigation")
    return nav if isinstance(nav, dict) else None


def analyse(records: List[Dict[str, object]]) -> Dict[str, object]:
    """The campaign's figures and targets from the run records (pure: tested on its own)."""
    good = [r for r in records if not r.get("error") and nav_of(r)]
    errors = {p: {q: stats([abs(float(nav_of(r)[p][q])) for r in good if p in nav_of(r)])  # type: ignore[index]
                  for q in QUANTITIES} for p in POINTS}
    sigma3 = {p: {q: stats([float(nav_of(r)[p][q]) for r in good if p in nav_of(r)])  # type: ignore[index]
                  for q in ("pos_3sigma_m", "vel_3sigma_mps")} for p in POINTS}
    targets: List[Dict[str, object]] = []
    for name, point, q, limit, words in ERROR_TARGETS:
        st = errors[point][q]
        value = st.get("p99.7", math.nan)
        targets.append({"name": name, "what": f"{words}, 3-sigma (p99.7 of the absolute error over the runs)",
                        "point": point, "quantity": q, "value": value, "max": st.get("max", math.nan),
                        "limit": limit, "op": "<=", "pass": bool(st.get("n")) and value <= limit})
    nees = [float(nav_of(r)["nees_mean"]) for r in good]  # type: ignore[index]
    dofs = {int(nav_of(r)["nees_dof"]) for r in good}  # type: ignore[index]
    dof = dofs.pop() if len(dofs) == 1 else 0
    m = len(nees)
    nees_out: Dict[str, object] = {"dof": dof, "runs": m, "per_run": stats(nees)}
    if m and dof:
        band = [x / m for x in chi2_band(m * dof)]
        one = chi2_band(dof)
        mean = sum(nees) / m
        nees_out.update({"campaign_mean": mean, "band": band, "per_run_band": one,
                         "runs_in_per_run_band": sum(1 for x in nees if one[0] <= x <= one[1]) / m})
        targets.append({"name": "nees_in_band", "what": f"time-averaged NEES ({dof} dof), mean of {m} runs, "
                        f"inside its {NEES_BAND_P:.0%} chi-square band", "value": mean, "lo": band[0], "limit": band[1],
                        "op": "in", "pass": band[0] <= mean <= band[1]})
    steps = [(float(nav_of(r)["outside_3sigma_fraction"]), int(nav_of(r)["steps"])) for r in good]  # type: ignore[index]
    total = sum(n for _, n in steps)
    pooled = sum(f * n for f, n in steps) / total if total else math.nan
    outside = {"pooled": pooled, "steps": total, "per_run": stats([f for f, _ in steps])}
    targets.append({"name": "outside_3sigma_fraction", "what": "share of steps with the truth outside the "
                    "filter's 3-sigma bound (all runs' steps pooled)", "value": pooled,
                    "max": outside["per_run"].get("max", math.nan), "limit": OUTSIDE_3SIGMA_LIMIT, "op": "<",
                    "pass": bool(total) and pooled < OUTSIDE_3SIGMA_LIMIT})
    return {"runs": len(records), "runs_with_navigation": len(good),
            "runner_errors": sum(1 for r in records if r.get("error")),
            "missing_navigation": [r["run_seed"] for r in records if not r.get("error") and not nav_of(r)],
            "landed": sum(1 for r in good if r.get("landed")),
            "all_gates": sum(1 for r in good if r.get("all_gates_pass")),
            "errors_abs": errors, "filter_3sigma": sigma3, "nees": nees_out, "outside_3sigma": outside,
            "targets": targets, "all_targets_pass": all(t["pass"] for t in targets)}


def _f(x: object, nd: int = 3) -> str:
    return f"{float(x):.{nd}f}" if isinstance(x, (int, float)) and math.isfinite(float(x)) else "-"  # type: ignore[arg-type]


def markdown_table(s: Dict[str, object]) -> str:
    """The targets table (also the generated block of docs/navigation.md)."""
    L = ["| target | measured | max over runs | limit | result |", "|---|---|---|---|---|"]
    for t in s["targets"]:  # type: ignore[union-attr]
        if t["op"] == "in":
            lim = f"[{_f(t['lo'], 2)}, {_f(t['limit'], 2)}]"
            mx = _f(s["nees"]["per_run"].get("max"), 2)  # type: ignore[index]
            val = _f(t["value"], 2)
        elif t["name"] == "outside_3sigma_fraction":
            lim, val, mx = f"< {100 * float(t['limit']):g} %", f"{100 * float(t['value']):.2f} %", \
                f"{100 * float(t['max']):.2f} %"
        else:
            lim, val, mx = f"<= {t['limit']:g}", _f(t["value"]), _f(t["max"])
        L.append(f"| {t['what']} | {val} | {mx} | {lim} | {'pass' if t['pass'] else 'FAIL'} |")
    L.append("")
    L.append("| absolute error over the runs, p99.7 / max | " + " | ".join(POINTS) + " |")
    L.append("|---|" + "---|" * len(POINTS))
    for q, label, nd in (("alt_err_m", "altitude [m]", 3), ("vel_err_mps", "velocity [m/s]", 4),
                         ("vertical_vel_err_mps", "vertical velocity [m/s]", 4),
                         ("horizontal_pos_err_m", "horizontal position [m]", 1), ("pos_err_m", "position [m]", 1)):
        cells = [f"{_f(s['errors_abs'][p][q].get('p99.7'), nd)} / {_f(s['errors_abs'][p][q].get('max'), nd)}"  # type: ignore[index]
                 for p in POINTS]
        L.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(L) + "\n"


def markdown(s: Dict[str, object]) -> str:
    p = s["params"]  # type: ignore[index]
    ne = s["nees"]  # type: ignore[index]
    L = [f"# Navigation accuracy campaign ({s['runs']} runs, base {p['base']}, seed {p['seed']})", "",
         f"Command: `{p['command']}` (git {p['git']}). {s['runs_with_navigation']} runs with a navigation section, "
         f"{s['runner_errors']} runner errors; {s['landed']} landed, {s['all_gates']} with every gate. "
         f"Targets: issue 12 section 4; {'every target met' if s['all_targets_pass'] else 'targets MISSED'}.", "",
         markdown_table(s)]
    if ne.get("runs"):
        L.append(f"NEES per run (time average, {ne['dof']} dof): median {_f(ne['per_run'].get('p50'), 2)}, "
                 f"p99.7 {_f(ne['per_run'].get('p99.7'), 2)}, max {_f(ne['per_run'].get('max'), 2)}; "
                 f"{100 * float(ne.get('runs_in_per_run_band', math.nan)):.1f} % of the runs inside the single-sample "
                 f"95 % band [{_f(ne['per_run_band'][0], 2)}, {_f(ne['per_run_band'][1], 2)}].")
    return "\n".join(L) + "\n"


def print_summary(s: Dict[str, object], out_dir: str) -> None:
    print(f"\nnav-campaign: {s['runs']} runs, {s['runner_errors']} runner errors, "
          f"{s['landed']} landed, {s['all_gates']} every gate")
    for t in s["targets"]:  # type: ignore[union-attr]
        lim = f"in [{t['lo']:.3g}, {t['limit']:.3g}]" if t["op"] == "in" else f"{t['op']} {t['limit']:g}"
        print(f"  {'PASS' if t['pass'] else 'FAIL'}  {t['name']:28s} {float(t['value']):.4g} (target {lim})")
    print(f"  summary: {os.path.relpath(out_dir, ROOT)}/summary.md, summary.json, records.json")


def git_describe() -> str:
    import subprocess

    try:
        return subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True, text=True,
                              timeout=10).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_json(path: str, obj: object) -> None:
    def clean(o: object) -> object:
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    with open(path, "w", encoding="utf-8") as f:
        json.dump(clean(obj), f, indent=1, allow_nan=False)
        f.write("\n")


def write_outputs(out_dir: str, records: List[Dict[str, object]], params: Dict[str, object]) -> Dict[str, object]:
    s = analyse(records)
    s["params"] = params
    write_json(os.path.join(out_dir, "records.json"), records)
    write_json(os.path.join(out_dir, "summary.json"), s)
    with open(os.path.join(out_dir, "summary.md"), "w", encoding="utf-8") as f:
        f.write(markdown(s))
    print_summary(s, out_dir)
    return s


def report_again(out_dir: str) -> int:
    """The summary again from a campaign's records (after a change of the analysis)."""
    with open(os.path.join(out_dir, "records.json"), encoding="utf-8") as f:
        records = json.load(f)
    with open(os.path.join(out_dir, "summary.json"), encoding="utf-8") as f:
        params = json.load(f)["params"]
    write_outputs(out_dir, records, params)
    return 0


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.montecarlo.navigation", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2014)
    ap.add_argument("--base", choices=("flat", "craters", "mix"), default="flat")
    ap.add_argument("--craters-fraction", type=float, default=0.2)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="build/nav_campaign")
    ap.add_argument("--land", default="build/bin/land")
    ap.add_argument("--timeout-s", type=float, default=120.0)
    ap.add_argument("--perilune", choices=dispersions.OPTIONAL_MODES, default="auto",
                    help="issue 13's perilune offsets, as the Monte Carlo's --perilune")
    ap.add_argument("--strict", action="store_true", help="exit 3 when a target is missed")
    ap.add_argument("--report", action="store_true", help="no runs: the summary again from --out's records.json")
    args = ap.parse_args(argv)
    if args.report:
        return report_again(os.path.abspath(os.path.join(ROOT, args.out)))
    if args.n < 1 or args.jobs < 1 or args.seed < 0:
        ap.error("--n >= 1, --jobs >= 1, --seed >= 0")
    land = os.path.abspath(os.path.join(ROOT, args.land))
    if not os.access(land, os.X_OK):
        sys.exit(f"nav-campaign: {args.land} not found or not executable (make all builds it)")
    out_dir = os.path.abspath(os.path.join(ROOT, args.out))
    if not out_dir.startswith(os.path.join(ROOT, "build") + os.sep):
        sys.exit(f"nav-campaign: --out must lie under build/ (got {args.out}): a previous campaign there is removed")
    try:
        optional = dispersions.resolve_optional(args.perilune, land)
    except (ValueError, RuntimeError) as e:
        ap.error(str(e))
    runs.clean_campaign(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    seeds = dispersions.run_seeds(args.seed, args.n)
    bases = [dispersions.base_of_run(i, args.base, args.craters_fraction) for i in range(args.n)]
    left_out = [n for n in dispersions.OPTIONAL_NAMES if n not in optional]
    print(f"nav-campaign: {args.n} runs on {args.base}, seed {args.seed}, {args.jobs} workers"
          + (f"; left out (the plant does not accept their keys, or off): {', '.join(left_out)}" if left_out else ""),
          flush=True)
    specs = [runs.RunSpec(**{**s.__dict__, "keep_trajectory": False})
             for s in runs.iter_specs(ROOT, out_dir, seeds, bases, land, args.timeout_s, None, optional, args.perilune)]
    t0 = time.monotonic()
    step = max(1, args.n // 10)
    done = [0]

    def progress(rec: Dict[str, object]) -> None:
        done[0] += 1
        if rec.get("error"):
            print(f"  RUNNER ERROR seed {rec['run_seed']} ({rec['base']}): {rec['error']}", flush=True)
        if done[0] % step == 0 or done[0] == args.n:
            print(f"  {done[0]}/{args.n} runs, {time.monotonic() - t0:.1f} s", flush=True)

    records = runs.run_pool(specs, args.jobs, progress)
    records.sort(key=lambda r: int(r["index"]))  # type: ignore[arg-type]
    params = {"n": args.n, "seed": args.seed, "base": args.base, "craters_fraction": args.craters_fraction,
                   "jobs": args.jobs, "perilune": args.perilune, "optional_emitted": list(optional),
                   "optional_left_out": left_out, "wall_s": time.monotonic() - t0, "git": git_describe(),
                   "command": f"make nav-campaign N={args.n} SEED={args.seed} BASE={args.base}"
                              + (f" PERILUNE={args.perilune}" if args.perilune != "auto" else "")}
    s = write_outputs(out_dir, records, params)
    if s["runner_errors"] or s["missing_navigation"]:
        print(f"nav-campaign: FAILED: {s['runner_errors']} runner error(s), "
              f"{len(s['missing_navigation'])} report(s) without a navigation section")  # type: ignore[arg-type]
        return 1
    if args.strict and not s["all_targets_pass"]:
        print("nav-campaign: --strict: a target is missed")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
