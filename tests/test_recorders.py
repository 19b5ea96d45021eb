"""The output callbacks: series rows on their stride and at the end, snapshots on physical
times and at the end, and the final record that closes the files."""

import netCDF4
import numpy as np
import pytest

from sphflow.recorders import (FLUID_TOTALS, RunRecord, SeriesRecorder, SnapshotWriter,
                               compressibility_error, series_variables)
from sphflow.simulation import Callback, Simulation
from sphflow.state import Observe
from sphflow.store import SERIES_VARS, ParticleWriter, SeriesWriter
from tests.helpers import DX, cloud


class _Scene:
    def score(self, series, state, surface=None):
        return {"error_test": float(len(series["t"]))}


class _Guard:
    p_max = 123.0


def _run(tmp_path, t_end, stride, stop_at=None):
    st = cloud(n_side=8)
    extra = Observe({"n_fast": ("1", "particles faster than 0.1 m/s")},
                    lambda s: {"n_fast": float(np.sum(np.hypot(s.u, s.v) > 0.1))})
    observers = [FLUID_TOTALS, extra]
    pw = ParticleWriter(tmp_path / "particles.nc", st.kind(), {"status": "running"})
    sw = SeriesWriter(tmp_path / "series.nc", series_variables(observers), {"status": "running"})
    series = SeriesRecorder(sw, observers, stride)
    snaps = SnapshotWriter(pw, 4e-4)
    callbacks = [series, snaps]
    if stop_at is not None:
        class Stop(Callback):
            def __call__(self, sim):
                if sim.clock.step == stop_at:
                    sim.stop("unstable", "test")
        callbacks.insert(0, Stop())
    record = RunRecord({"title": "test"}, (pw, sw), series, snaps, _Guard(), _Scene(),
                       {"rho_band": 0.2}, 1.5)
    sim = Simulation(st, t_end, DX, [*callbacks, record])
    sim.run()
    return sim


def test_series_variables_put_the_contract_first():
    names = list(series_variables([Observe({"extra": ("m", "x")}, None)]))
    assert names[:len(SERIES_VARS)] == list(SERIES_VARS) and names[-1] == "extra"


def test_rows_every_stride_and_the_last_state_once(tmp_path):
    sim = _run(tmp_path, 1e-3, stride=3)
    with netCDF4.Dataset(tmp_path / "series.nc") as s:
        steps = list(s["step"][:])
        dts = np.asarray(s["dt"][:])
        assert "n_fast" in s.variables and s["n_fast"].units == "1"
        assert s.getncattr("status") == "completed" and s.getncattr("error_test") == len(steps)
        assert s.getncattr("compile_time_s") >= 1.5 and s.getncattr("p_max") == 123.0
        assert s.getncattr("guard_rho_band") == 0.2
    last = sim.clock.step
    assert last % 3 != 0, "pick t_end so that the last step is off the stride"
    assert steps == [*range(0, last, 3), last]
    assert dts[0] == 0.0 and dts[-1] == sim.clock.dt > 0  # the real dt of the last step


def test_snapshots_on_the_interval_and_at_the_end(tmp_path):
    sim = _run(tmp_path, 1e-3, stride=1)
    with netCDF4.Dataset(tmp_path / "particles.nc") as p:
        times = list(p["time"][:])
    assert times[:3] == [0.0, 4e-4, 8e-4] and times[-1] == sim.clock.t == 1e-3


def test_a_stopped_run_records_its_last_state_but_no_scores(tmp_path):
    sim = _run(tmp_path, 1.0, stride=5, stop_at=3)
    with netCDF4.Dataset(tmp_path / "series.nc") as s, \
            netCDF4.Dataset(tmp_path / "particles.nc") as p:
        assert list(s["step"][:]) == [0, 3]
        assert p["time"][-1] == sim.clock.t
        assert s.getncattr("status") == "unstable" and "error_test" not in s.ncattrs()


def test_compressibility_error_is_the_largest_density_deviation():
    got = compressibility_error({"rho_min": np.array([995.0, 990.0]),
                                 "rho_max": np.array([1004.0, 1003.0])}, 1000.0)
    assert got["error_density_max"] == pytest.approx(0.01)
