import math

import numpy as np
import pytest
import xarray as xr

from sphflow.analysis.keel import deepest_fluid
from sphflow.config import run_spec
from sphflow.core.eos import tait_b
from sphflow.core.fields import BODY, FLUID
from sphflow.run import run
from tests.helpers import completed_run
from tests.helpers import scene as make_scene


def _inside_wedge(x, y, xc, keel, deadrise, breadth, margin=0.0):
    """Points strictly inside the triangle (less a margin) of a wedge with keel at (xc, keel)."""
    tb = math.tan(math.radians(deadrise))
    top = keel + 0.5 * breadth * tb
    return (y > keel + np.abs(x - xc) * tb + margin) & (y < top - margin)


def test_wedge_particles_line_the_inside_of_the_triangle():
    scene = make_scene("wedge")
    dx = scene.spacing(10_000, 3)
    parts, _ = scene.build(dx, 3, 1000.0, tait_b(1000.0, 50.0))
    body = parts.kind == BODY
    xk, yk = scene.keel(dx)
    tb = math.tan(scene.beta)
    x, y = parts.x[body], parts.y[body]
    depth_in = (y - yk - np.abs(x - xk) * tb) * math.cos(scene.beta)  # distance from the surface
    assert depth_in.min() > 0.4 * dx and depth_in.max() < 3.0 * dx
    np.testing.assert_allclose(np.sort(x - xk), np.sort(xk - x), atol=1e-12)  # symmetric
    assert abs(parts.n - 10_000) <= 200
    fluid = parts.kind == FLUID
    assert parts.y[fluid].max() < yk  # keel on the calm surface, water below it


@pytest.fixture(scope="module")
def free_fall(tmp_path_factory):
    return completed_run(tmp_path_factory.mktemp("wedge"), "scene=wedge", "size=small",
                         "t_end=0.03")


@pytest.mark.slow
def test_free_fall_velocity_inside_the_momentum_theory_band(free_fall):
    with xr.open_dataset(free_fall / "series.nc") as s:
        assert s.attrs["error_velocity_theory"] < 0.03  # fraction of v0, until chine wetting
        assert s.body_w.values[0] == pytest.approx(-5.05)
        assert np.all(np.diff(s.body_z.values) < 0)  # it keeps going down


@pytest.mark.slow
def test_no_fluid_particle_inside_the_wedge_in_any_snapshot(free_fall):
    with xr.open_dataset(free_fall / "particles.nc") as p, \
            xr.open_dataset(free_fall / "series.nc") as s:
        a = p.attrs
        fluid = p.kind.values == FLUID
        xc = 0.5 * a["tank_width"]
        assert p.sizes["time"] >= 4
        for k, t in enumerate(p.time.values):
            keel = np.interp(t, s.t.values, s.body_z.values) + a["water_depth"]
            inside = _inside_wedge(p.x.values[k][fluid], p.y.values[k][fluid], xc, keel,
                                   a["deadrise"], a["breadth"])
            assert not inside.any(), f"fluid inside the wedge at t = {t}"


@pytest.mark.slow
def test_body_momentum_change_equals_the_impulse_of_force_and_weight(free_fall):
    with xr.open_dataset(free_fall / "series.nc") as s:
        mass = s.attrs["body_mass"]
        g = s.attrs["gravity"]
        impulse = np.sum(s.dt.values * (s.body_fz.values - mass * g))
        change = mass * (s.body_w.values[-1] - s.body_w.values[0])
        assert impulse == pytest.approx(change, rel=1e-9)
        assert abs(change) > 0.1 * mass * 5.05  # a real slowdown, not a trivial balance


def test_forced_entry_force_inside_the_band_early(tmp_path):
    spec = run_spec(["scene=wedge_forced", "size=tiny", "output.progress=off", "t_end=0.02"])
    assert run(spec, tmp_path).status == "completed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        np.testing.assert_allclose(s.body_w.values, -5.05)
        assert s.attrs["error_force_theory"] < 0.15


def test_wedge_results_are_bitwise_identical_for_one_and_two_threads(tmp_path):
    data = []
    for threads in (1, 2):
        out = tmp_path / str(threads)
        out.mkdir()
        spec = run_spec(["scene=wedge", "size=tiny", "t_end=0.005", f"threads={threads}",
                         "output.progress=off", "scene.dof=planar", "scene.heel=5"])
        assert run(spec, out).status == "completed"
        with xr.open_dataset(out / "particles.nc") as p, xr.open_dataset(out / "series.nc") as s:
            data.append((p.x.values.copy(), p.p.values.copy(), s.body_fz.values.copy(),
                         s.body_theta.values.copy()))
    for a, b in zip(*data):
        np.testing.assert_array_equal(a, b)


# every deadrise at the small sizes; at 100,000 particles the two where the keel's notch once
# let fluid in (issue 16)
FIRST_CONTACT = [(size, deadrise) for size in ("tiny", "small") for deadrise in
                 (5, 10, 20, 30, 45, 60)] + [("100000", 30), ("100000", 45)]


@pytest.mark.slow
@pytest.mark.parametrize("motion", ["wedge", "wedge_forced"])
@pytest.mark.parametrize("size, deadrise", FIRST_CONTACT)
def test_first_contact_keeps_the_fluid_out_of_the_wedge_at_every_deadrise(tmp_path, motion,
                                                                          size, deadrise):
    """Through the first contact (2 ms) no guard trips, and no fluid particle gets deeper into
    the geometric wedge than the wall model reaches: its first layer of particles lies half a
    spacing inside the surface, so at the keel's tip (on the centreline) fluid half a spacing
    from the lowest wall particle is 0.5 (1 - cos beta) dx inside the triangle; a tenth of a
    spacing more is allowed for the compression of the slam. (With the layout before issue 16,
    the notch at the keel let a fluid particle half a spacing in at 30 and 45 degrees at
    100,000 particles, and the guard stopped the run.)"""
    overrides = [f"scene={motion}", f"scene.deadrise={deadrise}", f"size={size}",
                 "t_end=0.002", "output.dt=0.0005", "output.progress=off"]
    assert run(run_spec(overrides), tmp_path).status == "completed"
    deepest = deepest_fluid(tmp_path)
    allowed = 0.5 * (1.0 - math.cos(math.radians(deadrise))) + 0.1
    assert deepest < allowed, (deepest, allowed)


def test_the_similarity_peak_is_found_where_a_synthetic_profile_puts_it():
    scene = make_scene("wedge_forced", "scene.deadrise=30")
    V, dx, rho = scene.v0, 0.002, 1000.0
    times = np.linspace(0.0, 0.04, 81)
    s = (np.arange(300) + 0.5) * scene.side_length() / 300
    z = s[None] * math.sin(scene.beta) - V * times[:, None]  # the keel at -V t
    tau = np.maximum(times, 1e-9)[:, None]
    cp = 5.0 + 2.0 * np.exp(-((z / (V * tau) - 0.42) / 0.1) ** 2)  # peak 7 at eta 0.42
    p = cp * 0.5 * rho * V * V
    surface = {"time": times, "side": np.r_[-np.ones(300), np.ones(300)],
               "p": np.hstack([p, p]), "z": np.hstack([z, z])}
    t, cp_max, eta_max = scene.similarity_peak(scene.similarity_profiles(surface, rho, dx))
    assert t.min() >= 10 * dx / V and t.max() <= 0.8 * 0.0437  # the window
    np.testing.assert_allclose(cp_max, 7.0, rtol=0.02)
    station = (s[1] - s[0]) * math.sin(scene.beta) / (V * t)  # a station's height, in eta
    assert np.all(np.abs(eta_max - 0.42) <= 0.5 * station + 1e-3)
    assert abs(np.median(eta_max) - 0.42) < 0.01


def test_the_similarity_profiles_average_the_two_sides_in_similarity_variables():
    """Each record of the window is the mean of the two sides, in Cp and eta = z / (V t)."""
    scene = make_scene("wedge_forced", "scene.deadrise=30")
    V, dx, rho = scene.v0, 0.002, 1000.0
    times = np.linspace(0.0, 0.04, 81)
    n = 40
    s = (np.arange(n) + 0.5) * scene.side_length() / n
    z = s[None] * math.sin(scene.beta) - V * times[:, None]
    left = 1000.0 * (1.0 + s[None] + times[:, None])
    right = 3.0 * left  # the mean of the sides is twice the left's
    surface = {"time": times, "side": np.r_[-np.ones(n), np.ones(n)],
               "p": np.hstack([left, right]), "z": np.hstack([z - 0.001, z + 0.001])}
    t, cp, eta = scene.similarity_profiles(surface, rho, dx)
    rows = np.flatnonzero(np.isin(times, t + scene.t_contact))
    assert rows.size == t.size > 0 and cp.shape == eta.shape == (t.size, n)
    np.testing.assert_allclose(cp, 2.0 * left[rows] / (0.5 * rho * V * V))
    np.testing.assert_allclose(eta, z[rows] / (V * t[:, None]))
    # the peak is the largest of each record's profile, at its height
    t2, cp_max, eta_max = scene.similarity_peak((t, cp, eta))
    np.testing.assert_array_equal(cp_max, cp[:, -1])
    np.testing.assert_array_equal(eta_max, eta[:, -1])


@pytest.mark.slow
@pytest.mark.xdist_group("forced_entry_30")
def test_a_forced_entry_reports_its_pressure_peak_and_force_in_similarity_variables(
        forced_entry_30):
    with xr.open_dataset(forced_entry_30 / "series.nc") as s:
        a = s.attrs
    assert a["cp_max_reference"] == 6.927 and a["eta_max_reference"] == 0.4243
    assert 0.5 < a["cp_max"] / 6.927 < 2.0 and 0.0 < a["eta_max"] < 1.0
    assert a["error_cp_max"] == pytest.approx(abs(a["cp_max"] / 6.927 - 1.0))
    assert a["similarity_t_start"] < a["similarity_t_end"] <= 0.8 * 0.0437
    # the force lies between von Karman's and Wagner's coefficients
    assert a["force_coefficient_von_karman"] < a["force_coefficient"] < \
        a["force_coefficient_wagner"]


def test_the_inside_check_finds_fluid_that_moved_into_the_wedge_since_the_sort():
    from sphflow.core.fields import X, Y
    from sphflow.scenes.wedge import InsideWedge
    from sphflow.simulation import Clock
    from sphflow.state import State
    from tests.helpers import stepper_for

    st = stepper_for("scene=wedge", "size=tiny")
    st.prepare()
    scene = make_scene("wedge")
    dx = scene.spacing(st.n, 3)
    clock = Clock(1.0)
    state = State(st, clock, dx)
    check = InsideWedge(scene)
    assert check(state) is None
    xk, yk, _ = scene.wedge_frame(state.body)
    inside = (xk, yk + 2.0 * dx)  # 1.9 dx deep at 20 degrees
    fluid = np.flatnonzero(st.ik[0] == FLUID)
    k = fluid[np.argmin(np.hypot(st.f[X, fluid] - inside[0], st.f[Y, fluid] - inside[1]))]
    moved = math.hypot(st.f[X, k] - inside[0], st.f[Y, k] - inside[1])
    st.f[X, k], st.f[Y, k] = inside  # after the sort: its cell is still the old one
    # a half step at the largest speed covers the move: the check looks that far around
    st.limits = (1.0, *st.limits[1:])
    clock.dt = 2.0 * moved
    found = check(state)
    assert found is not None and (found.count, found.worst) == (1, k)
