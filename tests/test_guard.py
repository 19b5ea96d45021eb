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


def test_a_scene_check_stops_the_run_with_its_own_name_and_worst_particle(tmp_path):
    from sphflow.guard import Guard
    from sphflow.simulation import Simulation
    from sphflow.state import Breach
    from tests.helpers import DX, cloud

    settings = {"rho_band": 0.2, "max_move": 0.5, "dt_floor": 1e-3, "energy_growth": 0.5}
    guard = Guard(settings, (-1.0, 1.0, -1.0), 3, DX,
                  checks=[lambda state: Breach("fluid in the lid", 2, 4) if state.step == 2
                          else None])
    sim = Simulation(cloud(n_side=8), 1.0, DX, [guard])
    assert sim.run() == "unstable" and sim.clock.step == 2
    assert sim.message.startswith("fluid in the lid: 2 fluid particles at step 2, t = ")
    assert f"worst particle {sim.stepper.ik[1, 4]} at x = " in sim.message
    assert guard.p_max > 0.0
