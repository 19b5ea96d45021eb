"""Property-based checks (hypothesis): config validation over random values, kernel identities
over random distances, determinism over random thread counts, the band-parallel cell sort over
random grids and moves."""

import math

import numba
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sphflow.config import ConfigError, compose_config, validate
from sphflow.core.cells import Grid, band_bounds, counting_sort, sort_by_bands
from sphflow.core.kernels import CUBIC, SUPPORT, WENDLAND, kernel_f, kernel_w
from tests.helpers import same_on_thread_counts


@numba.njit
def _wf(kernel, r, ih):
    return kernel_w(kernel, r, ih), kernel_f(kernel, r, ih)


CFG = compose_config([])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(["solver.cfl", "solver.h_dx", "solver.delta", "solver.alpha",
                            "t_end", "scene.deadrise", "scene.mass", "guard.rho_band"]),
       value=st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_validation_accepts_exactly_the_documented_ranges(key, value):
    ranges = {"solver.cfl": (0, 4, True), "solver.h_dx": (1.0, 2.5, False),
              "solver.delta": (0, 1, False), "solver.alpha": (0, 10, False),
              "t_end": (0, math.inf, True), "scene.deadrise": (0, 90, True),
              "scene.mass": (0, math.inf, True), "guard.rho_band": (0, 1, True)}
    lo, hi, lo_open = ranges[key]
    cfg = CFG.copy()
    from omegaconf import OmegaConf

    OmegaConf.update(cfg, key, value)
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and value <= hi
    if key == "scene.deadrise":
        ok = ok and value < 90
    try:
        validate(cfg)
        accepted = True
    except ConfigError as err:
        accepted = False
        assert err.key == key and "\n" not in str(err)
    assert accepted == ok


@settings(max_examples=200, deadline=None)
@given(kernel=st.sampled_from([WENDLAND, CUBIC]), q=st.floats(0.0, 3.0),
       h=st.floats(1e-3, 10.0))
def test_kernel_is_positive_decreasing_and_compact(kernel, q, h):
    w, f = _wf(kernel, q * h, 1.0 / h)
    if (q * h) * (1.0 / h) >= SUPPORT:  # the q the kernel sees, after rounding
        assert w == 0.0 and f == 0.0
    else:
        assert w > 0.0 and f < 0.0
        w2, _ = _wf(kernel, min(q + 0.01, SUPPORT) * h, 1.0 / h)
        assert w2 <= w
        # scaling: h^2 W(q h; h) depends on q alone
        w1, _ = _wf(kernel, q, 1.0)
        assert math.isclose(w * h * h, w1, rel_tol=1e-9, abs_tol=1e-12)


@settings(max_examples=4, deadline=None)
@given(threads=st.integers(2, max(2, numba.config.NUMBA_NUM_THREADS)), seed=st.integers(0, 99))
def test_rates_are_identical_for_any_thread_count(threads, seed):
    # against one thread: a draw of 1 would compare a run with itself
    from tests.core.test_strips import _block

    def one_step():
        out = []
        for parallel in ("gather", "strips", "blocks"):
            s = _block(parallel, seed=seed, n_side=20, block_width=2)
            s.prepare()
            s.step(s.next_dt())
            out.append(s.f.copy())
        return tuple(out)

    same_on_thread_counts(one_step, (1, threads))


@settings(max_examples=40, deadline=None)
@given(nx=st.integers(1, 12), ny=st.integers(1, 12), n=st.integers(0, 400),
       move=st.floats(0.0, 2.5), bands=st.integers(1, 5), seed=st.integers(0, 2**31))
def test_band_parallel_sort_is_the_serial_sort_or_declines(nx, ny, n, move, bands, seed):
    rng = np.random.default_rng(seed)
    grid = Grid.over(0.0, 0.0, nx * 0.1, ny * 0.1, 0.1)

    def keys_of(x, y):
        cx = np.clip((x / grid.size).astype(np.int64), 0, grid.nx - 1)
        cy = np.clip((y / grid.size).astype(np.int64), 0, grid.ny - 1)
        return cy * grid.nx + cx

    def serial(keys):
        start = np.zeros(grid.ncells + 1, dtype=np.int64)
        order = np.zeros(keys.size, dtype=np.int64)
        counting_sort(keys, start, np.zeros(grid.ncells, dtype=np.int64), order)
        return start, order

    x, y = rng.uniform(-0.05, nx * 0.1 + 0.05, n), rng.uniform(-0.05, ny * 0.1 + 0.05, n)
    old_start, order = serial(keys_of(x, y))
    x = x[order] + rng.uniform(-move, move, n) * 0.1  # stored in cell order, then moved
    y = y[order] + rng.uniform(-move, move, n) * 0.1
    keys = keys_of(x, y)
    ref_start, ref_order = serial(keys)
    start = np.full(grid.ncells + 1, -1, dtype=np.int64)
    got = np.full(n, -1, dtype=np.int64)
    row_starts = old_start[np.arange(grid.ny + 1) * grid.nx]
    old_row = np.searchsorted(row_starts, np.arange(n), side="right") - 1
    rows_moved = np.abs(keys // grid.nx - old_row)
    bounds = np.zeros(bands + 1, dtype=np.int64)
    band_bounds(old_start, grid.nx, grid.ny, bounds)
    assert bounds[0] == 0 and bounds[-1] == grid.ny and np.all(np.diff(bounds) >= 0)
    ok = sort_by_bands(keys, old_start, grid.nx, grid.ny, bounds,
                       np.zeros(bands + 1, dtype=np.int64), start,
                       np.zeros(grid.ncells, dtype=np.int64), got)
    if bands == 1 or np.all(rows_moved <= 1):
        assert ok  # one band sees every particle; a move of one row is always found
    if ok:
        np.testing.assert_array_equal(got, ref_order)
        np.testing.assert_array_equal(start, ref_start)
    else:
        assert np.any(rows_moved > 1)
