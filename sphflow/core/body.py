"""Rigid bodies made of boundary particles: placement from the body's motion and the fluid
force on them.

A body particle carries the Adami pressure of a wall (``rates.wall_pressure``, with the body's
own acceleration at that particle), so the fluid sees it as a moving wall. The force of the fluid
on body particle b is the reaction of the same pair terms the fluid feels from b:
  F_b = -m_b sum_f m_f (p_b/rho_b^2 + p_f/rho_f^2 + Pi_bf) grad_b W_bf,
so action equals reaction pair by pair. Scenes without a body never call anything here.

The body's passes visit its particles only, through ``slots``: their sorted indices in
increasing order, found once after each cell sort (``RigidBody.find_slots``: one parallel read
of the kinds, ``mark_body``). The force, its totals (summed in that order, the sorted order)
and the placement are then the work of the body's few thousand particles, not of a pass over
all of them.
"""

import math

import numba as nb
import numpy as np

from .cells import cell_of, row_span, stencil_rows
from .fields import AX, AY, BODY, FLUID, KIND, M, PID, PR, RHO, TR, U, V, X, Y
from .rates import pair_loop, pair_loop_at, pair_terms


@nb.njit(parallel=True, cache=True)
def mark_body(ik, first, slot_of):
    """``slot_of[pid - first]``: the sorted index of every body particle."""
    kind = ik[KIND]
    pid = ik[PID]
    for i in nb.prange(kind.size):
        if kind[i] == BODY:
            slot_of[pid[i] - first] = i


@nb.njit(cache=True)
def slots_hold_the_body(ik, slots):
    """Whether ``slots`` (strictly increasing, one per body particle) still point at body
    particles only: then they are the body's slots in the current order."""
    kind = ik[KIND]
    for b in range(slots.size):
        if kind[slots[b]] != BODY or (b > 0 and slots[b] <= slots[b - 1]):
            return False
    return True


@nb.njit(inline="always", cache=True)
def rigid_acceleration(ax, ay, alpha, w2, rx, ry):
    """The acceleration of a rigid body's point at (rx, ry) from its centre of mass, which
    accelerates with (ax, ay), the body turning with angular acceleration alpha and the
    square of its angular velocity w2."""
    return ax - alpha * ry - w2 * rx, ay + alpha * rx - w2 * ry


@nb.njit(cache=True)
def place_body(f, ik, slots, first, lx, ly, xc, yc, theta, ub, vb, omega, axb, ayb, alpha):
    """Position, velocity and acceleration of every body particle (at the sorted indices
    ``slots``) from the rigid motion of the reference point (xc, yc) and rotation theta;
    (lx, ly) are body-frame offsets indexed by ``pid - first``. Serial: a few arithmetic
    operations for each of the body's particles."""
    pid = ik[PID]
    c = math.cos(theta)
    s = math.sin(theta)
    w2 = omega * omega
    for b in range(slots.size):
        i = slots[b]
        k = pid[i] - first
        rx = c * lx[k] - s * ly[k]
        ry = s * lx[k] + c * ly[k]
        f[X, i] = xc + rx
        f[Y, i] = yc + ry
        f[U, i] = ub - omega * ry
        f[V, i] = vb + omega * rx
        f[AX, i], f[AY, i] = rigid_acceleration(axb, ayb, alpha, w2, rx, ry)


@nb.njit(cache=True)
def side_points(s, side, cos_b, sin_b, xk, yk, theta, xc, yc, axc, ayc, alpha, omega):
    """Points at distances ``s`` from the keel (xk, yk) along the sides ``side`` (-1 left,
    +1 right) of a wedge of deadrise beta (its cosine and sine) heeled by theta: a (6, n)
    array of their positions x, y, the unit tangents up the sides tx, ty and the rigid
    body's acceleration there, ax, ay (its centre of mass (xc, yc) accelerating with
    (axc, ayc), angular acceleration alpha and velocity omega). One compiled pass: a gauge's
    few points cost a few numpy operations each otherwise (13 us for five points, every
    step)."""
    c = math.cos(theta)
    sn = math.sin(theta)
    w2 = omega ** 2
    out = np.empty((6, s.size))
    for k in range(s.size):
        bx = side[k] * s[k] * cos_b  # the keel's frame
        by = s[k] * sin_b
        x = xk + c * bx - sn * by
        y = yk + sn * bx + c * by
        tx0 = side[k] * cos_b
        out[0, k] = x
        out[1, k] = y
        out[2, k] = c * tx0 - sn * sin_b
        out[3, k] = sn * tx0 + c * sin_b
        rx = x - xc  # from the centre of mass
        ry = y - yc
        out[4, k], out[5, k] = rigid_acceleration(axc, ayc, alpha, w2, rx, ry)
    return out


@nb.njit(cache=True)
def body_forces(f, w, ik, cell_start, grid, c, kernel, tensile, walls, slots, out, varh, hs):
    """Fluid force on every body particle (at the sorted indices ``slots``) into out[0, b] (x)
    and out[1, b] (y), b its place in ``slots``. Serial: the body has a few hundred to a few
    thousand particles, and a parallel loop here compiled for 2-3 s more. With ``varh`` (a
    literal) each particle has its own smoothing length ``hs`` and a pair takes the mean of
    its two, as in ``rates.fluid_rates``: each pair's force is the reaction of the fluid's."""
    kernel = nb.literally(kernel)
    tensile = nb.literally(tensile)
    walls = nb.literally(walls)
    varh = nb.literally(varh)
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
    for b in range(slots.size):
        i = slots[b]
        xi = x[i]
        yi = y[i]
        hi = hs[i] if varh else 0.0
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
                if varh:  # the pair's constants at the mean of the two smoothing lengths
                    lp = pair_loop_at(c, 0.5 * (hi + hs[j]))
                else:
                    lp = lc
                if r2 >= lp.supp2:
                    continue
                fij, _, coef, _ = pair_terms(kernel, tensile, walls, r2, dx, dy, u[i] - u[j],
                                             v[i] - v[j], pr[i], pr[j], rho[i], rho[j], tr[i],
                                             tr[j], BODY, x[i], y[i], lp)
                fx -= coef * m[j] * fij * dx
                fy -= coef * m[j] * fij * dy
        out[0, b] = m[i] * fx
        out[1, b] = m[i] * fy


@nb.njit(cache=True)
def body_totals(f, slots, out, xc, yc):
    """Total force (Fx, Fy) and moment about (xc, yc) on the body, summed in the fixed sorted
    order of ``slots`` (serial, so independent of the thread count)."""
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for b in range(slots.size):
        i = slots[b]
        fx += out[0, b]
        fy += out[1, b]
        mz += (f[X, i] - xc) * out[1, b] - (f[Y, i] - yc) * out[0, b]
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
    def find_slots(self, stepper):
        """The body particles' sorted indices in increasing order (``slots``), for the
        stepper's current order."""
        mark_body(stepper.ik, self.first, self.slots)  # by particle, then in sorted order
        self.slots.sort()

    def place(self, stepper):
        if not slots_hold_the_body(stepper.ik, self.slots):  # the order changed outside a step
            self.find_slots(stepper)
        x, y, th, u, v, om = self.state
        ax, ay, al = self.accel
        place_body(stepper.f, stepper.ik, self.slots, self.first, self.lx, self.ly, x, y, th, u,
                   v, om, ax, ay, al)

    def bind(self, stepper):
        """Compile the force pass for the stepper's arrays and place the particles."""
        from .step import specialise

        self.out = np.zeros((2, self.lx.size))
        self.slots = np.zeros(self.lx.size, dtype=np.int64)
        self.find_slots(stepper)
        self._forces = specialise(body_forces, self._force_args(stepper),
                                  ("kernel", "tensile", "walls", "varh"))
        self.place(stepper)

    def _force_args(self, stepper):
        return (stepper.f, stepper.w, stepper.ik, stepper.cell_start, stepper.grid,
                stepper.constants, stepper.params.kernel, stepper.use_tensile, stepper.walls,
                self.slots, self.out) + stepper._own_h()

    # dynamics --------------------------------------------------------------------------
    def evaluate(self, stepper):
        """Fluid force and moment on the body at the current state (right after a cell sort:
        the slots are found again), and its accelerations."""
        self.find_slots(stepper)
        self._forces(*self._force_args(stepper))
        fx, fy, mz = body_totals(stepper.f, self.slots, self.out, self.state[0], self.state[1])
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
