"""2D smoothing kernels with support radius 2h.

Each kernel is given as two inlined functions of the distance r and 1/h:
``w(r, inv_h)`` the kernel value and ``f(r, inv_h)`` the gradient factor, defined by
``grad_i W_ij = f(r_ij) * (x_i - x_j)``, i.e. ``f = (dW/dr) / r``. ``f`` is negative inside the
support and finite at r = 0, so no pair loop ever divides by r.

Kernel identifiers are compile-time literals in the pair loops (see ``rates.py``).
"""

import math

import numba as nb

WENDLAND = 1
CUBIC = 2
KERNELS = {"wendland": WENDLAND, "cubic": CUBIC}
SUPPORT = 2.0  # support radius in units of h, both kernels

_W_NORM = 7.0 / (4.0 * math.pi)  # Wendland C2, 2D (Wendland 1995; Dehnen & Aly 2012)
_C_NORM = 10.0 / (7.0 * math.pi)  # cubic B-spline, 2D (Monaghan & Lattanzio 1985)


@nb.njit(inline="always", cache=True)
def wendland_w(r, inv_h):
    q = r * inv_h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return _W_NORM * inv_h * inv_h * t2 * t2 * (2.0 * q + 1.0)


@nb.njit(inline="always", cache=True)
def wendland_f(r, inv_h):
    # dW/dq = -5 q (1 - q/2)^3 * norm  ->  (dW/dr)/r = -5 norm (1 - q/2)^3 / h^4 * h^2 ...
    q = r * inv_h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    inv_h2 = inv_h * inv_h
    return -5.0 * _W_NORM * inv_h2 * inv_h2 * t * t * t


@nb.njit(inline="always", cache=True)
def cubic_w(r, inv_h):
    q = r * inv_h
    s = _C_NORM * inv_h * inv_h
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return s * 0.25 * t * t * t
    return 0.0


@nb.njit(inline="always", cache=True)
def cubic_f(r, inv_h):
    q = r * inv_h
    s = _C_NORM * inv_h * inv_h * inv_h * inv_h  # norm / h^2, times 1/h^2 from d/dr and 1/r
    if q < 1.0:
        return s * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -s * 0.75 * t * t / q
    return 0.0


@nb.njit(inline="always", cache=True)
def kernel_w(kernel, r, inv_h):
    """Kernel value for the literal kernel id ``kernel``."""
    if kernel == WENDLAND:
        return wendland_w(r, inv_h)
    return cubic_w(r, inv_h)


@nb.njit(inline="always", cache=True)
def kernel_f(kernel, r, inv_h):
    """Gradient factor (dW/dr)/r for the literal kernel id ``kernel``."""
    if kernel == WENDLAND:
        return wendland_f(r, inv_h)
    return cubic_f(r, inv_h)
