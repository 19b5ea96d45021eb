"""Pair interactions, gather form: each particle sums over its neighbours and writes its own slots.

Equations (seed paper, eqs. 1-3):
  continuity  drho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij               [+ delta-SPH]
  momentum    dv_i/dt   = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij + g
  Monaghan artificial viscosity  Pi_ij = -alpha c0 mu_ij / rho_bar_ij   when v_ij . x_ij < 0,
  mu_ij = h v_ij . x_ij / (r_ij^2 + 0.01 h^2).
Density diffusion (Molteni & Colagrossi 2009), fluid-fluid pairs only, with the hydrostatic part
of the density difference taken out (Fourtakas et al. 2019) so that diffusion does not fight
the hydrostatic density gradient:
  + 2 delta h c0 sum_j (rho_ji - rho_ji^H) (x_ji . grad_i W_ij) / (r_ij^2 + 0.01 h^2) m_j / rho_j,
  rho_ji^H = rho0 |g| (y_i - y_j) / c0^2 (linearised Tait law; gravity along -y).
Walls and bodies (kind != FLUID) carry the pressure of Adami, Hu & Adams (2012), eq. 27:
  p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf,
with a_w the wall particle's own acceleration (zero for a fixed tank), and the density that the
Tait law gives for p_w. Negative wall pressures are clipped to zero so walls never pull fluid.
The viscosity of a fluid-wall or fluid-body pair has its own coefficient alpha_wall (the fluid's
alpha by default) and, with free-slip walls (``WALLS_SLIP``), acts at a tank wall on
(v_ij . n)(x_ij . n) in place of v_ij . x_ij, n the wall's normal: the approach across the wall
is damped and the sliding along it is not.
Tensile correction (artificial stress of Monaghan 2000, in the scalar form for fluids of Gray,
Monaghan & Swift 2001), optional: where a particle's pressure is negative it adds
  (R_i + R_j) (W_ij / W(dx))^4  to the momentum coefficient,  R_i = eps |p_i| / rho_i^2 (p_i < 0),
a short-range repulsion that stops particles pairing and clumping under tension (free surface,
jets, the wake of a decelerating body). R is zero for walls and bodies.

With ``shifting`` (a literal), the pair loop also sums each fluid particle's concentration
gradient and divergence of position into ``conc`` (``core.shifting``), once per step at its half
step; otherwise ``conc`` is not touched.

The kernel id and the density-diffusion, tensile-correction and shifting switches are
compile-time literals (``numba.literally``), passed by name (``step.specialise``): each
combination is compiled (and cached) once, and what a scene does not use is not in its loop.
The grid (``cells.Grid``) and the run's constants (``Constants``) are named tuples, read by
name in the loops. Every sum runs over the neighbours in the fixed sorted order, so results do
not depend on the number of threads.
"""

import math
from collections import namedtuple

import numba as nb

from .cells import cell_of, row_span, row_span_at, stencil_rows, stencil_rows_at
from .eos import density, pressure
from .fields import AX, AY, DRHO, FLUID, KIND, M, P, PR, RHO, TR, U, V, VMAX_MU, WALL, X, Y
from .kernels import SUPPORT, kernel_f, kernel_w
from .shifting import WALL_ROW

NCHUNK = 256  # fixed chunking of reductions: independent of the thread count
R_CLUMP = 0.2  # the shifting's anti-clumping R (Sun et al. 2017, with exponent 4)

Constants = namedtuple("Constants", "h c0 rho0 b alpha delta gx gy eps inv_wdx alpha_wall wx0 "
                                    "wx1 wy0")
Constants.__doc__ = """The constants every compiled pass of a run reads (SI units): smoothing
length h, sound speed c0, reference density rho0, Tait stiffness B, artificial viscosity alpha,
density diffusion delta, gravity (gx, gy), the tensile coefficient eps, 1/W(dx) of the
tensile correction (0 when it is off), the artificial viscosity alpha_wall of the pairs of
a fluid particle with a wall or body particle, and the tank whose inside is x in [wx0, wx1],
y >= wy0 (the walls' normals of free slip, ``WALLS_SLIP``)."""

PairLoop = namedtuple("PairLoop", "h inv_h supp2 eta2 visc diff hydro inv_wdx visc_wall wx0 wx1 "
                                  "wy0")
PairLoop.__doc__ = """The derived constants of every pair loop (``pair_loop``)."""

# the walls' viscosity, a literal of the pair loops: the fluid's alpha on all of v_ij (nothing
# to tell walls from fluid: the loop of old), alpha_wall on all of v_ij, or alpha_wall on the
# normal part of v_ij at the tank's walls (free slip; bodies keep all of v_ij)
WALLS_AS_FLUID, WALLS_OWN_ALPHA, WALLS_SLIP = 0, 1, 2


@nb.njit(inline="always", cache=True)
def pair_terms(kernel, tensile, walls, r2, dx, dy, du, dv, pri, prj, rhoi, rhoj, tri, trj, wall,
               xw, yw, lc):
    """The shared terms of one pair within the support: the gradient factor f_ij, v_ij . x_ij,
    the momentum coefficient p_i/rho_i^2 + p_j/rho_j^2 [+ (R_i + R_j) f^4] + Pi_ij and mu_ij
    (0 if receding); ``lc`` is the loop's ``PairLoop``. ``tensile`` is a literal: without it
    the kernel value is never computed. ``walls`` (a literal, ``WALLS_*``) says what ``wall``,
    the kind of the pair's wall or body particle (FLUID for two fluid particles) at (xw, yw),
    changes: nothing (``WALLS_AS_FLUID``: not even read), the viscosity's coefficient
    (alpha_wall's, a select and not a branch) or, with ``WALLS_SLIP``, also the velocity it
    acts on at a tank wall: the normal part only (``normal_approach``)."""
    r = math.sqrt(r2)
    fij = kernel_f(kernel, r, lc.inv_h)
    vdotr = du * dx + dv * dy
    coef = pri + prj
    if tensile:
        rsum = tri + trj
        if rsum > 0.0:
            ratio = kernel_w(kernel, r, lc.inv_h) * lc.inv_wdx
            ratio *= ratio
            coef += rsum * ratio * ratio
    approach = vdotr  # what the viscosity acts on, and its coefficient (the walls' literal)
    visc = lc.visc
    if walls == WALLS_SLIP:
        if wall == WALL:
            approach = normal_approach(xw, yw, dx, dy, du, dv, lc)
    if walls != WALLS_AS_FLUID:
        visc = lc.visc_wall if wall != FLUID else lc.visc
    # mu_ij / h, 0 for a receding pair: computed for every pair, so that no branch on the
    # sign of v_ij . x_ij (random once the flow moves) is mispredicted; bitwise the branch's
    # result (a receding pair subtracts 0 from coef, and mu = -0.0 never raises a maximum)
    q = min(approach, 0.0) / (r2 + lc.eta2)
    coef -= visc * q / (0.5 * (rhoi + rhoj))
    mu = -lc.h * q
    return fij, vdotr, coef, mu


@nb.njit(inline="always", cache=True)
def normal_approach(xw, yw, dx, dy, du, dv, lc):
    """(v_ij . n)(x_ij . n) for a pair with the tank wall particle at (xw, yw), n the unit
    normal of the wall there: from the particle to the nearest point of the tank's inside
    (x in [wx0, wx1], y >= wy0; a corner's particle gets the diagonal). The viscosity then
    damps the pair's approach across the wall, not its sliding along it."""
    nx = min(max(xw, lc.wx0), lc.wx1) - xw
    ny = max(yw, lc.wy0) - yw
    n2 = nx * nx + ny * ny
    if n2 == 0.0:  # not behind a face (a particle on the inner face): the whole v_ij
        return du * dx + dv * dy
    return (du * nx + dv * ny) * (dx * nx + dy * ny) / n2


@nb.njit(inline="always", cache=True)
def concentration_weight(kernel, r2, fij, lc):
    """The shifting's pair factors: (f_ij [1 + R (W_ij / W(dx))^4], f_ij r^2), whose products
    with V_j (x_i - x_j) and -V_j sum the concentration gradient and div r
    (``core.shifting``)."""
    ratio = kernel_w(kernel, math.sqrt(r2), lc.inv_h) * lc.inv_wdx
    ratio *= ratio
    return fij * (1.0 + R_CLUMP * ratio * ratio), fij * r2


@nb.njit(inline="always", cache=True)
def pair_loop(c):
    """``PairLoop`` of the ``Constants`` c: h, 1/h, the squared support, the eta^2 = 0.01 h^2
    of mu_ij, the viscosity factor alpha c0 h (alpha c0 mu_ij = visc (v_ij . x_ij) /
    (r^2 + eta^2)), the density-diffusion factor 2 delta h c0, d rho^H / d(depth) =
    -rho0 gy / c0^2, 1/W(dx) and the walls' viscosity factor alpha_wall c0 h."""
    return pair_loop_at(c, c.h)


@nb.njit(inline="always", cache=True)
def pair_loop_at(c, h):
    """``pair_loop`` at the smoothing length h (a pair's, with a smoothing length per
    particle): 1/W(dx) scaled by (h / c.h)^2, a 2D kernel's value at a fixed r / h going as
    1/h^2. At h = c.h every field is bitwise ``pair_loop``'s."""
    ratio = h / c.h
    return PairLoop(h, 1.0 / h, (SUPPORT * h) ** 2, 0.01 * h * h, c.alpha * c.c0 * h,
                    2.0 * c.delta * h * c.c0, -c.rho0 * c.gy / (c.c0 * c.c0),
                    c.inv_wdx * (ratio * ratio), c.alpha_wall * c.c0 * h, c.wx0, c.wx1, c.wy0)


@nb.njit(parallel=True, cache=True)
def fluid_pressure(f, w, ik, c):
    """Pressure, p/rho^2 and the artificial stress R = eps max(-p, 0)/rho^2 of every fluid
    particle, once per step; R = 0 on walls and bodies (``w`` is not reordered with the
    particles, so every slot is rewritten)."""
    rho = f[RHO]
    kind = ik[KIND]
    rho0, b, eps = c.rho0, c.b, c.eps
    for i in nb.prange(rho.size):
        if kind[i] == FLUID:
            p = pressure(rho[i], rho0, b)
            pr = p / (rho[i] * rho[i])
            w[P, i] = p
            w[PR, i] = pr
            w[TR, i] = -eps * pr if p < 0.0 else 0.0
        else:
            w[TR, i] = 0.0


@nb.njit(inline="always", cache=True)
def extrapolated_pressure(f, w, ik, cell_start, grid, kernel, inv_h, supp2, xi, yi, bx, by,
                          volume, varh, hs, hi):
    """The sums of the Adami et al. (2012) extrapolation to the point (xi, yi) from the fluid
    within the support: (sum_f W', sum_f [p_f + rho_f b . (x - x_f)] W'), with b the body
    force per mass there and W' = W, or W m_f / rho_f with ``volume`` (a constant). With
    ``varh`` (a constant) the point has the smoothing length ``hi`` and each fluid particle its
    own (``hs``): a pair's kernel and support take the mean of the two, as in the pair loop;
    without it inv_h and supp2 are the run's and ``hs`` is not read."""
    x = f[X]
    y = f[Y]
    rho = f[RHO]
    kind = ik[KIND]
    p = w[P]
    cx, cy = cell_of(xi, yi, grid)
    sw = 0.0
    sp = 0.0
    ry0, ry1 = stencil_rows(cy, grid)
    for ry in range(ry0, ry1):
        j0, j1 = row_span(cell_start, grid, ry, cx)
        for j in range(j0, j1):
            if kind[j] != FLUID:
                continue
            dx = xi - x[j]
            dy = yi - y[j]
            r2 = dx * dx + dy * dy
            inv_hij = inv_h
            if varh:  # the pair's smoothing length, the mean of the two
                hij = 0.5 * (hi + hs[j])
                inv_hij = 1.0 / hij
                if r2 >= (SUPPORT * hij) ** 2:
                    continue
            elif r2 >= supp2:
                continue
            wij = kernel_w(kernel, math.sqrt(r2), inv_hij)
            if volume:
                wij *= f[M, j] / rho[j]
            sw += wij
            sp += (p[j] + rho[j] * (bx * dx + by * dy)) * wij
    return sw, sp


@nb.njit(parallel=True, cache=True)
def wall_pressure(f, w, ik, cell_start, grid, c, kernel, varh, hs):
    """Adami et al. (2012) pressure of every wall and body particle from its fluid neighbours.
    With ``varh`` (a literal) every particle has its own smoothing length (``hs``, in the
    sorted order) and a wall-fluid pair takes the mean of the two (``core.multires``); without
    it ``hs`` is not read."""
    kernel = nb.literally(kernel)
    varh = nb.literally(varh)
    x = f[X]
    y = f[Y]
    kind = ik[KIND]
    p = w[P]
    gx, gy, rho0, b = c.gx, c.gy, c.rho0, c.b
    inv_h = 1.0 / c.h
    supp2 = (SUPPORT * c.h) ** 2
    for i in nb.prange(x.size):
        if kind[i] == FLUID:
            continue
        # gravity minus the wall particle's own acceleration (Adami et al. 2012, eq. 27)
        hi = hs[i] if varh else 0.0
        sw, sp = extrapolated_pressure(f, w, ik, cell_start, grid, kernel, inv_h, supp2, x[i],
                                       y[i], gx - f[AX, i], gy - f[AY, i], False, varh, hs, hi)
        pw = sp / sw if sw > 0.0 else 0.0
        if pw < 0.0:
            pw = 0.0
        rw = density(pw, rho0, b)
        p[i] = pw
        f[RHO, i] = rw
        w[PR, i] = pw / (rw * rw)


@nb.njit(parallel=True, cache=True)
def fluid_rates(f, w, ik, cell_start, grid, c, kernel, use_delta, tensile, walls, shifting, conc,
                varh, hs, reach_of):
    """Continuity and momentum rates of every fluid particle (gather over all neighbours);
    with ``shifting``, its concentration sums too (``conc[0:3]``) and whether a wall or body
    particle is within its support (``conc[WALL_ROW]``). With ``varh`` (a literal) each
    particle has its own smoothing length, ``hs`` in the sorted order, and a pair takes the
    mean of its two (``core.multires``), each particle searching the cells of its own cell's
    reach (``reach_of``, ``cells.cell_reach``); without it ``hs`` and ``reach_of`` are not
    read."""
    kernel = nb.literally(kernel)
    use_delta = nb.literally(use_delta)
    tensile = nb.literally(tensile)
    walls = nb.literally(walls)
    shifting = nb.literally(shifting)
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
    for i in nb.prange(x.size):
        if kind[i] != FLUID:
            continue
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi = v[i]
        rhoi = rho[i]
        pri = pr[i]
        tri = tr[i]
        hi = hs[i] if varh else 0.0
        cx, cy = cell_of(xi, yi, grid)
        ax = 0.0
        ay = 0.0
        dr = 0.0
        mumax = 0.0
        cgx = 0.0
        cgy = 0.0
        cdiv = 0.0
        touch = 0.0
        if varh:  # the cells this particle's pairs need
            rc = reach_of[cy * grid.nx + cx]
            ry0, ry1 = stencil_rows_at(cy, grid, rc)
        else:
            rc = grid.reach
            ry0, ry1 = stencil_rows(cy, grid)
        for ry in range(ry0, ry1):
            if varh:
                j0, j1 = row_span_at(cell_start, grid, ry, cx, rc)
            else:
                j0, j1 = row_span(cell_start, grid, ry, cx)
            for j in range(j0, j1):
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if varh:  # the pair's constants at the mean of the two smoothing lengths
                    lp = pair_loop_at(c, 0.5 * (hi + hs[j]))
                else:
                    lp = lc
                if r2 >= lp.supp2:
                    continue
                fij, vdotr, coef, mu = pair_terms(kernel, tensile, walls, r2, dx, dy, ui - u[j],
                                                  vi - v[j], pri, pr[j], rhoi, rho[j], tri,
                                                  tr[j], kind[j], x[j], y[j], lp)
                mj = m[j]
                mf = mj * fij
                dr += mf * vdotr
                if mu > mumax:
                    mumax = mu
                ax -= coef * mf * dx
                ay -= coef * mf * dy
                if use_delta:
                    if kind[j] == FLUID:
                        drho = rho[j] - rhoi - lp.hydro * dy
                        dr -= lp.diff * drho * fij * r2 / (r2 + lp.eta2) * mj / rho[j]
                if shifting:
                    a, d = concentration_weight(kernel, r2, fij, lp)
                    volj = mj / rho[j]
                    cgx += a * volj * dx
                    cgy += a * volj * dy
                    cdiv -= d * volj
                    if kind[j] != FLUID:
                        touch = 1.0
        if shifting:
            conc[0, i] = cgx
            conc[1, i] = cgy
            conc[2, i] = cdiv
            conc[WALL_ROW, i] = touch
        f[AX, i] = ax + c.gx
        f[AY, i] = ay + c.gy
        f[DRHO, i] = dr
        w[VMAX_MU, i] = mumax


@nb.njit(inline="always", cache=True)
def fold_limits(vmax, amax, mmax, u, v, ax, ay, rho, mu):
    """One fluid particle folded into the running squared speed, squared acceleration and
    viscous |mu| maxima of the time-step limits; non-finite values are skipped (the stability
    guard reports those)."""
    s2 = u ** 2 + v ** 2
    a2 = ax ** 2 + ay ** 2
    if not (math.isfinite(s2) and math.isfinite(a2) and math.isfinite(rho)):
        return vmax, amax, mmax
    return max(vmax, s2), max(amax, a2), max(mmax, mu)


@nb.njit(inline="always", cache=True)
def reduce_limits(scratch):
    """(vmax, amax, mumax) from the per-chunk maxima in ``scratch`` (3, NCHUNK), in chunk order
    (a loop, not ``ndarray.max``, whose overload compiles for a second)."""
    s2 = scratch[0, 0]
    a2 = scratch[1, 0]
    mu = scratch[2, 0]
    for c in range(1, scratch.shape[1]):
        s2 = max(s2, scratch[0, c])
        a2 = max(a2, scratch[1, c])
        mu = max(mu, scratch[2, c])
    return math.sqrt(s2), math.sqrt(a2), mu


@nb.njit(cache=True)
def step_limits(f, w, ik, scratch):
    """Largest fluid speed, acceleration and viscous |mu| (for the time step), skipping
    non-finite values (the stability guard reports those). ``scratch`` is (3, NCHUNK): the
    same fixed chunks as the corrector's, which computes these limits in the loop. Serial:
    it runs once, before the first step."""
    n = f.shape[1]
    kind = ik[KIND]
    size = (n + NCHUNK - 1) // NCHUNK
    for c in range(NCHUNK):
        vmax = 0.0
        amax = 0.0
        mmax = 0.0
        for i in range(c * size, min((c + 1) * size, n)):
            if kind[i] == FLUID:
                vmax, amax, mmax = fold_limits(vmax, amax, mmax, f[U, i], f[V, i], f[AX, i],
                                               f[AY, i], f[RHO, i], w[VMAX_MU, i])
        scratch[0, c] = vmax
        scratch[1, c] = amax
        scratch[2, c] = mmax
    return reduce_limits(scratch)


@nb.njit(parallel=True, cache=True)
def neighbour_count(f, ik, cell_start, grid, h, counts):
    """Number of neighbours within the support (itself excluded) of every fluid particle:
    the pair interactions one gather evaluation computes (for benchmarks)."""
    x = f[X]
    y = f[Y]
    kind = ik[KIND]
    supp2 = (SUPPORT * h) ** 2
    for i in nb.prange(x.size):
        counts[i] = 0
        if kind[i] != FLUID:
            continue
        cx, cy = cell_of(x[i], y[i], grid)
        c = 0
        ry0, ry1 = stencil_rows(cy, grid)
        for ry in range(ry0, ry1):
            j0, j1 = row_span(cell_start, grid, ry, cx)
            for j in range(j0, j1):
                if j != i and (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 < supp2:
                    c += 1
        counts[i] = c
