"""The fluid pressure at points on walls and bodies: gauges and the stations of a body's surface.

At a point x_w on a wall moving with acceleration a_w, from the fluid particles f within the
support (walls and bodies excluded: their pressure is a model of the wall, not a measurement):
  p(x_w) = sum_f [p_f + rho_f (g - a_w) . (x_w - x_f)] W_wf V_f / sum_f W_wf V_f,  V_f = m_f/rho_f,
a Shepard-normalised SPH interpolation: the normalisation makes up for the half of the support
that lies in the wall, and the body-force term carries each particle's pressure to the wall
point as the wall model does (Adami, Hu & Adams 2012, eq. 27), so that a tank at rest reads
rho0 g (H - y) on its wall rather than the pressure a little way into the water. NaN where no
fluid particle is in the support (a dry gauge). Each point sums its neighbours in the fixed
sorted order: the readings do not depend on the thread count. With ``varh`` (a literal: the
particles have smoothing lengths of their own, ``hs``, issue 32) a point has the smoothing
length ``hp``, the stepper's smallest (a body and its gauges sit in the finest water), and
each of its pairs the mean of the two, as in the pair loops; without it the points use the
run's one h and neither ``hs`` nor ``hp`` is read.
"""

import math

import numba as nb

from .kernels import SUPPORT
from .rates import extrapolated_pressure


@nb.njit(cache=True)
def probe_pressure(f, w, ik, cell_start, grid, c, kernel, varh, hs, hp, px, py, pax, pay, out):
    """``out[k]``: the interpolated pressure at point (px[k], py[k]) of a wall whose
    acceleration there is (pax[k], pay[k]). Serial: a body's surface has a few hundred
    stations, read every surface record (a parallel loop here compiled for 1.5 s more)."""
    kernel = nb.literally(kernel)
    varh = nb.literally(varh)
    inv_h = 1.0 / c.h
    supp2 = (SUPPORT * c.h) ** 2
    for k in range(px.size):
        sw, sp = extrapolated_pressure(f, w, ik, cell_start, grid, kernel, inv_h, supp2, px[k],
                                       py[k], c.gx - pax[k], c.gy - pay[k], True, varh, hs, hp)
        out[k] = sp / sw if sw > 0.0 else math.nan


@nb.njit(cache=True)
def gauge_pressures(f, w, ik, cell_start, grid, c, kernel, varh, hs, hp, x, y, tx, ty, ax, ay,
                    offsets, owner, count, out):
    """``out[g]``: the reading of gauge g, the mean of the interpolated pressures at its
    sensor's sample points ``k`` (those with ``owner[k] == g``, ``count[g]`` of them), each
    ``offsets[k]`` along the wall's unit tangent (tx, ty)[g] from the gauge's point (x, y)[g]
    on a wall accelerating with (ax, ay)[g]; a dry sample point reads 0. One serial pass over
    the few sample points: a parallel loop's start would cost more than the sums."""
    kernel = nb.literally(kernel)
    varh = nb.literally(varh)
    inv_h = 1.0 / c.h
    supp2 = (SUPPORT * c.h) ** 2
    out[:] = 0.0
    for k in range(offsets.size):
        g = owner[k]
        px = x[g] + offsets[k] * tx[g]
        py = y[g] + offsets[k] * ty[g]
        sw, sp = extrapolated_pressure(f, w, ik, cell_start, grid, kernel, inv_h, supp2, px,
                                       py, c.gx - ax[g], c.gy - ay[g], True, varh, hs, hp)
        p = sp / sw if sw > 0.0 else math.nan
        out[g] += 0.0 if math.isnan(p) else p
    for g in range(out.size):
        out[g] /= count[g]
