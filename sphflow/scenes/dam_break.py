"""Collapse of a water column at the left wall of a tank.

``dam_break``: a column of width L and height 2L in a tank 4L long; references (the surge front
Z = x_front / L against T = t sqrt(2 g / L)): Koshizuka & Oka (1996), L = 0.146 m, and Martin &
Moyce (1952), a = 1.125 in, as digitised in ``shared/reference/dambreak_*.csv`` (copies in
``sphflow/data``).

``dam_break_buchner`` (``DamBreakBuchner``): Buchner's (2002) column H = 0.6 m high and 2H wide
in a tank 5.366 H long, the pressure on the downstream wall at probe P1 against
``shared/reference/dambreak_buchner2002_P1_pressure.csv``, in p / (rho g H) against
T = t sqrt(g / H).
"""

import math

import numpy as np

from ..reference import load_reference
from ..state import Observe
from ..theory import GRAVITY
from .tank import TankScene, free_fall_speed, water


class DamBreak(TankScene):
    name = "dam_break"

    def __init__(self, *, column_width, column_height, tank_length, wall_height, t_end_nondim,
                 output_dt_nondim, gravity, gauges):
        super().__init__(gravity, gauges)
        self.column = float(column_width)
        self.height = float(column_height)
        self.width = float(tank_length)
        self.wall_height = float(wall_height)
        self.t_scale = self.time_scale()
        self.default_t_end = t_end_nondim * self.t_scale
        self.default_output_dt = output_dt_nondim * self.t_scale

    def time_scale(self):
        """The unit of the non-dimensional time T (s): sqrt(L / 2g), T = t sqrt(2 g / L)."""
        return math.sqrt(self.column / (2.0 * GRAVITY))

    def water(self, dx):
        return [water(0, 0, self.spacings(self.column, dx), self.spacings(self.height, dx))]

    def column_width(self, dx):
        return self.spacings(self.column, dx) * dx

    def v_ref(self):
        """Reference speed for c0: free fall over the column's height."""
        return free_fall_speed(self.height, GRAVITY)

    def info(self, dx):
        return {**super().info(dx), "column_width": self.column_width(dx),
                "column_height": self.surface(dx)}

    def observers(self):
        return [Observe({"front_x": ("m", "surge-front position: foremost fluid particle's "
                                          "edge from the left wall")}, self._front)]

    @staticmethod
    def _front(state):
        return {"front_x": state.totals["x_max"] + 0.5 * state.dx}

    def front(self, series, dx):
        """Non-dimensional (T, Z) of the surge front from a run's series."""
        lc = self.column_width(dx)
        t = np.asarray(series["t"])
        return t * math.sqrt(2.0 * GRAVITY / lc), np.asarray(series["front_x"]) / lc

    def score(self, series, state, surface=None, t_max_nondim=2.5):
        """Relative RMS and max front error against each reference, up to T = 2.5."""
        return self.front_errors(series, state.dx, t_max_nondim)

    def front_errors(self, series, dx, t_max_nondim=2.5):
        """``score`` from the series and the spacing alone."""
        return front_errors(*self.front(series, dx), t_max_nondim)


def front_errors(T, Z, t_max_nondim=2.5):
    """Relative RMS and max error of a surge-front history Z(T) (Z = x_front / L,
    T = t sqrt(2 g / L)) against Koshizuka & Oka (``error_front_rms``, ``error_front_max``) and
    Martin & Moyce (suffixed ``_mm``), at the data's times up to ``t_max_nondim`` (and the
    history's end). Any code's history can be scored so (``analysis/peer_compare.py`` scores
    PySPH's with it)."""
    tt, zz = np.asarray(T, dtype=float), np.asarray(Z, dtype=float)
    out = {}
    for tag, ref in (("ko", "dambreak_koshizuka_oka_1996_front"),
                     ("mm", "dambreak_martin_moyce_1952_a1p125in_front")):
        data = load_reference(ref)
        sel = (data["T"] <= min(t_max_nondim, tt[-1]) + 1e-12)
        if not sel.any():
            continue
        z_sph = np.interp(data["T"][sel], tt, zz)
        rel = z_sph / data["Z"][sel] - 1.0
        suffix = "" if tag == "ko" else "_mm"
        out["error_front_rms" + suffix] = float(np.sqrt(np.mean(rel * rel)))
        out["error_front_max" + suffix] = float(np.max(np.abs(rel)))
    return out


BUCHNER = "dambreak_buchner2002_P1_pressure"


class DamBreakBuchner(DamBreak):
    """Buchner's (2002) dam break: the pressure at gauge P1 on the downstream wall."""

    name = "dam_break_buchner"
    # free-slip walls: the artificial viscosity's friction on the floor delays the front by
    # 8% at 10,000 particles (analysis/RESULTS.md, "The walls' viscosity")
    wall_viscosity = "normal"

    def time_scale(self):
        """The unit of T (s): sqrt(H / g), T = t sqrt(g / H)."""
        return math.sqrt(self.height / GRAVITY)

    def observers(self):
        return []  # the front runs into the wall at once: the gauges are the observables

    def score(self, series, state, surface=None):
        """For every gauge, p / (rho0 g H) against Buchner's P1 over T = 2 to 7: the RMS error
        (``error_gauge_rms``, suffixed ``_<name>`` for each gauge but P1, as fractions of
        rho0 g H), the arrival time (p first above 0.1 rho0 g H), the first peak (T < 3.3),
        the plateau (mean over T = 3.3 to 5) and the second peak (T > 5), with their errors
        relative to the data's."""
        if "gauge_p" not in series or state.gravity == 0.0:
            return {}
        ref = load_reference(BUCHNER)
        scale = state.constants.rho0 * state.gravity * self.height
        T = np.asarray(series["t"]) / self.t_scale
        out = {}
        for k, gauge in enumerate(self.gauge_specs):
            if T[-1] < 7.0 - 1e-6:  # the data run to T = 7
                break
            p = np.asarray(series["gauge_p"])[:, k] / scale
            suffix = "" if gauge.name == "P1" else f"_{gauge.name}"
            got, want = _features(T, p), _features(ref["time"], ref["P1"])
            window = (ref["time"] >= 2.0) & (ref["time"] <= 7.0)
            d = np.interp(ref["time"][window], T, p) - ref["P1"][window]
            out[f"error_gauge_rms{suffix}"] = float(np.sqrt(np.mean(d * d)))
            for name in got:
                out[f"gauge_{name}{suffix}"] = got[name]
                out[f"error_gauge_{name}{suffix}"] = abs(got[name] / want[name] - 1.0)
        return out


def gauge_arrival(T, p):
    """The arrival time of a P1 history (p / rho g H against T): the first T >= 2 where p is
    above 0.1; NaN if it never is."""
    T, p = np.asarray(T), np.asarray(p)
    wet = np.flatnonzero((T >= 2.0) & (p > 0.1))
    return float(T[wet[0]]) if wet.size else float("nan")


def _features(T, p):
    """Arrival time, first peak, plateau and second peak of a P1 history (p / rho g H)."""
    T, p = np.asarray(T), np.asarray(p)
    first = (T >= 2.0) & (T < 3.3)
    plateau = (T >= 3.3) & (T <= 5.0)
    second = (T > 5.0) & (T <= 7.0)
    return {"arrival": gauge_arrival(T, p),
            "first_peak": float(p[first].max()), "plateau": float(p[plateau].mean()),
            "second_peak": float(p[second].max())}
