"""The fluid pressure at points on walls and bodies: gauges and the stations of a body's surface.

At a point x_w on a wall moving with acceleration a_w, from the fluid particles f within the
support (walls and bodies excluded: their pressure is a model of the wall, not a measurement):
  p(x_w) = sum_f [p_f + rho_f (g - a_w) . (x_w - x_f)] W_wf V_f / sum_f W_wf V_f,  V_f = m_f/rho_f,
a Shepard-normalised SPH interpolation: the normalisation makes up for the half of the support
that lies in the wall, and the body-force term carries each particle's pressure to the wall
point as the wall model does (Adami, Hu & Adams 2012, eq. 27), so that a tank at rest reads
rho0 g (H - y) on its wall rather than the pressure a little way into the water. NaN where no
fluid particle is in the support (a dry gauge). Each point sums its neighbours in the fixed
sorted order: the readings do not depend on the thread count.
"""

import math

import numba as nb

from .cells import cell_of, row_span
from .fields import FLUID, KIND, M, P, RHO, X, Y
from .kernels import SUPPORT, kernel_w


@nb.njit(parallel=True, cache=True)
def probe_pressure(f, w, ik, cell_start, grid, c, kernel, px, py, pax, pay, out):
    """``out[k]``: the interpolated pressure at point (px[k], py[k]) of a wall whose
    acceleration there is (pax[k], pay[k])."""
    kernel = nb.literally(kernel)
    x = f[X]
    y = f[Y]
    rho = f[RHO]
    m = f[M]
    kind = ik[KIND]
    p = w[P]
    inv_h = 1.0 / c.h
    supp2 = (SUPPORT * c.h) ** 2
    for k in nb.prange(px.size):
        xk = px[k]
        yk = py[k]
        bx = c.gx - pax[k]
        by = c.gy - pay[k]
        cx, cy = cell_of(xk, yk, grid)
        sw = 0.0
        sp = 0.0
        for ry in range(max(cy - 1, 0), min(cy + 2, grid.ny)):
            j0, j1 = row_span(cell_start, grid.nx, ry, cx)
            for j in range(j0, j1):
                if kind[j] != FLUID:
                    continue
                dx = xk - x[j]
                dy = yk - y[j]
                r2 = dx * dx + dy * dy
                if r2 >= supp2:
                    continue
                wv = kernel_w(kernel, math.sqrt(r2), inv_h) * m[j] / rho[j]
                sw += wv
                sp += (p[j] + rho[j] * (bx * dx + by * dy)) * wv
        out[k] = sp / sw if sw > 0.0 else math.nan
