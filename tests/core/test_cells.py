import numpy as np
import pytest

from sphflow.core.cells import (Grid, cell_of, band_bounds, cell_keys, counting_sort, resort,
                                row_span, sort_by_bands, sorted_keys_of, stencil_rows)
from sphflow.core.fields import NF, NI, X, Y
from tests.helpers import sorted_into_cells


def test_counting_sort_is_a_stable_sort_by_cell():
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 1, 500), rng.uniform(0, 1, 500)
    grid = Grid.over(0, 0, 1, 1, 0.1)
    keys, start, order = sorted_into_cells(x, y, grid)
    np.testing.assert_array_equal(order, np.argsort(keys, kind="stable"))
    assert start[0] == 0 and start[-1] == x.size
    for c in range(grid.ncells):
        assert np.all(keys[order[start[c]:start[c + 1]]] == c)


def test_particles_outside_the_box_are_clamped_into_edge_cells():
    grid = Grid.over(0, 0, 1, 1, 0.25)
    keys, _, _ = sorted_into_cells(np.array([-5.0, 7.0, 0.5]), np.array([-1.0, 9.0, 0.5]), grid)
    assert keys[0] == 0
    assert keys[1] == grid.ncells - 1
    assert keys[2] == 2 * grid.nx + 2


@pytest.mark.parametrize("reach", [1, 2, 3])
def test_the_stencil_of_a_cell_holds_every_neighbour(reach):
    # cells of radius / reach: the (2 reach + 1)^2 cells around a point's own, as the passes
    # walk them (stencil_rows, row_span), hold every point within the radius, also for
    # points clamped in from outside the box
    rng = np.random.default_rng(3)
    n = 800
    x, y = rng.uniform(-0.2, 1.2, n), rng.uniform(-0.2, 1.4, n)  # some outside the box
    radius = 0.1
    grid = Grid.over(0, 0, 1, 1, radius, reach)
    assert grid.size == pytest.approx(radius / reach) and grid.reach == reach
    keys, start, order = sorted_into_cells(x, y, grid)
    xs, ys = x[order], y[order]
    for i in range(0, n, 7):
        cx, cy = keys[order[i]] % grid.nx, keys[order[i]] // grid.nx
        found = []
        ry0, ry1 = stencil_rows(cy, grid)
        assert (ry0, ry1) == (max(cy - reach, 0), min(cy + reach + 1, grid.ny))
        for ry in range(ry0, ry1):
            j0, j1 = row_span(start, grid, ry, cx)
            found.extend(range(j0, j1))
        assert len(found) == len(set(found))  # no candidate twice
        near = np.nonzero(np.hypot(xs - xs[i], ys - ys[i]) < radius)[0]
        assert set(near) <= set(found)


def _keys(x, y, grid):
    f = np.zeros((NF, x.size))
    f[X], f[Y] = x, y
    keys = np.zeros(x.size, dtype=np.int64)
    cell_keys(f, np.zeros((NI, x.size), dtype=np.int64), 0.0, grid, keys)
    return keys


def _moved_after_a_sort(seed, move, fraction=1.0):
    """3,000 points sorted into cells and stored in that order, then a ``fraction`` of them
    moved up to ``move`` cells (some out of the box: clamped): (grid, the sort's cell starts,
    its sorted keys, the new keys, and the counting sort's starts and order of the new keys)."""
    rng = np.random.default_rng(seed)
    grid = Grid.over(0, 0, 2, 1, 0.1)
    x, y = rng.uniform(0, 2, 3000), rng.uniform(0, 1, 3000)
    keys, old_start, order = sorted_into_cells(x, y, grid)
    x, y = x[order], y[order]  # stored in cell order, as after a sort
    moving = rng.random(x.size) < fraction
    x = x + moving * rng.uniform(-move, move, x.size) * grid.size
    y = y + moving * rng.uniform(-move, move, y.size) * grid.size
    new_keys = _keys(x, y, grid)
    ref_start = np.zeros(grid.ncells + 1, dtype=np.int64)
    ref_order = np.zeros(x.size, dtype=np.int64)
    counting_sort(new_keys, ref_start, np.zeros(grid.ncells, dtype=np.int64), ref_order)
    return grid, old_start, keys[order], new_keys, ref_start, ref_order


@pytest.mark.parametrize("bands", [1, 2, 3, 7])
@pytest.mark.parametrize("move, parallel_ok", [(0.9, True), (3.0, False)])
def test_band_parallel_sort_equals_the_serial_sort_or_declines(move, parallel_ok, bands):
    grid, old_start, _, new_keys, ref_start, ref_order = _moved_after_a_sort(7, move)
    start = np.full(grid.ncells + 1, -1, dtype=np.int64)
    order = np.full(new_keys.size, -1, dtype=np.int64)
    bounds = np.zeros(bands + 1, dtype=np.int64)
    band_bounds(old_start, grid.nx, grid.ny, bounds)
    ok = sort_by_bands(new_keys, old_start, grid.nx, grid.ny, bounds,
                       np.zeros(bands + 1, dtype=np.int64), start,
                       np.zeros(grid.ncells, dtype=np.int64), order)
    assert ok == (parallel_ok or bands == 1)  # one band sees every particle
    if ok:
        np.testing.assert_array_equal(order, ref_order)
        np.testing.assert_array_equal(start, ref_start)


@pytest.mark.parametrize("move, fraction, budget_ok", [(0.3, 0.05, True), (1.5, 1.0, True),
                                                     (3.0, 1.0, False)])
def test_resort_equals_the_serial_sort_or_declines_past_its_budget(move, fraction, budget_ok):
    grid, old_start, sorted_keys, new_keys, ref_start, ref_order = _moved_after_a_sort(
        11, move, fraction)
    assert 0 < (new_keys != sorted_keys).sum() < new_keys.size
    start = np.full(grid.ncells + 1, -1, dtype=np.int64)
    order = np.full(new_keys.size, -1, dtype=np.int64)
    budget = 10**12 if budget_ok else new_keys.size + grid.ncells  # unlimited, or the solver's
    ok = resort(new_keys, sorted_keys, old_start, start, order, budget)
    assert ok == budget_ok
    if ok:
        np.testing.assert_array_equal(order, ref_order)
        np.testing.assert_array_equal(start, ref_start)
        np.testing.assert_array_equal(sorted_keys, new_keys[ref_order])
        out = np.zeros_like(sorted_keys)
        sorted_keys_of(new_keys, ref_order, out)
        np.testing.assert_array_equal(out, sorted_keys)


def test_bands_hold_about_equal_particle_counts():
    grid = Grid.over(0, 0, 1, 1, 0.1)  # 10 rows
    y = np.repeat((np.arange(10) + 0.5) * 0.1, [90, 90, 90, 90, 10, 10, 10, 10, 0, 0])
    _, old_start, _ = sorted_into_cells(np.full(y.size, 0.05), y, grid)
    bounds = np.zeros(3, dtype=np.int64)
    band_bounds(old_start, grid.nx, grid.ny, bounds)
    np.testing.assert_array_equal(bounds, [0, 2, 10])  # 180 and 220 of the 400 particles


def test_each_cells_reach_covers_every_pair_of_particles_of_their_own_size():
    """Particles of two sizes (h and 4 h, the coarse ones in a band across the box) on cells of
    the small h: every pair within h_i + h_j lies within the reach of both of its cells, and
    cells far from the coarse particles reach 2 cells, not the grid's 8."""
    from sphflow.core.cells import cell_reach

    rng = np.random.default_rng(3)
    n = 3000
    x, y = rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)
    h = np.where((y > 0.45) & (y < 0.55), 0.04, 0.01)
    grid = Grid.over(0.0, 0.0, 1.0, 1.0, 2 * 0.04, 8)  # cells of 0.01, reach 8
    keys = np.array([cell_of(a, b, grid)[1] * grid.nx + cell_of(a, b, grid)[0]
                     for a, b in zip(x, y)])
    order = np.argsort(keys, kind="stable")
    x, y, h, keys = x[order], y[order], h[order], keys[order]
    cell_start = np.searchsorted(keys, np.arange(grid.ncells + 1))
    reach = np.zeros(grid.ncells, dtype=np.int64)
    cell_reach(cell_start, h, grid, np.zeros((2, grid.ncells)), reach)
    cx, cy = keys % grid.nx, keys // grid.nx
    r = np.hypot(x[:, None] - x[None], y[:, None] - y[None])
    i, j = np.nonzero((r < h[:, None] + h[None]) & (r > 0))
    apart = np.maximum(np.abs(cx[i] - cx[j]), np.abs(cy[i] - cy[j]))
    assert (apart <= reach[keys[i]]).all() and (apart <= reach[keys[j]]).all()
    assert apart.max() > 2  # the coarse pairs need more than the fine cells' reach
    far = np.unique(keys[np.abs(y - 0.5) > 0.15])  # more than k cells from the band
    assert (reach[far] == 2).all() and reach.max() == 8
