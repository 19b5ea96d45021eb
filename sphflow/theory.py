"""Closed-form references: hydrostatics and the momentum theory of 2D wedge entry.

Momentum theory (von Karman 1929; Wagner 1932): a symmetric wedge of deadrise beta entering calm
water at downward speed V with penetration zeta (keel depth below the calm surface) carries the
added mass m_a = rho pi c^2 / 2 per metre of depth, with the wetted half-width
c = k zeta / tan(beta): k = 1 (von Karman, no pile-up) or k = pi/2 (Wagner, with pile-up).
Free fall of a wedge of mass M per metre: d/dt[(M + m_a) V] = M g (g = 0 without gravity).
Forced entry at constant V: F = d(m_a V)/dt = rho pi k^2 V^3 t / tan^2(beta).
Both hold until the chine wets: c = B/2.
"""

import math

import numpy as np

GRAVITY = 9.81  # m s-2: the one value of g in sphflow (standard gravity, rounded)
VON_KARMAN = 1.0
WAGNER = math.pi / 2.0


def hydrostatic_pressure(depth, rho0=1000.0, g=GRAVITY):
    """p = rho0 g (H - y) at a depth below the free surface."""
    return rho0 * g * np.asarray(depth)


def wetted_half_width(zeta, deadrise_deg, k):
    return k * np.asarray(zeta) / math.tan(math.radians(deadrise_deg))


def added_mass(zeta, deadrise_deg, k, rho=1000.0):
    """m_a = rho pi c^2 / 2 per metre of depth."""
    c = wetted_half_width(zeta, deadrise_deg, k)
    return 0.5 * rho * math.pi * c * c


def chine_wetting_depth(breadth, deadrise_deg, k):
    """Penetration at which c = B/2."""
    return 0.5 * breadth * math.tan(math.radians(deadrise_deg)) / k


def free_fall(t, deadrise_deg, mass, v0, k, rho=1000.0, g=GRAVITY, breadth=None):
    """Downward speed V(t) and penetration zeta(t) of a free-falling wedge (keel at the surface at
    t = 0 moving down at v0). Integrates dP/dt = M g, dzeta/dt = P / (M + m_a(zeta)) with RK4 on
    4,000 steps. Past the chine-wetting time (when ``breadth`` is given) values are NaN."""
    t = np.asarray(t, dtype=float)
    t_max = float(t.max()) if t.size else 0.0
    n = 4001
    grid = np.linspace(0.0, t_max, n)
    h = grid[1] - grid[0] if n > 1 else 0.0

    def rhs(zeta, p):
        return p / (mass + added_mass(zeta, deadrise_deg, k, rho)), mass * g

    zeta = np.zeros(n)
    mom = np.zeros(n)
    mom[0] = mass * v0
    for i in range(n - 1):
        z, p = zeta[i], mom[i]
        k1 = rhs(z, p)
        k2 = rhs(z + 0.5 * h * k1[0], p + 0.5 * h * k1[1])
        k3 = rhs(z + 0.5 * h * k2[0], p + 0.5 * h * k2[1])
        k4 = rhs(z + h * k3[0], p + h * k3[1])
        zeta[i + 1] = z + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        mom[i + 1] = p + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    speed = mom / (mass + added_mass(zeta, deadrise_deg, k, rho))
    v = np.interp(t, grid, speed)
    z = np.interp(t, grid, zeta)
    if breadth is not None:
        wet = z > chine_wetting_depth(breadth, deadrise_deg, k)
        v = np.where(wet, np.nan, v)
        z = np.where(wet, np.nan, z)
    return v, z


def forced_force(t, deadrise_deg, v, k, rho=1000.0):
    """Vertical force per metre of depth on a wedge driven down at constant speed v."""
    tb = math.tan(math.radians(deadrise_deg))
    return rho * math.pi * k * k * v ** 3 * np.asarray(t, dtype=float) / (tb * tb)


def band_distance(value, lower, upper):
    """How far values lie outside the band [min(lower, upper), max(lower, upper)] (0 inside)."""
    lo = np.minimum(lower, upper)
    hi = np.maximum(lower, upper)
    return np.where(value < lo, lo - value, np.where(value > hi, value - hi, 0.0))


def wagner_peak_pressure(v, deadrise_deg, rho=1000.0):
    """Wagner's estimate of the peak (spray-root) pressure of a wedge entering at speed v:
    p_max = rho/2 (dc/dt)^2 = rho v^2 pi^2 / (8 tan^2 beta) (small deadrise; Zhao & Faltinsen
    1993)."""
    tb = math.tan(math.radians(deadrise_deg))
    return rho * v * v * math.pi ** 2 / (8.0 * tb * tb)
