"""Pressure gauges: their configuration, their place on the walls and bodies, the readings in
series.nc, the surface file of a body, and both bitwise the same on 1 and 2 threads."""

import numpy as np
import pytest
import xarray as xr

from sphflow.config import ConfigError, run_spec
from sphflow.gauges import Gauges, parse_gauges, wall_locator
from sphflow.run import run


@pytest.mark.parametrize("items, key", [
    ([{"name": "a", "x": 0.0, "y": 0.1}, {"name": "a", "x": 0.0, "y": 0.2}], "[1].name"),
    ([{"name": "a", "s": 0.1, "side": "port"}], "[0].side"),
    ([{"name": "a", "x": 0.0, "y": 0.1, "size": -0.01}], "[0].size"),
    ([{"name": "a", "x": 0.0, "y": 0.1, "depth": 1}], "[0].depth"),
    ([{"name": "a", "x": "left", "y": 0.1}], "[0].x"),
])
def test_a_bad_gauge_is_named_in_one_line(items, key):
    with pytest.raises(ConfigError) as err:
        parse_gauges(items)
    assert err.value.key == "scene.gauges" + key and "\n" not in str(err.value)


def test_wall_gauges_sit_on_the_laid_out_faces_and_off_wall_points_are_refused():
    specs = parse_gauges([{"name": "L", "x": 0.0, "y": 0.1},
                          {"name": "R", "x": 2.0, "y": 0.2},
                          {"name": "B", "x": 0.5, "y": 0.0}])
    locate = wall_locator(specs, width=2.0, layout_width=1.99, height=1.0)
    x, y, tx, ty, ax, ay = locate(None)
    np.testing.assert_allclose(x, [0.0, 1.99, 0.5])  # the right face as laid out
    np.testing.assert_allclose(np.c_[tx, ty], [[0, 1], [0, 1], [1, 0]])  # along each face
    with pytest.raises(ConfigError, match="on a wall"):
        wall_locator(parse_gauges([{"name": "M", "x": 1.0, "y": 0.5}]), 2.0, 1.99, 1.0)
    with pytest.raises(ConfigError, match="no body"):
        wall_locator(parse_gauges([{"name": "W", "s": 0.1, "side": "left"}]), 2.0, 1.99, 1.0)


class _Probe:
    """A state whose pressure is 100 y Pa where y < 0.5 and dry above, read as
    ``State.gauges`` reads (each gauge the mean of its sample points, a dry one 0; the compiled
    reading is checked against this in tests/core/test_probe.py)."""

    def gauges(self, x, y, tx, ty, ax, ay, offsets, owner, count):
        py = y[owner] + offsets * ty[owner]
        return np.bincount(owner, weights=np.where(py < 0.5, 100.0 * py, 0.0)) / count


def test_a_sensor_averages_its_footprint_and_a_dry_part_reads_zero():
    specs = parse_gauges([{"name": "point", "x": 0.0, "y": 0.3},
                          {"name": "sensor", "x": 0.0, "y": 0.3, "size": 0.2},
                          {"name": "half_dry", "x": 0.0, "y": 0.5, "size": 0.2}])
    gauges = Gauges(specs, wall_locator(specs, 1.0, 1.0, 1.0), dx=0.01)
    p, x, y = gauges.read(_Probe())
    assert p[0] == pytest.approx(30.0)
    assert p[1] == pytest.approx(30.0)  # a linear field: the footprint's mean is the centre's
    assert p[2] == pytest.approx(0.5 * 100.0 * 0.45)  # the wet half's mean, the dry half 0


@pytest.mark.slow
@pytest.mark.xdist_group("hydrostatic_tank")
def test_wall_gauges_of_a_tank_at_rest_read_the_hydrostatic_pressure(hydrostatic_tank):
    # the gauges of conftest.TANK_GAUGES
    with xr.open_dataset(hydrostatic_tank / "series.nc") as s:
        assert list(s.gauge.values) == ["L10", "L25", "R10", "B"]
        assert s.gauge_p.dims == ("t", "gauge") and s.gauge_p.units == "Pa"
        depth = s.attrs["water_depth"]
        late = s.t >= 0.5 * float(s.t[-1])
        got = s.gauge_p[late].mean("t").values
    want = 1000.0 * 9.81 * (depth - np.array([0.1, 0.25, 0.1, 0.0]))
    np.testing.assert_allclose(got, want, rtol=0.05)  # within 5% once settled


@pytest.mark.slow
def test_gauges_and_the_surface_file_are_bitwise_the_same_on_1_and_2_threads(tmp_path):
    data = []
    for threads in (1, 2):
        out = tmp_path / str(threads)
        out.mkdir()
        spec = run_spec(["scene=wedge_forced", "size=tiny", "t_end=0.004", f"threads={threads}",
                         "output.progress=off", "output.surface_dt=0.0002"])
        assert run(spec, out).status == "completed"
        with xr.open_dataset(out / "series.nc") as s, \
                xr.open_dataset(out / "surface.nc") as f:
            data.append((s.gauge_p.values.copy(), f.p.values.copy(), f.z.values.copy()))
            assert f.sizes["time"] >= 15 and f.attrs["deadrise"] == 20.0
            assert s.attrs["time_surface_s"] > 0.0  # its own timer
            assert np.abs(np.diff(f.s.values[f.side.values > 0])).max() <= f.attrs["dx"]
    for a, b in zip(*data):
        np.testing.assert_array_equal(a, b)
    assert np.nanmax(data[0][1]) > 0.0  # the slam does show on the surface
