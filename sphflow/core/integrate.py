"""Symplectic time integration of the fluid (the scheme of DualSPHysics, Crespo et al. 2015,
after Leimkuhler et al. 1996) and per-step diagnostics.

With rates R^n = (a^n, D^n) evaluated at the start of the step:
  predictor   x^{n+1/2} = x^n + dt/2 v^n,  v^{n+1/2} = v^n + dt/2 a^n,
              rho^{n+1/2} = rho^n + dt/2 D^n
  rates a^{n+1/2}, D^{n+1/2} at the half state
  corrector   v^{n+1} = v^n + dt a^{n+1/2},  x^{n+1} = x^n + dt (v^n + v^{n+1}) / 2,
              rho^{n+1} = rho^n (2 - e) / (2 + e),  e = -dt D^{n+1/2} / rho^{n+1/2}
Second order with two force evaluations per step. (A plain kick-drift-kick that kicks density
and velocity together with lagged rates is forward Euler on the acoustic pair and blows up.)

Fewer passes over memory: the predictor is done inside the half-step cell sort (the keys are
those of the predicted positions, ``cells.cell_keys`` with dt, and the gather into the new
order writes the start-of-step copies and the half state in one pass, ``reorder``), and the
corrector computes the next step's limits as it goes (``corrector``). Both give bitwise the
values of separate passes.
"""

import numba as nb

from .fields import (AX, AY, DRHO, FLUID, KIND, M, REORDER_HALF, RHO, RHO0, U, U0, V, V0,
                     VMAX_MU, X, X0, Y, Y0)
from .rates import NCHUNK, fold_limits, reduce_limits


@nb.njit(parallel=True, cache=True)
def reorder(order, f_src, f_dst, i_src, i_dst, rows, dt):
    """Gather the particles into the cell order ``order``: every integer row, and for
    ``dt = 0`` the first ``rows`` float rows. For dt > 0 this is the half-step gather with the
    predictor in it: every fluid particle's start-of-step state goes to X0 .. RHO0 and its half
    state to X .. RHO (with AX, AY, M); the other particles' first REORDER_HALF rows are
    copied. One pass over memory either way (one compiled function for both sorts)."""
    half = 0.5 * dt
    kind = i_src[KIND]
    ni = i_src.shape[0]
    copied = REORDER_HALF if half != 0.0 else rows
    # the predictor's branch first and the float rows before the integer ones: the other
    # arrangement (integer rows, then the copy's branch) measured 10-20% slower
    for k in nb.prange(order.size):
        o = order[k]
        if half != 0.0 and kind[o] == FLUID:
            x, y, u, v, rho = f_src[X, o], f_src[Y, o], f_src[U, o], f_src[V, o], f_src[RHO, o]
            ax = f_src[AX, o]
            ay = f_src[AY, o]
            f_dst[X0, k] = x
            f_dst[Y0, k] = y
            f_dst[U0, k] = u
            f_dst[V0, k] = v
            f_dst[RHO0, k] = rho
            f_dst[X, k] = x + half * u
            f_dst[Y, k] = y + half * v
            f_dst[U, k] = u + half * ax
            f_dst[V, k] = v + half * ay
            f_dst[RHO, k] = rho + half * f_src[DRHO, o]
            f_dst[AX, k] = ax
            f_dst[AY, k] = ay
            f_dst[M, k] = f_src[M, o]
        else:
            for a in range(copied):
                f_dst[a, k] = f_src[a, o]
        for a in range(ni):
            i_dst[a, k] = i_src[a, o]


@nb.njit(parallel=True, cache=True)
def corrector(f, w, ik, dt, scratch):
    """Full step of every fluid particle from the start-of-step state and half-step rates;
    returns the limits of ``rates.step_limits`` at the new state (same fixed chunks of
    ``scratch``, so the same values for any thread count)."""
    n = f.shape[1]
    kind = ik[KIND]
    size = (n + NCHUNK - 1) // NCHUNK
    for c in nb.prange(NCHUNK):
        vmax = 0.0
        amax = 0.0
        mmax = 0.0
        for i in range(c * size, min((c + 1) * size, n)):
            if kind[i] != FLUID:
                continue
            u0 = f[U0, i]
            v0 = f[V0, i]
            u = u0 + dt * f[AX, i]
            v = v0 + dt * f[AY, i]
            f[U, i] = u
            f[V, i] = v
            f[X, i] = f[X0, i] + 0.5 * dt * (u0 + u)
            f[Y, i] = f[Y0, i] + 0.5 * dt * (v0 + v)
            e = -dt * f[DRHO, i] / f[RHO, i]
            rho = f[RHO0, i] * (2.0 - e) / (2.0 + e)
            f[RHO, i] = rho
            vmax, amax, mmax = fold_limits(vmax, amax, mmax, u, v, f[AX, i], f[AY, i], rho,
                                           w[VMAX_MU, i])
        scratch[0, c] = vmax
        scratch[1, c] = amax
        scratch[2, c] = mmax
    return reduce_limits(scratch)


@nb.njit(cache=True)
def fluid_totals(f, ik, gy, y_ref, rho0, b):
    """Serial (fixed-order) sums over the fluid: kinetic energy, potential energy relative to
    y_ref, mass, min and max density, max x (the front), max y, and the internal (elastic)
    energy of the Tait law, sum_i m_i e(rho_i) with e = int_rho0^rho p / rho^2 drho
    = B [rho^6 / (6 rho0^7) + 1 / rho - 7 / (6 rho0)]. Per metre of depth."""
    kind = ik[KIND]
    c6 = 1.0 / (6.0 * rho0 ** 7)
    e0 = 7.0 / (6.0 * rho0)
    ie = 0.0
    ke = 0.0
    pe = 0.0
    mass = 0.0
    rmin = 1e300
    rmax = -1e300
    xmax = -1e300
    ymax = -1e300
    for i in range(f.shape[1]):
        if kind[i] != FLUID:
            continue
        m = f[M, i]
        ke += 0.5 * m * (f[U, i] ** 2 + f[V, i] ** 2)
        pe -= m * gy * (f[Y, i] - y_ref)
        mass += m
        r = f[RHO, i]
        r2 = r * r
        ie += m * b * (r2 * r2 * r2 * c6 + 1.0 / r - e0)
        rmin = min(rmin, r)
        rmax = max(rmax, r)
        xmax = max(xmax, f[X, i])
        ymax = max(ymax, f[Y, i])
    return ke, pe, mass, rmin, rmax, xmax, ymax, ie


@nb.njit(cache=True)
def mean_in_box(x, y, value, kind, x0, x1, y0, y1):
    """Mean of a per-particle ``value`` over the fluid particles inside a box (serial, fixed
    order); NaN when the box holds none."""
    s = 0.0
    n = 0
    for i in range(x.size):
        if kind[i] != FLUID:
            continue
        xi = x[i]
        yi = y[i]
        if x0 <= xi <= x1 and y0 <= yi <= y1:
            s += value[i]
            n += 1
    return s / n if n > 0 else float("nan")
