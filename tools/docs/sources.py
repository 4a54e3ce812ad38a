"""Where the docs' numbers come from: the programs and make targets of the repository, run once per
invocation (subprocess; build/bin/land through tools.land_runner, the one runner of land), and the
committed records."""
import csv
import json
import os
import pathlib
import re
import subprocess

from .. import land_runner

HERE = pathlib.Path(__file__).resolve().parent
DOC_FILES = ("README.md", "docs/results.md", "docs/montecarlo.md", "docs/navigation.md")
DEFAULT = "sil/scenarios/default.toml"
CRATERS = "sil/scenarios/craters.toml"
OPTIMUM = "tools/optimal/optimum.json"
PERF = "docs/data/perf.json"


class DocsError(Exception):
    """A program the docs come from failed, or its output is not what the renderer expects."""


class NoRecord(Exception):
    """The record a block would be rendered from does not exist (yet): the block stays "recorded"."""


class Sources:
    """Runs each program once per invocation and keeps its output."""

    def __init__(self, root, docs_root=None):
        self.root = pathlib.Path(root).resolve()
        self.docs = pathlib.Path(docs_root or root).resolve()  # the Markdown files and docs/data/
        self._cache = {}

    def run(self, cmd, what):
        env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
        p = subprocess.run(cmd, cwd=self.root, env=env, capture_output=True, text=True)
        if p.returncode != 0:
            raise DocsError(f"{what}: `{' '.join(cmd)}` exited {p.returncode}:\n{_tail(p.stdout + p.stderr)}")
        return p

    def land_bin(self):
        return self.root / "build" / "bin" / "land"

    def _once(self, key, fn):
        if key not in self._cache:
            self._cache[key] = fn()
        return self._cache[key]

    def land(self, scenario=DEFAULT, fsw_set=(), fresh=False):
        """(command as printed, stdout, report) of an in-process landing (fresh: fly it again)."""
        def go():
            tag = pathlib.Path(scenario).stem + "".join("-" + s.replace("=", "") for s in fsw_set)
            sets = dict(s.split("=", 1) for s in fsw_set)
            shown = " ".join(["build/bin/land", "--scenario", scenario, *(a for s in fsw_set for a in ("--fsw-set", s))])
            try:
                r = land_runner.run(scenario, self.root / "build" / "docs" / f"land-{tag}", fsw_set=sets, quiet=False,
                                    timeout_s=None, land_bin=self.land_bin(), cwd=self.root)
            except land_runner.LandMissing as e:
                raise DocsError(f"landing: {e}") from None
            if r.report is None:
                why = r.report_problem or f"exited {r.returncode} ({r.outcome})"
                raise DocsError(f"landing: `{shown}` {why}:\n{_tail(r.log)}")
            return shown, r.stdout, r.report
        if fresh:
            self._cache.pop(("land", scenario, tuple(fsw_set)), None)
        return self._once(("land", scenario, tuple(fsw_set)), go)

    def fsw_keys(self):
        """{name: (default, unit)} of the flight software's parameters (`land --fsw-keys`)."""
        def go():
            keys = {k.name: (k.default, k.unit) for k in land_runner.fsw_keys(self.land_bin())}
            if not keys:
                raise DocsError("`build/bin/land --fsw-keys` listed no parameters")
            return keys
        return self._once("fsw_keys", go)

    def make(self, target, output, what):
        """Run `make TARGET` and read one of its output files (JSON or CSV)."""
        def go():
            self.run(["make", "--no-print-directory", "-s", target], what)
            if output.endswith(".csv"):
                with open(self.root / output, newline="") as f:
                    return list(csv.DictReader(f))
            return self.json(output, what)
        return self._once(("make", target), go)

    def json(self, rel, what, base=None):
        path = (base or self.root) / rel
        try:
            return json.loads(path.read_text())
        except FileNotFoundError:
            raise DocsError(f"{what}: {rel} does not exist") from None
        except json.JSONDecodeError as e:
            raise DocsError(f"{what}: {rel} is not JSON: {e}") from None

    def optimum(self):
        """The committed optimum (`make optimum`): tools/optimal/optimum.json, or wherever the Makefile's
        OPTIMUM variable now points (the tools may move)."""
        def go():
            rel = OPTIMUM
            if not (self.root / rel).exists():
                db = self.run(["make", "-pn", "--no-print-directory", "orbit"], "make's database").stdout
                m = re.search(r"^OPTIMUM :?= *(\S+)$", db, re.M)
                rel = m.group(1) if m else rel
            return rel, self.json(rel, "the optimum (make optimum)")
        return self._once("optimum", go)

    def record(self, rel=PERF):
        return self._once(("record", rel), lambda: self.json(rel, "recorded results", self.docs))


def _tail(text, lines=15):
    return "\n".join(text.strip().split("\n")[-lines:])


def phase_map(report):
    return {p["name"]: p for p in report["phases"]}


def need(d, *keys, what="report"):
    """d[k1][k2]... with a clear error when a field is missing."""
    cur = d
    for k in keys:
        if not isinstance(cur, dict) or k not in cur:
            raise DocsError(f"{what}: no field {'.'.join(map(str, keys))}")
        cur = cur[k]
    return cur


def landing_stamp(report):
    """What identifies the flight code a record was measured on, cheaply: its default landing."""
    return {k: round(report[k], 4) for k in ("fuel_kg", "duration_s")}


def same_landing(a, b):
    return all(abs(a[k] - b[k]) <= 0.005 for k in ("fuel_kg", "duration_s"))

