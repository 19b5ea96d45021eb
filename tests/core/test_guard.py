import math

import numpy as np

from sphflow.core import guard as g
from sphflow.core.fields import BODY, FLUID, KIND, NF, NI, NW, P, RHO, WALL, X, X0, Y, Y0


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


def test_inside_wedge_counts_fluid_below_the_surface_of_the_triangle():
    f, w, ik = _arrays(4)
    # keel at (0, 0), 45 degrees, chine height 1
    f[X, :] = [0.0, 0.0, 0.5, 0.0]
    f[Y, :] = [0.5, -0.1, 0.55, 1.5]  # inside, below the keel, just inside the side, above
    ik[KIND, :] = FLUID
    flags = np.zeros(4, dtype=np.int8)
    n = g.inside_wedge(f[X], f[Y], ik[KIND], 0.0, 0.0, 0.0, 1.0, 1.0, 0.01, flags)
    assert n == 2 and list(flags) == [1, 0, 1, 0]
    # heeled by 90 degrees the same points are no longer inside
    assert g.inside_wedge(f[X], f[Y], ik[KIND], 0.0, 0.0, math.pi / 2, 1.0, 1.0, 0.01, flags) < 2


def test_inside_wedge_counts_what_it_flags_on_any_number_of_threads():
    import numba

    rng = np.random.default_rng(3)
    n = 5000
    x, y = rng.uniform(-1.0, 1.0, n), rng.uniform(-0.5, 1.5, n)
    kind = rng.choice(np.array([FLUID, WALL, BODY], dtype=np.int64), n)
    counts = []
    for threads in (1, 2):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        flags = np.zeros(n, dtype=np.int8)
        counts.append(g.inside_wedge(x, y, kind, 0.0, 0.0, 0.1, 1.0, 1.0, 0.01, flags))
        assert counts[-1] == int(flags.sum()) > 100
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert counts[0] == counts[1]


def test_wedge_depths_measure_what_the_inside_check_flags():
    # keel at (0, 0), 45 degrees, chine height 1: depths of points on and around the triangle
    x = np.array([0.0, 0.0, 0.5, 0.0, 0.3])
    y = np.array([0.5, -0.1, 0.55, 1.5, 0.9])
    out = np.empty(5)
    g.wedge_depths(x, y, 0.0, 0.0, 0.0, 1.0, 1.0, out)
    s2 = math.sqrt(2.0)
    np.testing.assert_allclose(out, [0.5 / s2, -0.1 / s2, 0.05 / s2, -0.5, 0.1], atol=1e-12)
    flags = np.zeros(5, dtype=np.int8)
    n = g.inside_wedge(x, y, np.zeros(5, dtype=np.int64), 0.0, 0.0, 0.0, 1.0, 1.0, 0.05, flags)
    assert n == 2 and list(flags) == [1, 0, 0, 0, 1]  # deeper than the margin, as measured
