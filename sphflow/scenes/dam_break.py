"""Collapse of a water column of width L and height 2L in a tank 4L wide.

References (non-dimensional surge front Z = x_front / L against T = t sqrt(2 g / L)):
Koshizuka & Oka (1996), L = 0.146 m, and Martin & Moyce (1952), a = 1.125 in, as digitised in
``shared/reference/dambreak_*.csv`` (copies in ``sphflow/data``).
"""

import math

import numpy as np

from ..reference import load_reference
from ..state import Observe
from ..theory import GRAVITY
from .tank import TankScene, free_fall_speed, water


class DamBreak(TankScene):
    name = "dam_break"

    def __init__(self, *, column_width, t_end_nondim, output_dt_nondim, gravity, gauges):
        super().__init__(gravity, gauges)
        self.column = float(column_width)
        self.width = 4.0 * self.column
        self.wall_height = 2.2 * self.column
        self.t_scale = math.sqrt(self.column / (2.0 * GRAVITY))
        self.default_t_end = t_end_nondim * self.t_scale
        self.default_output_dt = output_dt_nondim * self.t_scale

    def water(self, dx):
        return [water(0, 0, self.spacings(self.column, dx),
                      self.spacings(2.0 * self.column, dx))]

    def column_width(self, dx):
        return self.spacings(self.column, dx) * dx

    def v_ref(self):
        """Reference speed for c0: free fall over the column height 2L."""
        return free_fall_speed(2.0 * self.column, GRAVITY)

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
        tt, zz = self.front(series, dx)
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
