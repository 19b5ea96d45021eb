"""Tait equation of state (the seed paper's eq. 3): p = B ((rho/rho0)^gamma - 1), gamma = 7."""

import numba as nb

GAMMA = 7


def tait_b(rho0, c0):
    """Stiffness B = rho0 c0^2 / gamma."""
    return rho0 * c0 * c0 / GAMMA


@nb.njit(inline="always", cache=True)
def pressure(rho, rho0, b):
    """Tait pressure; gamma = 7 as an integer power (three multiplications)."""
    s = rho / rho0
    s2 = s * s
    s4 = s2 * s2
    return b * (s4 * s2 * s - 1.0)


@nb.njit(inline="always", cache=True)
def density(p, rho0, b):
    """Inverse of ``pressure``: the density that gives pressure p."""
    return rho0 * (p / b + 1.0) ** (1.0 / GAMMA)
