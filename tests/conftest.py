"""Fixtures shared across the test modules. The runs here are made once per test process
(a session fixture) and read by every test that needs them; the tests that share one carry
its ``xdist_group`` mark, so that under pytest-xdist (``--dist loadgroup``) they run in one
worker and the run is made once."""

import os
import subprocess
import sys

import pytest

from sphflow.config import run_spec
from tests.helpers import completed_run

# the suite runs a worker per core already: each run compiles what it lacks in its own process
# (tests/test_precompile.py sets its own), and so do the command lines the tests start
os.environ.setdefault("SPHFLOW_COMPILE_PROCESSES", "1")
# ...and each worker's runs, and the runs it starts, use every core too. GNU OpenMP (Numba's
# threading layer here) lets a thread that reaches the end of a parallel loop spin for the next
# one before it sleeps; with two such processes on two cores, each spins on the core the other
# needs, and the documents' commands took 2.5-3.6x as long side by side as alone. Threads that
# sleep at once cost a lone two-thread run 15-20% (docs/record/compile-time-and-the-test-suite.md),
# so this is the suite's setting, not the package's; it changes no result.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

TANK_GAUGES = ("[{name:L10,x:0.0,y:0.1},{name:L25,x:0.0,y:0.25},{name:R10,x:1.0,y:0.1},"
               "{name:B,x:0.5,y:0.0,size:0.1}]")


@pytest.fixture
def spec_for():
    """RunSpec from command-line style overrides, e.g. spec_for("scene=hydrostatic")."""
    return lambda *overrides: run_spec(overrides)


@pytest.fixture(scope="session")
def smoke_sweep(tmp_path_factory):
    """The CI smoke sweep: the default wedge, threads=1,2 x size=tiny,3000 to 4 ms, run by the
    command line (``sphflow -m``); its sweep directory."""
    cwd = tmp_path_factory.mktemp("smoke")
    res = subprocess.run([sys.executable, "-m", "sphflow.cli", "-m", "threads=1,2",
                          "size=tiny,3000", "t_end=0.004", "hydra.sweep.dir=sweep"],
                         cwd=cwd, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    return cwd / "sweep"


@pytest.fixture(scope="session")
def hydrostatic_tank(tmp_path_factory):
    """The hydrostatic tank at size tiny to its default end time, with four wall gauges
    (``TANK_GAUGES``: L10, L25, R10 and B, the bottom's, 0.1 m wide)."""
    return completed_run(tmp_path_factory.mktemp("tank"), "scene=hydrostatic", "size=tiny",
                         f"scene.gauges={TANK_GAUGES}")


@pytest.fixture(scope="session")
def forced_entry_30(tmp_path_factory):
    """The forced 30-degree entry without gravity at 25,000 particles to 26 ms (past the
    similarity window's start, before the chines wet)."""
    return completed_run(tmp_path_factory.mktemp("forced30"), "scene=wedge_forced",
                         "scene.deadrise=30", "scene.gravity=false", "size=25000",
                         "t_end=0.026")


def pytest_collection_modifyitems(config, items):
    """The slow tests first (a stable sort): pytest-xdist hands the tests out in this order, so
    the longest ones start early and the workers end together, rather than one worker running
    a long test begun last while the other waits."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
