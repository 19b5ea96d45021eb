"""Water at rest in a tank: after settling, pressure must follow p = rho0 g (H - y)."""

import numpy as np

from ..core.fields import FLUID
from ..core.integrate import mean_in_box
from ..state import Observe
from ..theory import GRAVITY
from .tank import TankScene, free_fall_speed, water


class Hydrostatic(TankScene):
    """A tank ``width`` wide holding water ``depth`` deep, walls ``1.2 depth`` high."""

    name = "hydrostatic"

    def __init__(self, *, width, depth, t_end, output_dt, gravity, gauges):
        super().__init__(gravity, gauges)
        self.width = float(width)
        self.depth = float(depth)
        self.wall_height = 1.2 * self.depth
        self.default_t_end = float(t_end)
        self.default_output_dt = float(output_dt)

    def water(self, dx):
        return [water(0, 0, self.spacings(self.width, dx), self.spacings(self.depth, dx))]

    def v_ref(self):
        """Reference speed for c0: the free-fall speed over the water depth."""
        return free_fall_speed(self.depth, GRAVITY)

    def info(self, dx):
        return {**super().info(dx), "water_depth": self.spacings(self.depth, dx) * dx}

    def observers(self):
        return [Observe({
            "p_bottom": ("Pa", "mean pressure of the fluid row next to the bottom, central half"),
            "p_bottom_theory": ("Pa", "hydrostatic pressure rho0 g (H - y) at that row"),
        }, self._bottom_pressure)]

    def _bottom_pressure(self, state):
        w, dx = self.width, state.dx
        p = mean_in_box(state.x, state.y, state.p, state.kind, 0.25 * w, 0.75 * w, 0.0, dx)
        theory = state.constants.rho0 * state.gravity * (self.surface(dx) - 0.5 * dx)
        return {"p_bottom": p, "p_bottom_theory": theory}

    def score(self, series, state, surface=None):
        """RMS pressure error in the lower half of the water, as a fraction of rho0 g H."""
        g, rho0 = state.gravity, state.constants.rho0
        if g == 0.0:
            return {}
        surface = self.surface(state.dx)
        snap = state.snapshot()
        fluid = state.kinds() == FLUID
        y = snap["y"][fluid]
        p = snap["p"][fluid]
        lower = y < 0.5 * surface
        theory = rho0 * g * (surface - y[lower])
        err = (p[lower] - theory) / (rho0 * g * surface)
        return {"error_pressure_rms": float(np.sqrt(np.mean(err * err))),
                "error_pressure_max": float(np.max(np.abs(err)))}
