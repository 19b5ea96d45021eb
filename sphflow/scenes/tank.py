"""Open tanks of water: the shared geometry of the hydrostatic, dam-break and wedge scenes."""

import math

from ..core.fields import FLUID
from .base import Lattice, Scene, assemble, spacing_for_count, tank_walls


class TankScene(Scene):
    """Water lattices in an open-topped tank of walls several layers thick.

    Subclasses set the tank (``width``, ``wall_height``) and the water (``water``), in metres;
    layouts are rounded to whole particle spacings.
    """

    width = 1.0
    wall_height = 1.0

    # -- layout --------------------------------------------------------------------------
    def spacings(self, length, dx):
        """A length in whole particle spacings (at least one)."""
        return max(1, int(round(length / dx)))

    def water(self, dx):
        """The water at rest, as lattices (in particle spacings)."""
        raise NotImplementedError

    def lattices(self, dx, layers):
        walls = tank_walls(self.spacings(self.width, dx), self.spacings(self.wall_height, dx),
                           layers)
        return self.water(dx) + walls

    def count(self, dx, layers):
        return sum(lat.count for lat in self.lattices(dx, layers))

    def spacing(self, target, layers):
        """Particle spacing giving ``target`` particles in all (fluid, walls and whatever the
        subclass's ``count`` adds) within 2%."""
        dx1 = min(self.width, self.wall_height) / 40.0
        area = self.count(dx1, layers) * dx1 * dx1
        return spacing_for_count(lambda d: self.count(d, layers), target, area)

    def surface(self, dx):
        """Free-surface height of the water at rest (for the hydrostatic initial density)."""
        return max(lat.y0 + lat.ny for lat in self.water(dx)) * dx

    def box(self, dx, layers):
        """Box of the cell grid: the tank, with head room for splashes above the walls."""
        pad = layers * dx
        top = self.spacings(self.wall_height, dx) * dx
        return (-pad, -pad, self.spacings(self.width, dx) * dx + pad, top + 0.5 * top)

    def tank(self, dx, layers, rho0, b):
        """The particles of the tank and its water."""
        return assemble(self.lattices(dx, layers), dx, rho0, b, self.g, self.surface(dx),
                        self.box(dx, layers), (0.0, self.spacings(self.width, dx) * dx, 0.0),
                        self.info(dx))

    def build(self, dx, layers, rho0, b):
        return self.tank(dx, layers, rho0, b), None

    def make_gauges(self, dx):
        from ..gauges import Gauges, wall_locator

        if not self.gauge_specs:
            return None
        locate = wall_locator(self.gauge_specs, self.width, self.spacings(self.width, dx) * dx,
                              self.wall_height)
        return Gauges(self.gauge_specs, locate, dx)

    def info(self, dx):
        return {"tank_width": self.spacings(self.width, dx) * dx}


def water(x0, y0, nx, ny):
    """A lattice of fluid, corner and size in particle spacings."""
    return Lattice(x0, y0, nx, ny, FLUID)


def free_fall_speed(height, g):
    return math.sqrt(2.0 * g * height)
