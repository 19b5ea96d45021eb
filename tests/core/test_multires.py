"""A smoothing length per particle (``core.multires``, the gather loop's ``varh`` form)."""

import numba
import numpy as np
import pytest

from sphflow.core.fields import AX, AY, DRHO, FLUID, KIND, M, VMAX_MU
from sphflow.core.multires import smoothing_lengths
from sphflow.core.rates import fluid_rates
from sphflow.core.step import RATE_LITERALS, WALL_LITERALS, specialise
from tests.helpers import DX, cloud, same_on_thread_counts


def _rates(st, hs, shifting=False):
    """(AX, AY, DRHO, VMAX_MU) of the stepper's fluid at its current state, with the
    particles' smoothing lengths ``hs`` (in its sorted order) through the varh form of the
    stepper's pair loop (gather, strips or blocks)."""
    from sphflow.core import rates, strips

    rates.fluid_pressure(st.f, st.w, st.ik, st.constants)
    st._wall_pressure(*st._wall_args())
    loop = {"gather": fluid_rates, "strips": strips.fluid_rates_strips,
            "blocks": strips.fluid_rates_blocks}[st.params.parallel]
    args = st._rate_args(shifting, (True, hs)) + st._rate_extra
    if st.params.parallel == "blocks":
        args += (numba.get_num_threads(),)
    specialise(loop, args, RATE_LITERALS)(*args)
    return tuple(st.f[r].copy() for r in (AX, AY, DRHO)) + (st.w[VMAX_MU].copy(),)


def _stepper_rates(st, shifting=False):
    """The same from the stepper's own loop (uniform unless it has ``own_h``)."""
    st.compute_rates(shifting)
    return tuple(st.f[r].copy() for r in (AX, AY, DRHO)) + (st.w[VMAX_MU].copy(),)


@pytest.mark.parametrize("tensile, shifting, wall_viscosity",
                         [(0.0, False, "full"), (0.2, True, "slip")])
def test_equal_smoothing_lengths_give_bitwise_the_uniform_loops_rates(tensile, shifting,
                                                                      wall_viscosity):
    st = cloud(wall_layers=3, delta=0.1, gy=-9.81, tensile=tensile, wall_alpha=0.05,
               wall_viscosity=wall_viscosity, shifting=0.5 if shifting else 0.0)
    st.sort()
    uniform = _stepper_rates(st, shifting)
    varh = _rates(st, np.full(st.n, st.params.h), shifting)
    for a, b in zip(uniform, varh):
        np.testing.assert_array_equal(a, b)


def test_a_run_at_a_smaller_h_is_the_uniform_loop_at_that_h():
    """Every particle at h' < h (the grid's cells still of the run's h) gives the rates of a
    run whose h is h', to round-off (the candidates come in another order; the tensile and
    shifting's 1/W(dx) scaled, not recomputed)."""
    small = 1.1 * DX
    st = cloud(seed=3, delta=0.1, h=1.4 * DX)  # no walls: their pressure takes the run's h
    ref = cloud(seed=3, delta=0.1, h=small)
    st.sort()
    ref.sort()
    got = _rates(st, np.full(st.n, small))
    want = _stepper_rates(ref)
    pid_st, pid_ref = st.ik[1], ref.ik[1]
    back = np.argsort(pid_st)[pid_ref]  # st's slot of each of ref's particles
    fluid = ref.ik[KIND] == FLUID
    for a, b in zip(got, want):
        np.testing.assert_allclose(a[back][fluid], b[fluid], rtol=1e-10, atol=1e-9)
    # and the smoothing length matters: the run's own h gives other rates
    assert not np.allclose(_stepper_rates(st)[0][back][fluid], want[0][fluid], rtol=1e-3)


def _walls_pressure(st, hs=None):
    """(P, RHO) of the stepper's walls from its fluid's pressure, with the particles' own
    smoothing lengths ``hs`` (the varh form) or, without, the run's h."""
    from sphflow.core import rates
    from sphflow.core.fields import P, RHO, WALL

    rates.fluid_pressure(st.f, st.w, st.ik, st.constants)
    args = st._wall_args() if hs is None else st._point_args() + (True, hs)
    specialise(rates.wall_pressure, args, WALL_LITERALS)(*args)
    walls = st.ik[KIND] == WALL
    return st.w[P][walls].copy(), st.f[RHO][walls].copy()


def test_walls_pressure_with_equal_smoothing_lengths_is_bitwise_the_uniform_walls():
    st = cloud(wall_layers=3, gy=-9.81)
    st.sort()
    uniform = _walls_pressure(st)
    assert uniform[0].max() > 0.0  # the walls read the fluid's pressure
    for a, b in zip(uniform, _walls_pressure(st, np.full(st.n, st.params.h))):
        np.testing.assert_array_equal(a, b)


def test_walls_at_a_smaller_h_read_the_uniform_walls_at_that_h():
    """Every particle, wall and fluid, at h' < h: the walls' pressure of a run whose h is h',
    to round-off; and not that of the run's own h."""
    small = 1.1 * DX
    st = cloud(seed=4, wall_layers=3, gy=-9.81, h=1.4 * DX)
    ref = cloud(seed=4, wall_layers=3, gy=-9.81, h=small)
    st.sort()
    ref.sort()
    got = _walls_pressure(st, np.full(st.n, small))
    want = _walls_pressure(ref)
    order_st = np.argsort(st.ik[1][st.ik[KIND] != FLUID])  # the walls in their original order
    order_ref = np.argsort(ref.ik[1][ref.ik[KIND] != FLUID])
    for a, b in zip(got, want):
        np.testing.assert_allclose(a[order_st], b[order_ref], rtol=1e-12, atol=1e-9)
    assert not np.allclose(_walls_pressure(st)[0][order_st], want[0][order_ref], rtol=1e-3)


def _probe(st, hs=None, hp=0.0):
    """The stepper's probe along a line just above its floor and through its water, with the
    particles' own smoothing lengths ``hs`` and the points' ``hp`` (the varh form) or,
    without, the run's h."""
    from sphflow.core import probe, rates

    px = np.linspace(0.005, 0.13, 9)
    py = np.linspace(0.0, 0.12, 9)
    points = (px, py, np.zeros(9), np.zeros(9), np.empty(9))
    rates.fluid_pressure(st.f, st.w, st.ik, st.constants)
    if hs is None:
        return st.probe(*points[:4])
    args = st._point_args() + (True, hs, hp) + points
    specialise(probe.probe_pressure, args, WALL_LITERALS)(*args)
    return points[-1]


def test_probes_with_equal_smoothing_lengths_read_bitwise_the_uniform_probes():
    st = cloud(seed=4, wall_layers=3, gy=-9.81)
    st.sort()
    uniform = _probe(st)
    assert np.isfinite(uniform).all() and uniform.max() > 0.0
    np.testing.assert_array_equal(_probe(st, np.full(st.n, st.params.h), st.params.h), uniform)


def test_probes_at_a_smaller_h_read_the_uniform_probes_at_that_h():
    small = 1.1 * DX
    st = cloud(seed=4, wall_layers=3, gy=-9.81, h=1.4 * DX)
    ref = cloud(seed=4, wall_layers=3, gy=-9.81, h=small)
    st.sort()
    ref.sort()
    want = _probe(ref)
    np.testing.assert_allclose(_probe(st, np.full(st.n, small), small), want, rtol=1e-12)
    assert not np.allclose(_probe(st), want, rtol=1e-3)


def _two_sizes(seed=5, parallel="gather"):
    """A fluid-only cloud whose particles have smoothing lengths between 0.55 and 1 of the
    grid's h, at random, and the pair forces' total."""
    st = cloud(n_side=16, seed=seed, delta=0.1, alpha=0.2, h=2.0 * DX, parallel=parallel)
    st.sort()
    rng = np.random.default_rng(seed)
    hs = st.params.h * rng.uniform(0.55, 1.0, st.n)
    return st, hs


def test_pair_forces_of_particles_of_two_sizes_are_equal_and_opposite():
    st, hs = _two_sizes()
    ax, ay, _, _ = _rates(st, hs)
    m = st.f[M]
    fx, fy = m * ax, m * ay  # no gravity, no walls: the forces are the pairs' alone
    scale = np.abs(fx).sum() + np.abs(fy).sum()
    assert scale > 0
    assert abs(fx.sum()) < 1e-12 * scale and abs(fy.sum()) < 1e-12 * scale
    # and the sizes are used: equal ones give other forces
    assert not np.allclose(_rates(st, np.full(st.n, st.params.h))[0], ax, rtol=1e-3)


@pytest.mark.parametrize("parallel", ["gather", "strips", "blocks"])
def test_rates_of_two_sizes_are_bitwise_the_same_on_any_thread_count(parallel):
    st, hs = _two_sizes(seed=6, parallel=parallel)
    same_on_thread_counts(lambda: _rates(st, hs))


@pytest.mark.parametrize("parallel", ["strips", "blocks"])
def test_the_symmetric_loops_of_two_sizes_give_the_gathers_rates(parallel):
    """Each pair once, applied to both (strips, blocks), against every particle summing its
    own (gather): the same rates to round-off; and at equal h's bitwise their uniform loop's."""
    st, hs = _two_sizes(seed=6, parallel=parallel)
    ref, _ = _two_sizes(seed=6)
    want = _rates(ref, hs)
    for a, b in zip(_rates(st, hs), want):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    uniform = _stepper_rates(st)
    for a, b in zip(_rates(st, np.full(st.n, st.params.h)), uniform):
        np.testing.assert_array_equal(a, b)


def _halves(parallel, own_h, seed=8):
    """A random fluid cloud, its left half of particles at half the spacing (h 0.65 dx, the
    right half's 1.3 dx), sorted: with ``own_h`` on cells of the small h (``cells.cell_reach``),
    without it on the grid of the large one."""
    from sphflow.core.step import Stepper
    from tests.helpers import params

    rng = np.random.default_rng(seed)
    n = 500
    x, y = rng.uniform(0.0, 0.2, n), rng.uniform(0.0, 0.2, n)
    m = np.where(x < 0.1, 1000.0 * (DX / 2) ** 2, 1000.0 * DX * DX)
    st = Stepper(x, y, rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), np.full(n, 1000.0), m,
                 np.zeros(n, dtype=np.int8), (-0.05, -0.05, 0.25, 0.25),
                 params(parallel=parallel, delta=0.1), own_h=own_h)
    st.sort()
    return st


@pytest.mark.parametrize("parallel", ["gather", "strips"])
def test_cells_of_the_smallest_h_give_the_rates_of_cells_of_the_largest(parallel):
    """The stepper's own cells (the small h's, each cell's reach its pairs' need) against the
    large h's grid with its full reach: the same pairs, so the same rates to round-off (the
    candidates come in another order); and the fine particles search fewer cells."""
    st = _halves(parallel, own_h=True)
    ref = _halves(parallel, own_h=False)
    hs = np.zeros(ref.n)
    smoothing_lengths(ref.f, 1.3, 1000.0, hs)
    want = _rates(ref, hs)
    got = _stepper_rates(st)
    back = np.argsort(st.ik[1])[ref.ik[1]]  # st's slot of each of ref's particles
    for a, b in zip(got, want):
        np.testing.assert_allclose(a[back], b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    assert st.grid.reach == 4 and st.grid.size == pytest.approx(0.65 * DX)
    full = np.diff(st.cell_start) > 0
    assert st.reach_of[full].min() == 2 and st.reach_of[full].max() == 4
    same_on_thread_counts(lambda: _stepper_rates(st))


def test_smoothing_lengths_follow_the_mass():
    st = cloud(seed=1)
    hs = np.zeros(st.n)
    smoothing_lengths(st.f, 1.3, 1000.0, hs)
    np.testing.assert_allclose(hs, 1.3 * np.sqrt(st.f[M] / 1000.0), rtol=1e-15)


def test_a_stepper_with_its_own_h_keeps_each_particles_h_through_the_sorts():
    """Two sizes of particle: after every sort the smoothing lengths are those of the masses in
    the new order, and the time step is set by the smallest."""
    from tests.helpers import params
    from sphflow.core.step import Stepper

    rng = np.random.default_rng(2)
    n = 300
    x, y = rng.uniform(0.0, 0.2, n), rng.uniform(0.0, 0.2, n)
    fine = rng.uniform(size=n) < 0.5
    m = np.where(fine, 1000.0 * (DX / 2) ** 2, 1000.0 * DX * DX)
    st = Stepper(x, y, rng.normal(0, 0.1, n), rng.normal(0, 0.1, n), np.full(n, 1000.0), m,
                 np.zeros(n, dtype=np.int8), (-0.05, -0.05, 0.25, 0.25), params(),
                 own_h=True)
    st.prepare()
    for _ in range(3):
        st.step(st.next_dt())
        np.testing.assert_allclose(st.hs, 1.3 * np.sqrt(st.f[M] / 1000.0), rtol=1e-14)
    assert st.h_min == pytest.approx(1.3 * DX / 2, rel=1e-14)
    assert len(set(np.round(st.hs / DX, 6))) == 2


def test_the_force_on_a_body_of_two_sizes_is_the_reaction_of_the_force_on_the_fluid():
    """The body test's scene (a jittered block with a prescribed body just above it), every
    particle's mass, fluid and body, scaled by 0.3-1 at random: its h by 0.55-1."""
    st = cloud(n_side=12, seed=2, jitter=0.15, speed=0.2, body="prescribed", alpha=0.02,
               delta=0.1, h=2.0 * DX, own_h=True)
    st.f[M] *= np.random.default_rng(7).uniform(0.3, 1.0, st.n)
    st.prepare()
    assert np.ptp(st.hs) > 0.3 * st.params.h  # the sizes differ
    fluid = st.ik[KIND] == FLUID
    m = st.f[M][fluid]
    on_fluid = np.array([np.sum(m * st.f[AX][fluid]), np.sum(m * st.f[AY][fluid])])
    force = st.body.force[:2].copy()
    assert np.abs(force).max() > 0  # the body is in contact
    # the fluid's pairs with the body take their mean h, so the body's must too, or this fails
    np.testing.assert_allclose(force, -on_fluid, rtol=1e-10, atol=1e-12 * np.abs(on_fluid).max())


def test_own_h_is_refused_with_shifting():
    with pytest.raises(ValueError, match="issue 32"):
        cloud(own_h=True, shifting=0.5)
