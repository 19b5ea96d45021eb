"""Particle spacing of stored snapshots: the fingerprint of the tensile instability.

Under negative pressure, SPH particles attract their nearest neighbours and pair up or clump
(Swegle et al. 1995): the nearest-neighbour distance of some particles falls far below the
initial spacing dx, while the rest of the flow looks normal. ``spacing_history`` reduces each
snapshot of a run to the smallest nearest-neighbour distance of the fluid, its 1st percentile,
the fraction of fluid particles closer than ``CLUMPED`` dx to another fluid particle, and the
fraction under negative pressure. Distances are in units of the run's dx.
"""

import numba as nb
import numpy as np

from ..core.cells import Grid, cell_of, counting_sort, row_span, stencil_rows
from ..core.fields import FLUID

CLUMPED = 0.7  # nearest fluid neighbour closer than this many dx: paired or clumped


@nb.njit(cache=True)
def nearest_distance(x, y, cell):
    """Distance from every point to its nearest other point (inf if none within ``cell``),
    by the core's cell sort on a grid of size ``cell``; serial, deterministic."""
    n = x.size
    out = np.full(n, np.inf)
    if n == 0:
        return out
    x0 = x.min()
    y0 = y.min()
    inv = 1.0 / cell
    nx = int((x.max() - x0) * inv) + 1
    ny = int((y.max() - y0) * inv) + 1
    grid = Grid(nx, ny, x0, y0, cell, inv, 1)
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx, cy = cell_of(x[i], y[i], grid)
        keys[i] = cy * nx + cx
    start = np.empty(nx * ny + 1, dtype=np.int64)
    order = np.empty(n, dtype=np.int64)
    counting_sort(keys, start, np.empty(nx * ny, dtype=np.int64), order)
    for i in range(n):
        cy, cx = divmod(keys[i], nx)
        best = np.inf
        ry0, ry1 = stencil_rows(cy, grid)
        for ry in range(ry0, ry1):
            j0, j1 = row_span(start, grid, ry, cx)
            for k in range(j0, j1):
                j = order[k]
                if j != i:
                    d = (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2
                    if d < best:
                        best = d
        if best <= cell * cell:
            out[i] = np.sqrt(best)
    return out


def spacing_history(run_dir):
    """One row per snapshot of the run: time, min_spacing and p01_spacing (in dx),
    clumped_fraction (nearest fluid neighbour < CLUMPED dx) and negative_p_fraction."""
    import pandas as pd

    from ..store import open_particles

    ds = open_particles(run_dir)
    dx = float(ds.attrs["dx"])
    fluid = ds["kind"].values == FLUID
    rows = []
    for k in range(ds.sizes["time"]):
        snap = ds.isel(time=k)
        x = snap["x"].values[fluid]
        y = snap["y"].values[fluid]
        d = nearest_distance(x, y, 2.0 * dx) / dx  # exact up to 2 dx, inf beyond
        rows.append({"time": float(snap["time"]), "min_spacing": float(d.min()),
                     "p01_spacing": float(np.percentile(d, 1)),
                     "clumped_fraction": float(np.mean(d < CLUMPED)),
                     "negative_p_fraction": float(np.mean(snap["p"].values[fluid] < 0.0))})
    ds.close()
    return pd.DataFrame(rows)
