"""make docs-record: measure the slow and load-dependent numbers again (benchmarks, coverage, the
Cortex-M4F image, the sweeps of make analysis) and write them, stamped with the date, the commit, the
machine's load and the default landing of the code measured, into docs/data/perf.json."""
import datetime
import json
import os
import re
import statistics

from .blocks import ANALYSIS, MC_KEEP, MONTECARLO, NAV_CAMPAIGN
from .sources import CRATERS, DEFAULT, PERF, DocsError, landing_stamp, need


# ---------------------------------------------------------------- records (make docs-record)

def _stamp(src, how):
    commit = src.run(["git", "rev-parse", "--short", "HEAD"], "git").stdout.strip()
    # local changes to the code measured (not to the docs being written)
    dirty = src.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!docs", ":!README.md",
                     ":!tools/docs"], "git").stdout.strip()
    load = os.getloadavg()[0]
    return {"date": datetime.date.today().isoformat(),
            "how": f"{how} on commit {commit}{' + local changes' if dirty else ''}, "
                   f"load {load:.1f} on {os.cpu_count()} cores",
            "landing": landing_stamp(src.land()[2])}


def _grab(pattern, text, what):
    m = re.search(pattern, text, re.M)
    if not m:
        raise DocsError(f"{what}: no line matching {pattern!r} in its output")
    return m


def record_land(src):
    def walls(scenario, n):
        w = []
        for _ in range(n):
            w.append(src.land(scenario, fresh=True)[2]["wall_time_s"])
        return statistics.median(w)
    return {"default_wall_s": walls(DEFAULT, 5), "craters_wall_s": walls(CRATERS, 5), "runs": 5}


def record_bench_sil(src):
    src.run(["make", "--no-print-directory", "bench-sil"], "make bench-sil")
    return {"landing": src.json("build/bench/sil-landing.json", "bench-sil"),
            "with_logger": src.json("build/bench/sil-with-logger.json", "bench-sil")}


def record_bench_hazard(src):
    src.run(["make", "--no-print-directory", "bench-hazard"], "make bench-hazard")
    return src.json("build/hazard/bench/bench.json", "bench-hazard")


def record_bench_fsw(src):
    out = src.run(["make", "--no-print-directory", "bench-fsw"], "make bench-fsw").stdout
    m = _grab(r"^bench-fsw: mean (\d+) .* worst (\d+) ", out, "make bench-fsw")
    return {"mean": int(m.group(1)), "worst": int(m.group(2))}


def record_arm(src):
    out = src.run(["make", "--no-print-directory", "arm"], "make arm").stdout
    text = int(_grab(r"^arm: size  \.text (\d+) B", out, "make arm").group(1))
    ram = int(_grab(r"^arm: size  \.data \d+ B \+ \.bss \d+ B = (\d+) B", out, "make arm").group(1))
    stack = int(_grab(r"^arm: worst stack of the image: .* = (\d+) B", out, "make arm").group(1))
    return {"text_B": text, "ram_B": ram, "stack_B": stack}


def record_coverage(src):
    out = src.run(["make", "--no-print-directory", "coverage"], "make coverage").stdout
    lines = float(_grab(r"^coverage: total lines: ([0-9.]+)%", out, "make coverage").group(1))
    br = float(_grab(r"^coverage: total branches: ([0-9.]+)%", out, "make coverage").group(1))
    return {"lines_pct": lines, "branches_pct": br}


def record_analysis(src):
    src.run(["make", "--no-print-directory", "-s", "analysis"], "make analysis")
    (src.docs / ANALYSIS).write_text((src.root / "build/analysis/summary.csv").read_text())
    # the stamp (_stamp) holds the nominal landing it was measured on: docs-check refuses the record
    # once the code lands otherwise
    return {"file": ANALYSIS}


def record_montecarlo(src):
    s = src.json("build/montecarlo/summary.json", "the campaign's summary (run `make montecarlo` first)")
    keep = {k: s[k] for k in MC_KEEP if k in s}
    keep["params"] = {k: v for k, v in s.get("params", {}).items() if not isinstance(v, (list, dict))}
    rel = MONTECARLO
    stamp = _stamp(src, "build/montecarlo/summary.json of `make montecarlo`, copied by make docs-record")
    (src.docs / rel).write_text(json.dumps(dict(keep, recorded=stamp), indent=1) + "\n")
    return {"file": rel}


def record_nav_campaign(src):
    s = src.json("build/nav_campaign/summary.json", "the navigation campaign's summary (run `make nav-campaign` first)")
    stamp = _stamp(src, "build/nav_campaign/summary.json of `make nav-campaign`, copied by make docs-record")
    (src.docs / NAV_CAMPAIGN).write_text(json.dumps(dict(s, recorded=stamp), indent=1) + "\n")
    return {"file": NAV_CAMPAIGN}


def record_optimum_hover30(src):
    rel = "build/optimal/optimum_hover30.json"
    d = src.json(rel, "the 30 s hover optimum (run `.venv/bin/python -m tools.optimal.solve --hover-time 30 "
                      f"--out {rel}` first: about 6 min)")
    return {"fuel_kg": need(d, "landing", "fuel_kg", what=rel)}


RECORDS = {  # item: (function, how it is measured)
    "land": (record_land, "make docs-record"),
    "bench-sil": (record_bench_sil, "make docs-record"),
    "bench-hazard": (record_bench_hazard, "make docs-record"),
    "bench-fsw": (record_bench_fsw, "make docs-record"),
    "arm": (record_arm, "make docs-record"),
    "coverage": (record_coverage, "make docs-record"),
    "analysis": (record_analysis, "make docs-record"),
    "montecarlo": (record_montecarlo, "build/montecarlo/summary.json copied by make docs-record"),
    "optimum-hover30": (record_optimum_hover30, "build/optimal/optimum_hover30.json copied by make docs-record"),
    "nav-campaign": (record_nav_campaign, "build/nav_campaign/summary.json copied by make docs-record"),
}
# What `make docs-record` measures without ITEMS (the others need a slow run first: a campaign, a solve).
DEFAULT_RECORDS = ["land", "bench-sil", "bench-hazard", "bench-fsw", "arm", "coverage", "analysis"]
RECORD_KEY = {"land": "land_wall", "bench-sil": "bench_sil", "bench-hazard": "bench_hazard", "bench-fsw": "bench_fsw",
              "arm": "arm", "coverage": "coverage", "analysis": "analysis", "montecarlo": "montecarlo_record",
              "optimum-hover30": "optimum_hover30", "nav-campaign": "nav_campaign_record"}


def cmd_record(src, items):
    path = src.docs / PERF
    perf = json.loads(path.read_text())
    for item in items:
        fn, how = RECORDS[item]
        print(f"docs-record: {item} ...", flush=True)
        entry = fn(src)
        entry["recorded"] = _stamp(src, how)
        perf[RECORD_KEY[item]] = entry
        path.write_text(json.dumps(perf, indent=1) + "\n")
        print(f"docs-record: {item}: {json.dumps({k: v for k, v in entry.items() if k != 'recorded'})[:200]}")
    print(f"docs-record: wrote {PERF}; `make docs` renders it")


