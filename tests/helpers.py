"""Shared builders for the tests: explicit numerical parameters, jittered particle clouds with
optional wall rows and a small rigid body, and the one helper that checks a computation gives
bitwise the same result on different thread counts."""

import numba
import numpy as np

from sphflow.core.body import RigidBody
from sphflow.core.fields import BODY, FLUID, WALL
from sphflow.core.kernels import WENDLAND
from sphflow.core.step import Params, Stepper

DX = 0.01  # particle spacing of every cloud, m


def params(dx=DX, **overrides):
    """``Params`` for a cloud of spacing ``dx``: h = 1.3 dx, c0 = 20 m/s, alpha 0.1 (and the
    walls' alpha the same unless given), no diffusion, no gravity, gather; any field can be
    overridden."""
    values = dict(h=1.3 * dx, c0=20.0, rho0=1000.0, alpha=0.1, wall_viscosity="full", delta=0.0,
                  kernel=WENDLAND, gx=0.0, gy=0.0, cfl=0.25, cfl_speed="absolute",
                  parallel="gather", strip_factor=1.5, block_width=8, tensile=0.0, shifting=0.0,
                  shifting_speed="local", shifting_walls="shift", dx=dx)
    values.update(overrides)
    if "wall_alpha" not in overrides:
        values["wall_alpha"] = values["alpha"]
    return Params(**values)


def cloud(n_side=14, seed=0, wall_layers=0, jitter=0.2, speed=0.3, rho_spread=(-0.01, 0.01),
          body=None, body_speed=-1.0, head_room=0.05, own_h=False, **param_overrides):
    """A stepper over a jittered square of n_side x n_side fluid particles (spacing DX) with
    random velocities and densities, ``wall_layers`` rows of wall beneath it and, with
    ``body="prescribed" | "heave" | "planar"``, a 4 x 3 rigid body just above it moving at
    ``body_speed`` (m/s, up positive); ``own_h``: the stepper's smoothing length per particle.
    Returns the stepper (its ``body`` attribute holds the body, if any)."""
    rng = np.random.default_rng(seed)
    dx = DX
    ix, iy = np.meshgrid(np.arange(n_side), np.arange(n_side))
    x = (ix.ravel() + 0.5) * dx + rng.uniform(-jitter, jitter, ix.size) * dx
    y = (iy.ravel() + 0.5) * dx + rng.uniform(-jitter, jitter, ix.size) * dx
    kind = np.full(x.size, FLUID, dtype=np.int8)
    wx = (np.arange(-3, n_side + 3) + 0.5) * dx
    for layer in range(wall_layers):
        x = np.concatenate([x, wx])
        y = np.concatenate([y, np.full(wx.size, -(layer + 0.5) * dx)])
        kind = np.concatenate([kind, np.full(wx.size, WALL, dtype=np.int8)])
    rigid = None
    if body is not None:
        bx, by = np.meshgrid((np.arange(4) + 4.5) * dx, (np.arange(3) + n_side + 0.6) * dx)
        lx, ly = bx.ravel() - bx.mean(), by.ravel() - by.mean()
        rigid = RigidBody(x.size, lx, ly, 2.0, 1e-3, bx.mean(), by.mean(), 0.0, body_speed, body,
                          -param_overrides.get("gy", 0.0))
        x = np.concatenate([x, bx.ravel()])
        y = np.concatenate([y, by.ravel()])
        kind = np.concatenate([kind, np.full(lx.size, BODY, dtype=np.int8)])
    n = x.size
    u, v = rng.normal(0, speed, n), rng.normal(0, speed, n)
    u[kind == WALL] = 0.0
    v[kind == WALL] = 0.0
    rho = 1000.0 * (1 + rng.uniform(*rho_spread, n))
    top = n_side * dx + (0.05 if body is None else 0.2) + head_room
    box = (-0.05, -0.05, n_side * dx + 0.05, top)
    # the walls are a floor: the inside of the "tank" is y >= 0 (for free-slip walls)
    return Stepper(x, y, u, v, rho, rho * dx * dx, kind, box, params(**param_overrides),
                   body=rigid, container=(-1.0, 1.0, 0.0), own_h=own_h)


def scene(name, *overrides):
    """The scene of ``conf/scene/<name>.yaml`` (with ``scene.*`` overrides, e.g.
    "scene.deadrise=30"), built as a run builds it."""
    from sphflow.config import run_spec
    from sphflow.scenes import make_scene

    spec = run_spec([f"scene={name}", *overrides])
    return make_scene(spec.scene_target, spec.scene_params)


def completed_run(out_dir, *overrides):
    """Run the command-line ``overrides`` (progress off) into ``out_dir``, assert that the run
    completed, and return ``out_dir``: the body of the module fixtures that share one run."""
    from sphflow.config import run_spec
    from sphflow.run import run

    assert run(run_spec([*overrides, "output.progress=off"]), out_dir).status == "completed"
    return out_dir


def stepper_for(*overrides):
    """The compiled stepper a run of these command-line overrides would use (built, not
    prepared)."""
    from sphflow.config import run_spec
    from sphflow.preflight import plan
    from sphflow.run import build, make_stepper

    run = plan(run_spec(overrides))
    return make_stepper(run, *build(run))[0]


def same_on_thread_counts(compute, threads=(1, 2)):
    """Run ``compute()`` (it returns an array or a tuple of arrays) on each thread count in
    turn (capped at Numba's pool) and assert that every result is bitwise the first."""
    results = []
    try:
        for t in threads:
            numba.set_num_threads(min(t, numba.config.NUMBA_NUM_THREADS))
            out = compute()
            results.append(out if isinstance(out, tuple) else (out,))
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    for other in results[1:]:
        for a, b in zip(results[0], other):
            np.testing.assert_array_equal(a, b)
    return results[0]


def sorted_into_cells(x, y, grid):
    """(keys, cell_start, order) of the points (x, y) counting-sorted into the cells of
    ``grid``: the sorted order's k-th point is the old point ``order[k]``."""
    from sphflow.core.cells import cell_keys, counting_sort
    from sphflow.core.fields import NF, NI, X, Y

    f = np.zeros((NF, x.size))
    f[X], f[Y] = x, y
    keys = np.zeros(x.size, dtype=np.int64)
    cell_keys(f, np.zeros((NI, x.size), dtype=np.int64), 0.0, grid, keys)
    start = np.zeros(grid.ncells + 1, dtype=np.int64)
    cursor = np.zeros(grid.ncells, dtype=np.int64)
    order = np.zeros(x.size, dtype=np.int64)
    counting_sort(keys, start, cursor, order)
    return keys, start, order
