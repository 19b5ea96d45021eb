import numpy as np
import pytest

from sphflow.core import shifting
from sphflow.core.fields import FLUID, KIND, U, V, X, Y
from tests.helpers import DX, cloud, same_on_thread_counts


def _sums(st):
    """Sort the stepper's particles and sum the shifting's concentration terms (as the half
    step does)."""
    st.evaluate()
    st.compute_rates(shifting=True)


def _moving(st, speed=1.0):
    """The stepper with every fluid particle moving to the right at ``speed`` (the shift
    scales with each particle's own speed); returns it."""
    fluid = st.ik[KIND] == FLUID
    st.f[U][fluid] = speed
    st.f[V][fluid] = 0.0
    return st


def _shift(st, scale):
    """The shift vectors of the stepper's current state (``scale`` = C h dt)."""
    _sums(st)
    st._shift_vectors(*st._shift_args(scale, 0.0))
    return st.shift[3].copy(), st.shift[4].copy()


@pytest.mark.parametrize("parallel", ["gather", "strips", "blocks"])
def test_divergence_of_position_tells_the_bulk_the_surface_and_a_corner_apart(parallel):
    st = cloud(n_side=20, jitter=0.0, speed=0.0, rho_spread=(0, 0), shifting=1.0,
               parallel=parallel, block_width=3)
    _sums(st)
    div, x, y = st.shift[2], st.f[X], st.f[Y]
    top, mid = y.max(), np.abs(x - x.mean()) < 2 * DX
    bulk = mid & (np.abs(y - y.mean()) < 2 * DX)
    assert div[bulk].min() > shifting.NEAR_SURFACE
    assert div[mid & np.isclose(y, top)].max() < shifting.SURFACE
    below = div[mid & np.isclose(y, top - DX)]
    assert (below > shifting.SURFACE).all() and (below < shifting.NEAR_SURFACE).all()
    assert div[np.isclose(x, x.max()) & np.isclose(y, top)][0] < shifting.SPLASH + 0.05


def test_a_lattice_is_not_shifted_inside_and_not_pulled_out_at_its_surface():
    st = _moving(cloud(n_side=20, jitter=0.0, speed=0.0, rho_spread=(0, 0), shifting=4.0))
    sx, sy = _shift(st, 1e-4)
    x, y = st.f[X], st.f[Y]
    inner = (np.abs(x - x.mean()) < 5 * DX) & (np.abs(y - y.mean()) < 5 * DX)
    assert np.abs(sx[inner]).max() < 1e-12 and np.abs(sy[inner]).max() < 1e-12
    top = np.isclose(y, y.max()) & (np.abs(x - x.mean()) < 5 * DX)
    # without the surface treatment the top row would move up (out of the fluid); the row
    # under it may move down (inward) only
    assert np.abs(sy[top]).max() < 1e-12
    below = np.isclose(y, y.max() - DX) & (np.abs(x - x.mean()) < 5 * DX)
    assert sy[below].max() <= 1e-12


def test_the_shift_scales_with_each_particles_speed():
    st = cloud(n_side=16, jitter=0.3, speed=0.0, shifting=4.0)
    still = _shift(st, 1e-6)
    assert not np.any(still[0]) and not np.any(still[1])
    one = _shift(_moving(st, 1.0), 1e-6)  # well under the cap
    two = _shift(_moving(st, 2.0), 1e-6)
    assert np.abs(one[0]).max() > 0
    np.testing.assert_allclose(two, 2.0 * np.array(one), rtol=1e-12, atol=1e-18)


def test_shifting_evens_out_a_disordered_cloud_and_keeps_its_extent():
    st = _moving(cloud(n_side=24, jitter=0.3, speed=0.0, rho_spread=(0, 0), shifting=4.0))
    fluid = st.ik[KIND] == FLUID

    def spread():
        x, y = st.f[X][fluid], st.f[Y][fluid]
        d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
        np.fill_diagonal(d, np.inf)
        return d.min(axis=1).std() / DX, x.min(), x.max(), y.min(), y.max()

    before = spread()
    for _ in range(40):
        _shift(st, 0.002 * st.params.h)
        st._apply_shift(st.f, st.ik, st.shift)
    after = spread()
    assert after[0] < 0.6 * before[0]
    # the free surface does not spread: each edge moves by less than a tenth of a spacing
    np.testing.assert_allclose(after[1:], before[1:], atol=0.1 * DX)


def test_no_particle_moves_more_than_the_cap_in_one_step():
    st = _moving(cloud(n_side=16, jitter=0.4, shifting=4.0))
    sx, sy = _shift(st, 10.0 * st.params.h)  # far beyond any step's scale
    assert np.hypot(sx, sy).max() == pytest.approx(shifting.CAP * st.params.h)


def test_walls_are_not_shifted_and_push_the_fluid_off():
    st = _moving(cloud(n_side=14, jitter=0.0, speed=0.0, rho_spread=(0, 0), wall_layers=3,
                       shifting=4.0))
    sx, sy = _shift(st, 1e-3)
    kind = st.ik[KIND]
    assert (sx[kind != FLUID] == 0).all() and (sy[kind != FLUID] == 0).all()
    # the fluid row on the wall sees the wall as more fluid: no shift into it (away from
    # the block's side surfaces)
    first = ((kind == FLUID) & np.isclose(st.f[Y], 0.5 * DX) &
             (np.abs(st.f[X] - 7 * DX) < 4 * DX))
    assert first.sum() == 8 and sy[first].min() >= -1e-12


@pytest.mark.parametrize("parallel", ["gather", "strips", "blocks"])
def test_holding_leaves_the_particles_in_a_walls_support_where_they_are(parallel):
    shifts = {}
    for mode in ("hold", "shift"):
        st = _moving(cloud(n_side=16, jitter=0.3, wall_layers=3, shifting=4.0,
                           shifting_walls=mode, parallel=parallel, block_width=3))
        shifts[mode] = _shift(st, 1e-3)
        x, y, kind = st.f[X], st.f[Y], st.ik[KIND]
    walls = kind != FLUID
    # a fluid particle within the support (2h) of some wall particle, by brute force
    d2 = (x[:, None] - x[walls][None, :]) ** 2 + (y[:, None] - y[walls][None, :]) ** 2
    touching = (kind == FLUID) & (d2.min(axis=1) < (2.0 * st.params.h) ** 2)
    np.testing.assert_array_equal(st.shift[shifting.WALL_ROW], touching.astype(float))
    held = np.hypot(*shifts["hold"])
    free = np.hypot(*shifts["shift"])
    assert touching.sum() > 16 and (held[touching] == 0).all() and free[touching].max() > 0
    # the others are shifted as they would be without the key, bitwise
    others = (kind == FLUID) & ~touching
    for a, b in zip(shifts["hold"], shifts["shift"]):
        np.testing.assert_array_equal(a[others], b[others])
    assert free[others].max() > 0


@pytest.mark.parametrize("walls", ["shift", "hold"])
@pytest.mark.parametrize("parallel", ["gather", "strips", "blocks"])
def test_shifted_steps_are_bitwise_the_same_on_one_and_two_threads(parallel, walls):
    def run():
        st = cloud(n_side=20, jitter=0.25, shifting=4.0, parallel=parallel, block_width=3,
                   wall_layers=3, body="heave", shifting_walls=walls)
        st.prepare()
        for _ in range(10):
            st.step(0.2 * st.next_dt())
        return st.snapshot()["x"], st.snapshot()["y"], st.snapshot()["rho"]

    same_on_thread_counts(run)


def test_the_three_pair_loops_sum_the_same_concentration_terms():
    sums = []
    for parallel in ("gather", "strips", "blocks"):
        st = cloud(n_side=18, jitter=0.3, shifting=1.0, parallel=parallel, block_width=3,
                   wall_layers=3)
        _sums(st)
        fluid = st.ik[KIND] == FLUID
        order = np.argsort(st.ik[1][fluid])  # by particle id
        sums.append(st.shift[:3][:, fluid][:, order])
    for other in sums[1:]:
        np.testing.assert_allclose(other, sums[0], rtol=1e-10, atol=1e-9 / DX)


def test_without_shifting_nothing_of_it_is_built_or_timed():
    st = cloud(n_side=8)
    assert st.shift.size == 0 and st._fluid_rates_shifting is None
    assert "shifting" not in st.timers
    on = cloud(n_side=8, shifting=1.0)
    assert on.shift.shape == (shifting.ROWS, on.n) and "shifting" in on.timers
