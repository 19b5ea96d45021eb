import numpy as np

from sphflow.analysis.spacing import nearest_distance


def test_nearest_distance_on_a_lattice_is_the_spacing():
    ix, iy = np.meshgrid(np.arange(12), np.arange(9))
    dx = 0.02
    d = nearest_distance(ix.ravel() * dx, iy.ravel() * dx, 1.5 * dx)
    np.testing.assert_allclose(d, dx, rtol=1e-12)


def test_nearest_distance_finds_a_close_pair_and_isolated_points():
    x = np.array([0.0, 0.3, 5.0, 0.0, 1.0])
    y = np.array([0.0, 0.0, 5.0, 1.0, 1.0])
    d = nearest_distance(x, y, 1.0)
    np.testing.assert_allclose(d[:2], 0.3)
    assert d[2] == np.inf  # nothing within one cell size
    np.testing.assert_allclose(d[3:], 1.0)
    # brute force on random points
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 1, 300), rng.uniform(0, 1, 300)
    r = np.hypot(x[:, None] - x[None], y[:, None] - y[None])
    np.fill_diagonal(r, np.inf)
    np.testing.assert_allclose(nearest_distance(x, y, 0.2), r.min(axis=1))
