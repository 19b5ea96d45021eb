"""What every scene provides, and the particle geometry helpers scenes share.

A scene is plain Python and numpy: it lays out particles for a given spacing ``dx``, names the
reference speed that sets the sound speed, samples its observables from the stepper, and scores
the finished run against its reference. It never sees Numba code or a file.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.fields import FLUID, WALL
from ..core.kernels import SUPPORT

TOLERANCE = 0.02  # particle count within 2% of the requested size


@dataclass
class Block:
    """A rectangular lattice of nx x ny particles at cell centres, lower-left corner (x0, y0)."""

    x0: float
    y0: float
    nx: int
    ny: int
    kind: int

    @property
    def count(self):
        return max(self.nx, 0) * max(self.ny, 0)

    def positions(self, dx):
        if self.count == 0:
            return np.empty(0), np.empty(0)
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="xy")
        return (self.x0 + (ix.ravel() + 0.5) * dx, self.y0 + (iy.ravel() + 0.5) * dx)


@dataclass
class Particles:
    """Initial particle arrays and the box the cell grid must cover."""

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    kind: np.ndarray
    box: tuple
    dx: float
    info: dict = field(default_factory=dict)

    @property
    def n(self):
        return self.x.size

    @property
    def n_fluid(self):
        return int(np.count_nonzero(self.kind == FLUID))


def wall_layers(h_dx):
    """Number of wall layers that give a fluid particle at the wall a full kernel support."""
    return int(math.ceil(SUPPORT * h_dx - 1e-9))


def tank_blocks(width_cells, height_cells, layers):
    """Wall blocks of an open-topped tank whose inside is [0, nx dx] x [0, ny dx] (in cells)."""
    return [
        # bottom, including the corners
        Block(-layers, -layers, width_cells + 2 * layers, layers, WALL),
        Block(-layers, 0, layers, height_cells, WALL),  # left
        Block(width_cells, 0, layers, height_cells, WALL),  # right
    ]


def hydrostatic_density(y, surface, rho0, b, g):
    """Density that puts water of free-surface height ``surface`` in hydrostatic equilibrium
    under the Tait law (inverse EOS of p = rho0 g (surface - y))."""
    p = rho0 * g * np.maximum(surface - y, 0.0)
    return rho0 * (p / b + 1.0) ** (1.0 / 7.0)


def assemble(blocks, dx, rho0, b, g, surface, box, info):
    """Expand cell-unit blocks into particles: fluid in hydrostatic equilibrium below ``surface``
    (uniform rho0 when g = 0), walls at rho0; every particle of volume dx^2."""
    xs, ys, ks = [], [], []
    for blk in blocks:
        bx, by = Block(blk.x0 * dx, blk.y0 * dx, blk.nx, blk.ny, blk.kind).positions(dx)
        xs.append(bx)
        ys.append(by)
        ks.append(np.full(bx.size, blk.kind, dtype=np.int8))
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    kind = np.concatenate(ks)
    rho = np.full(x.size, rho0)
    fluid = kind == FLUID
    rho[fluid] = hydrostatic_density(y[fluid], surface, rho0, b, g)
    m = rho * dx * dx
    zeros = np.zeros(x.size)
    return Particles(x, y, zeros.copy(), zeros.copy(), rho, m, kind, box, dx, info)


def spacing_for_count(count, target, area):
    """The particle spacing dx whose layout ``count(dx)`` is nearest ``target`` particles.

    Scans a fine geometric range around sqrt(area / target); raises ValueError if no spacing
    comes within 2% (tiny targets on lattices can jump by more than that)."""
    guess = math.sqrt(area / target)
    best = None
    for dx in guess * np.geomspace(0.5, 1.5, 3001):
        n = count(dx)
        err = abs(n - target)
        if best is None or err < best[1]:
            best = (dx, err, n)
    dx, err, n = best
    if err > TOLERANCE * target:
        raise ValueError(f"no particle spacing gives {target} particles within 2% (nearest: {n})")
    return float(dx)
