"""Rigid bodies made of boundary particles: placement from the body's motion and the fluid
force on them.

A body particle carries the Adami pressure of a wall (``rates.wall_pressure``, with the body's
own acceleration at that particle), so the fluid sees it as a moving wall. The force of the fluid
on body particle b is the reaction of the same pair terms the fluid feels from b:
  F_b = -m_b sum_f m_f (p_b/rho_b^2 + p_f/rho_f^2 + Pi_bf) grad_b W_bf,
so action equals reaction pair by pair. Scenes without a body never call anything here.
"""

import math

import numba as nb
import numpy as np

from .cells import cell_of, row_span, stencil_rows
from .fields import AX, AY, BODY, FLUID, KIND, M, PID, PR, RHO, TR, U, V, X, Y
from .rates import pair_loop, pair_terms


@nb.njit(parallel=True, cache=True)
def place_body(f, ik, first, lx, ly, xc, yc, theta, ub, vb, omega, axb, ayb, alpha):
    """Position, velocity and acceleration of every body particle from the rigid motion of the
    reference point (xc, yc) and rotation theta; (lx, ly) are body-frame offsets indexed by
    ``pid - first``."""
    kind = ik[KIND]
    pid = ik[PID]
    c = math.cos(theta)
    s = math.sin(theta)
    w2 = omega * omega
    for i in nb.prange(f.shape[1]):
        if kind[i] != BODY:
            continue
        k = pid[i] - first
        rx = c * lx[k] - s * ly[k]
        ry = s * lx[k] + c * ly[k]
        f[X, i] = xc + rx
        f[Y, i] = yc + ry
        f[U, i] = ub - omega * ry
        f[V, i] = vb + omega * rx
        f[AX, i] = axb - alpha * ry - w2 * rx
        f[AY, i] = ayb + alpha * rx - w2 * ry


@nb.njit(parallel=True, cache=True)
def body_forces(f, w, ik, cell_start, grid, c, kernel, tensile, walls, out):
    """Fluid force on every body particle into out[0] (x) and out[1] (y); zero elsewhere."""
    kernel = nb.literally(kernel)
    tensile = nb.literally(tensile)
    walls = nb.literally(walls)
    x = f[X]
    y = f[Y]
    u = f[U]
    v = f[V]
    rho = f[RHO]
    m = f[M]
    kind = ik[KIND]
    pr = w[PR]
    tr = w[TR]
    lc = pair_loop(c)
    for i in nb.prange(x.size):
        out[0, i] = 0.0
        out[1, i] = 0.0
        if kind[i] != BODY:
            continue
        xi = x[i]
        yi = y[i]
        cx, cy = cell_of(xi, yi, grid)
        fx = 0.0
        fy = 0.0
        ry0, ry1 = stencil_rows(cy, grid)
        for ry in range(ry0, ry1):
            j0, j1 = row_span(cell_start, grid, ry, cx)
            for j in range(j0, j1):
                if kind[j] != FLUID:
                    continue
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 >= lc.supp2:
                    continue
                fij, _, coef, _ = pair_terms(kernel, tensile, walls, r2, dx, dy, u[i] - u[j],
                                             v[i] - v[j], pr[i], pr[j], rho[i], rho[j], tr[i],
                                             tr[j], BODY, x[i], y[i], lc)
                fx -= coef * m[j] * fij * dx
                fy -= coef * m[j] * fij * dy
        out[0, i] = m[i] * fx
        out[1, i] = m[i] * fy


@nb.njit(cache=True)
def body_totals(f, ik, out, xc, yc):
    """Total force (Fx, Fy) and moment about (xc, yc) on the body, summed in the fixed sorted
    order (serial, so independent of the thread count)."""
    kind = ik[KIND]
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for i in range(f.shape[1]):
        if kind[i] != BODY:
            continue
        fx += out[0, i]
        fy += out[1, i]
        mz += (f[X, i] - xc) * out[1, i] - (f[Y, i] - yc) * out[0, i]
    return fx, fy, mz


class RigidBody:
    """A rigid body of boundary particles, moved by the fluid force with the fluid's symplectic
    scheme (or driven at a prescribed constant velocity).

    ``dof`` is "heave" (vertical only), "planar" (surge, heave and pitch) or "prescribed".
    The reference point (x, y) is the centre of mass; (lx, ly) are the particles' offsets from it
    at theta = 0, indexed by ``pid - first``. Units SI, per metre of depth.
    """

    def __init__(self, first, lx, ly, mass, inertia, x, y, u, v, dof, g, theta=0.0):
        self.first = int(first)
        self.lx = np.ascontiguousarray(lx, dtype=np.float64)
        self.ly = np.ascontiguousarray(ly, dtype=np.float64)
        self.mass = float(mass)
        self.inertia = float(inertia)
        self.dof = dof
        self.g = float(g)
        self.state = np.array([x, y, theta, u, v, 0.0])  # x, y, theta, u, v, omega
        self.accel = np.zeros(3)  # ax, ay, alpha
        self.force = np.zeros(3)  # fx, fy, moment about the centre of mass
        self.start = self.state.copy()
        self._forces = None

    # positions -------------------------------------------------------------------------
    def place(self, stepper):
        x, y, th, u, v, om = self.state
        ax, ay, al = self.accel
        place_body(stepper.f, stepper.ik, self.first, self.lx, self.ly, x, y, th, u, v, om,
                   ax, ay, al)

    def bind(self, stepper):
        """Compile the force pass for the stepper's arrays and place the particles."""
        from .step import specialise

        self.out = np.zeros((2, stepper.n))
        self._forces = specialise(body_forces, self._force_args(stepper),
                                  ("kernel", "tensile", "walls"))
        self.place(stepper)

    def _force_args(self, stepper):
        return (stepper.f, stepper.w, stepper.ik, stepper.cell_start, stepper.grid,
                stepper.constants, stepper.params.kernel, stepper.use_tensile, stepper.walls,
                self.out)

    # dynamics --------------------------------------------------------------------------
    def evaluate(self, stepper):
        """Fluid force and moment on the body at the current state, and its accelerations."""
        self._forces(*self._force_args(stepper))
        fx, fy, mz = body_totals(stepper.f, stepper.ik, self.out, self.state[0], self.state[1])
        self.force[:] = (fx, fy, mz)
        if self.dof == "prescribed":
            self.accel[:] = 0.0
        elif self.dof == "heave":
            self.accel[:] = (0.0, fy / self.mass - self.g, 0.0)
        else:
            self.accel[:] = (fx / self.mass, fy / self.mass - self.g, mz / self.inertia)

    def predictor(self, stepper, dt):
        self.start[:] = self.state
        s = self.state
        s[0:3] += 0.5 * dt * s[3:6]
        s[3:6] += 0.5 * dt * self.accel
        self.place(stepper)

    def corrector(self, stepper, dt):
        s0 = self.start
        s = self.state
        s[3:6] = s0[3:6] + dt * self.accel
        s[0:3] = s0[0:3] + 0.5 * dt * (s0[3:6] + s[3:6])
        self.place(stepper)
