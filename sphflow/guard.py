"""The stability guard, as two callbacks of the time loop. On a breach it stops the run with
status ``unstable`` and one line naming the criterion, the step, the time and the worst particle.

``Guard`` runs every step (and at t = 0), first of all callbacks: one parallel scan of the
particles (fixed-chunk reductions, so the verdict does not depend on the thread count) for a
NaN or infinity, fluid density outside rho0 (1 +- rho_band), a particle moving more than
``max_move`` cells (of 2h) in one step and fluid beyond the walls (outside the scene's container
by more than the wall thickness); then the scene's own checks (the wedge: fluid inside it); then
the next time step against ``dt_floor`` h / c0.

``EnergyGuard`` runs with the series samples (it reads the same totals, computed once per step):
total energy (fluid kinetic, potential and internal; body kinetic and potential) growing by more
than ``energy_growth`` times the largest kinetic energy so far. A scene that drives the flow
(``Scene.driven``) does not get one.
"""

import math

import numpy as np

from .core import guard as scans
from .simulation import Callback, IterationInterval
from .state import Observe
from .store import SERIES_VARS

NAMES = {scans.NONFINITE: "NaN or infinite value", scans.DENSITY: "density out of band",
         scans.MOVE: "particle moved too far in one step", scans.ESCAPE: "fluid beyond a wall"}


class Guard(Callback):
    """The per-step stability scan, the scene's ``checks`` and the time-step floor.
    ``settings``: the ``guard.*`` config values; ``container``: the scene's (x_min, x_max,
    y_min); ``layers``: wall layers. ``p_max`` is the largest fluid pressure of the run,
    ``p_max_step`` that of the last step (``pressure_observer`` records it)."""

    def __init__(self, settings, container, layers, dx, checks=()):
        self.s = dict(settings)
        pad = (layers + 1) * dx
        x_min, x_max, y_min = container
        self.box = (x_min - pad, x_max + pad, y_min - pad)
        self.checks = list(checks)
        self.counts = np.zeros((scans.NCRIT, scans.NCHUNK), dtype=np.int64)
        self.worst = np.zeros((scans.NCRIT, scans.NCHUNK), dtype=np.int64)
        self.badness = np.zeros((scans.NCRIT, scans.NCHUNK))
        self.pmax = np.zeros(scans.NCHUNK)
        self.p_max = 0.0
        self.p_max_step = float("nan")

    def pressure_observer(self):
        """The series variable ``p_max``: the largest fluid pressure of the step."""
        return Observe({"p_max": SERIES_VARS["p_max"]}, lambda state: {"p_max": self.p_max_step})

    def _scan(self, sim):
        st, p = sim.stepper, sim.stepper.params
        band = self.s["rho_band"] * p.rho0
        return scans.scan(st.f, st.w, st.ik, p.rho0 - band, p.rho0 + band,
                          self.s["max_move"] * 2.0 * p.h, *self.box, self.counts, self.worst,
                          self.badness, self.pmax)

    def warm_up(self, sim):
        self._scan(sim)
        for check in self.checks:
            check(sim.state)

    def carried(self, sim):
        return {"p_max": self.p_max}

    def carry(self, values):
        self.p_max = values["p_max"]

    def __call__(self, sim):
        breach = self.inspect(sim)
        if breach:
            sim.stop("unstable", breach)

    def inspect(self, sim):
        """The first breach of the current state, as one line, or None."""
        state = sim.state
        self.p_max_step = self._scan(sim)
        self.p_max = max(self.p_max, self.p_max_step)
        if self.counts.any():  # one look at the counts; the usual step has no breach
            for crit, name in NAMES.items():
                n, i = scans.first_worst(self.counts, self.worst, self.badness, crit)
                if n:
                    return f"{name}: {n} fluid particles {_when(state)}; worst {state.where(i)}"
        for check in self.checks:
            found = check(state)
            if found:
                return (f"{found.what}: {found.count} fluid particles {_when(state)}; "
                        f"worst {state.where(found.worst)}")
        p = sim.stepper.params
        dt = state.next_dt()
        floor = self.s["dt_floor"] * p.h / p.c0
        if not math.isfinite(dt) or dt < floor:
            return (f"time step collapsed: dt = {dt:.3g} s below the floor {floor:.3g} s "
                    f"(guard.dt_floor = {self.s['dt_floor']:g} h/c0) {_when(state)}")
        return None


def _when(state):
    return f"at step {state.step}, t = {state.t:.6g} s"


class EnergyGuard(Callback):
    """Total energy against its value at the start, every ``stride`` steps (where nothing
    drives the flow)."""

    def __init__(self, energy_growth, stride):
        self.growth = energy_growth
        self.schedule = IterationInterval(stride)
        self.e0 = None
        self.pe_scale = 0.0
        self.ke_max = 0.0

    def warm_up(self, sim):
        sim.state.totals  # compiles (or loads) the totals pass

    def carried(self, sim):
        return {"e0": self.e0, "pe_scale": self.pe_scale, "ke_max": self.ke_max}

    def carry(self, values):
        self.e0, self.pe_scale, self.ke_max = values["e0"], values["pe_scale"], values["ke_max"]

    def __call__(self, sim):
        breach = self.inspect(sim.state)
        if breach:
            sim.stop("unstable", breach)

    def inspect(self, state):
        totals = state.totals
        ke = totals["kinetic_energy"]
        e = ke + totals["potential_energy"] + totals["internal_energy"]
        body = state.body
        if body is not None:
            ke += body.kinetic_energy
            e += body.energy
        if self.e0 is None:
            self.e0 = e
            self.pe_scale = abs(e - ke)
        self.ke_max = max(self.ke_max, ke)
        scale = max(self.ke_max, 1e-3 * self.pe_scale, 1e-12)
        if e - self.e0 > self.growth * scale:
            return (f"energy growing without a source: total energy {e:.6g} J/m against "
                    f"{self.e0:.6g} J/m at the start (guard.energy_growth = {self.growth:g} "
                    f"of the largest kinetic energy) {_when(state)}")
        return None
