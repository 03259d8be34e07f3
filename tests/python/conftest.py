"""Shared by the Python tests: where the CLI and the shipped scenarios are (set by ctest)."""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = pathlib.Path(os.environ.get("SCENARIOS", ROOT / "scenarios"))
HEDGE = os.environ.get("HEDGE", str(ROOT / "build" / "hedge"))

# Small enough to plan in well under a second each on a loaded machine.
SMALL = ["thesis_exp1.yaml", "thesis_exp2.yaml", "thesis_exp3.yaml", "thesis_fig14.yaml"]


def scenario_files():
    return sorted(SCENARIOS.glob("*.yaml"))


def run_cli(*args, check=True):
    """Runs the hedge CLI; returns (exit status, stdout, stderr)."""
    p = subprocess.run([HEDGE, *map(str, args)], capture_output=True, text=True, timeout=120)
    if check and p.returncode != 0:
        raise AssertionError(f"hedge {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def without_timings(document):
    """A plan's JSON document without what depends on the clock."""
    doc = json.loads(document) if isinstance(document, str) else document
    doc["summary"] = {k: v for k, v in doc["summary"].items() if not k.endswith("_seconds")}
    if "bound" in doc:
        doc["bound"] = {k: v for k, v in doc["bound"].items() if k != "seconds"}
    return doc


@pytest.fixture(scope="session")
def scenarios_dir():
    return SCENARIOS


def pytest_configure(config):
    # Debian 12's distributed 2022.12 on tornado 6.2: a deprecation inside Dask, not ours.
    config.addinivalue_line("filterwarnings", "ignore:make_current is deprecated:DeprecationWarning")
