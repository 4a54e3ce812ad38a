"""Shared fixtures of the closed-loop tests: the repository root and the landing binary."""
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LAND = ROOT / "build" / "bin" / "land"


@pytest.fixture(scope="session")
def land_bin():
    if not LAND.exists():
        pytest.fail(f"{LAND} is missing: run `make` first (make test builds it)")
    return LAND


def run_land(land_bin, scenario, out_dir, *extra):
    """Run an in-process landing; returns (completed process, parsed report or None)."""
    import json
    proc = subprocess.run([str(land_bin), "--scenario", str(scenario), "--out", str(out_dir), "--quiet", *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    report_path = pathlib.Path(out_dir) / "report.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else None
    return proc, report
