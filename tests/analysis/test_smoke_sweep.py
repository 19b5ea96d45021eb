"""CI smoke sweep: a tiny threads x size multirun, the analysis command and the notebooks."""

import csv
import math
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

pytestmark = pytest.mark.slow  # a whole sweep, its analyses and notebooks

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def smoke(smoke_sweep):
    return smoke_sweep


pytestmark = pytest.mark.xdist_group("smoke_sweep")


def test_speedup_analysis_writes_figure_and_finite_table(smoke):
    res = subprocess.run([sys.executable, "-m", "sphflow.analysis", "speedup", str(smoke)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert (smoke / "speedup.png").stat().st_size > 10_000
    rows = list(csv.DictReader((smoke / "speedup.csv").open()))
    assert len(rows) == 4  # two sizes x two thread counts
    for r in rows:
        assert math.isfinite(float(r["speedup"])) and float(r["speedup"]) > 0
        assert math.isfinite(float(r["efficiency"]))


def test_velocity_and_report_analysis(smoke):
    for kind, out in (("velocity", "velocity.png"), ("report", "runs.md"),
                      ("spacing", "spacing.md")):
        (smoke / out).unlink(missing_ok=True)  # the command must write it itself
        res = subprocess.run([sys.executable, "-m", "sphflow.analysis", kind, str(smoke)],
                             capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr
        assert (smoke / out).stat().st_size > 0


@pytest.mark.parametrize("name, outputs", [
    ("speedup", ["speedup.png"]),
    ("wedge_velocity", ["velocity.png", "particles.png"]),
    ("error_vs_runtime", ["error_vs_time.png"]),
])
def test_notebooks_run_on_the_smoke_sweep(smoke, name, outputs, monkeypatch):
    monkeypatch.setenv("SPHFLOW_SWEEP", str(smoke))
    monkeypatch.setenv("SPHFLOW_ERROR", "error_velocity_theory")
    path = ROOT / "analysis" / f"{name}.ipynb"
    for out in outputs:  # the notebook must write them itself
        (smoke / out).unlink(missing_ok=True)
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")  # stored clean
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    for out in outputs:
        assert (smoke / out).stat().st_size > 10_000, out  # a figure, not an empty file
