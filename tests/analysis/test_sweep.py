import subprocess
import sys

import numpy as np
import pytest

from sphflow.analysis import failed_jobs, open_sweep


@pytest.fixture(scope="module")
def bad_sweep(tmp_path_factory):
    """A sweep of the tank in which one job has a bad value (t_end=-1)."""
    root = tmp_path_factory.mktemp("sweep")
    bad = [sys.executable, "-m", "sphflow.cli", "-m", "scene=hydrostatic", "size=tiny",
           "t_end=0.005,-1", "hydra.sweep.dir=bad"]
    res_bad = subprocess.run(bad, cwd=root, capture_output=True, text=True, timeout=600)
    return root, res_bad


@pytest.mark.xdist_group("smoke_sweep")
def test_open_sweep_has_one_row_per_job_with_the_swept_keys(smoke_sweep):
    table = open_sweep(smoke_sweep)
    assert len(table) == 4
    assert sorted(table["threads"].unique()) == [1, 2]
    assert set(table["size"].astype(str)) == {"tiny", "3000"}
    assert (table["status"] == "completed").all()
    assert np.isfinite(table["wall_time_s"]).all()


def test_a_bad_job_fails_alone_and_is_reported(bad_sweep):
    root, res = bad_sweep
    table = open_sweep(root / "bad")
    assert len(table) == 2
    ok = table[table["status"] == "completed"]
    assert len(ok) == 1
    failed = failed_jobs(table)
    assert list(failed["job"]) == ["1"]
    assert "t_end" in failed["status_message"].iloc[0]
