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
"""

import numba as nb

from .fields import AX, AY, DRHO, FLUID, KIND, M, RHO, RHO0, U, U0, V, V0, X, X0, Y, Y0


@nb.njit(parallel=True, cache=True)
def predictor(f, ik, dt):
    """Keep the start-of-step state and move every fluid particle to the half step."""
    kind = ik[KIND]
    half = 0.5 * dt
    for i in nb.prange(f.shape[1]):
        if kind[i] != FLUID:
            continue
        x, y, u, v, rho = f[X, i], f[Y, i], f[U, i], f[V, i], f[RHO, i]
        f[X0, i] = x
        f[Y0, i] = y
        f[U0, i] = u
        f[V0, i] = v
        f[RHO0, i] = rho
        f[X, i] = x + half * u
        f[Y, i] = y + half * v
        f[U, i] = u + half * f[AX, i]
        f[V, i] = v + half * f[AY, i]
        f[RHO, i] = rho + half * f[DRHO, i]


@nb.njit(parallel=True, cache=True)
def corrector(f, ik, dt):
    """Full step of every fluid particle from the start-of-step state and half-step rates."""
    kind = ik[KIND]
    for i in nb.prange(f.shape[1]):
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
        f[RHO, i] = f[RHO0, i] * (2.0 - e) / (2.0 + e)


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
def mean_in_box(f, w_row, ik, x0, x1, y0, y1):
    """Mean of a per-particle value over the fluid particles inside a box (serial, fixed order);
    NaN when the box holds none."""
    kind = ik[KIND]
    s = 0.0
    n = 0
    for i in range(f.shape[1]):
        if kind[i] != FLUID:
            continue
        xi = f[X, i]
        yi = f[Y, i]
        if x0 <= xi <= x1 and y0 <= yi <= y1:
            s += w_row[i]
            n += 1
    return s / n if n > 0 else float("nan")
