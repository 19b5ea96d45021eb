"""The stability guard of the time loop: after every step it scans the particles (one parallel
pass, fixed-chunk reductions) and, on a breach, returns one line naming the criterion, the
step, the time and the worst particle. The loop then stops with status ``unstable``.

Criteria: a NaN or infinity; fluid density outside rho0 (1 +- rho_band); a particle moving more
than ``max_move`` cells (of 2h) in one step; fluid beyond the walls (outside the tank by more
than the wall thickness); fluid inside the wedge (deeper than half a spacing); dt below
``dt_floor`` h / c0; total energy (fluid kinetic, potential and internal; body kinetic and
potential) growing by more than ``energy_growth`` times the largest kinetic energy so far, where
no driver does work.
"""

import math

import numpy as np

from .core import guard as scans
from .core.fields import PID, X, Y

NAMES = {scans.NONFINITE: "NaN or infinite value", scans.DENSITY: "density out of band",
         scans.MOVE: "particle moved too far in one step", scans.ESCAPE: "fluid beyond a wall"}


class Guard:
    def __init__(self, stepper, scene, parts, params, settings, g, layers):
        self.st = stepper
        self.scene = scene
        self.p = params
        self.s = settings
        self.g = g
        self.dx = parts.dx
        pad = (layers + 1) * parts.dx
        self.box = (-pad, scene.cells(scene.width, parts.dx) * parts.dx + pad, -pad)
        self.counts = np.zeros((scans.NCRIT, scans.NCHUNK), dtype=np.int64)
        self.worst = np.zeros((scans.NCRIT, scans.NCHUNK), dtype=np.int64)
        self.badness = np.zeros((scans.NCRIT, scans.NCHUNK))
        self.pmax = np.zeros(scans.NCHUNK)
        self.flags = np.zeros(stepper.n, dtype=np.int8)
        self.e0 = None
        self.ke_max = 0.0
        self.p_max = 0.0
        self.p_max_step = float("nan")
        self.checks_energy = getattr(scene, "motion", "free") != "forced"

    def _where(self, i):
        st = self.st
        return (f"worst particle {int(st.ik[PID, i])} at x = {st.f[X, i]:.4g} m, "
                f"y = {st.f[Y, i]:.4g} m")

    def check_dt(self, dt, step, t):
        floor = self.s["dt_floor"] * self.p.h / self.p.c0
        if not math.isfinite(dt) or dt < floor:
            return (f"time step collapsed: dt = {dt:.3g} s below the floor {floor:.3g} s "
                    f"(guard.dt_floor = {self.s['dt_floor']:g} h/c0) at step {step}, "
                    f"t = {t:.6g} s")
        return None

    def check(self, step, t):
        st, p = self.st, self.p
        band = self.s["rho_band"] * p.rho0
        self.p_max_step = scans.scan(
            st.f, st.w, st.ik, p.rho0 - band, p.rho0 + band,
            self.s["max_move"] * 2.0 * p.h, *self.box, self.counts, self.worst, self.badness,
            self.pmax)
        self.p_max = max(self.p_max, self.p_max_step)
        for crit, name in NAMES.items():
            n, i = scans.first_worst(self.counts, self.worst, self.badness, crit)
            if n:
                return (f"{name}: {n} fluid particles at step {step}, t = {t:.6g} s; "
                        f"{self._where(i)}")
        if st.body is not None and hasattr(self.scene, "wedge_frame"):
            xk, yk, th = self.scene.wedge_frame(st.body)
            n = scans.inside_wedge(st.f, st.ik, xk, yk, th, math.tan(self.scene.beta),
                                   self.scene.height, 0.5 * self.dx, self.flags)
            if n:
                i = int(np.argmax(self.flags))
                return (f"fluid inside the wedge: {n} fluid particles at step {step}, "
                        f"t = {t:.6g} s; {self._where(i)}")
        return None

    def check_energy(self, totals, step, t):
        """Total energy against its start (where nothing drives the flow)."""
        if not self.checks_energy:
            return None
        ke = totals["kinetic_energy"]
        e = ke + totals["potential_energy"] + totals["internal_energy"]
        body = self.st.body
        if body is not None:
            x, y, th, u, v, om = body.state
            body_ke = 0.5 * body.mass * (u * u + v * v)
            ke += body_ke
            e += body_ke + 0.5 * body.inertia * om * om + body.mass * self.g * y
        if self.e0 is None:
            self.e0 = e
            self.pe_scale = abs(e - ke)
        self.ke_max = max(self.ke_max, ke)
        scale = max(self.ke_max, 1e-3 * self.pe_scale, 1e-12)
        if e - self.e0 > self.s["energy_growth"] * scale:
            return (f"energy growing without a source: total energy {e:.6g} J/m against "
                    f"{self.e0:.6g} J/m at the start (guard.energy_growth = "
                    f"{self.s['energy_growth']:g} of the largest kinetic energy) at step "
                    f"{step}, t = {t:.6g} s")
        return None
