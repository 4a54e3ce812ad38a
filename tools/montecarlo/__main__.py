#!/usr/bin/env python3
"""Monte Carlo campaign of dispersed in-process landings (docs/montecarlo.md).

  python -m tools.montecarlo campaign --n 1000 --seed 2014 [--base craters|flat|mix] [--craters-fraction F]
                         [--runner pool|dask] [--jobs J] [--out build/montecarlo] [--tank-kg 1300]
  python -m tools.montecarlo run --run-seed S --base craters|flat [--out DIR]     (reproduce one run)
  python -m tools.montecarlo report [--out build/montecarlo]  (summary and plots again from records.json)

(from the repository root; the modules: dispersions, scenario_file, runs (one run, the pool and Dask
executors), summary (statistics, summary.md, plots).)

`campaign` flies each base scenario once undispersed (the nominal), then N dispersed runs across
all cores, and writes summary.json, summary.md, records.json and the plots into --out. Its exit
status is 1 on any runner error (crash, hang, bad exit status or report), else 0: a landing that
misses a gate is a result, reported, not an error (--strict makes it exit 3).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from typing import Dict, List

from .. import land_runner
from . import dispersions, runs, scenario_file, summary as mc_summary

ROOT = str(land_runner.ROOT)

# Assumed usable propellant at powered descent (docs/montecarlo.md, "Fuel margin": the brief gives
# the 2400 kg mass but no dry mass; a parameter to set, TANK_KG).
DEFAULT_TANK_KG = 1300.0


def git_describe() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                             timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return f"commit {rev}{' + local changes' if dirty else ''}" if rev else "no git"
    except (OSError, subprocess.SubprocessError):
        return "no git"


def _json_default(o: object) -> object:
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def _clean(o: object) -> object:
    """NaN/inf -> None, so the JSON is standard."""
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def write_json(path: str, obj: object) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(_clean(obj), f, indent=1, default=_json_default, allow_nan=False)
        f.write("\n")


def land_bin(args: argparse.Namespace) -> str:
    path = os.path.abspath(os.path.join(ROOT, args.land))
    if not os.access(path, os.X_OK):
        sys.exit(f"montecarlo: {args.land} not found or not executable (make all builds it)")
    return path


def run_nominal(base: str, out_dir: str, land: str, timeout_s: float) -> Dict[str, object]:
    """The base scenario undispersed: the reference of the campaign."""
    run_dir = os.path.join(out_dir, "nominal", base)
    os.makedirs(run_dir, exist_ok=True)
    scen = os.path.join(ROOT, runs.BASE_FILES[base])
    rec: Dict[str, object] = {"base": base, "error": None}
    try:
        p = land_runner.run(scen, run_dir, quiet=False, timeout_s=timeout_s, land_bin=land)
    except subprocess.TimeoutExpired:
        rec["error"] = "nominal run did not end"
        return rec
    with open(os.path.join(run_dir, "land.log"), "w", encoding="utf-8") as f:
        f.write(p.log)
    if p.returncode not in runs.LAND_EXIT:
        rec["error"] = f"land exit {p.returncode}: {p.stderr.strip()[-300:]}"
        return rec
    if p.report is None:
        rec["error"] = f"nominal {p.report_problem}"
        return rec
    try:
        rep = p.report
        rec.update({"fuel_kg": rep["fuel_kg"], "all_gates_pass": rep["all_gates_pass"], "touchdown": rep["touchdown"],
                    "gates": {g["name"]: g for g in rep["gates"]}})
    except (OSError, ValueError, KeyError, TypeError) as e:
        rec["error"] = f"nominal report unreadable: {type(e).__name__}: {e}"
    return rec


def write_report(out_dir: str, records: List[Dict[str, object]], nominal: Dict[str, Dict[str, object]],
                 params: Dict[str, object]) -> Dict[str, object]:
    """summary.json, summary.md, the plots, records.json, nominal.json; prints the summary."""
    summary = mc_summary.summarize(records, params, nominal)
    site_text = scenario_file.numbers_of(runs.base_text(ROOT, "flat"))
    site = (site_text["site.lat_deg"], site_text["site.lon_deg"],
            site_text["moon.radius_m"] + site_text["site.elevation_m"])
    try:
        params["plots"] = mc_summary.plots(records, summary, out_dir, site)
    except Exception as e:  # plots are a view; their failure is reported, the numbers stand
        params["plots"] = []
        print(f"montecarlo: plots failed: {type(e).__name__}: {e}", file=sys.stderr)
    write_json(os.path.join(out_dir, "records.json"), records)
    write_json(os.path.join(out_dir, "nominal.json"), nominal)
    write_json(os.path.join(out_dir, "summary.json"), summary)
    with open(os.path.join(out_dir, "summary.md"), "w", encoding="utf-8") as f:
        f.write(mc_summary.markdown(summary))
    print_summary(summary, out_dir)
    return summary


def cmd_report(args: argparse.Namespace) -> int:
    """Summary, Markdown and plots again from a campaign's records (after a change of the analysis)."""
    out_dir = os.path.abspath(os.path.join(ROOT, args.out))
    with open(os.path.join(out_dir, "records.json"), encoding="utf-8") as f:
        records = json.load(f)
    with open(os.path.join(out_dir, "nominal.json"), encoding="utf-8") as f:
        nominal = json.load(f)
    with open(os.path.join(out_dir, "summary.json"), encoding="utf-8") as f:
        params = json.load(f)["params"]
    if args.tank_kg is not None:
        params["tank_kg"] = args.tank_kg
    write_report(out_dir, records, nominal, params)
    return 0


def cmd_campaign(args: argparse.Namespace) -> int:
    land = land_bin(args)
    if args.n < 1:
        sys.exit("montecarlo: --n must be >= 1")
    jobs = args.jobs or os.cpu_count() or 1
    out_dir = os.path.abspath(os.path.join(ROOT, args.out))
    if not out_dir.startswith(os.path.join(ROOT, "build") + os.sep):
        sys.exit(f"montecarlo: --out must lie under build/ (got {args.out}): a previous campaign there is removed")
    runs.clean_campaign(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    seeds = dispersions.run_seeds(args.seed, args.n)
    bases = [dispersions.base_of_run(i, args.base, args.craters_fraction) for i in range(args.n)]
    used_bases = sorted(set(bases))
    left_out = [n for n in dispersions.OPTIONAL_NAMES if n not in args.optional]
    if left_out:
        print(f"montecarlo: left out (--perilune {args.perilune}: the plant does not accept their keys, or off): "
              f"{', '.join(left_out)}", flush=True)
    print(f"montecarlo: {args.n} runs ({', '.join(f'{b} {bases.count(b)}' for b in used_bases)}), campaign seed "
          f"{args.seed}, runner {args.runner}, {jobs} workers, output {os.path.relpath(out_dir, ROOT)}/", flush=True)
    t0 = time.monotonic()
    nominal = {b: run_nominal(b, out_dir, land, args.timeout_s) for b in used_bases}
    specs = list(runs.iter_specs(ROOT, out_dir, seeds, bases, land, args.timeout_s, args.only, args.optional,
                                 args.perilune))
    done = [0]
    step = max(1, args.n // 10)

    def progress(rec: Dict[str, object]) -> None:
        done[0] += 1
        if rec.get("error"):
            print(f"  RUNNER ERROR run {rec['index']} seed {rec['run_seed']} ({rec['base']}): {rec['error']}\n"
                  f"    reproduce: {rec['reproduce']}", flush=True)
        if done[0] % step == 0 or done[0] == args.n:
            print(f"  {done[0]}/{args.n} runs, {time.monotonic() - t0:.1f} s", flush=True)

    if args.runner == "dask":
        records = runs.run_dask(specs, jobs, progress, args.dask_address)
    else:
        records = runs.run_pool(specs, jobs, progress)
    wall_s = time.monotonic() - t0
    records.sort(key=lambda r: int(r["index"]))  # type: ignore[arg-type]
    if len(records) != args.n:
        print(f"montecarlo: {len(records)} records for {args.n} runs", file=sys.stderr)
        return 1

    craters_text = runs.base_text(ROOT, "craters")
    safety = scenario_file.numbers_of(craters_text)
    params: Dict[str, object] = {
        "n": args.n, "seed": args.seed, "base": args.base, "craters_fraction": args.craters_fraction,
        "disperse": list(args.only) if args.only is not None else "all",
        "perilune": args.perilune, "optional_emitted": list(args.optional),
        "optional_left_out": [n for n in dispersions.OPTIONAL_NAMES if n not in args.optional],
        "runner": args.runner, "jobs": jobs, "tank_kg": args.tank_kg, "wall_s": wall_s, "git": git_describe(),
        "max_slope_deg": safety.get("safety.max_slope_deg", 8.0),
        "max_roughness_m": safety.get("safety.max_roughness_m", 0.2),
        "command": " ".join(["python -m tools.montecarlo"] + sys.argv[1:]),
        "dispersions": [{"name": d.name, "keys": list(d.keys), "distribution": d.distribution, "unit": d.unit,
                         "source": d.source, "bases": list(d.bases)} for d in dispersions.DISPERSIONS],
    }
    summary = write_report(out_dir, records, nominal, params)
    # Keep the trajectories of the failures (at most 50) and of the worst cases; delete the rest.
    keep = {int(f["index"]) for f in summary["failures"][:50]}  # type: ignore[index]
    by_seed = {(r["run_seed"], r["base"]): int(r["index"]) for r in records}  # type: ignore[arg-type]
    for rows in summary["worst"].values():  # type: ignore[union-attr]
        for w in rows[:3]:
            keep.add(by_seed[(w["run_seed"], w["base"])])
    print(f"  trajectories kept (failures, worst cases): {runs.prune_trajectories(ROOT, records, keep)}")
    nominal_errors = [b for b, v in nominal.items() if v.get("error")]
    if summary["runner_errors"] or nominal_errors:
        print(f"montecarlo: FAILED: {summary['runner_errors']} runner error(s)"
              + (f", nominal run(s) failed: {', '.join(nominal_errors)}" if nominal_errors else ""))
        return 1
    if args.strict and summary["success"].get("rate") != 1.0:  # type: ignore[union-attr]
        print("montecarlo: --strict: not every run succeeded")
        return 3
    return 0


def print_summary(s: Dict[str, object], out_dir: str) -> None:
    p = s["params"]
    print(f"\nmontecarlo: {s['runs']} runs in {p['wall_s']:.1f} s wall ({p['jobs']} workers, {p['runner']}); "  # type: ignore[index]
          f"runner errors {s['runner_errors']}")
    for b, v in s["nominal"].items():  # type: ignore[union-attr]
        if v.get("error"):
            print(f"  nominal {b}: ERROR {v['error']}")
        else:
            print(f"  nominal {b}: fuel {v['fuel_kg']:.2f} kg, gates {'all met' if v['all_gates_pass'] else 'failed: ' + ', '.join(v['failed_gates'])}, "
                  f"site {'safe' if v['safe'] else 'UNSAFE'}")
    bases = ["all"] + list(s["runs_by_base"])  # type: ignore[arg-type]
    print(f"  {'criterion':44s}" + "".join(f"{b:>20s}" for b in bases))
    for k, row in s["criteria"].items():  # type: ignore[union-attr]
        cells = []
        for b in bases:
            c = row.get(b)
            cells.append(f"{c['pass']}/{c['n']} {100 * c['rate']:6.1f}%" if c and c["n"] else "-")
        print(f"  {k:44s}" + "".join(f"{c:>20s}" for c in cells))
    fu = s["fuel"]["used"]  # type: ignore[index]
    if fu.get("n"):  # type: ignore[union-attr]
        f = s["fuel"]
        print(f"  fuel used: mean {fu['mean']:.2f} kg, sd {fu['sd']:.2f}, p99 {fu['p99']:.2f}, max {fu['max']:.2f} kg "
              f"(brief nominal {f['brief_nominal_kg']:g} kg, tank {f['tank_kg']:g} kg: smallest margin "  # type: ignore[index]
              f"{f['margin_to_tank_kg']['min']:.1f} kg)")  # type: ignore[index]
    tg = s.get("target") or {}
    for label, k in (("aim point to the target", "aim_point_distance_to_target_m"),
                     ("touchdown to the target", "touchdown_distance_to_target_m")):
        st = tg.get(k) or {}  # type: ignore[union-attr]
        if st.get("n"):  # type: ignore[union-attr]
            print(f"  {label}: mean {st['mean']:.1f} m, p99 {st['p99']:.1f} m, max {st['max']:.1f} m "  # type: ignore[index]
                  f"({st['n']} runs)")
    if s["failure_causes"]:
        print("  failures by cause:")
        for c in s["failure_causes"][:10]:  # type: ignore[index]
            print(f"    {c['count']:5d}  {c['failed']}")
        print("  most severe failures (reproduce with the command shown):")
        for fl in s["failures"][:5]:  # type: ignore[index]
            print(f"    seed {fl['run_seed']} ({fl['base']}): {fl['cause']}\n      {fl['reproduce']}")
    sc = s["success"]
    if sc:
        print(f"  SUCCESS RATE {sc['pass']}/{sc['n']} = {100 * sc['rate']:.1f} % "  # type: ignore[index]
              f"(95 % lower bound {100 * sc['rate_95_low']:.1f} %)")  # type: ignore[index]
    print(f"  summary: {os.path.relpath(out_dir, ROOT)}/summary.md, summary.json, records.json, plots")


def cmd_run(args: argparse.Namespace) -> int:
    """Reproduce one run: the same scenario file, land with its full output."""
    land = land_bin(args)
    out_dir = os.path.abspath(os.path.join(ROOT, args.out or f"build/montecarlo/repro/{args.base}-{args.run_seed}"))
    os.makedirs(out_dir, exist_ok=True)
    scen = os.path.join(out_dir, "scenario.toml")
    d = runs.write_scenario(ROOT, args.run_seed, args.base, scen, args.only, args.optional, args.perilune)
    print(f"montecarlo: run seed {args.run_seed} on {runs.BASE_FILES[args.base]}; scenario {os.path.relpath(scen, ROOT)}")
    for k, v in d.values.items():
        print(f"  {k:32s} {v}")
    cmd = land_runner.command(scen, out_dir, quiet=False, land_bin=land)
    print("  " + " ".join(os.path.relpath(c, ROOT) for c in cmd), flush=True)
    rc = land_runner.run(scen, out_dir, quiet=False, capture=False, timeout_s=None, land_bin=land).returncode
    print(f"land exit {rc}: {runs.LAND_EXIT.get(rc, 'runner error')}")
    return rc


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.montecarlo", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("campaign", help="N dispersed landings across all cores")
    c.add_argument("--n", type=int, default=1000)
    c.add_argument("--seed", type=int, default=2014, help="campaign seed (the run seeds follow from it)")
    c.add_argument("--base", choices=("craters", "flat", "mix"), default="craters")
    c.add_argument("--craters-fraction", type=float, default=0.2, help="with --base mix: share of crater runs")
    c.add_argument("--runner", choices=("pool", "dask"), default="pool")
    c.add_argument("--dask-address", default=None, help="an existing Dask scheduler (default: a LocalCluster)")
    c.add_argument("--jobs", type=int, default=0, help="workers (default: every core)")
    c.add_argument("--out", default="build/montecarlo")
    c.add_argument("--tank-kg", type=float, default=DEFAULT_TANK_KG)
    c.add_argument("--timeout-s", type=float, default=120.0, help="wall-time limit of one landing")
    c.add_argument("--land", default="build/bin/land")
    c.add_argument("--strict", action="store_true", help="exit 3 unless every run succeeds")
    c.add_argument("--disperse", default="all", help="comma-separated dispersions to draw (default all): "
                   + ",".join(dispersions.NAMES))
    r = sub.add_parser("run", help="reproduce one run from its seed")
    r.add_argument("--run-seed", type=int, required=True)
    r.add_argument("--base", choices=("craters", "flat"), required=True)
    r.add_argument("--out", default=None)
    r.add_argument("--land", default="build/bin/land")
    r.add_argument("--disperse", default="all", help="as the campaign's --disperse")
    perilune_help = "issue 13's perilune offsets (orbit.along_track_offset_deg, orbit.cross_track_offset_m): " \
        "auto (default) draws them when the plant accepts the keys, on requires it, off leaves them out"
    for sp in (c, r):
        sp.add_argument("--perilune", choices=dispersions.OPTIONAL_MODES, default="auto", help=perilune_help)
    rp = sub.add_parser("report", help="summary and plots again from a campaign's records.json")
    rp.add_argument("--out", default="build/montecarlo")
    rp.add_argument("--tank-kg", type=float, default=None)
    args = ap.parse_args(argv)
    if args.cmd in ("campaign", "run"):
        args.only = None if args.disperse == "all" else tuple(x for x in args.disperse.split(",") if x)
        try:
            dispersions.check_names(args.only)
        except ValueError as e:
            ap.error(str(e))
        try:
            args.optional = dispersions.resolve_optional(args.perilune, land_bin(args))
        except (ValueError, RuntimeError, OSError, subprocess.TimeoutExpired) as e:
            ap.error(str(e))
    if args.cmd == "report":
        return cmd_report(args)
    if args.cmd == "campaign":
        if args.seed < 0 or not 0.0 <= args.craters_fraction <= 1.0 or args.tank_kg <= 0 or args.timeout_s <= 0:
            ap.error("--seed >= 0, --craters-fraction in [0, 1], --tank-kg > 0, --timeout-s > 0")
        return cmd_campaign(args)
    if args.run_seed < 0:
        ap.error("--run-seed must be >= 0")
    return cmd_run(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
