import json
import os
import subprocess
import sys

import pytest

from sphflow import precompile
from sphflow.config import ConfigError
from sphflow.core import cells, integrate, rates, strips

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_the_processes_come_from_the_environment_or_the_cores(monkeypatch):
    from sphflow.config import available_cores

    monkeypatch.delenv(precompile.ENV, raising=False)
    assert precompile.processes() == min(available_cores(), precompile.MOST)
    monkeypatch.setenv(precompile.ENV, "3")
    assert precompile.processes() == 3
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(precompile.ENV, bad)
        with pytest.raises(ConfigError, match=f"{precompile.ENV}='{bad}' is not allowed"):
            precompile.processes()


def test_shares_are_balanced_by_weight_with_the_heaviest_first():
    missing = [(d, (i,)) for i, d in enumerate([strips.fluid_rates_strips, cells.cell_keys,
                                                integrate.corrector, rates.wall_pressure,
                                                cells.counting_sort, cells.band_bounds])]
    groups = precompile.shares(missing, 2)
    assert sorted(sig for g in groups for _, sig in g) == [(i,) for i in range(6)]  # once each
    loads = [sum(precompile.weight(d) for d, _ in g) for g in groups]
    heaviest = max(precompile.weight(d) for d, _ in missing)
    assert abs(loads[0] - loads[1]) <= heaviest
    assert groups[0][0][0] is strips.fluid_rates_strips  # the strip loop (with its pair loop)
    assert precompile.weight(strips.fluid_rates_strips) > precompile.weight(cells.cell_keys)
    assert len(precompile.shares(missing[:1], 4)) == 1  # no empty shares


_RUN = r"""
import json, logging, sys, tempfile
from pathlib import Path
logging.basicConfig(level=logging.INFO)
import netCDF4, numpy as np
from sphflow.config import run_spec
from sphflow.run import run
with tempfile.TemporaryDirectory() as tmp:
    out = run(run_spec([*sys.argv[1:], "output.progress=off"]), Path(tmp))
    with netCDF4.Dataset(Path(tmp) / "particles.nc") as ds:
        data = {v: np.asarray(ds[v][:]).tobytes().hex() for v in ("x", "y", "p")}
print(json.dumps({"status": out.status, **data}))
"""


@pytest.mark.slow
def test_a_cold_run_compiled_on_two_processes_gives_the_serial_compilations_results(tmp_path):
    """With an empty cache, a run whose missing kernels two processes compiled writes the same
    particles, bit for bit, as the same run here (its kernels compiled serially, as the suite
    compiles them)."""
    import netCDF4
    import numpy as np

    from sphflow.config import run_spec
    from sphflow.run import run

    args = ["scene=hydrostatic", "size=tiny", "t_end=0.01", "output.dt=0.005"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), **{precompile.ENV: "2"})
    done = subprocess.run([sys.executable, "-c", _RUN, *args], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "kernels on 2 processes" in done.stderr  # it was cold, and shared out
    cold = json.loads(done.stdout.strip().splitlines()[-1])
    assert run(run_spec([*args, "output.progress=off"]), tmp_path).status == "completed"
    with netCDF4.Dataset(tmp_path / "particles.nc") as ds:
        here = {v: np.asarray(ds[v][:]).tobytes().hex() for v in ("x", "y", "p")}
    assert cold == {"status": "completed", **here}
