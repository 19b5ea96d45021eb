"""Per-step stability scans: per-particle flags reduced over fixed chunks (so the verdict and the
worst particle never depend on the thread count), one parallel pass over the particles; and the
wedge's inside check over the cells around the wedge alone, reduced row by row."""

import math

import numba as nb
import numpy as np

from .cells import cell_of
from .fields import FLUID, KIND, P, RHO, U, V, X, X0, Y, Y0
from .rates import NCHUNK  # the same fixed chunking as the time-step reductions
# criteria, in the order of the returned counts
NONFINITE, DENSITY, MOVE, ESCAPE = range(4)
NCRIT = 4


@nb.njit(parallel=True, cache=True)
def scan(f, w, ik, rho_lo, rho_hi, max_move, xlo, xhi, ylo, counts, worst, badness, pmax):
    """Count fluid particles that are not finite, outside [rho_lo, rho_hi], moved more than
    ``max_move`` in the last step (from X0, Y0) or left the box x in [xlo, xhi], y >= ylo;
    ``worst[c]`` is the sorted index of the worst one of criterion c (-1 if none). Returns the
    largest fluid pressure. counts (NCRIT, NCHUNK) int, worst/badness (NCRIT, NCHUNK), pmax
    (NCHUNK) scratch: nothing is allocated per step."""
    n = f.shape[1]
    kind = ik[KIND]
    size = (n + NCHUNK - 1) // NCHUNK
    mm2 = max_move * max_move
    for c in nb.prange(NCHUNK):
        for k in range(NCRIT):
            counts[k, c] = 0
            worst[k, c] = -1
            badness[k, c] = -1.0
        pm = -np.inf
        for i in range(c * size, min((c + 1) * size, n)):
            if kind[i] != FLUID:
                continue
            x, y, rho = f[X, i], f[Y, i], f[RHO, i]
            s = x + y + f[U, i] + f[V, i] + rho + w[P, i]
            if not math.isfinite(s):
                counts[NONFINITE, c] += 1
                if worst[NONFINITE, c] < 0:
                    worst[NONFINITE, c] = i
                    badness[NONFINITE, c] = 1.0
                continue
            pm = max(pm, w[P, i])
            dev = max(rho_lo - rho, rho - rho_hi)
            if dev > 0.0:
                counts[DENSITY, c] += 1
                if dev > badness[DENSITY, c]:
                    badness[DENSITY, c] = dev
                    worst[DENSITY, c] = i
            d2 = (x - f[X0, i]) ** 2 + (y - f[Y0, i]) ** 2
            if d2 > mm2:
                counts[MOVE, c] += 1
                if d2 > badness[MOVE, c]:
                    badness[MOVE, c] = d2
                    worst[MOVE, c] = i
            out = max(xlo - x, x - xhi, ylo - y)
            if out > 0.0:
                counts[ESCAPE, c] += 1
                if out > badness[ESCAPE, c]:
                    badness[ESCAPE, c] = out
                    worst[ESCAPE, c] = i
        pmax[c] = pm
    pm = pmax[0]
    for c in range(1, NCHUNK):  # a loop: ndarray.max compiles for a second
        pm = max(pm, pmax[c])
    return pm


@nb.njit(inline="always", cache=True)
def _depth_in_wedge(px, py, xk, yk, c, s, tanb, height):
    """Depth of a point inside a wedge (keel (xk, yk), heel with cosine c and sine s, deadrise
    tan(beta) = tanb, chine height ``height`` above the keel); negative outside."""
    dx = px - xk
    dy = py - yk
    bx = c * dx + s * dy  # body frame: keel at the origin, apex down
    by = -s * dx + c * dy
    return min((by - abs(bx) * tanb) / math.sqrt(1.0 + tanb * tanb), height - by)


@nb.njit(cache=True)
def inside_wedge(x, y, kind, cell_start, grid, xk, yk, theta, tanb, height, margin, pad,
                 row_count, row_first):
    """(count, first sorted index or -1) of the fluid particles deeper than ``margin`` inside a
    wedge with keel (xk, yk), heel theta, deadrise tan(beta) = tanb and chine height
    ``height`` above the keel. Only the cells of the wedge's bounding box, widened by ``pad``
    (what a particle may have moved since the last cell sort ``cell_start``), are visited: the
    work is the wedge's, not the tank's, and serial (a few percent of the particles, one
    comparison each: a parallel loop would cost more to compile than it saves in a run).
    ``row_count``, ``row_first`` (at least ``grid.ny``): scratch, one row of cells each, summed
    in row order."""
    c = math.cos(theta)
    s = math.sin(theta)
    half = height / tanb  # the chines at (-half, height) and (half, height) in the body frame
    x_lo = min(xk, xk - c * half - s * height, xk + c * half - s * height) - pad
    x_hi = max(xk, xk - c * half - s * height, xk + c * half - s * height) + pad
    y_lo = min(yk, yk - s * half + c * height, yk + s * half + c * height) - pad
    y_hi = max(yk, yk - s * half + c * height, yk + s * half + c * height) + pad
    cx0, cy0 = cell_of(x_lo, y_lo, grid)
    cx1, cy1 = cell_of(x_hi, y_hi, grid)
    nx = grid.nx
    for r in range(cy1 - cy0 + 1):
        row = (cy0 + r) * nx
        count = 0
        first = -1
        for i in range(cell_start[row + cx0], cell_start[row + cx1 + 1]):
            if kind[i] == FLUID and _depth_in_wedge(x[i], y[i], xk, yk, c, s, tanb,
                                                    height) > margin:
                count += 1
                if first < 0:
                    first = i
        row_count[r] = count
        row_first[r] = first
    total = 0
    first = -1
    for r in range(cy1 - cy0 + 1):  # rows in sorted order: the first found is the least index
        total += row_count[r]
        if first < 0:
            first = row_first[r]
    return total, first


@nb.njit(cache=True)
def wedge_depths(x, y, xk, yk, theta, tanb, height, out):
    """``out[i]``: the depth of point i inside the wedge of ``inside_wedge`` (negative
    outside); serial (for the analysis of snapshots)."""
    c = math.cos(theta)
    s = math.sin(theta)
    for i in range(x.size):
        out[i] = _depth_in_wedge(x[i], y[i], xk, yk, c, s, tanb, height)


def first_worst(counts, worst, badness, criterion):
    """(count, worst sorted index) of one criterion from the per-chunk arrays."""
    total = int(counts[criterion].sum())
    if total == 0:
        return 0, -1
    k = int(np.argmax(badness[criterion]))
    return total, int(worst[criterion, k])


