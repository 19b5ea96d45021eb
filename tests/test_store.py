"""The NetCDF data contract of particles.nc and series.nc."""

import numpy as np
import pytest
import xarray as xr

from tests.helpers import completed_run
from sphflow import store
from sphflow.core.fields import FLUID
from sphflow.store import PARTICLE_VARS, SERIES_VARS, OutputFull, ParticleWriter, SeriesWriter

REQUIRED_ATTRS = ("sphflow_version", "numba_version", "scene", "threads", "size", "n_particles",
                  "n_fluid", "dx", "h", "c0", "status", "steps", "wall_time_s",
                  "compile_time_s", "particle_steps_per_s", "time_neighbours_s",
                  "time_rates_s", "time_integration_s", "time_output_s", "config")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return completed_run(tmp_path_factory.mktemp("run"), "scene=dam_break", "size=tiny",
                         "t_end=0.025", "output.dt=0.01")


def test_particles_nc_has_the_contract_variables(run_dir):
    with xr.open_dataset(run_dir / "particles.nc") as ds:
        assert set(PARTICLE_VARS) <= set(ds.data_vars)
        for name in PARTICLE_VARS:
            assert ds[name].dims == ("time", "particle")
            assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
        assert ds.kind.dims == ("particle",)
        assert set(np.unique(ds.kind.values)) <= {0, 1, 2}
        assert int((ds.kind == FLUID).sum()) == ds.attrs["n_fluid"]
        assert ds.sizes["particle"] == ds.attrs["n_particles"]
        for attr in REQUIRED_ATTRS:
            assert attr in ds.attrs, attr
        assert ds.attrs["status"] == "completed"
        assert np.isfinite(ds.x.values).all()


def test_snapshots_at_zero_every_output_dt_and_the_end(run_dir):
    with xr.open_dataset(run_dir / "particles.nc") as ds:
        np.testing.assert_allclose(ds.time.values, [0.0, 0.01, 0.02, 0.025], atol=1e-12)


def test_series_nc_has_one_sample_per_step(run_dir):
    with xr.open_dataset(run_dir / "series.nc") as s:
        for name in (*SERIES_VARS, "front_x"):
            assert s[name].dims == ("t",)
            assert s[name].attrs["units"] and s[name].attrs["long_name"]
        assert s.sizes["t"] == s.attrs["steps"] + 1
        assert np.all(np.diff(s.t.values) > 0)
        assert s.t.values[-1] == pytest.approx(0.025)
        np.testing.assert_allclose(s.mass.values, s.mass.values[0], rtol=1e-12)
        assert "error_front_rms" in s.attrs


def test_writers_leave_readable_files_before_close(tmp_path):
    kind = np.zeros(5, dtype=np.int8)
    pw = ParticleWriter(tmp_path / "particles.nc", kind, {"status": "running"})
    pw.write(0.0, {name: np.arange(5.0) for name in PARTICLE_VARS})
    sw = SeriesWriter(tmp_path / "series.nc", {}, {"status": "running"}, flush_every=2)
    for k in range(3):
        sw.append({"t": 0.1 * k, "step": k, "dt": 0.1})
    with xr.open_dataset(tmp_path / "particles.nc") as ds:
        assert ds.sizes["time"] == 1
    with xr.open_dataset(tmp_path / "series.nc") as s:
        assert s.sizes["t"] == 2  # the flushed samples
    pw.close()
    sw.close()
    with xr.open_dataset(tmp_path / "series.nc") as s:
        assert s.sizes["t"] == 3


def test_snapshot_fields_bypass_the_chunk_cache_new_and_appended(tmp_path):
    # a chunk is one snapshot of one field, written once: HDF5's cache (64 MB a field by
    # default) would only hold the last snapshots in memory until the file closes
    kind = np.zeros(5, dtype=np.int8)
    path = tmp_path / "particles.nc"
    for append in (None, 1):
        pw = ParticleWriter(path, kind, {"status": "running"}, append=append)
        pw.write(0.1 * pw.count, {name: np.arange(5.0) for name in PARTICLE_VARS})
        assert all(pw.ds[name].get_var_chunk_cache()[0] == 0 for name in PARTICLE_VARS)
        pw.close()
    with xr.open_dataset(path) as ds:
        assert ds.sizes["time"] == 2
        np.testing.assert_array_equal(ds["x"].values[1], np.arange(5.0))


def test_a_write_that_does_not_fit_is_refused_and_the_files_stay_readable(tmp_path,
                                                                          monkeypatch):
    kind = np.zeros(50, dtype=np.int8)
    pw = ParticleWriter(tmp_path / "particles.nc", kind, {"status": "running"})
    pw.write(0.0, {name: np.arange(50.0) for name in PARTICLE_VARS})
    sw = SeriesWriter(tmp_path / "series.nc", {}, {"status": "running"}, flush_every=100)
    sw.append({"t": 0.0, "step": 0, "dt": 0.1})
    sw.flush()
    sw.append({"t": 0.1, "step": 1, "dt": 0.1})
    # the disk fills up: less than the reserve left
    monkeypatch.setattr(store, "room", lambda path: (store.RESERVE // 2, "disk full"))
    with pytest.raises(OutputFull, match="no room for the next write of particles.nc"):
        pw.write(0.1, {name: np.arange(50.0) for name in PARTICLE_VARS})
    with pytest.raises(OutputFull, match="series.nc"):
        sw.close()  # the buffered sample does not fit; the file is closed all the same
    pw.set_attrs({"status": "failed"})
    pw.close()
    with xr.open_dataset(tmp_path / "particles.nc") as ds:
        assert ds.sizes["time"] == 1 and ds.attrs["status"] == "failed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        assert s.sizes["t"] == 1


def test_room_is_the_free_disk_space_or_the_file_size_limit_if_less(tmp_path, monkeypatch):
    import resource
    import shutil

    free = shutil.disk_usage(tmp_path).free
    limits = {}
    monkeypatch.setattr(resource, "getrlimit", lambda which: limits[which])
    limits[resource.RLIMIT_FSIZE] = (resource.RLIM_INFINITY, resource.RLIM_INFINITY)
    left, why = store.room(tmp_path / "x.nc")
    assert why == "disk full" and abs(left - free) < 100e6
    (tmp_path / "x.nc").write_bytes(b"0" * 1000)
    limits[resource.RLIMIT_FSIZE] = (5000, resource.RLIM_INFINITY)
    assert store.room(tmp_path / "x.nc") == (4000, "file-size limit, ulimit -f")
    limits[resource.RLIMIT_FSIZE] = (int(2 * free), resource.RLIM_INFINITY)  # more than free
    left, why = store.room(tmp_path / "x.nc")
    assert why == "disk full" and abs(left - free) < 100e6


def test_single_precision_and_compression_shrink_particles_nc_and_keep_the_values(tmp_path):
    rng = np.random.default_rng(1)
    n = 20_000
    kind = np.zeros(n, dtype=np.int8)
    snaps = [{name: 1000.0 + np.cumsum(rng.normal(0, 1e-3, n)) for name in PARTICLE_VARS}
             for _ in range(3)]
    sizes = {}
    for precision, level in (("double", 0), ("single", 0), ("double", 4)):
        path = tmp_path / f"{precision}{level}.nc"
        w = ParticleWriter(path, kind, {}, precision=precision, compression=level)
        for k, snap in enumerate(snaps):
            w.write(0.1 * k, snap)
        w.close()
        sizes[precision, level] = path.stat().st_size
        with xr.open_dataset(path) as ds:
            assert ds.x.dtype == (np.float32 if precision == "single" else np.float64)
            assert ds.time.dtype == np.float64
            want = snaps[2]["p"].astype(ds.p.dtype)
            np.testing.assert_array_equal(ds.p.values[2], want)
    data = 3 * len(PARTICLE_VARS) * n * 8
    assert sizes["single", 0] < 0.55 * sizes["double", 0] and sizes["double", 0] > data
    assert sizes["double", 4] < 0.9 * sizes["double", 0]


@pytest.mark.parametrize("override, key", [("output.precision=half", "output.precision"),
                                           ("output.compression=10", "output.compression"),
                                           ("output.compression=-1", "output.compression")])
def test_bad_output_precision_or_compression_names_the_key(override, key):
    from sphflow.config import ConfigError, run_spec

    with pytest.raises(ConfigError) as err:
        run_spec(["scene=dam_break", override])
    assert err.value.key == key


def test_surface_writer_buffers_records_and_writes_them_all(tmp_path):
    s = np.array([0.1, 0.2, 0.3])
    side = np.array([-1, 1, 1])
    w = store.SurfaceWriter(tmp_path / "surface.nc", s, side, {"v0": 5.0}, flush_every=3,
                            flush_seconds=1e9)
    for k in range(4):
        w.write(1e-3 * k, {name: np.full(3, float(k)) for name in store.SurfaceWriter.VARS})
    assert w.count == 3 and len(w.buffer) == 1  # the fourth is still in memory
    with xr.open_dataset(tmp_path / "surface.nc") as ds:  # another reader sees what is synced
        assert ds.sizes["time"] == 3
    cols = w.columns()  # flushes
    assert list(cols["time"]) == [0.0, 1e-3, 2e-3, 3e-3]
    assert cols["p"].shape == (4, 3) and list(cols["p"][:, 1]) == [0.0, 1.0, 2.0, 3.0]
    w.write(4e-3, {name: np.full(3, 4.0) for name in store.SurfaceWriter.VARS})
    w.close()  # writes what is left
    with xr.open_dataset(tmp_path / "surface.nc") as ds:
        assert ds.sizes["time"] == 5 and float(ds.z[4, 2]) == 4.0
