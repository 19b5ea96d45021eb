import math

import numpy as np

from sphflow.core import guard as g
from sphflow.core.cells import Grid
from sphflow.core.fields import BODY, FLUID, KIND, NF, NI, NW, P, RHO, WALL, X, X0, Y, Y0
from tests.helpers import same_on_thread_counts, sorted_into_cells


def _arrays(n=600):
    f = np.zeros((NF, n))
    w = np.zeros((NW, n))
    ik = np.zeros((NI, n), dtype=np.int64)
    f[X] = f[X0] = np.linspace(0.0, 1.0, n)
    f[Y] = f[Y0] = 0.5
    f[RHO] = 1000.0
    return f, w, ik


def _scan(f, w, ik):
    counts = np.zeros((g.NCRIT, g.NCHUNK), dtype=np.int64)
    worst = np.zeros((g.NCRIT, g.NCHUNK), dtype=np.int64)
    bad = np.zeros((g.NCRIT, g.NCHUNK))
    pmax = g.scan(f, w, ik, 900.0, 1100.0, 0.05, -0.1, 1.1, -0.1, counts, worst, bad,
                  np.zeros(g.NCHUNK))
    return {c: g.first_worst(counts, worst, bad, c) for c in range(g.NCRIT)}, pmax


def test_a_clean_state_passes():
    res, pmax = _scan(*_arrays())
    assert all(n == 0 for n, _ in res.values())
    assert pmax == 0.0


def test_each_criterion_names_its_worst_particle():
    f, w, ik = _arrays()
    f[RHO, 10] = 1200.0
    f[RHO, 400] = 1500.0  # the worse one
    f[X, 50] += 0.2  # moved 0.2 > 0.05
    f[Y, 500] = -0.5  # below the tank
    f[X0, 500] = f[X, 500]
    f[Y0, 500] = -0.5
    w[P, 7] = math.nan
    w[P, 300] = 12345.0
    res, pmax = _scan(f, w, ik)
    assert res[g.NONFINITE] == (1, 7)
    assert res[g.DENSITY] == (2, 400)
    assert res[g.MOVE] == (1, 50)
    assert res[g.ESCAPE] == (1, 500)
    assert pmax == 12345.0


def test_walls_are_not_judged():
    f, w, ik = _arrays()
    ik[KIND, :] = WALL
    f[RHO] = 5000.0
    res, _ = _scan(f, w, ik)
    assert res[g.DENSITY] == (0, -1)


def _inside(x, y, kind, xk, yk, theta, tanb, height, margin, pad=0.0, cell=0.05,
            moved=(0.0, 0.0)):
    """``g.inside_wedge`` on the points sorted into cells of ``cell`` over [-2, 2] x [-1, 2]
    (the points then moved by ``moved`` after the sort): (count, first sorted index), and the
    points' sorted order."""
    grid = Grid.over(-2.0, -1.0, 2.0, 2.0, 2 * cell, 2)
    _, start, order = sorted_into_cells(x, y, grid)
    rows = np.zeros((2, grid.ny), dtype=np.int64)
    found = g.inside_wedge(np.ascontiguousarray(x[order] + moved[0]),
                           np.ascontiguousarray(y[order] + moved[1]),
                           np.ascontiguousarray(kind[order]), start, grid, xk, yk, theta, tanb,
                           height, margin, pad, rows[0], rows[1])
    return found, order


def _depths(x, y, xk, yk, theta, tanb, height):
    out = np.empty(x.size)
    g.wedge_depths(x, y, xk, yk, theta, tanb, height, out)
    return out


def test_inside_wedge_counts_fluid_below_the_surface_of_the_triangle():
    # keel at (0, 0), 45 degrees, chine height 1
    x = np.array([0.0, 0.0, 0.5, 0.0])
    y = np.array([0.5, -0.1, 0.55, 1.5])  # inside, below the keel, just inside the side, above
    kind = np.full(4, FLUID, dtype=np.int64)
    (n, first), order = _inside(x, y, kind, 0.0, 0.0, 0.0, 1.0, 1.0, 0.01)
    assert n == 2 and order[first] == 0  # the lower of the two sorts first
    # heeled by 90 degrees the same points are no longer inside
    assert _inside(x, y, kind, 0.0, 0.0, math.pi / 2, 1.0, 1.0, 0.01)[0][0] < 2


def test_inside_wedge_finds_in_the_cells_around_the_wedge_what_a_pass_over_all_finds():
    rng = np.random.default_rng(3)
    n = 5000
    x, y = rng.uniform(-2.0, 2.0, n), rng.uniform(-1.0, 2.0, n)
    kind = rng.choice(np.array([FLUID, WALL, BODY], dtype=np.int64), n)
    xk, yk, theta, tanb, height = 0.3, 0.1, 0.4, 0.7, 0.6
    for moved in ((0.0, 0.0), (0.04, -0.03)):  # moved after the sort, by less than the pad
        deep = (_depths(x + moved[0], y + moved[1], xk, yk, theta, tanb, height) > 0.01) & (
            kind == FLUID)
        (n_in, first), order = same_on_thread_counts(
            lambda: tuple(np.array(v) for v in _inside(x, y, kind, xk, yk, theta, tanb, height,
                                                       0.01, pad=0.05, moved=moved)),
            (1, 2, 3))
        assert n_in == deep.sum() > 40
        assert first == np.flatnonzero(deep[order])[0]  # the first in the sorted order
    # the wedge's cells alone: fluid far outside the pad is not seen, fluid inside is
    (n_in, _), _ = _inside(np.array([1.9, 0.3]), np.array([1.9, 0.3]),
                           np.full(2, FLUID, dtype=np.int64), xk, yk, theta, tanb, height, 0.01)
    assert n_in == 1


def test_wedge_depths_measure_what_the_inside_check_flags():
    # keel at (0, 0), 45 degrees, chine height 1: depths of points on and around the triangle
    x = np.array([0.0, 0.0, 0.5, 0.0, 0.3])
    y = np.array([0.5, -0.1, 0.55, 1.5, 0.9])
    out = np.empty(5)
    g.wedge_depths(x, y, 0.0, 0.0, 0.0, 1.0, 1.0, out)
    s2 = math.sqrt(2.0)
    np.testing.assert_allclose(out, [0.5 / s2, -0.1 / s2, 0.05 / s2, -0.5, 0.1], atol=1e-12)
    (n, first), order = _inside(x, y, np.zeros(5, dtype=np.int64), 0.0, 0.0, 0.0, 1.0, 1.0,
                                0.05)
    assert n == 2 and order[first] in (0, 4)  # deeper than the margin, as measured
