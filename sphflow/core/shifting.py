"""Particle shifting that respects the free surface (``solver.shifting``; 0 compiles it out).

In the form of Sun et al. (2017, delta-plus-SPH), every fluid particle is moved after each step
down the gradient of the particle concentration, with their anti-clumping term:
  dr_i = -C h |u_i| dt sum_j [1 + R (W_ij / W(dx))^4] grad_i W_ij V_j,  V_j = m_j / rho_j,
  R = 0.2 (``rates.R_CLUMP``), C = ``solver.shifting``, u_i the particle's velocity at the half
step, summed over every neighbour (walls and bodies too, so the fluid is not pushed into
them). The particle's own speed sets the diffusion coefficient, C h |u_i| dt, as in Skillen et
al. (2013), where Sun et al. take the flow's largest speed (the jets', several times the
wedge's) for every particle. Measured on the default wedge at 51,800 particles with C = 2: the
noise of the gauges R10 and R20 after 20 ms (``analysis.pressure.gauge_noise``, 1 ms) was
0.017 and 0.033 rho0 v0^2 with the largest speed, 0.016 and 0.018 with each particle's own
(0.012 and 0.012 without shifting).

Near the free surface the concentration gradient is the kernel's truncation, not disorder, and
must not pull particles out of the water. The surface is found by the divergence of position
(Lind et al. 2012), div r_i = -sum_j V_j (x_i - x_j) . grad_i W_ij: 2 in the bulk of a 2D
fluid (1.95 on a square lattice with the Wendland kernel at h = 1.3 dx, 1.87 a row under
the surface), 1.25 on a flat surface, 0.76 at a right-angled corner. With n_i the outward
normal of the surface (from the neighbours' gradients, ``surface_normal``):
  div r < SPLASH (0.75):          no shift (a drop or a thin jet, its normal undefined);
  div r < SURFACE (1.5):          the tangential part only, dr - (dr . n) n;
  div r < NEAR_SURFACE (1.9):     the outward normal part removed (inward kept);
  otherwise:                      dr as it is,
and |dr| is capped at CAP h (0.1 h) per step. Densities and velocities are not corrected for
the shift; the shift is a regularisation of the particle positions, of
order |u| dt h |grad C| per step.

The sums over the neighbours are taken in the half step's pair loop (``rates.fluid_rates``,
``strips``: the ``shifting`` literal, a second compiled loop used only at the half step); the
shift vectors follow from them (``shift_vectors``, with one more neighbour sum for the
particles near the surface) and are added to the positions after the corrector
(``apply_shift``). Every sum runs in the pair loops' fixed order: the result does not depend on
the thread count.
"""

import math

import numba as nb

from .cells import cell_of, row_span, stencil_rows
from .fields import FLUID, KIND, M, RHO, U, V, X, Y
from .kernels import SUPPORT, kernel_w

ROWS = 6  # the work array: concentration gradient (0, 1), div r (2), shift (3, 4), WALL_ROW
WALL_ROW = 5  # 1 where a fluid particle has a wall or body particle within its support, else 0
SPLASH = 0.75
SURFACE = 1.5
NEAR_SURFACE = 1.9
CAP = 0.1  # largest shift per step, in h


@nb.njit(parallel=True, cache=True)
def shift_vectors(f, ik, cell_start, grid, c, kernel, scale, speed_floor, hold_walls, work):
    """``work[3], work[4]``: the shift of every fluid particle (0 for the others) with ``scale``
    = C h dt times the particle's speed or ``speed_floor`` if larger (0: the particle's own
    speed; the flow's largest: Sun et al.'s), from the concentration gradient and div r that the
    half step's pair loop summed into ``work[0:3]`` (``rates.fluid_rates`` and the strips loops
    with ``shifting``). Near the surface its normal at a particle is taken from its fluid
    neighbours' gradients (their kernel-weighted sum, ``surface_normal``): a particle's own
    gradient is its shift's direction, and projecting a shift on the plane normal to itself
    would leave nothing. With ``hold_walls`` a particle with a wall or body particle within its
    support (``work[WALL_ROW]``, from the same pair loop) is not shifted."""
    kernel = nb.literally(kernel)
    kind = ik[KIND]
    inv_h = 1.0 / c.h
    supp2 = (SUPPORT * c.h) ** 2
    cap = CAP * c.h
    for i in nb.prange(f.shape[1]):
        work[3, i] = 0.0
        work[4, i] = 0.0
        div = work[2, i]
        if kind[i] != FLUID or div < SPLASH or (hold_walls and work[WALL_ROW, i] != 0.0):
            continue
        speed = max(math.sqrt(f[U, i] * f[U, i] + f[V, i] * f[V, i]), speed_floor)
        sx = -scale * speed * work[0, i]
        sy = -scale * speed * work[1, i]
        if div < NEAR_SURFACE:
            nx, ny = surface_normal(f, ik, cell_start, grid, kernel, inv_h, supp2, work, i)
            normal = sx * nx + sy * ny
            if div < SURFACE or normal > 0.0:
                sx -= normal * nx
                sy -= normal * ny
        s = math.sqrt(sx * sx + sy * sy)
        if s > cap:
            sx *= cap / s
            sy *= cap / s
        work[3, i] = sx
        work[4, i] = sy


@nb.njit(inline="always", cache=True)
def surface_normal(f, ik, cell_start, grid, kernel, inv_h, supp2, work, i):
    """The outward unit normal of the free surface at fluid particle i: against the
    kernel-weighted sum of its fluid neighbours' concentration gradients (``work[0:2]``);
    (0, 0) where that sum vanishes."""
    x = f[X]
    y = f[Y]
    kind = ik[KIND]
    xi = x[i]
    yi = y[i]
    cx, cy = cell_of(xi, yi, grid)
    gx = 0.0
    gy = 0.0
    ry0, ry1 = stencil_rows(cy, grid)
    for ry in range(ry0, ry1):
        j0, j1 = row_span(cell_start, grid, ry, cx)
        for j in range(j0, j1):
            if kind[j] != FLUID:
                continue
            dx = xi - x[j]
            dy = yi - y[j]
            r2 = dx * dx + dy * dy
            if r2 >= supp2:
                continue
            a = kernel_w(kernel, math.sqrt(r2), inv_h) * f[M, j] / f[RHO, j]
            gx += a * work[0, j]
            gy += a * work[1, j]
    g = math.sqrt(gx * gx + gy * gy)
    if g == 0.0:
        return 0.0, 0.0
    return -gx / g, -gy / g


@nb.njit(parallel=True, cache=True)
def apply_shift(f, ik, work):
    """Move every fluid particle by its shift (``work[3], work[4]`` of ``shift_vectors``)."""
    kind = ik[KIND]
    for i in nb.prange(f.shape[1]):
        if kind[i] == FLUID:
            f[X, i] += work[3, i]
            f[Y, i] += work[4, i]

