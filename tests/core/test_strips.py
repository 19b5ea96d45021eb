import numba
import numpy as np
import pytest

from sphflow.core.fields import AX, AY, DRHO, FLUID, KIND, WALL
from sphflow.core.step import Params, Stepper
from sphflow.core.cells import spread_order
from sphflow.core.strips import strip_rows


def _block(parallel, seed=4, n_side=40, tensile=0.0):
    """Jittered water over three wall rows with random velocities, gravity and diffusion."""
    rng = np.random.default_rng(seed)
    dx = 0.01
    ix, iy = np.meshgrid(np.arange(n_side), np.arange(n_side))
    x = (ix.ravel() + 0.5) * dx + rng.uniform(-0.2, 0.2, ix.size) * dx
    y = (iy.ravel() + 0.5) * dx + rng.uniform(-0.2, 0.2, ix.size) * dx
    kind = np.zeros(x.size, dtype=np.int8)
    wx = (np.arange(-3, n_side + 3) + 0.5) * dx
    for layer in range(3):
        x = np.concatenate([x, wx])
        y = np.concatenate([y, np.full(wx.size, -(layer + 0.5) * dx)])
        kind = np.concatenate([kind, np.full(wx.size, WALL, dtype=np.int8)])
    n = x.size
    u, v = rng.normal(0, 0.3, n), rng.normal(0, 0.3, n)
    u[kind == WALL] = 0.0
    v[kind == WALL] = 0.0
    rho = 1000.0 * (1 + rng.uniform(-0.005, 0.01, n))
    params = Params(h=1.3 * dx, c0=20.0, alpha=0.1, delta=0.1, parallel=parallel,
                    tensile=tensile, dx=dx)
    box = (-0.05, -0.05, n_side * dx + 0.05, n_side * dx + 0.3)
    return Stepper(x, y, u, v, rho, rho * dx * dx, kind, box, params)


def test_strip_height_exceeds_2sh():
    assert strip_rows(1.5) == 2 and strip_rows(1.0) == 2 and strip_rows(2.0) == 3
    for s in (1.0, 1.5, 2.7):
        assert strip_rows(s) * 2.0 > 2.0 * s  # H = rows * 2h > 2 s h


def test_spread_order_visits_every_strip_once_and_shares_them_out_evenly():
    for count in (1, 2, 7, 12, 21, 46, 100):
        order = spread_order(count)
        assert sorted(order) == list(range(count))
        # each half of the sequence (a thread's share of 2) takes about half of the lower part
        lower = count // 2
        first = sum(1 for s in order[: (count + 1) // 2] if s < lower)
        assert abs(first - lower / 2) <= 1


@pytest.mark.parametrize("tensile", [0.0, 0.2])
def test_strips_agree_with_gather_to_round_off(tensile):
    a, b = _block("gather", tensile=tensile), _block("strips", tensile=tensile)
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


@pytest.mark.parametrize("threads", [2])
def test_strips_are_bitwise_identical_for_any_thread_count(threads):
    out = []
    for t in (1, threads):
        numba.set_num_threads(min(t, numba.config.NUMBA_NUM_THREADS))
        st = _block("strips")
        st.prepare()
        for _ in range(3):
            st.step(st.next_dt())
        out.append(st.f.copy())
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    np.testing.assert_array_equal(out[0], out[1])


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
