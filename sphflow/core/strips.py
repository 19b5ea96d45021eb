"""The seed paper's strip decomposition: every pair computed once and applied to both particles.

The cell grid (cells of h, ``reach`` = 2 cells per support radius 2h: ``cells.REACH``) is cut
into horizontal strips of ``rows`` cell rows, of height H = (floor(s) + 1) 2h > 2 s h for the
strip factor s (rows = reach (floor(s) + 1)). A particle in cell (cx, cy) takes its pairs from
the half stencil: the later particles of its own cell, the ``reach`` cells to its right and the
2 reach + 1 cells (cx - reach .. cx + reach) of each of the ``reach`` rows above. So a strip
writes only to its own rows and to the first ``reach`` rows of the strip above it. Strips of
even index run in parallel first, then the odd ones: two strips running at once are two strips
apart and never write the same particle, and every particle receives its contributions in a
fixed order (its lower neighbour strip first, then its own), so results do not depend on the
number of threads. Each strip is done by one thread in grid order (rows bottom-up, cells left
to right, particles in sorted order). The seed paper's cells are of 2h (reach 1): the same
loop, with about 1.4 times the candidates of cells of h.

``blocks`` cuts each strip further into blocks of ``cols`` cell columns (cols >= 2 reach: the
``solver.block_width`` columns of 2h) and runs four colours, (even row of blocks, even column),
(even, odd), (odd, even), (odd, odd). A block writes to its own cells, the ``reach`` columns to
its right and the ``reach`` rows above (``reach`` columns wider on each side), so two blocks of
one colour, at least one block apart in x or in y, never write the same particle. The colours
run in that fixed order, so the results do not depend on the thread count either. With one
block per strip (cols >= the grid's columns) this is the strip loop exactly; with more, each
colour has about ``ncx / (2 cols)`` times as many independent pieces of work, which is what
many threads need on a low, wide scene.

Same equations as ``rates.fluid_rates``; only fluid particles receive rates (walls and bodies
contribute to them). The layout depends only on the grid, never on the thread count.
"""

import math

import numba as nb

import numpy as np

from .cells import row_span, spread_order
from .fields import AX, AY, DRHO, FLUID, KIND, M, PR, RHO, TR, U, V, VMAX_MU, X, Y
from .kernels import SUPPORT
from .rates import concentration_weight, pair_loop, pair_loop_at, pair_terms
from .shifting import WALL_ROW


def strip_rows(strip_factor, reach=1):
    """Cell rows per strip for the strip factor s on a grid of ``reach`` cells per support
    radius 2h: the least whole number above s, times the reach (the strips are
    (floor(s) + 1) 2h high for any reach)."""
    return (int(math.floor(strip_factor)) + 1) * reach


def block_orders(ncx, ncy, rows, cols):
    """The blocks of ``rows`` x ``cols`` cells by colour: ``(orders, counts)``, where
    ``orders[c, :counts[c]]`` are the flat indices ``by * nbx + bx`` of colour
    c = 2 (by % 2) + bx % 2 in grid order (rows of blocks bottom-up, left to right, so that a
    run of them is a run of memory); padded with -1."""
    nby = (ncy + rows - 1) // rows
    nbx = (ncx + cols - 1) // cols
    lists = [[by * nbx + bx for by in range(nby) for bx in range(nbx)
              if 2 * (by % 2) + bx % 2 == colour] for colour in range(4)]
    counts = np.array([len(b) for b in lists], dtype=np.int64)
    orders = np.full((4, max(1, counts.max())), -1, dtype=np.int64)
    for colour, blocks in enumerate(lists):
        orders[colour, :len(blocks)] = blocks
    return orders, counts


def strip_orders(ncy, rows):
    """The order in which each colour's strips are visited (even strips, odd strips):
    ``spread_order`` of their counts, stacked into one (2, count) array padded with -1."""
    nstrips = (ncy + rows - 1) // rows
    counts = [(nstrips + 1) // 2, nstrips // 2]
    out = np.full((2, max(counts[0], 1)), -1, dtype=np.int64)
    for colour, count in enumerate(counts):
        out[colour, :count] = spread_order(count) if count else []
    return out


@nb.njit(inline="always", cache=True)
def _block_span(b, ncx, ncy, rows, cols):
    """Cell rows cy0:cy1 and columns cx0:cx1 of the block with flat index b."""
    nbx = (ncx + cols - 1) // cols
    by = b // nbx
    bx = b - by * nbx
    return by * rows, min((by + 1) * rows, ncy), bx * cols, min((bx + 1) * cols, ncx)


@nb.njit(parallel=True, cache=True)
def block_weights(ik, cell_start, ncx, ncy, rows, cols, weights):
    """Fluid particles in each block (flat index): the work a block brings, near enough, since
    every pair the loop computes has a fluid particle in it."""
    kind = ik[KIND]
    for b in nb.prange(weights.size):
        cy0, cy1, cx0, cx1 = _block_span(b, ncx, ncy, rows, cols)
        fluid = 0
        for cy in range(cy0, cy1):  # one run of the sort per row
            for i in range(cell_start[cy * ncx + cx0], cell_start[cy * ncx + cx1]):
                if kind[i] == FLUID:
                    fluid += 1
        weights[b] = fluid


@nb.njit(cache=True)
def share_cuts(weights, orders, counts, threads, cuts):
    """Share each colour's blocks out to ``threads`` threads: thread t takes the blocks
    ``orders[c, cuts[c, t]:cuts[c, t + 1]]``, a run of consecutive entries of ``orders``
    holding about 1 / threads of the colour's ``weights`` (each cut at the block edge nearest
    to its share). Only who does what depends on the thread count; each block's sums, and so
    the results, do not."""
    for colour in range(4):
        total = 0
        for k in range(counts[colour]):
            total += weights[orders[colour, k]]
        cuts[colour, 0] = 0
        t = 1
        done = 0
        for k in range(counts[colour]):
            before = done
            done += weights[orders[colour, k]]
            while t < threads and done * threads >= t * total:
                nearer_before = t * total - before * threads < done * threads - t * total
                cuts[colour, t] = max(k if nearer_before else k + 1, cuts[colour, t - 1])
                t += 1
        for r in range(t, threads + 1):
            cuts[colour, r] = counts[colour]


@nb.njit(parallel=True, cache=True)
def _start_rates(f, w, ik, gx, gy, shifting, conc):
    """Fluid rates start from gravity (walls keep their own motion), the concentration sums
    from 0. The strips loop does the same inline: as a call it measured 1-1.5% slower on one
    thread."""
    kind = ik[KIND]
    for i in nb.prange(f.shape[1]):
        if kind[i] == FLUID:
            f[AX, i] = gx
            f[AY, i] = gy
            f[DRHO, i] = 0.0
            w[VMAX_MU, i] = 0.0
            if shifting:
                conc[0, i] = 0.0
                conc[1, i] = 0.0
                conc[2, i] = 0.0
                conc[WALL_ROW, i] = 0.0


@nb.njit(cache=True)
def _cell_block(f, w, ik, cell_start, ncx, ncy, reach, cy0, cy1, cx0, cx1, c, kernel, use_delta,
                tensile, walls, shifting, conc, varh, hs, reach_of):
    """The half-stencil pair loop over the cells cy0:cy1 x cx0:cx1, in grid order, for the
    run's ``Constants`` c and the grid's ``reach``: each pair (i, j) computed once and applied
    to both particles (to fluid ones only). Particle i's partners are the later particles of
    its own cell and the ``reach`` cells to its right (one run of the sorted order), then the
    cells cx - reach .. cx + reach of each of the ``reach`` rows above, in that order. With
    ``shifting`` the pairs' concentration terms go into ``conc`` too. With ``varh`` each
    particle has its own smoothing length ``hs`` and a pair takes the mean of its two
    (``core.multires``), and each cell its own reach (``reach_of``, ``cells.cell_reach``: a
    pair is found from the earlier of its two cells, whose reach covers it).

    Particle i's sums stay in locals across its partners and are stored once after them: no
    partner is i, so they are the same additions in the same order, bitwise. The pair's body is
    written twice, once per run (the own row, the rows above): one loop over the rows with the
    body once, its first run starting at i + 1, measured 5% slower on Yettou's large wedge, and
    the body as a helper returning i's sums 1.7-2 times slower (record, "compile time and the
    test suite"). Keep the two copies the same."""
    kind = ik[KIND]
    x = f[X]
    y = f[Y]
    u = f[U]
    v = f[V]
    rho = f[RHO]
    m = f[M]
    pr = w[PR]
    tr = w[TR]
    lc = pair_loop(c)
    for cy in range(cy0, cy1):
        row = cy * ncx
        for cx in range(cx0, cx1):
            cell = row + cx
            rc = reach_of[cell] if varh else reach
            x_lo = max(cx - rc, 0)
            x_hi = min(cx + rc, ncx - 1) + 1
            y_hi = min(cy + rc + 1, ncy)
            right_end = cell_start[row + x_hi]
            for i in range(cell_start[cell], cell_start[cell + 1]):
                ki = kind[i]
                xi = x[i]
                yi = y[i]
                ui = u[i]
                vi = v[i]
                rhoi = rho[i]
                pri = pr[i]
                tri = tr[i]
                mi = m[i]
                axi = f[AX, i]
                ayi = f[AY, i]
                drhoi = f[DRHO, i]
                mui = w[VMAX_MU, i]
                hi = hs[i] if varh else 0.0
                if shifting:
                    c0i = conc[0, i]
                    c1i = conc[1, i]
                    c2i = conc[2, i]
                    walli = conc[WALL_ROW, i]
                for j in range(i + 1, right_end):
                    kj = kind[j]
                    if ki != FLUID and kj != FLUID:
                        continue
                    dx = xi - x[j]
                    dy = yi - y[j]
                    r2 = dx * dx + dy * dy
                    if varh:  # the pair's constants at the mean of the two h's
                        lp = pair_loop_at(c, 0.5 * (hi + hs[j]))
                    else:
                        lp = lc
                    if r2 >= lp.supp2:
                        continue
                    rhoj = rho[j]
                    both = ki == FLUID and kj == FLUID
                    # the pair's wall or body particle (kind FLUID for two fluid particles)
                    kw = kj if ki == FLUID else ki
                    xw = x[j] if ki == FLUID else xi
                    yw = y[j] if ki == FLUID else yi
                    fij, vdotr, coef, mu = pair_terms(kernel, tensile, walls, r2, dx, dy,
                                                      ui - u[j], vi - v[j], pri, pr[j], rhoi,
                                                      rhoj, tri, tr[j], kw, xw, yw, lp)
                    mj = m[j]
                    gx = coef * fij * dx
                    gy = coef * fij * dy
                    dr = fij * vdotr
                    # the largest approach is kept by max() (select mu if mu > the slot's
                    # value, else the value: bitwise the rule ``if mu > slot: slot = mu``),
                    # so its store is unconditional: as a branch it was mispredicted so
                    # often that the loop took 15-18% longer (RESULTS, "One branch in the
                    # pair loop")
                    if ki == FLUID:
                        axi -= mj * gx
                        ayi -= mj * gy
                        drhoi += mj * dr
                        mui = max(mui, mu)
                    if kj == FLUID:
                        f[AX, j] += mi * gx
                        f[AY, j] += mi * gy
                        f[DRHO, j] += mi * dr
                        w[VMAX_MU, j] = max(w[VMAX_MU, j], mu)
                    if use_delta:
                        if both:
                            g = lp.diff * fij * r2 / (r2 + lp.eta2)
                            drho = rhoj - rhoi - lp.hydro * dy
                            drhoi -= g * drho * mj / rhoj
                            f[DRHO, j] -= g * (-drho) * mi / rhoi
                    if shifting:
                        a, d = concentration_weight(kernel, r2, fij, lp)
                        if ki == FLUID:
                            volj = mj / rhoj
                            c0i += a * volj * dx
                            c1i += a * volj * dy
                            c2i -= d * volj
                        if kj == FLUID:
                            voli = mi / rhoi
                            conc[0, j] -= a * voli * dx
                            conc[1, j] -= a * voli * dy
                            conc[2, j] -= d * voli
                        if not both:  # a wall or body particle in the fluid one's support
                            if ki == FLUID:
                                walli = 1.0
                            else:
                                conc[WALL_ROW, j] = 1.0
                for ry in range(cy + 1, y_hi):
                    for j in range(cell_start[ry * ncx + x_lo], cell_start[ry * ncx + x_hi]):
                        kj = kind[j]
                        if ki != FLUID and kj != FLUID:
                            continue
                        dx = xi - x[j]
                        dy = yi - y[j]
                        r2 = dx * dx + dy * dy
                        if varh:  # the pair's constants at the mean of the two h's
                            lp = pair_loop_at(c, 0.5 * (hi + hs[j]))
                        else:
                            lp = lc
                        if r2 >= lp.supp2:
                            continue
                        rhoj = rho[j]
                        both = ki == FLUID and kj == FLUID
                        # the pair's wall or body particle (kind FLUID for two fluid particles)
                        kw = kj if ki == FLUID else ki
                        xw = x[j] if ki == FLUID else xi
                        yw = y[j] if ki == FLUID else yi
                        fij, vdotr, coef, mu = pair_terms(kernel, tensile, walls, r2, dx, dy,
                                                          ui - u[j], vi - v[j], pri, pr[j], rhoi,
                                                          rhoj, tri, tr[j], kw, xw, yw, lp)
                        mj = m[j]
                        gx = coef * fij * dx
                        gy = coef * fij * dy
                        dr = fij * vdotr
                        # the largest approach is kept by max() (select mu if mu > the slot's
                        # value, else the value: bitwise the rule ``if mu > slot: slot = mu``),
                        # so its store is unconditional: as a branch it was mispredicted so
                        # often that the loop took 15-18% longer (RESULTS, "One branch in the
                        # pair loop")
                        if ki == FLUID:
                            axi -= mj * gx
                            ayi -= mj * gy
                            drhoi += mj * dr
                            mui = max(mui, mu)
                        if kj == FLUID:
                            f[AX, j] += mi * gx
                            f[AY, j] += mi * gy
                            f[DRHO, j] += mi * dr
                            w[VMAX_MU, j] = max(w[VMAX_MU, j], mu)
                        if use_delta:
                            if both:
                                g = lp.diff * fij * r2 / (r2 + lp.eta2)
                                drho = rhoj - rhoi - lp.hydro * dy
                                drhoi -= g * drho * mj / rhoj
                                f[DRHO, j] -= g * (-drho) * mi / rhoi
                        if shifting:
                            a, d = concentration_weight(kernel, r2, fij, lp)
                            if ki == FLUID:
                                volj = mj / rhoj
                                c0i += a * volj * dx
                                c1i += a * volj * dy
                                c2i -= d * volj
                            if kj == FLUID:
                                voli = mi / rhoi
                                conc[0, j] -= a * voli * dx
                                conc[1, j] -= a * voli * dy
                                conc[2, j] -= d * voli
                            if not both:  # a wall or body particle in the fluid one's support
                                if ki == FLUID:
                                    walli = 1.0
                                else:
                                    conc[WALL_ROW, j] = 1.0
                if ki == FLUID:
                    f[AX, i] = axi
                    f[AY, i] = ayi
                    f[DRHO, i] = drhoi
                    w[VMAX_MU, i] = mui
                    if shifting:
                        conc[0, i] = c0i
                        conc[1, i] = c1i
                        conc[2, i] = c2i
                        conc[WALL_ROW, i] = walli


@nb.njit(parallel=True, cache=True)
def fluid_rates_strips(f, w, ik, cell_start, grid, c, kernel, use_delta, tensile, walls, shifting,
                       conc, varh, hs, reach_of, rows, orders):
    """Continuity and momentum rates of every fluid particle by symmetric pair updates over
    strips of ``rows`` cell rows (same arguments as ``rates.fluid_rates`` plus ``rows`` and
    ``orders = strip_orders(ncy, rows)``)."""
    kernel = nb.literally(kernel)
    use_delta = nb.literally(use_delta)
    tensile = nb.literally(tensile)
    walls = nb.literally(walls)
    shifting = nb.literally(shifting)
    varh = nb.literally(varh)
    n = f.shape[1]
    kind = ik[KIND]
    gx, gy = c.gx, c.gy
    for i in nb.prange(n):  # fluid rates start from gravity; walls keep their own motion
        if kind[i] == FLUID:
            f[AX, i] = gx
            f[AY, i] = gy
            f[DRHO, i] = 0.0
            w[VMAX_MU, i] = 0.0
            if shifting:
                conc[0, i] = 0.0
                conc[1, i] = 0.0
                conc[2, i] = 0.0
                conc[WALL_ROW, i] = 0.0
    ncx, ncy = grid.nx, grid.ny
    nstrips = (ncy + rows - 1) // rows
    for colour in range(2):
        count = (nstrips - colour + 1) // 2
        # strips differ in work (water below, air above): spread each thread's share over
        # the height; which thread takes which strip never changes the result
        for k in nb.prange(count):
            # a strip is a block as wide as the grid: its span typed as a block's (no literal
            # 0 for cx0), so that the strips and blocks loops share one compiled pair loop
            cy0, cy1, cx0, cx1 = _block_span(2 * orders[colour, k] + colour, ncx, ncy, rows,
                                             ncx)
            _cell_block(f, w, ik, cell_start, ncx, ncy, grid.reach, cy0, cy1, cx0, cx1, c,
                        kernel, use_delta, tensile, walls, shifting, conc, varh, hs,
                        reach_of)


@nb.njit(parallel=True, cache=True)
def fluid_rates_blocks(f, w, ik, cell_start, grid, c, kernel, use_delta, tensile, walls, shifting,
                       conc, varh, hs, reach_of, rows, cols, orders, counts, weights, cuts,
                       threads):
    """``fluid_rates_strips`` over blocks of ``rows`` x ``cols`` cells in four colours:
    ``orders, counts = block_orders(ncx, ncy, rows, cols)``, room for the ``block_weights``
    (one per block) and for the ``share_cuts`` of the ``threads`` in use (shape
    (4, threads + 1) or more). Each thread takes one run of blocks per colour."""
    kernel = nb.literally(kernel)
    use_delta = nb.literally(use_delta)
    tensile = nb.literally(tensile)
    walls = nb.literally(walls)
    shifting = nb.literally(shifting)
    varh = nb.literally(varh)
    _start_rates(f, w, ik, c.gx, c.gy, shifting, conc)
    ncx, ncy = grid.nx, grid.ny
    block_weights(ik, cell_start, ncx, ncy, rows, cols, weights)
    share_cuts(weights, orders, counts, threads, cuts)
    for colour in range(4):
        for t in nb.prange(threads):
            for k in range(cuts[colour, t], cuts[colour, t + 1]):
                cy0, cy1, cx0, cx1 = _block_span(orders[colour, k], ncx, ncy, rows, cols)
                _cell_block(f, w, ik, cell_start, ncx, ncy, grid.reach, cy0, cy1, cx0, cx1, c,
                            kernel, use_delta, tensile, walls, shifting, conc, varh, hs,
                            reach_of)


@nb.njit(inline="always", cache=True)
def _pairs_of(x, y, kind, i, j0, j1, supp2):
    count = 0
    for j in range(j0, j1):
        if (kind[i] == FLUID or kind[j] == FLUID) and \
                (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 < supp2:
            count += 1
    return count


@nb.njit(cache=True)
def block_pairs(f, ik, cell_start, grid, h, rows, cols, out):
    """Pairs within the support, with at least one fluid particle, that each block's loop
    computes (its work; ``out[b]`` for the flat block index b). Counting, not timing: this
    says how evenly a layout can share out the pair loop."""
    ncx, ncy, reach = grid.nx, grid.ny, grid.reach
    kind = ik[KIND]
    x = f[X]
    y = f[Y]
    supp2 = (SUPPORT * h) ** 2
    nbx = (ncx + cols - 1) // cols
    out[:] = 0
    for cy in range(ncy):
        row = cy * ncx
        for cx in range(ncx):
            b = (cy // rows) * nbx + cx // cols
            c = row + cx
            right_end = cell_start[row + min(cx + reach, ncx - 1) + 1]
            for i in range(cell_start[c], cell_start[c + 1]):
                out[b] += _pairs_of(x, y, kind, i, i + 1, right_end, supp2)
                for ry in range(cy + 1, min(cy + reach + 1, ncy)):
                    j0, j1 = row_span(cell_start, grid, ry, cx)
                    out[b] += _pairs_of(x, y, kind, i, j0, j1, supp2)


def shared_speedup(shares):
    """The pair loop's speedup if its time were its work: ``shares`` holds, for each parallel
    loop run in turn, the work of each thread's share; a loop lasts as long as its largest
    share. An upper bound: memory bandwidth, launch costs and the serial parts are left out."""
    total = sum(float(sum(s)) for s in shares)
    longest = sum(float(max(s, default=0)) for s in shares)
    return total / longest if longest > 0 else 1.0
