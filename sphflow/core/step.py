"""The compiled step assembled from the core kernels, with per-phase timers.

``Stepper`` owns the preallocated particle arrays (double-buffered for the cell sort) and calls
the Numba functions in order. It takes plain numbers (``Params``), never a config object.
"""

import inspect
import time
from dataclasses import dataclass

import numba
import numpy as np

from . import cells, integrate, multires, probe, rates, rehearsal, shifting, strips
from .eos import tait_b
from .fields import (KIND, M, NF, NI, NW, P, PID, REORDER_HALF, REORDER_STEP, RHO, U, V, X,
                     X0, Y, Y0)
from .kernels import SUPPORT, kernel_w

PHASES = ("neighbours", "rates", "integration")
# When the cell sort runs in parallel by bands of rows (cells.sort_by_bands) instead of serially
# (same order either way): on 2 threads or more, once threads x particles reaches BAND_SORT_WORK.
# Measured on the dam break (2 cores, fastest of 40): on 1 thread 1.1-1.2x the serial sort's
# time; on 2 threads 1.5x at 2,000 particles, 0.79x at 10,000, 0.67x at 51,800, 0.60x at 400,000.
# With cells of h (medians of 300 after 100 steps, 2 threads): 0.87x on the dam break at 7,518
# and 0.82x on Yettou's entry at 9,937 (whose 2 x 9,937 had missed the 20,000 of before), 1.05x
# on the entry at 7,441, 1.35x at 2,487.
BAND_SORT_WORK = 15_000


def sorts_by_bands(threads, n):
    """Whether the cell sort of ``n`` particles runs by bands of rows (``cells.sort_by_bands``)
    on ``threads`` threads."""
    return threads > 1 and threads * n >= BAND_SORT_WORK


# the pair loops' compile-time switches, the last a smoothing length per particle
RATE_LITERALS = ("kernel", "use_delta", "tensile", "walls", "shifting", "varh")
WALL_LITERALS = ("kernel", "varh")  # the walls' pressure's and the probes'


def specialise(dispatcher, args, literals):
    """Compile (or load from cache) ``dispatcher`` for the positional ``args`` with the
    parameters named in ``literals`` as compile-time literals, and return the compiled entry
    point (call it with the same arguments).

    Calling the entry point skips Numba's dispatch, which for ``numba.literally`` arguments
    would otherwise retry a compilation on every call. The literals are found by name in the
    kernel's signature, so a change of that signature cannot silently shift them. Inside a
    ``rehearsal`` it compiles nothing: the entry is loaded from the cache or is the kernel's
    plain-Python twin."""
    names = list(inspect.signature(dispatcher.py_func).parameters)
    if len(args) != len(names) or not set(literals) <= set(names):
        raise TypeError(f"{dispatcher.__name__}{tuple(names)} cannot take {len(args)} "
                        f"arguments with the literals {tuple(literals)}")
    types = [numba.typeof(a) for a in args]
    for name in literals:
        k = names.index(name)
        types[k] = numba.types.literal(args[k])
    sig = tuple(types)
    if rehearsal.current() is not None and rehearsal.ours(dispatcher):  # compiles nothing
        return rehearsal.current().entry(dispatcher, sig)
    dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point


@dataclass(frozen=True)
class Params:
    """Numerical parameters of one run (SI units). No defaults: the config (``conf/``) is the
    one place that sets them."""

    h: float
    c0: float
    rho0: float
    alpha: float  # Monaghan artificial viscosity
    wall_alpha: float  # the same for fluid-wall and fluid-body pairs
    wall_viscosity: str  # full (all of v_ij: a friction) | normal (tank walls: its normal part)
    delta: float  # density diffusion; 0 = off
    kernel: int  # kernels.WENDLAND or kernels.CUBIC
    gx: float
    gy: float
    cfl: float
    cfl_speed: str  # relative (c0 + max mu_ij: the pairs') | absolute (c0 + max(|v|, mu_ij))
    parallel: str  # gather | strips | blocks
    strip_factor: float
    block_width: int  # blocks: columns of 2h per block (>= 2)
    tensile: float  # artificial stress coefficient eps (Monaghan 2000); 0 = off
    shifting: float  # particle shifting coefficient C (core.shifting); 0 = off
    shifting_speed: str  # local (each particle's |u|) | max (the flow's largest, Sun et al.)
    dx: float  # particle spacing (the tensile correction's and the shifting's W(dx))
    shifting_walls: str  # shift (every fluid particle) | hold (none within a wall's support)

    @property
    def b(self):
        return tait_b(self.rho0, self.c0)


class Stepper:
    """Advance a particle set by symplectic steps (``integrate``: predictor, half-step rates,
    corrector; two force evaluations a step) with adaptive dt.

    Particles are stored in cell order; ``pid`` maps each sorted slot to the particle's
    original index, and ``snapshot`` returns fields in the original order. With ``own_h``
    each particle has a smoothing length of its own, from its mass (``core.multires``:
    params.h is then the largest and params.dx its spacing; the time step takes the
    smallest); built for every pair loop, without shifting (a body's forces take the pairs'
    mean h too), not yet a config key.
    """

    def __init__(self, x, y, u, v, rho, m, kind, box, params: Params, body=None,
                 container=None, own_h=False):
        n = x.size
        self.n = n
        self.params = params
        self.f = np.zeros((NF, n))
        self.f_tmp = np.zeros((NF, n))
        self.ik = np.zeros((NI, n), dtype=np.int64)
        self.ik_tmp = np.zeros((NI, n), dtype=np.int64)
        self.w = np.zeros((NW, n))
        for row, val in ((X, x), (Y, y), (U, u), (V, v), (RHO, rho), (M, m), (X0, x), (Y0, y)):
            self.f[row] = val
        self.ik[KIND] = kind
        self.ik[PID] = np.arange(n)
        # with ``own_h`` each particle has a smoothing length of its own, from its mass
        # (``core.multires``; params.h is then the largest, params.dx its spacing), and the
        # cells are the smallest h's: each cell's reach (``cells.cell_reach``, after every
        # sort) spans what its particles' pairs need, the grid's that of the largest
        self.hs = None
        self._no_hs = np.zeros(1)
        self.h_min = params.h  # the time step's h
        reach = cells.REACH
        if own_h:
            if params.shifting > 0.0:
                raise ValueError("a smoothing length per particle is built without shifting "
                                 "(issue 32)")
            self.hs = np.zeros(n)
            multires.smoothing_lengths(self.f, params.h / params.dx, params.rho0, self.hs)
            self.h_min = float(self.hs.min())  # the masses, so the h's, never change
            # cells of about the smallest h (any size is right: each cell's reach is
            # counted from the h's, the grid's from the largest), not smaller for a few
            # particles a little finer than their level (a body's corners)
            reach = max(cells.REACH, round(SUPPORT * params.h / self.h_min))
        self.grid = cells.Grid.over(*box, SUPPORT * params.h, reach)
        ncells = self.grid.ncells
        # each cell's reach (unread without own_h) and the scratch of its maxima
        self.reach_of = np.full(ncells if own_h else 1, self.grid.reach, dtype=np.int64)
        self._reach_scratch = np.zeros((2, ncells if own_h else 0))  # cells.cell_reach's
        self.keys = np.zeros(n, dtype=np.int64)
        self.order = np.zeros(n, dtype=np.int64)
        self.cell_start = np.zeros(self.grid.ncells + 1, dtype=np.int64)
        self.cell_start_old = np.zeros(self.grid.ncells + 1, dtype=np.int64)
        self.band_bounds = np.zeros(numba.config.NUMBA_NUM_THREADS + 1, dtype=np.int64)
        self.band_n = np.zeros(numba.config.NUMBA_NUM_THREADS + 1, dtype=np.int64)
        self.in_cell_order = False  # the arrays are in the order of the last cell sort
        self.sorted_keys = np.zeros(n, dtype=np.int64)  # that sort's keys, when serial
        self.sorted_keys_valid = False
        self.cursor = np.zeros(self.grid.ncells, dtype=np.int64)
        self.scratch = np.zeros((3, rates.NCHUNK))
        self.use_delta = params.delta > 0.0
        self.use_tensile = params.tensile > 0.0
        self.use_shifting = params.shifting > 0.0
        self.timers = dict.fromkeys(PHASES + (("shifting",) if self.use_shifting else ()) +
                                    (("body",) if body is not None else ()), 0.0)
        self.inv_wdx = 0.0
        if self.use_tensile or self.use_shifting:
            if params.dx <= 0.0:
                raise ValueError("Params.dx (the particle spacing) is needed for the tensile "
                                 "correction and the shifting")
            self.inv_wdx = 1.0 / kernel_w(params.kernel, params.dx, 1.0 / params.h)
        # the walls' viscosity (a literal of the pair loops): free slip on the tank's walls
        # takes their normals from the inside of the container
        slip = params.wall_viscosity == "normal"
        self.walls = (rates.WALLS_SLIP if slip else rates.WALLS_AS_FLUID
                      if params.wall_alpha == params.alpha else rates.WALLS_OWN_ALPHA)
        if slip and container is None:
            raise ValueError("wall_viscosity='normal' needs the container (x_min, x_max, y_min) "
                             "of the tank's walls")
        wx0, wx1, wy0 = (float(c) for c in container) if slip else (0.0, 0.0, 0.0)
        self.constants = rates.Constants(
            h=params.h, c0=params.c0, rho0=params.rho0, b=params.b, alpha=params.alpha,
            delta=params.delta, gx=params.gx, gy=params.gy, eps=params.tensile,
            inv_wdx=self.inv_wdx, alpha_wall=params.wall_alpha, wx0=wx0, wx1=wx1, wy0=wy0)
        self.limits = (0.0, 0.0, 0.0)
        self.evaluations = 0
        self._point_passes = {}  # the compiled core.probe passes (_point_pass)
        self._wall_pressure = specialise(rates.wall_pressure, self._wall_args(), WALL_LITERALS)
        # with shifting: the concentration gradient, div r, the shift of a step and the
        # wall-contact flag, summed and computed at its half step (core.shifting's rows)
        self.shift = np.zeros((shifting.ROWS, n if self.use_shifting else 0))
        if self.use_shifting:
            self._shift_vectors = specialise(shifting.shift_vectors,
                                             self._shift_args(0.0, 0.0), ("kernel",))
            self._apply_shift = specialise(shifting.apply_shift, (self.f, self.ik, self.shift),
                                           ())
        g = self.grid
        rows = strips.strip_rows(params.strip_factor, g.reach)
        if params.parallel == "strips":  # the strips loop also takes the rows per strip
            self._rate_extra = (rows, strips.strip_orders(g.ny, rows))
            kernel = strips.fluid_rates_strips
        elif params.parallel == "blocks":  # and its blocks, their weights and shares
            if params.block_width < 2:
                raise ValueError(f"Params.block_width must be at least 2 (got "
                                 f"{params.block_width})")
            cols = params.block_width * g.reach  # block_width counts columns of 2h
            orders, counts = strips.block_orders(g.nx, g.ny, rows, cols)
            weights = np.zeros(counts.sum(), dtype=np.int64)  # one per block
            cuts = np.zeros((4, numba.config.NUMBA_NUM_THREADS + 1), dtype=np.int64)
            self._rate_extra = (rows, cols, orders, counts, weights, cuts)
            kernel = strips.fluid_rates_blocks
        else:
            self._rate_extra = ()
            kernel = rates.fluid_rates
        threads = (1,) if params.parallel == "blocks" else ()  # the threads in use, per call
        self._fluid_rates = specialise(kernel, self._rate_args() + self._rate_extra + threads,
                                       RATE_LITERALS)
        self._fluid_rates_shifting = None  # the half step's loop, with the shifting's sums
        if self.use_shifting:
            self._fluid_rates_shifting = specialise(
                kernel, self._rate_args(True) + self._rate_extra + threads, RATE_LITERALS)
        self.body = body
        if body is not None:
            body.bind(self)

    def _point_args(self):
        """The arrays and constants that the walls' pressure and the probes read first."""
        return (self.f, self.w, self.ik, self.cell_start, self.grid, self.constants,
                self.params.kernel)

    def _wall_args(self):
        return self._point_args() + self._own_h()

    def _own_h(self):
        """The loops' (varh, hs): whether each particle has its own smoothing length, and
        those lengths (an unread one-element array without)."""
        return (False, self._no_hs) if self.hs is None else (True, self.hs)

    def _shift_args(self, scale, speed_floor):
        return (self.f, self.ik, self.cell_start, self.grid, self.constants, self.params.kernel,
                scale, speed_floor, self.params.shifting_walls == "hold", self.shift)

    def _rate_args(self, shifting=False, own_h=None):
        """The pair loops' arguments before their strategy's (``_rate_extra``): with the
        stepper's (varh, hs) and cells' reach, or ``own_h``, a (varh, hs) of the caller's, and
        the grid's reach in every cell."""
        h = self._own_h() + (self.reach_of,) if own_h is None else \
            (*own_h, np.full(self.grid.ncells, self.grid.reach, dtype=np.int64))
        return (self.f, self.w, self.ik, self.cell_start, self.grid, self.constants,
                self.params.kernel, self.use_delta, self.use_tensile, self.walls, shifting,
                self.shift) + h

    # -- phases -------------------------------------------------------------------------
    def sort(self, rows=REORDER_HALF, predict_dt=None):
        """Counting-sort the particles by cell; the first ``rows`` float fields follow them.
        With ``predict_dt`` this is the half-step sort with the fluid predictor in it: the
        particles are sorted by their half-step cells and arrive there at the half state
        (``integrate.reorder``; the first REORDER_HALF rows)."""
        dt = 0.0 if predict_dt is None else predict_dt
        cells.cell_keys(self.f, self.ik, dt, self.grid, self.keys)
        self.cell_start, self.cell_start_old = self.cell_start_old, self.cell_start
        threads = numba.get_num_threads()
        if self.in_cell_order and sorts_by_bands(threads, self.n) and \
                self.sort_by_bands(threads):
            self.sorted_keys_valid = False
        elif not (self.in_cell_order and self.sorted_keys_valid and
                  cells.resort(self.keys, self.sorted_keys, self.cell_start_old,
                               self.cell_start, self.order, self.n + self.grid.ncells)):
            cells.counting_sort(self.keys, self.cell_start, self.cursor, self.order)
            cells.sorted_keys_of(self.keys, self.order, self.sorted_keys)
            self.sorted_keys_valid = True
        self.in_cell_order = True
        integrate.reorder(self.order, self.f, self.f_tmp, self.ik, self.ik_tmp, rows, dt)
        self.f, self.f_tmp = self.f_tmp, self.f
        self.ik, self.ik_tmp = self.ik_tmp, self.ik
        if self.hs is not None:  # the smoothing lengths in the new order (from the masses)
            p = self.params
            multires.smoothing_lengths(self.f, p.h / p.dx, p.rho0, self.hs)
            cells.cell_reach(self.cell_start, self.hs, self.grid, self._reach_scratch,
                             self.reach_of)

    def sort_by_bands(self, bands):
        """The parallel sort of ``keys`` from the previous order ``cell_start_old`` into
        ``cell_start`` and ``order``, in ``bands`` bands of rows; False if a particle moved more
        than a cell row across a band edge."""
        g = self.grid
        bounds = self.band_bounds[:bands + 1]
        cells.band_bounds(self.cell_start_old, g.nx, g.ny, bounds)
        return cells.sort_by_bands(self.keys, self.cell_start_old, g.nx, g.ny, bounds,
                                   self.band_n[:bands + 1], self.cell_start, self.cursor,
                                   self.order)

    def compute_rates(self, shifting=False):
        """Pressures and rates; with ``shifting`` (the half step of a run with it), the
        shifting's concentration sums too."""
        rates.fluid_pressure(self.f, self.w, self.ik, self.constants)
        self._wall_pressure(*self._wall_args())
        loop = self._fluid_rates_shifting if shifting else self._fluid_rates
        args = self._rate_args(shifting) + self._rate_extra
        if self.params.parallel == "blocks":  # shared out to the threads in use
            loop(*args, numba.get_num_threads())
        else:
            loop(*args)

    def evaluate(self, rows=REORDER_HALF, predict_dt=None):
        """Neighbour sort and all rates at the current state (one force evaluation); with
        ``predict_dt``, at the half state the sort predicts (see ``sort``), with the
        shifting's sums where the run has it."""
        t0 = time.perf_counter()
        self.sort(rows, predict_dt)
        t1 = time.perf_counter()
        self.compute_rates(predict_dt is not None and self.use_shifting)
        t2 = time.perf_counter()
        self.timers["neighbours"] += t1 - t0
        self.timers["rates"] += t2 - t1
        if self.body is not None:
            self.body.evaluate(self)
            self.timers["body"] += time.perf_counter() - t2

    def prepare(self):
        """Rates, pressures and time-step limits at the initial state."""
        self.evaluate()
        self.limits = rates.step_limits(self.f, self.w, self.ik, self.scratch)

    def next_dt(self):
        """dt = CFL min(h / (c0 + max |mu_ij|), sqrt(h / |a|)) from the last evaluation, with
        ``cfl_speed=relative``: the signal speed of the pairs, the sound speed plus their
        largest approach h |v_ij . x_ij| / (r^2 + eta^2) (Monaghan 1992; DualSPHysics's
        dt_cv), which a flow's motion as a whole does not change; with ``absolute`` (the rule
        before 2026-12-15) c0 + max(|v|, |mu|), where the fastest particle's own speed counts
        even when its neighbours move with it (a jet)."""
        p = self.params
        vmax, amax, mumax = self.limits
        speed = mumax if p.cfl_speed == "relative" else max(vmax, mumax)
        dt = self.h_min / (p.c0 + speed)
        if amax > 0.0:
            dt = min(dt, np.sqrt(self.h_min / amax))
        return p.cfl * dt

    def step(self, dt):
        """One symplectic step of size dt (two force evaluations: at the start of the step and
        at the half step, whose sort carries the fluid predictor); returns (vmax, amax, mumax)
        at the new state. The neighbours phase includes the predictor; integration is the
        corrector with the limits, and the body's predictor and corrector. With shifting, the
        fluid is shifted after the corrector (``core.shifting``) by vectors computed at the
        half step, scaled by each particle's speed there or, with ``shifting_speed=max``, the
        largest fluid speed at the start of the step."""
        floor = self.limits[0] if self.params.shifting_speed == "max" else 0.0
        self.evaluate(REORDER_STEP)
        t0 = time.perf_counter()
        if self.body is not None:
            self.body.predictor(self, dt)
        t1 = time.perf_counter()
        self.evaluate(predict_dt=dt)
        t2 = time.perf_counter()
        if self.use_shifting:
            self._shift_vectors(*self._shift_args(self.params.shifting * self.params.h * dt,
                                                  floor))
        t3 = time.perf_counter()
        self.limits = integrate.corrector(self.f, self.w, self.ik, dt, self.scratch)
        if self.body is not None:
            self.body.corrector(self, dt)
        t4 = time.perf_counter()
        if self.use_shifting:
            self._apply_shift(self.f, self.ik, self.shift)
            self.timers["shifting"] += (t3 - t2) + (time.perf_counter() - t4)
        self.timers["integration"] += (t1 - t0) + (t4 - t3)
        self.evaluations += 2
        return self.limits

    # -- views ---------------------------------------------------------------------------
    def snapshot(self):
        """x, y, u, v, rho, p in the original particle order (copies)."""
        pid = self.ik[PID]
        out = {}
        for name, arr in (("x", self.f[X]), ("y", self.f[Y]), ("u", self.f[U]),
                          ("v", self.f[V]), ("rho", self.f[RHO]), ("p", self.w[P])):
            o = np.empty(self.n)
            o[pid] = arr
            out[name] = o
        return out

    def kind(self):
        k = np.empty(self.n, dtype=np.int8)
        k[self.ik[PID]] = self.ik[KIND]
        return k

    def _point_pass(self, dispatcher, *points):
        """Run ``dispatcher`` (a ``core.probe`` pass) over the stepper's arrays
        (``_point_args``), its smoothing lengths (``_own_h`` and the smallest, the points') and
        ``points``, its other arguments with the output last; compiled for this stepper at its
        first call."""
        args = self._wall_args() + (self.h_min,) + points
        entry = self._point_passes.get(dispatcher)
        if entry is None:
            entry = self._point_passes[dispatcher] = specialise(dispatcher, args, WALL_LITERALS)
        entry(*args)

    def probe(self, px, py, pax, pay):
        """``core.probe.probe_pressure`` at the points (px, py) (walls accelerating with
        (pax, pay) there)."""
        out = np.empty(px.size)
        self._point_pass(probe.probe_pressure, px, py, pax, pay, out)
        return out

    def gauges(self, x, y, tx, ty, ax, ay, offsets, owner, count):
        """``core.probe.gauge_pressures``: the readings of gauges at (x, y) on walls with
        tangent (tx, ty) and acceleration (ax, ay), sampled at ``offsets`` (owned by gauge
        ``owner``, ``count`` a gauge)."""
        out = np.empty(count.size)
        self._point_pass(probe.gauge_pressures, x, y, tx, ty, ax, ay, offsets, owner, count,
                         out)
        return out

    def totals(self, y_ref=0.0):
        p = self.params
        return integrate.fluid_totals(self.f, self.ik, p.gy, y_ref, p.rho0, p.b)
