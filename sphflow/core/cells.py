"""Cell-linked-list neighbour search by counting sort.

The domain box is cut into square cells of half the kernel support (h; ``REACH`` = 2 cells per
support radius 2h), so that a particle's neighbours lie in the 5 x 5 cells around its own: 25 h^2
of candidates for the support's 4 pi h^2, where cells of 2h and their 3 x 3 stencil give 36 h^2.
Every step the particles are counting-sorted by cell (a stable sort, so the order never depends
on the thread count) and all per-particle fields are gathered into the new order, so that the
particles of one cell, and of one row of ``2 REACH + 1`` neighbouring cells, sit next to each
other in memory. ``cell_start[c]`` is the first sorted index of cell c; cell c holds
``cell_start[c] : cell_start[c + 1]``. A grid carries its ``reach`` (cells per support radius):
``stencil_rows`` and ``row_span`` give a point's stencil for any reach.

After the first sort the particles are nearly in order, and each moves less than a cell between
sorts (the stability guard stops a run whose particles jump further), so ``sort_by_bands``
sorts in parallel by bands of cell rows: the particles of a band's new cells come only from
its old rows and the rows next to it. It produces exactly the order of the serial sort, for
any number of bands, and falls back to it when a particle jumped further. Where the sort is
serial (small runs), ``resort`` updates the previous sort instead: only the particles that
changed cells cost more than a look, and there is no prefix sum over every cell (at 4,226
particles on 13,312 cells, 15 us against 32 us a sort in the loop); it too gives exactly the
counting sort's order, and declines when the update would cost more than a fresh sort.

Particles outside the box are clamped into the edge cells. Clamping maps cells that differ by at
most ``reach`` to cells that differ by at most ``reach``, so neighbour lists stay exact; it only
costs distance checks if many particles leave the box.
"""

from collections import namedtuple

import numba as nb
import numpy as np

from .fields import FLUID, KIND, U, V, X, Y

# cells per support radius of the solver's grid: cells of h for the support 2h. Measured on
# developed flows (2 cores, strips, the pair loop alone): 17% less time than cells of 2h on
# the 25 deg entry at 51,755 particles, 10% on the dam break at 51,807 and on the entry at
# 400,000 (RESULTS, "Cells of h and the pairs' signal speed").
REACH = 2


class Grid(namedtuple("Grid", "nx ny x0 y0 size inv_size reach")):
    """Cell grid over a fixed box: cell counts, origin, cell size and its inverse, and the
    reach, the cells a point's neighbourhood spans on each side of its own cell (the search
    radius over the cell size). A named tuple, so compiled loops take the whole grid as one
    argument and read it by name."""

    __slots__ = ()

    @classmethod
    def over(cls, xmin, ymin, xmax, ymax, radius, reach=1):
        """The grid of cells of ``radius / reach`` covering the box [xmin, xmax] x
        [ymin, ymax], for neighbours within ``radius``."""
        cell_size = radius / reach
        nx = max(1, int(np.ceil((xmax - xmin) / cell_size)))
        ny = max(1, int(np.ceil((ymax - ymin) / cell_size)))
        return cls(nx, ny, float(xmin), float(ymin), float(cell_size), 1.0 / cell_size,
                   int(reach))

    @property
    def ncells(self):
        return self.nx * self.ny


@nb.njit(inline="always", cache=True)
def cell_of(x, y, grid):
    """Cell (cx, cy) of a point, clamped into the grid."""
    cx = min(max(int((x - grid.x0) * grid.inv_size), 0), grid.nx - 1)
    cy = min(max(int((y - grid.y0) * grid.inv_size), 0), grid.ny - 1)
    return cx, cy


@nb.njit(inline="always", cache=True)
def stencil_rows(cy, grid):
    """The rows ry0:ry1 of the stencil of a point in row cy: cy - reach .. cy + reach, within
    the grid."""
    return max(cy - grid.reach, 0), min(cy + grid.reach + 1, grid.ny)


@nb.njit(inline="always", cache=True)
def row_span(cell_start, grid, ry, cx):
    """Sorted-index range [j0, j1) of the cells cx - reach .. cx + reach of row ry (one
    contiguous range of memory); loop ry over ``stencil_rows`` for the whole stencil."""
    row = ry * grid.nx
    return (cell_start[row + max(cx - grid.reach, 0)],
            cell_start[row + min(cx + grid.reach, grid.nx - 1) + 1])


@nb.njit(parallel=True, cache=True)
def cell_keys(f, ik, dt, grid, keys):
    """Row-major cell index of every particle (clamped into the grid), where it is for
    ``dt = 0``, or at the half step of a step dt for the half-step sort: fluid particles at
    x + dt/2 u, the others where they are (walls stay, bodies are placed before)."""
    kind = ik[KIND]
    half = 0.5 * dt
    for i in nb.prange(f.shape[1]):
        x = f[X, i]
        y = f[Y, i]
        if half != 0.0 and kind[i] == FLUID:
            x = x + half * f[U, i]
            y = y + half * f[V, i]
        cx, cy = cell_of(x, y, grid)
        keys[i] = cy * grid.nx + cx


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


@nb.njit(cache=True)
def resort(keys, sorted_keys, old_start, cell_start, order, budget):
    """The stable sort of ``counting_sort`` for particles stored in the cell order of the
    previous sort (``old_start``, its sorted keys ``sorted_keys``), by updating it: a particle
    whose cell changed shifts the starts of the cells between its old and new one by one, and
    an insertion sort moves it to its place. Exactly the counting sort's ``cell_start`` and
    ``order`` (integers, and the same stable order), and ``sorted_keys`` becomes the new
    sorted keys. Its work is the particles plus the starts shifted and the places moved: cheap
    when few particles change cells, with no pass over every cell (only a copy of the
    starts). Returns False (outputs undefined) once that extra work passes ``budget``; then
    run ``counting_sort`` (and ``sorted_keys_of``) instead."""
    n = keys.size
    for c in range(old_start.size):  # a loop: a slice assignment compiles its error message
        cell_start[c] = old_start[c]
    work = 0
    last = -1  # the largest key placed so far
    for k in range(n):
        key = keys[k]
        was = sorted_keys[k]  # slot k's key at the previous sort (not yet overwritten)
        if was != key:  # the cells between start one particle earlier (moved up) or later
            lo, hi, shift = (was, key, -1) if was < key else (key, was, 1)
            for c in range(lo + 1, hi + 1):
                cell_start[c] += shift
            work += hi - lo
            if work > budget:
                return False
        if key >= last:  # in order: the usual case, without reading back what was stored
            sorted_keys[k] = key
            order[k] = k
            last = key
            continue
        j = k
        while j > 0 and sorted_keys[j - 1] > key:  # after the equal keys: stable
            sorted_keys[j] = sorted_keys[j - 1]
            order[j] = order[j - 1]
            j -= 1
        sorted_keys[j] = key
        order[j] = k
        work += k - j
        if work > budget:
            return False
    return True  # every addition to work was checked against the budget


@nb.njit(cache=True)
def sorted_keys_of(keys, order, out):
    """``out[k] = keys[order[k]]``: the keys in sorted order (``resort``'s input)."""
    for k in range(order.size):
        out[k] = keys[order[k]]


def spread_order(count):
    """The numbers 0 .. count - 1 in van der Corput (bit-reversed) order: any contiguous run
    of the sequence samples the whole range evenly. Parallel loops visit strips in this
    order, so each thread's share (a contiguous run of iterations) mixes water (below) and air
    (above). Which thread takes which strip never changes a result."""
    bits = max(1, int(count - 1).bit_length())
    seq = [int(format(j, f"0{bits}b")[::-1], 2) for j in range(1 << bits)]
    return np.array([r for r in seq if r < count], dtype=np.int64)


@nb.njit(cache=True)
def band_bounds(old_start, ncx, ncy, bounds):
    """Cut the cell rows into ``bounds.size - 1`` bands of consecutive rows holding about equal
    numbers of particles in the previous sort ``old_start``: band b is rows
    ``bounds[b] : bounds[b + 1]`` (possibly empty)."""
    bands = bounds.size - 1
    n = old_start[ncx * ncy]
    bounds[0] = 0
    b = 1
    for r in range(ncy):  # cut b goes at the row edge nearest to b n / bands particles
        before = old_start[r * ncx] * bands
        after = old_start[(r + 1) * ncx] * bands
        while b < bands and after >= b * n:
            bounds[b] = max(r if b * n - before < after - b * n else r + 1, bounds[b - 1])
            b += 1
    for k in range(b, bands + 1):
        bounds[k] = ncy


@nb.njit(parallel=True, cache=True)
def sort_by_bands(keys, old_start, ncx, ncy, bounds, band_n, cell_start, cursor, order):
    """The stable counting sort of ``counting_sort``, in parallel by bands of cell rows
    (``bounds``, from ``band_bounds``), for particles stored in the cell order ``old_start`` of
    the previous sort.

    Band b owns the cells of its rows. The particles that can land there sit, in the old order,
    in one contiguous range: the band's old rows and one row either side. Each band counts and
    then places the particles of that range whose new cell it owns, in increasing old index, so
    every cell gets exactly the serial sort's order, for any number of bands. ``band_n``
    (bands + 1) is scratch; ``cursor`` (ncells) too.

    Returns False (outputs undefined) if some particle was not found by its band, i.e. it moved
    more than one cell row across a band edge since the previous sort; then run
    ``counting_sort`` instead."""
    bands = bounds.size - 1
    for b in nb.prange(bands):  # count the particles of each owned cell
        r0 = bounds[b]
        r1 = bounds[b + 1]
        c0 = r0 * ncx
        c1 = r1 * ncx
        for c in range(c0, c1):
            cursor[c] = 0
        total = 0
        for i in range(old_start[max(r0 - 1, 0) * ncx], old_start[min(r1 + 1, ncy) * ncx]):
            k = keys[i]
            if c0 <= k < c1:
                cursor[k] += 1
                total += 1
        band_n[b + 1] = total
    band_n[0] = 0
    for b in range(bands):
        band_n[b + 1] += band_n[b]
    if band_n[bands] != keys.size:  # each particle is counted at most once
        return False
    for b in nb.prange(bands):  # cell starts, then place
        r0 = bounds[b]
        r1 = bounds[b + 1]
        c0 = r0 * ncx
        c1 = r1 * ncx
        start = band_n[b]
        for c in range(c0, c1):
            m = cursor[c]
            cell_start[c] = start
            cursor[c] = start
            start += m
        for i in range(old_start[max(r0 - 1, 0) * ncx], old_start[min(r1 + 1, ncy) * ncx]):
            k = keys[i]
            if c0 <= k < c1:
                order[cursor[k]] = i
                cursor[k] += 1
    cell_start[ncx * ncy] = keys.size
    return True


@nb.njit(inline="always", cache=True)
def stencil_rows_at(cy, grid, reach):
    """``stencil_rows`` for a reach of its own (a cell's, ``cell_reach``)."""
    return max(cy - reach, 0), min(cy + reach + 1, grid.ny)


@nb.njit(inline="always", cache=True)
def row_span_at(cell_start, grid, ry, cx, reach):
    """``row_span`` for a reach of its own (a cell's, ``cell_reach``)."""
    row = ry * grid.nx
    return (cell_start[row + max(cx - reach, 0)],
            cell_start[row + min(cx + reach, grid.nx - 1) + 1])


@nb.njit(parallel=True, cache=True)
def cell_reach(cell_start, hs, grid, scratch, reach):
    """Each cell's reach for particles of their own smoothing length (``hs``, sorted): a pair
    (i, j) interacts within h_i + h_j (the support of their mean h), so the cells a particle of
    cell c must search span ceil((H_c + N_c) / size) on each side, H_c the largest h in c and
    N_c the largest within the grid's own reach k of c (that of the largest h's, which bounds
    every pair; the largest along the rows, then along the columns). So fine particles away
    from coarse ones search a stencil of their own size, not of the coarsest support:
    ``reach[c]`` (at most k; an empty cell's is never set nor used). ``scratch`` holds two
    values per cell. Every maximum is taken in a fixed order: the reach does not depend on the
    thread count. (The ceiling forgives 1e-12 of a cell, so that equal h's of a cell's size
    give their exact reach: a pair that far out would weigh W(2 h (1 - 1e-12)), nothing at
    double precision.) Measured on the graded wedge of 40,672 particles on 182,952 cells: 3.0
    ms a call, against 4.8-8.4 ms for van Herk and Gil-Werman's windows, which gave the same
    reaches."""
    nx, ny, k = grid.nx, grid.ny, grid.reach
    hmax, near = scratch[0], scratch[1]
    for c in nb.prange(nx * ny):
        top = 0.0
        for i in range(cell_start[c], cell_start[c + 1]):
            top = max(top, hs[i])
        hmax[c] = top
    for cy in nb.prange(ny):
        for cx in range(nx):
            top = 0.0
            for x in range(max(cx - k, 0), min(cx + k, nx - 1) + 1):
                top = max(top, hmax[cy * nx + x])
            near[cy * nx + cx] = top
    for cy in nb.prange(ny):
        for cx in range(nx):
            c = cy * nx + cx
            if cell_start[c] == cell_start[c + 1]:
                continue
            top = 0.0
            for y in range(max(cy - k, 0), min(cy + k, ny - 1) + 1):
                top = max(top, near[y * nx + cx])
            span = (hmax[c] + top) / grid.size
            reach[c] = min(int(np.ceil(span * (1.0 - 1e-12))), k)
