"""The seed paper's strip decomposition: every pair computed once and applied to both particles.

The cell grid (cells of the support 2h) is cut into horizontal strips of ``rows`` cell rows,
height H = 2h rows > 2 s h for the strip factor s (rows = floor(s) + 1). A particle in cell
(cx, cy) takes its pairs from the half stencil: the later particles of its own cell, the cell to
its right and the three cells of the row above. So a strip writes only to its own rows and to
the first row of the strip above it. Strips of even index run in parallel first, then the odd
ones: two strips running at once are two strips apart and never write the same particle, and
every particle receives its contributions in a fixed order (its lower neighbour strip first,
then its own), so results do not depend on the number of threads. Each strip is done by one
thread in grid order (rows bottom-up, cells left to right, particles in sorted order).

Same equations as ``rates.fluid_rates``; only fluid particles receive rates (walls and bodies
contribute to them). The strip layout depends only on the grid, never on the thread count.
"""

import math

import numba as nb

import numpy as np

from .cells import row_span, spread_order
from .fields import AX, AY, DRHO, FLUID, KIND, M, PR, RHO, TR, U, V, VMAX_MU, X, Y
from .rates import diffusion_constants, pair_constants, pair_terms


def strip_rows(strip_factor):
    """Cell rows per strip for the strip factor s: the least whole number above s."""
    return int(math.floor(strip_factor)) + 1


def strip_orders(ncy, rows):
    """The order in which each colour's strips are visited (even strips, odd strips):
    ``spread_order`` of their counts, stacked into one (2, count) array padded with -1."""
    nstrips = (ncy + rows - 1) // rows
    counts = [(nstrips + 1) // 2, nstrips // 2]
    out = np.full((2, max(counts[0], 1)), -1, dtype=np.int64)
    for colour, count in enumerate(counts):
        out[colour, :count] = spread_order(count) if count else []
    return out


@nb.njit(inline="always", cache=True)
def _pair(f, w, kind, i, j, xi, yi, ui, vi, rhoi, pri, tri, ki, inv_h, inv_wdx, supp2, eta2,
          visc, diff, hydro, h, kernel, use_delta, tensile):
    x = f[X]
    y = f[Y]
    kj = kind[j]
    if ki != FLUID and kj != FLUID:
        return
    dx = xi - x[j]
    dy = yi - y[j]
    r2 = dx * dx + dy * dy
    if r2 >= supp2:
        return
    rhoj = f[RHO, j]
    fij, vdotr, coef, mu = pair_terms(kernel, tensile, r2, dx, dy, ui - f[U, j], vi - f[V, j],
                                      pri, w[PR, j], rhoi, rhoj, tri, w[TR, j], inv_h, inv_wdx,
                                      eta2, visc, h)
    mi = f[M, i]
    mj = f[M, j]
    gx = coef * fij * dx
    gy = coef * fij * dy
    dr = fij * vdotr
    both = ki == FLUID and kj == FLUID
    if ki == FLUID:
        f[AX, i] -= mj * gx
        f[AY, i] -= mj * gy
        f[DRHO, i] += mj * dr
        if mu > w[VMAX_MU, i]:
            w[VMAX_MU, i] = mu
    if kj == FLUID:
        f[AX, j] += mi * gx
        f[AY, j] += mi * gy
        f[DRHO, j] += mi * dr
        if mu > w[VMAX_MU, j]:
            w[VMAX_MU, j] = mu
    if use_delta:
        if both:
            g = diff * fij * r2 / (r2 + eta2)
            drho = rhoj - rhoi - hydro * dy
            f[DRHO, i] -= g * drho * mj / rhoj
            f[DRHO, j] -= g * (-drho) * mi / rhoi


@nb.njit(inline="always", cache=True)
def _strip(f, w, ik, cell_start, ncx, ncy, s, rows, inv_h, inv_wdx, supp2, eta2, visc, diff,
           hydro, h, kernel, use_delta, tensile):
    kind = ik[KIND]
    for cy in range(s * rows, min((s + 1) * rows, ncy)):
        row = cy * ncx
        for cx in range(ncx):
            c = row + cx
            right_end = cell_start[row + min(cx + 1, ncx - 1) + 1]
            for i in range(cell_start[c], cell_start[c + 1]):
                ki = kind[i]
                xi = f[X, i]
                yi = f[Y, i]
                ui = f[U, i]
                vi = f[V, i]
                rhoi = f[RHO, i]
                pri = w[PR, i]
                tri = w[TR, i]
                for j in range(i + 1, right_end):
                    _pair(f, w, kind, i, j, xi, yi, ui, vi, rhoi, pri, tri, ki, inv_h, inv_wdx,
                          supp2, eta2, visc, diff, hydro, h, kernel, use_delta, tensile)
                if cy + 1 < ncy:
                    j0, j1 = row_span(cell_start, ncx, cy + 1, cx)
                    for j in range(j0, j1):
                        _pair(f, w, kind, i, j, xi, yi, ui, vi, rhoi, pri, tri, ki, inv_h,
                              inv_wdx, supp2, eta2, visc, diff, hydro, h, kernel, use_delta,
                              tensile)


@nb.njit(parallel=True, cache=True)
def fluid_rates_strips(f, w, ik, cell_start, ncx, ncy, x0, y0, inv_cs, h, c0, alpha, delta,
                       kernel, use_delta, tensile, inv_wdx, gx, gy, rho0, rows, orders):
    """Continuity and momentum rates of every fluid particle by symmetric pair updates over
    strips of ``rows`` cell rows (same arguments as ``rates.fluid_rates`` plus ``rows`` and
    ``orders = strip_orders(ncy, rows)``)."""
    kernel = nb.literally(kernel)
    use_delta = nb.literally(use_delta)
    tensile = nb.literally(tensile)
    n = f.shape[1]
    kind = ik[KIND]
    for i in nb.prange(n):  # fluid rates start from gravity; walls keep their own motion
        if kind[i] == FLUID:
            f[AX, i] = gx
            f[AY, i] = gy
            f[DRHO, i] = 0.0
            w[VMAX_MU, i] = 0.0
    inv_h, supp2, eta2, visc = pair_constants(h, c0, alpha)
    diff, hydro = diffusion_constants(h, c0, delta, rho0, gy)
    nstrips = (ncy + rows - 1) // rows
    for colour in range(2):
        count = (nstrips - colour + 1) // 2
        # strips differ in work (water below, air above): spread each thread's share over
        # the height; which thread takes which strip never changes the result
        for k in nb.prange(count):
            s = orders[colour, k]
            _strip(f, w, ik, cell_start, ncx, ncy, 2 * s + colour, rows, inv_h, inv_wdx, supp2,
                   eta2, visc, diff, hydro, h, kernel, use_delta, tensile)
