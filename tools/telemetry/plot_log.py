#!/usr/bin/env python3
"""Plots and a Markdown report of a landing, from its LCM log alone.

    .venv/bin/python -m tools.telemetry.plot_log LOG --out DIR [--report-json FILE] [--run-json FILE] [--strict]
                                                 [--no-plots]

Writes DIR/{altitude,speed,thrust,mass,phases,ground_track,nav_errors}.png and DIR/report.md (per-phase table, gates,
touchdown, hazard answers, fault bits and counters of the last FSW_HK, LCM statistics, the plots).
--report-json (the run's report.json, optional): its numbers are cross-checked against the log's and the
per-phase end states are taken from it; run.json next to it (or --run-json) adds the run's LCM numbers.
Exit status: 0 written; 2 the log is missing, not an LCM log, corrupt or not a landing (message on
stderr); 3 bad report.json/run.json; 4 with --strict, the log and report.json disagree."""
import argparse
import json
import pathlib
import sys
import time

from .. import fswdefs
from .landing_log import LandingLog, LogError


class JsonError(Exception):
    pass


def _load_json(path, what):
    try:
        v = json.loads(pathlib.Path(path).read_text())
    except OSError as e:
        raise JsonError(f"cannot read {what} {path}: {e.strerror}") from e
    except json.JSONDecodeError as e:
        raise JsonError(f"{what} {path} is not valid JSON: {e}") from e
    if not isinstance(v, dict):
        raise JsonError(f"{what} {path} is not a JSON object")
    return v


def _fail(code, msg):
    print(f"plot_log: {msg}", file=sys.stderr)
    return code


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", help="LCM log of a landing (build/sil/landing.lcmlog)")
    ap.add_argument("--out", required=True, help="output directory (created)")
    ap.add_argument("--report-json", help="the run's report.json, to cross-check (optional; a missing file is noted)")
    ap.add_argument("--run-json", help="the run's run.json (default: next to --report-json, when there)")
    ap.add_argument("--strict", action="store_true", help="exit 4 when the log and report.json disagree")
    ap.add_argument("--no-plots", action="store_true", help="report.md only (no PNGs)")
    a = ap.parse_args(argv)

    t0 = time.monotonic()
    try:
        log = LandingLog.read(a.log)
    except LogError as e:
        return _fail(2, str(e))
    t_read = time.monotonic() - t0

    rj = rj_path = run = None
    try:
        if a.report_json:
            p = pathlib.Path(a.report_json)
            if p.exists():
                rj, rj_path = _load_json(p, "report.json"), p
            else:
                print(f"plot_log: note: {p} does not exist (the run wrote none): report from the log alone")
            rp = pathlib.Path(a.run_json) if a.run_json else p.parent / "run.json"
            if rp.exists():
                run = _load_json(rp, "run.json")
        elif a.run_json:
            run = _load_json(a.run_json, "run.json")
    except JsonError as e:
        return _fail(3, str(e))

    from . import report_md

    if rj is not None:
        why = report_md.report_json_problem(rj)
        if why:
            return _fail(3, f"{rj_path} is not a landing report.json: {why}")

    out = pathlib.Path(a.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        return _fail(2, f"cannot create {out}: {e.strerror}")
    try:
        names = fswdefs.phase_names()
    except RuntimeError as e:
        return _fail(2, str(e))
    if a.no_plots:
        paths, drawn = {}, {"elevation_maps": 0, "safety_maps": 0}
    else:
        from . import plots  # matplotlib only when plotting
        paths, drawn = plots.save_all(log, names, out)
    text, cc = report_md.build(log, paths, drawn, rj, run, rj_path)
    (out / "report.md").write_text(text)
    print(f"plot_log: {log.n_events} events ({log.size_bytes / 1e6:.1f} MB) read in {t_read:.2f} s; "
          f"{len(paths)} plots and report.md in {out}/ ({time.monotonic() - t0:.2f} s)")
    if log.summary is None:
        print("plot_log: note: no SIL_SUMMARY in the log (the run did not end normally)")
    if cc is not None:
        bad = cc.failures
        if bad:
            for w, lv, jv, tol, _ in bad:
                print(f"plot_log: DIFFERS {w}: log {lv!r}, report.json {jv!r} (tolerance {tol})", file=sys.stderr)
            if a.strict:
                return 4
        else:
            print(f"plot_log: cross-check with {rj_path}: {len(cc.rows)} quantities agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
