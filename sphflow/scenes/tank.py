"""Open tanks of water: the shared geometry of the hydrostatic and dam-break scenes."""

import math

from ..core.fields import FLUID
from .base import Block, assemble, spacing_for_count, tank_blocks


class TankScene:
    """Water blocks in an open-topped tank of walls several layers thick.

    Subclasses set the tank (``width``, ``wall_height``) and the water (``water_blocks``), in
    metres; layouts are rounded to whole particle spacings.
    """

    name = "tank"
    width = 1.0
    wall_height = 1.0
    g = 9.81

    # -- layout --------------------------------------------------------------------------
    def cells(self, length, dx):
        return max(1, int(round(length / dx)))

    def water_blocks(self, dx):
        raise NotImplementedError

    def blocks(self, dx, layers):
        fluid = self.water_blocks(dx)
        walls = tank_blocks(self.cells(self.width, dx), self.cells(self.wall_height, dx), layers)
        return fluid + walls

    def count(self, dx, layers):
        return sum(b.count for b in self.blocks(dx, layers))

    def spacing(self, target, layers):
        """Particle spacing giving ``target`` particles in all (fluid, walls and whatever the
        subclass's ``count`` adds) within 2%."""
        dx1 = min(self.width, self.wall_height) / 40.0
        area = self.count(dx1, layers) * dx1 * dx1
        return spacing_for_count(lambda d: self.count(d, layers), target, area)

    def surface(self, dx):
        """Free-surface height of the water at rest (for the hydrostatic initial density)."""
        return max(b.y0 + b.ny for b in self.water_blocks(dx)) * dx

    def box(self, dx, layers):
        """Box of the cell grid: the tank, with head room for splashes above the walls."""
        pad = layers * dx
        top = self.cells(self.wall_height, dx) * dx
        return (-pad, -pad, self.cells(self.width, dx) * dx + pad, top + 0.5 * top)

    def particles(self, dx, layers, rho0, b, gravity):
        g = self.g if gravity else 0.0
        return assemble(self.blocks(dx, layers), dx, rho0, b, g, self.surface(dx),
                        self.box(dx, layers), self.info(dx))

    def info(self, dx):
        return {"tank_width": self.cells(self.width, dx) * dx}


def water(x_cells, y_cells, nx, ny):
    return Block(x_cells, y_cells, nx, ny, FLUID)


def free_fall_speed(height, g):
    return math.sqrt(2.0 * g * height)
