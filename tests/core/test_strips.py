import numba
import numpy as np
import pytest

from sphflow.core.cells import spread_order
from sphflow.core.fields import AX, AY, DRHO, FLUID, KIND, VMAX_MU, X, Y
from sphflow.core.strips import (block_orders, block_pairs, block_weights, share_cuts,
                                 shared_speedup, strip_rows)
from tests.helpers import cloud, same_on_thread_counts


def _block(parallel, seed=4, n_side=40, tensile=0.0, block_width=3, wall_viscosity="full"):
    """Jittered water over three wall rows with random velocities, gravity and diffusion."""
    return cloud(n_side=n_side, seed=seed, wall_layers=3, rho_spread=(-0.005, 0.01),
                 head_room=0.25, alpha=0.1, delta=0.1, gy=-9.81, parallel=parallel,
                 tensile=tensile, block_width=block_width, wall_viscosity=wall_viscosity)


def test_strip_height_exceeds_2sh():
    assert strip_rows(1.5) == 2 and strip_rows(1.0) == 2 and strip_rows(2.0) == 3
    for s in (1.0, 1.5, 2.7):
        assert strip_rows(s) * 2.0 > 2.0 * s  # H = rows * 2h > 2 s h
        # on cells of h the same height in twice the rows: a strip still writes only to its
        # own rows and to fewer rows of the strip above than that strip has
        assert strip_rows(s, 2) == 2 * strip_rows(s) and strip_rows(s, 2) > 2


def test_spread_order_visits_every_strip_once_and_shares_them_out_evenly():
    for count in (1, 2, 7, 12, 21, 46, 100):
        order = spread_order(count)
        assert sorted(order) == list(range(count))
        # each half of the sequence (a thread's share of 2) takes about half of the lower part
        lower = count // 2
        first = sum(1 for s in order[: (count + 1) // 2] if s < lower)
        assert abs(first - lower / 2) <= 1


def _footprint(ncx, ncy, rows, cols, b):
    """The cells a block's half-stencil pair loop writes to: its own, the column to its right
    and the row above it, one column wider on each side (clipped to the grid)."""
    nbx = (ncx + cols - 1) // cols
    by, bx = divmod(b, nbx)
    cy0, cy1 = by * rows, min((by + 1) * rows, ncy)
    cx0, cx1 = bx * cols, min((bx + 1) * cols, ncx)
    cells = {(cx, cy) for cy in range(cy0, cy1) for cx in range(cx0, min(cx1 + 1, ncx))}
    if cy1 < ncy:
        cells |= {(cx, cy1) for cx in range(max(cx0 - 1, 0), min(cx1 + 1, ncx))}
    return cells


@pytest.mark.parametrize("ncx, ncy, rows, cols", [
    (10, 9, 2, 2), (11, 7, 2, 3), (25, 20, 3, 8), (7, 5, 2, 100), (1, 6, 2, 1), (40, 3, 2, 5)])
def test_blocks_of_one_colour_never_write_the_same_cell(ncx, ncy, rows, cols):
    orders, counts = block_orders(ncx, ncy, rows, cols)
    nblocks = ((ncx + cols - 1) // cols) * ((ncy + rows - 1) // rows)
    seen = [b for c in range(4) for b in orders[c, :counts[c]]]
    assert sorted(seen) == list(range(nblocks))  # every block once
    assert (orders[counts[:, None] <= np.arange(orders.shape[1])] == -1).all()
    for c in range(4):
        written = set()
        for b in orders[c, :counts[c]]:
            cells = _footprint(ncx, ncy, rows, cols, b)
            assert not cells & written, (c, b)
            written |= cells


@pytest.mark.parametrize("threads", [1, 2, 3, 8, 40])
def test_share_cuts_give_every_block_once_in_runs_of_about_equal_weight(threads):
    rng = np.random.default_rng(threads)
    orders, counts = block_orders(30, 24, 2, 3)
    weights = rng.integers(0, 50, orders.max() + 1)
    cuts = np.zeros((4, threads + 1), dtype=np.int64)
    share_cuts(weights, orders, counts, threads, cuts)
    for c in range(4):
        assert cuts[c, 0] == 0 and cuts[c, threads] == counts[c]
        assert (np.diff(cuts[c]) >= 0).all()
        mine = weights[orders[c, :counts[c]]]
        shares = [mine[cuts[c, t]:cuts[c, t + 1]].sum() for t in range(threads)]
        # each share is within one block's weight of an equal share
        assert max(shares) <= mine.sum() / threads + mine.max()


def test_block_weights_and_pairs_count_what_the_loop_sees():
    st = _block("blocks")
    st.prepare()
    g = st.grid
    rows, cols = 2, 3
    nblocks = ((g.ny + rows - 1) // rows) * ((g.nx + cols - 1) // cols)
    weights = np.zeros(nblocks, dtype=np.int64)
    block_weights(st.ik, st.cell_start, g.nx, g.ny, rows, cols, weights)
    fluid = st.ik[KIND] == FLUID
    assert weights.sum() == fluid.sum()
    pairs = np.zeros(nblocks, dtype=np.int64)
    block_pairs(st.f, st.ik, st.cell_start, g, st.params.h, rows, cols, pairs)
    x, y = st.f[X], st.f[Y]
    r2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    near = np.triu(r2 < (2.0 * st.params.h) ** 2, 1) & (fluid[:, None] | fluid[None, :])
    assert pairs.sum() == near.sum()  # every pair with a fluid particle, once


def test_shared_speedup_is_work_over_the_longest_shares():
    assert shared_speedup([[5, 5]]) == 2.0
    assert shared_speedup([[6, 2], [1, 3]]) == 12 / 9  # loops run in turn
    assert shared_speedup([[4]]) == 1.0 and shared_speedup([[0, 0]]) == 1.0


def test_blocks_as_wide_as_the_grid_are_the_strips_bitwise():
    a, b = _block("strips"), _block("blocks", block_width=10_000)
    for st in (a, b):
        st.prepare()
        for _ in range(3):
            st.step(st.next_dt())
    np.testing.assert_array_equal(a.f, b.f)


def test_narrow_blocks_differ_from_strips_only_by_round_off():
    a, b = _block("strips"), _block("blocks", block_width=2)
    assert b.grid.nx > 4  # several blocks per strip, so the summation order does change
    a.prepare()
    b.prepare()
    assert not np.array_equal(a.f, b.f)
    np.testing.assert_allclose(b.f, a.f, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("parallel", ["strips", "blocks"])
@pytest.mark.parametrize("tensile, wall_viscosity", [(0.0, "full"), (0.2, "full"),
                                                     (0.0, "normal")])
def test_strips_agree_with_gather_to_round_off(parallel, tensile, wall_viscosity):
    a = _block("gather", tensile=tensile, wall_viscosity=wall_viscosity)
    b = _block(parallel, tensile=tensile, wall_viscosity=wall_viscosity)
    a.prepare()
    b.prepare()
    fluid = a.ik[KIND] == FLUID
    for row in (AX, AY, DRHO):
        scale = np.abs(a.f[row][fluid]).max()
        np.testing.assert_allclose(b.f[row][fluid], a.f[row][fluid], rtol=0, atol=1e-11 * scale)
    for _ in range(3):
        dt = a.next_dt()
        a.step(dt)
        b.step(dt)
    np.testing.assert_allclose(b.f, a.f, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("parallel", ["strips", "blocks"])
def test_each_particles_largest_approach_is_exactly_the_gathers(parallel):
    # a maximum does not depend on the order of the pairs, so the symmetric loops' max()
    # over both particles of a pair must give each fluid particle the gather's value exactly
    a, b = _block("gather"), _block(parallel)
    a.prepare()
    b.prepare()
    fluid = a.ik[KIND] == FLUID
    mu = a.w[VMAX_MU][fluid]
    assert (mu > 0.0).mean() > 0.5 and len(np.unique(mu)) > 100  # approaching pairs, varied
    np.testing.assert_array_equal(b.w[VMAX_MU][fluid], mu)


@pytest.mark.parametrize("parallel", ["strips", "blocks"])
@pytest.mark.parametrize("wall_viscosity", ["full", "normal"])
def test_strips_are_bitwise_identical_for_any_thread_count(parallel, wall_viscosity):
    def three_steps():
        st = _block(parallel, wall_viscosity=wall_viscosity)
        st.prepare()
        for _ in range(3):
            st.step(st.next_dt())
        return st.f.copy()

    same_on_thread_counts(three_steps)


def test_band_parallel_sort_leaves_the_run_bitwise_unchanged(monkeypatch):
    from sphflow.core import step

    if numba.get_num_threads() < 2:
        pytest.skip("the band-parallel sort runs on 2 threads or more")
    out = []
    for threshold in (10**12, 0):  # never / always the band-parallel sort
        monkeypatch.setattr(step, "BAND_SORT_WORK", threshold)
        st = _block("strips")
        st.prepare()
        for _ in range(4):
            st.step(st.next_dt())
        out.append(st.f.copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_the_pair_loops_two_copies_of_the_pair_body_are_the_same():
    """``_cell_block`` writes the pair's body twice (the own row's run, the rows above: one
    body in one loop measured slower); an edit to one copy alone would make the two runs of a
    particle's partners compute different physics."""
    import inspect
    import textwrap

    from sphflow.core.strips import _cell_block

    src = inspect.getsource(_cell_block.py_func)
    own = src.index("for j in range(i + 1, right_end):")
    above = src.index("for ry in range(cy + 1, y_hi):")
    store = src.index("if ki == FLUID:\n", src.index("conc[WALL_ROW, j] = 1.0", above))

    def body(text):
        return textwrap.dedent(text.split(":\n", 1)[1])

    first = body(src[own:above])
    second = body(src[above:store].split("\n", 1)[1])
    assert "pair_terms(" in first and first.count("\n") > 40
    assert first.strip() == second.strip()
