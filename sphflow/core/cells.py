"""Cell-linked-list neighbour search by counting sort.

The domain box is cut into square cells of the kernel support (2h). Every step the particles
are counting-sorted by cell (a stable sort, so the order never depends on the thread count) and
all per-particle fields are gathered into the new order, so that the particles of one cell, and
of one row of three neighbouring cells, sit next to each other in memory. ``cell_start[c]`` is
the first sorted index of cell c; cell c holds ``cell_start[c] : cell_start[c + 1]``.

After the first sort the particles are nearly in order, and each moves less than a cell between
sorts (the stability guard stops a run whose particles jump further), so ``sort_by_rows``
sorts row by row in parallel: the particles of a new cell row come only from the old rows
next to it. It produces exactly the order of the serial sort, and falls back to it when a
particle jumped further.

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


def spread_order(count):
    """The numbers 0 .. count - 1 in van der Corput (bit-reversed) order: any contiguous block
    of the sequence samples the whole range evenly. Parallel loops visit rows or strips in this
    order, so each thread's share (a contiguous block of iterations) mixes water (below) and air
    (above). Which thread takes which row or strip never changes a result."""
    bits = max(1, int(count - 1).bit_length())
    seq = [int(format(j, f"0{bits}b")[::-1], 2) for j in range(1 << bits)]
    return np.array([r for r in seq if r < count], dtype=np.int64)


@nb.njit(inline="always", cache=True)
def _source(key, below, ncx):
    """For a particle of old row q now in cell ``key``, with ``below`` the first cell of row
    q - 1: its source slot d = 2, 1 or 0 seen from its new row (new row q - 1, q or q + 1,
    whose sources are old rows r - 1 + d); 3 if it moved further. No integer division."""
    off = key - below
    if off < 0:
        return 3
    if off < ncx:
        return 2
    if off < 2 * ncx:
        return 1
    if off < 3 * ncx:
        return 0
    return 3


@nb.njit(parallel=True, cache=True)
def sort_by_rows(keys, old_start, ncx, ncy, cell_start, counts, row_start, order, rows_order):
    """The stable counting sort of ``counting_sort``, in parallel by cell rows, for particles
    stored in the cell order ``old_start`` of the previous sort.

    A particle of old row q can only land in rows q - 1, q, q + 1 (d = 0, 1, 2). Cell c of new
    row r takes, in this order, the particles from old row r - 1, then r, then r + 1, each in
    increasing old index: exactly the serial sort's order. ``counts[d, c]`` counts (and then
    places) the particles coming into c from old row r - 1 + d; every (d, c) belongs to one old
    row, so rows run in parallel without sharing a slot. ``row_start`` (ncy + 1) is scratch;
    rows are visited in ``rows_order`` (``spread_order(ncy)``).

    Returns False (outputs undefined) if some particle moved more than one cell row since the
    previous sort; then run ``counting_sort`` instead."""
    n = keys.size
    for k in nb.prange(ncy):  # new rows: clear the counts of their cells
        first = rows_order[k] * ncx
        for c in range(first, first + ncx):
            counts[0, c] = 0
            counts[1, c] = 0
            counts[2, c] = 0
    for k in nb.prange(ncy):  # old rows: count where their particles go
        q = rows_order[k]
        below = (q - 1) * ncx  # first cell of row q - 1 (d = 0)
        moved_far = 0
        for i in range(old_start[q * ncx], old_start[(q + 1) * ncx]):
            key = keys[i]
            d = _source(key, below, ncx)
            if d < 3:
                counts[d, key] += 1
            else:
                moved_far += 1
        row_start[q + 1] = moved_far
    far = 0
    for q in range(ncy):
        far += row_start[q + 1]
    if far > 0:
        return False
    for k in nb.prange(ncy):  # particles per new row
        r = rows_order[k]
        first = r * ncx
        total = 0
        for c in range(first, first + ncx):
            total += counts[0, c] + counts[1, c] + counts[2, c]
        row_start[r + 1] = total
    row_start[0] = 0
    for r in range(ncy):
        row_start[r + 1] += row_start[r]
    for k in nb.prange(ncy):  # new rows: cell starts, and where each source row's block goes
        r = rows_order[k]
        first = r * ncx
        start = row_start[r]
        for c in range(first, first + ncx):
            cell_start[c] = start
            for d in range(3):
                m = counts[d, c]
                counts[d, c] = start
                start += m
    cell_start[ncx * ncy] = n
    for k in nb.prange(ncy):  # old rows: scatter
        q = rows_order[k]
        below = (q - 1) * ncx
        for i in range(old_start[q * ncx], old_start[(q + 1) * ncx]):
            key = keys[i]
            d = _source(key, below, ncx)
            order[counts[d, key]] = i
            counts[d, key] += 1
    return True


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
