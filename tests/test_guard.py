"""The run-level guard: a breach stops the run with status unstable and a message naming the
criterion, the step, the time and the worst particle."""

import pytest
import xarray as xr

from sphflow.config import run_spec
from sphflow.run import EXIT_UNSTABLE, run


@pytest.mark.parametrize("overrides, criterion", [
    (["scene=dam_break", "solver.cfl=1.5"], "energy growing"),  # beyond the stable CFL
    (["scene=dam_break", "solver.c0=0.3"], "density out of band"),  # far too soft
    (["scene=wedge", "solver.c0_factor=1"], "density out of band"),
    (["scene=dam_break", "guard.dt_floor=0.9"], "time step collapsed"),
])
def test_breaches_stop_the_run_and_name_the_criterion(tmp_path, overrides, criterion):
    spec = run_spec([*overrides, "size=tiny", "output.progress=off"])
    outcome = run(spec, tmp_path)
    assert outcome.status == "unstable" and outcome.exit_code == EXIT_UNSTABLE
    assert criterion in outcome.message and "step" in outcome.message
    for name in ("particles.nc", "series.nc"):
        with xr.open_dataset(tmp_path / name) as ds:
            assert ds.attrs["status"] == "unstable"
            assert criterion in ds.attrs["status_message"]


def test_stable_runs_pass_every_criterion_and_store_no_nan(tmp_path):
    for scene in ("dam_break", "wedge", "wedge_forced", "hydrostatic"):
        out = tmp_path / scene
        out.mkdir()
        spec = run_spec([f"scene={scene}", "size=tiny", "output.progress=off", "t_end=0.01"])
        assert run(spec, out).status == "completed", scene
        with xr.open_dataset(out / "particles.nc") as p:
            for var in ("x", "y", "u", "v", "rho", "p"):
                assert bool(p[var].notnull().all())
