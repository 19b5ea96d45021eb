"""Cell-linked-list neighbour search by counting sort.

The domain box is cut into square cells of the kernel support (2h). Every step the particles
are counting-sorted by cell (a stable sort, so the order never depends on the thread count) and
all per-particle fields are gathered into the new order, so that the particles of one cell, and
of one row of three neighbouring cells, sit next to each other in memory. ``cell_start[c]`` is
the first sorted index of cell c; cell c holds ``cell_start[c] : cell_start[c + 1]``.

Particles outside the box are clamped into the edge cells. Clamping maps cells that differ by at
most one to cells that differ by at most one, so neighbour lists stay exact; it only costs
distance checks if many particles leave the box.
"""

import numba as nb
import numpy as np

from .fields import X, Y


class Grid:
    """Cell grid over a fixed box: origin, cell size and cell counts."""

    def __init__(self, xmin, ymin, xmax, ymax, cell_size):
        self.x0 = float(xmin)
        self.y0 = float(ymin)
        self.size = float(cell_size)
        self.nx = max(1, int(np.ceil((xmax - xmin) / cell_size)))
        self.ny = max(1, int(np.ceil((ymax - ymin) / cell_size)))

    @property
    def ncells(self):
        return self.nx * self.ny


@nb.njit(inline="always", cache=True)
def cell_of(x, y, x0, y0, inv_cs, ncx, ncy):
    """Cell (cx, cy) of a point, clamped into the grid."""
    cx = min(max(int((x - x0) * inv_cs), 0), ncx - 1)
    cy = min(max(int((y - y0) * inv_cs), 0), ncy - 1)
    return cx, cy


@nb.njit(inline="always", cache=True)
def row_span(cell_start, ncx, ry, cx):
    """Sorted-index range [j0, j1) of the cells cx - 1 .. cx + 1 of row ry (one contiguous
    block of memory); loop ry over cy - 1 .. cy + 1 for the full 3 x 3 stencil."""
    row = ry * ncx
    return cell_start[row + max(cx - 1, 0)], cell_start[row + min(cx + 1, ncx - 1) + 1]


@nb.njit(parallel=True, cache=True)
def cell_keys(f, x0, y0, inv_cs, ncx, ncy, keys):
    """Row-major cell index of every particle (clamped into the grid)."""
    x = f[X]
    y = f[Y]
    for i in nb.prange(x.size):
        cx, cy = cell_of(x[i], y[i], x0, y0, inv_cs, ncx, ncy)
        keys[i] = cy * ncx + cx


@nb.njit(cache=True)
def counting_sort(keys, cell_start, cursor, order):
    """Stable counting sort by cell: ``order[k]`` is the old index of the k-th sorted particle.

    ``cell_start`` (ncells + 1) receives the prefix sum; ``cursor`` (ncells) is scratch.
    """
    ncells = cursor.size
    cell_start[:] = 0
    for i in range(keys.size):
        cell_start[keys[i] + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
        cursor[c] = cell_start[c]
    for i in range(keys.size):
        k = keys[i]
        order[cursor[k]] = i
        cursor[k] += 1


@nb.njit(parallel=True, cache=True)
def reorder(order, f_src, f_dst, i_src, i_dst, nf):
    """Gather the first ``nf`` float fields and every integer field into sorted order (one
    pass over memory)."""
    ni = i_src.shape[0]
    for k in nb.prange(order.size):
        o = order[k]
        for a in range(nf):
            f_dst[a, k] = f_src[a, o]
        for a in range(ni):
            i_dst[a, k] = i_src[a, o]
