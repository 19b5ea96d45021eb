import numpy as np
import pytest
import xarray as xr

from sphflow.config import run_spec
from sphflow.run import EXIT_UNSTABLE, run


@pytest.mark.parametrize("scene, parallel, tensile", [
    ("dam_break", "gather", 0.0), ("hydrostatic", "gather", 0.0), ("dam_break", "strips", 0.0),
    ("wedge", "strips", 0.0), ("wedge", "strips", 0.2), ("dam_break", "gather", 0.2),
    ("wedge", "blocks", 0.0)])
def test_particles_are_bitwise_identical_for_one_and_two_threads(tmp_path, scene, parallel,
                                                                   tensile):
    data = []
    for threads in (1, 2):
        spec = run_spec([f"scene={scene}", "size=tiny", "t_end=0.01", "output.dt=0.005",
                         f"threads={threads}", "output.progress=off",
                         f"solver.parallel={parallel}", f"solver.tensile={tensile}"])
        out = tmp_path / f"t{threads}"
        out.mkdir()
        assert run(spec, out).status == "completed"
        with xr.open_dataset(out / "particles.nc") as ds:
            data.append({k: ds[k].values.copy() for k in ("x", "y", "u", "v", "rho", "p")})
    for key in data[0]:
        np.testing.assert_array_equal(data[0][key], data[1][key])


def test_a_blow_up_stops_with_status_unstable_and_keeps_the_files(tmp_path):
    # a sound speed of 0.3 m/s is far too soft for a 0.3 m column: density leaves its band
    spec = run_spec(["scene=dam_break", "size=tiny", "solver.c0=0.3", "output.progress=off"])
    outcome = run(spec, tmp_path)
    assert outcome.status == "unstable"
    assert outcome.exit_code == EXIT_UNSTABLE
    assert "density" in outcome.message
    for name in ("particles.nc", "series.nc"):
        with xr.open_dataset(tmp_path / name) as ds:
            assert ds.attrs["status"] == "unstable"
            assert "density" in ds.attrs["status_message"]


def test_a_completed_run_reports_its_compressibility_error(tmp_path):
    spec = run_spec(["scene=dam_break", "size=tiny", "t_end=0.02", "output.progress=off"])
    assert run(spec, tmp_path).status == "completed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        dev = max(float(s.rho_max.max()) - 1000.0, 1000.0 - float(s.rho_min.min())) / 1000.0
        assert s.attrs["error_density_max"] == pytest.approx(dev, rel=1e-12)
        assert 0.0 < s.attrs["error_density_max"] < 0.05


_SIGNATURES = r"""
import json, sys, tempfile
from pathlib import Path
from numba.core.dispatcher import Dispatcher
from sphflow import run as R
from sphflow.config import run_spec
from sphflow.preflight import plan
from sphflow.simulation import Callback


def signatures():
    # every compiled (or cache-loaded) signature of every sphflow kernel in this process
    found = {}
    for name, mod in list(sys.modules.items()):
        if name.startswith("sphflow"):
            for obj in vars(mod).values():
                if isinstance(obj, Dispatcher):
                    found[obj.py_func.__module__ + "." + obj.__name__] = len(obj.overloads)
    return found


class Signatures(Callback):
    # first in the loop's list: its first call comes before every other callback's at t = 0,
    # its finalize after the last step's callbacks and before any other finalize
    def __init__(self):
        self.start = None
    def __call__(self, sim):
        if self.start is None:
            self.start = signatures()
    def finalize(self, sim):
        self.end = signatures()


spec = run_spec([*sys.argv[1:], "size=tiny", "t_end=0.004", "output.dt=0.002",
                 "output.surface_dt=0.001", "output.progress=log"])
p = plan(spec)
parts, body = R.build(p)
st, compile_s = R.make_stepper(p, parts, body)
with tempfile.TemporaryDirectory() as tmp:
    sim, record = R.simulation(spec, p, st, parts, Path(tmp), R.provenance(spec, p, parts),
                               compile_s)
    sig = Signatures()
    sim.callbacks.insert(0, sig)
    sim.run()
new = {k: sig.end[k] - sig.start.get(k, 0) for k in sig.end if sig.end[k] != sig.start.get(k, 0)}
print(json.dumps({"status": sim.status, "steps": sim.clock.step, "before": sum(sig.start.values()),
                  "new_in_loop": new}))
"""


@pytest.mark.parametrize("overrides", [
    ("scene=wedge",), ("scene=dam_break",),
    ("scene=wedge_forced", "solver.parallel=gather"),
    ("scene=dam_break_buchner", "solver.parallel=blocks", "solver.shifting=1"),
    ("scene=wedge", "scene.dof=planar", "solver.tensile=0.2", "solver.kernel=cubic")],
    ids=lambda o: " ".join(o))
def test_no_kernel_gains_a_signature_inside_the_time_loop(overrides):
    """Everything the loop calls is compiled (or loaded from Numba's cache) before its clock
    starts: by compile_core, the callbacks' and the scenes' warm-up. Counted, not timed: in a
    fresh process (so nothing another test compiled is there already), the signatures of
    every sphflow kernel at the loop's first callback and after its last step are the
    same."""
    import json
    import os
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    done = subprocess.run([sys.executable, "-c", _SIGNATURES, *overrides], capture_output=True,
                          text=True, timeout=900, cwd=root)
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["status"] == "completed" and result["steps"] > 5
    assert result["before"] > 10  # the core was there before the loop
    assert result["new_in_loop"] == {}


def test_a_run_leaves_numbas_thread_count_as_it_found_it(tmp_path):
    import numba

    before = numba.get_num_threads()
    spec = run_spec(["scene=hydrostatic", "size=tiny", "t_end=0.002", "threads=1",
                     "output.progress=off"])
    assert run(spec, tmp_path).status == "completed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        assert s.attrs["threads"] == 1  # it did run on one
    assert numba.get_num_threads() == before
