import numpy as np
import pytest

from sphflow.core.fields import U, V, X, Y
from sphflow.core.step import Stepper
from tests.helpers import params


def _single_particle(u=1.0, v=2.0, gy=-9.81):
    """One fluid particle alone: no neighbours, so only gravity acts."""
    one = np.ones(1)
    return Stepper(np.array([0.5]), np.array([0.5]), u * one, v * one, 1000.0 * one,
                   0.1 * one, np.zeros(1, dtype=np.int8), (0.0, 0.0, 1.0, 1.0),
                   params(gy=gy))


def test_free_flight_is_exact_under_constant_gravity():
    st = _single_particle()
    st.prepare()
    t = 0.0
    for _ in range(50):
        dt = 1e-3
        st.step(dt)
        t += dt
    assert st.f[U, 0] == pytest.approx(1.0, abs=1e-14)
    assert st.f[V, 0] == pytest.approx(2.0 - 9.81 * t, rel=1e-12)
    assert st.f[X, 0] == pytest.approx(0.5 + t, rel=1e-12)
    assert st.f[Y, 0] == pytest.approx(0.5 + 2.0 * t - 0.5 * 9.81 * t * t, rel=1e-12)


def test_time_step_follows_the_cfl_limits():
    st = _single_particle(u=0.0, v=0.0, gy=-9.81)
    st.prepare()
    p = st.params
    # no velocity: the acoustic limit and the force limit sqrt(h / g)
    expected = p.cfl * min(p.h / p.c0, np.sqrt(p.h / 9.81))
    assert st.next_dt() == pytest.approx(expected)


def _random_state(n=500, seed=4):
    from sphflow.core.fields import NF, NI, NW, KIND, PID

    rng = np.random.default_rng(seed)
    f = rng.uniform(0.1, 1.0, size=(NF, n))
    w = rng.uniform(0.0, 1.0, size=(NW, n))
    ik = np.zeros((NI, n), dtype=np.int64)
    ik[KIND] = rng.choice([0, 0, 0, 1, 2], size=n)  # fluid, wall, body
    ik[PID] = rng.permutation(n)
    return f, w, ik, rng


def test_half_step_sort_gathers_the_predictor_state_into_the_new_order():
    from sphflow.core.fields import (AX, AY, DRHO, FLUID, KIND, M, REORDER_HALF, RHO, RHO0,
                                     U0, V0, X0, Y0)
    from sphflow.core.integrate import reorder

    f, _, ik, rng = _random_state()
    dt = 0.37
    fluid = ik[KIND] == FLUID
    want = f.copy()  # the predictor's equations, then the permutation
    for row, start in ((X0, X), (Y0, Y), (U0, U), (V0, V), (RHO0, RHO)):
        want[row, fluid] = f[start, fluid]
    want[X, fluid] = f[X, fluid] + 0.5 * dt * f[U, fluid]
    want[Y, fluid] = f[Y, fluid] + 0.5 * dt * f[V, fluid]
    want[U, fluid] = f[U, fluid] + 0.5 * dt * f[AX, fluid]
    want[V, fluid] = f[V, fluid] + 0.5 * dt * f[AY, fluid]
    want[RHO, fluid] = f[RHO, fluid] + 0.5 * dt * f[DRHO, fluid]
    order = rng.permutation(f.shape[1])
    f_dst = np.full_like(f, np.nan)
    ik_dst = np.zeros_like(ik)
    reorder(order, f, f_dst, ik, ik_dst, REORDER_HALF, dt)
    np.testing.assert_array_equal(f_dst[:REORDER_HALF], want[:REORDER_HALF, order])
    np.testing.assert_array_equal(ik_dst, ik[:, order])
    assert M < REORDER_HALF <= DRHO


def test_half_step_keys_are_the_cells_of_the_predicted_positions():
    from sphflow.core.cells import Grid, cell_keys
    from sphflow.core.fields import FLUID, KIND

    f, _, ik, _ = _random_state()
    grid = Grid.over(0.0, 0.0, 1.2, 1.0, 0.07)
    dt = 3.0
    moved = f.copy()
    fluid = ik[KIND] == FLUID
    moved[X, fluid] = f[X, fluid] + 0.5 * dt * f[U, fluid]
    moved[Y, fluid] = f[Y, fluid] + 0.5 * dt * f[V, fluid]
    want = np.zeros(f.shape[1], dtype=np.int64)
    cell_keys(moved, ik, 0.0, grid, want)  # where the moved ones are now
    got = np.zeros_like(want)
    cell_keys(f, ik, dt, grid, got)
    np.testing.assert_array_equal(got, want)
    assert np.any(moved[X, fluid] > 1.2) and np.any(moved[Y, fluid] > 1.0)  # clamped ones
    cx = np.clip(((moved[X] - grid.x0) * grid.inv_size).astype(int), 0, grid.nx - 1)
    cy = np.clip(((moved[Y] - grid.y0) * grid.inv_size).astype(int), 0, grid.ny - 1)
    np.testing.assert_array_equal(want, cy * grid.nx + cx)


def test_the_plain_reorder_gathers_the_first_rows_and_every_integer_row():
    from sphflow.core.integrate import reorder

    f, _, ik, rng = _random_state(50)
    order = rng.permutation(50)
    f2, ik2 = np.zeros_like(f), np.empty_like(ik)
    reorder(order, f, f2, ik, ik2, f.shape[0], 0.0)
    np.testing.assert_array_equal(f2, f[:, order])
    np.testing.assert_array_equal(ik2, ik[:, order])
    f3 = np.zeros_like(f)
    reorder(order, f, f3, ik, ik2, 3, 0.0)  # only the first three float fields
    np.testing.assert_array_equal(f3[:3], f[:3, order])
    assert not f3[3:].any()


def test_corrector_returns_the_limits_of_a_separate_pass():
    from sphflow.core.fields import FLUID, KIND, RHO, U0
    from sphflow.core.integrate import corrector
    from sphflow.core.rates import NCHUNK, step_limits

    f, w, ik, _ = _random_state(n=3000)
    fluid = np.flatnonzero(ik[KIND] == FLUID)
    f[RHO, fluid[7]] = np.nan  # a broken particle is left to the guard, not to dt
    f[U0, fluid[8]] = 1e3  # the fastest fluid particle
    f[U, np.flatnonzero(ik[KIND] != FLUID)[0]] = 1e6  # walls and bodies do not count
    g = f.copy()
    limits = corrector(f, w, ik, 0.01, np.zeros((3, NCHUNK)))
    vmax = step_limits(f, w, ik, np.zeros((3, NCHUNK)))[0]
    assert limits == step_limits(f, w, ik, np.zeros((3, NCHUNK)))
    assert vmax == pytest.approx(np.hypot(f[U, fluid[8]], f[V, fluid[8]]), rel=1e-12)
    assert vmax > 999.0
    assert not np.array_equal(f[U, fluid], g[U, fluid])  # the corrector did move the fluid
    assert np.array_equal(f[:, ik[KIND] != FLUID], g[:, ik[KIND] != FLUID])
