"""Water at rest in a tank: after settling, pressure must follow p = rho0 g (H - y)."""

import numpy as np

from ..core.fields import P
from ..core.integrate import mean_in_box
from .tank import TankScene, free_fall_speed, water


class Hydrostatic(TankScene):
    """A tank ``width`` wide holding water ``depth`` deep, walls ``1.2 depth`` high."""

    name = "hydrostatic"
    series_meta = {
        "p_bottom": ("Pa", "mean pressure of the fluid row next to the bottom, central half"),
        "p_bottom_theory": ("Pa", "hydrostatic pressure rho0 g (H - y) at that row"),
    }

    def __init__(self, width=1.0, depth=0.5, t_end=1.0, output_dt=0.1, gravity=True):
        self.width = float(width)
        self.depth = float(depth)
        self.wall_height = 1.2 * self.depth
        self.default_t_end = float(t_end)
        self.default_output_dt = float(output_dt)

    def water_blocks(self, dx):
        return [water(0, 0, self.cells(self.width, dx), self.cells(self.depth, dx))]

    def v_ref(self):
        """Reference speed for c0: the free-fall speed over the water depth."""
        return free_fall_speed(self.depth, self.g)

    def info(self, dx):
        return {**super().info(dx), "water_depth": self.cells(self.depth, dx) * dx}

    def observe(self, stepper, totals, dx, rho0, g):
        w = self.width
        surface = self.surface(dx)
        p = mean_in_box(stepper.f, stepper.w[P], stepper.ik, 0.25 * w, 0.75 * w, 0.0, dx)
        return {"p_bottom": p, "p_bottom_theory": rho0 * g * (surface - 0.5 * dx)}

    def score(self, series, snap, kind, dx, rho0, g):
        """RMS pressure error in the lower half of the water, as a fraction of rho0 g H."""
        if g == 0.0:
            return {}
        surface = self.surface(dx)
        fluid = kind == 0
        y = snap["y"][fluid]
        p = snap["p"][fluid]
        lower = y < 0.5 * surface
        theory = rho0 * g * (surface - y[lower])
        err = (p[lower] - theory) / (rho0 * g * surface)
        return {"error_pressure_rms": float(np.sqrt(np.mean(err * err))),
                "error_pressure_max": float(np.max(np.abs(err)))}
