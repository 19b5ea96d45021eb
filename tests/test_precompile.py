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


def test_the_kernels_are_handed_out_heaviest_first():
    missing = [(d, (i,)) for i, d in enumerate([cells.cell_keys, strips.fluid_rates_strips,
                                                integrate.corrector, rates.wall_pressure,
                                                cells.counting_sort, cells.band_bounds])]
    order = precompile.heaviest_first(missing)
    assert sorted(sig for _, sig in order) == [(i,) for i in range(6)]  # once each
    weights = [precompile.weight(d) for d, _ in order]
    assert weights == sorted(weights, reverse=True)
    assert order[0][0] is strips.fluid_rates_strips  # the strip loop (with its pair loop)


_SHARE = r"""
import json, sys
import numba, numpy as np
from sphflow import precompile
from sphflow.core import cells, fields

a = np.zeros(4, dtype=np.int64)
f, ik = np.zeros((fields.NF, 4)), np.zeros((fields.NI, 4), dtype=np.int64)
kernels = [(cells.counting_sort, (a, a, a, a)), (cells.sorted_keys_of, (a, a, a)),
           (cells.band_bounds, (a, 2, 2, a)),
           (cells.cell_keys, (f, ik, 0.0, cells.Grid.over(0.0, 0.0, 1.0, 1.0, 0.5), a))]
missing = [(d, tuple(numba.typeof(x) for x in args)) for d, args in kernels]
if sys.argv[1] == "share":
    done = precompile.compile_on_processes(missing, [precompile._start_helper()])
    print(json.dumps(done))
else:  # a fresh process: every kernel loads from the cache
    for d, sig in missing:
        d.compile(sig)
    print(json.dumps([sum(d.stats.cache_hits.values()) for d, _ in missing]))
"""


def test_a_helper_and_this_process_compile_the_missing_kernels_once_each(tmp_path):
    """Both processes take kernels from one list (the helper its first as soon as it starts,
    this process the next), and every kernel ends up in the cache."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    done = [json.loads(subprocess.run([sys.executable, "-c", _SHARE, step], env=env, cwd=ROOT,
                                      capture_output=True, text=True, timeout=300,
                                      check=True).stdout.strip().splitlines()[-1])
            for step in ("share", "load")]
    compiled, hits = done
    assert sum(compiled) == 4 and min(compiled) >= 1, compiled
    assert hits == [1, 1, 1, 1]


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
