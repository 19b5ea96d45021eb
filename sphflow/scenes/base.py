"""What every scene provides (``Scene``), and the particle geometry helpers scenes share.

A scene is plain Python and numpy: it lays out particles (and a rigid body, if it has one) for a
given spacing ``dx``, names the reference speed that sets the sound speed, contributes its
observables and stability checks to the run, and scores the finished run against its reference.
It reads the running simulation only through ``state.State`` and never sees Numba code or a file.
"""

import abc
import math
from dataclasses import dataclass, field

import numpy as np

from ..core.fields import FLUID, WALL
from ..core.kernels import SUPPORT
from ..theory import GRAVITY

TOLERANCE = 0.02  # particle count within 2% of the requested size


@dataclass
class Lattice:
    """A rectangle of nx x ny particles, one at the centre of each square of side dx, lower-left
    corner (x0, y0)."""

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
    """Initial particle arrays, the box the cell grid must cover, and ``container``: the
    inner faces (x_min, x_max, y_min) of the walls that hold the fluid (the stability guard
    calls fluid beyond them, by more than the wall thickness, an escape)."""

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    kind: np.ndarray
    box: tuple
    dx: float
    container: tuple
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


def tank_walls(width, height, layers):
    """Wall lattices of an open-topped tank whose inside is [0, width dx] x [0, height dx]
    (all in particle spacings)."""
    return [
        # bottom, including the corners
        Lattice(-layers, -layers, width + 2 * layers, layers, WALL),
        Lattice(-layers, 0, layers, height, WALL),  # left
        Lattice(width, 0, layers, height, WALL),  # right
    ]


def hydrostatic_density(y, surface, rho0, b, g):
    """Density that puts water of free-surface height ``surface`` in hydrostatic equilibrium
    under the Tait law (inverse EOS of p = rho0 g (surface - y))."""
    p = rho0 * g * np.maximum(surface - y, 0.0)
    return rho0 * (p / b + 1.0) ** (1.0 / 7.0)


def assemble(lattices, dx, rho0, b, g, surface, box, container, info):
    """Expand lattices (their corners in particle spacings) into particles: fluid in hydrostatic
    equilibrium below ``surface`` (uniform rho0 when g = 0), walls at rho0; every particle of
    volume dx^2."""
    xs, ys, ks = [], [], []
    for lat in lattices:
        lx, ly = Lattice(lat.x0 * dx, lat.y0 * dx, lat.nx, lat.ny, lat.kind).positions(dx)
        xs.append(lx)
        ys.append(ly)
        ks.append(np.full(lx.size, lat.kind, dtype=np.int8))
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    kind = np.concatenate(ks)
    rho = np.full(x.size, rho0)
    fluid = kind == FLUID
    rho[fluid] = hydrostatic_density(y[fluid], surface, rho0, b, g)
    m = rho * dx * dx
    zeros = np.zeros(x.size)
    return Particles(x, y, zeros.copy(), zeros.copy(), rho, m, kind, box, dx, container, info)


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


class Scene(abc.ABC):
    """The contract of a scene. A subclass is configured by one ``conf/scene/*.yaml`` (its
    ``_target_``) whose keys are the constructor's keyword arguments, ``gravity`` among them,
    and it sets ``default_t_end`` and ``default_output_dt`` (s).

    Layout: ``v_ref`` (the reference speed of the sound speed), ``spacing`` (dx for a particle
    count) and ``build`` (particles and the rigid body, or None). What it adds to a run:
    ``observers`` (series variables), ``checks`` (stability criteria) and ``driven`` (True when
    something does work on the fluid, which turns the energy check off). What it makes of a
    finished run: ``score``. Each defaults to nothing, so a scene pays for no feature it does
    not use."""

    name = "scene"
    driven = False
    default_t_end: float
    default_output_dt: float

    def __init__(self, gravity):
        self.gravity = bool(gravity)
        self.g = GRAVITY if self.gravity else 0.0  # the g of the physics (0: no gravity)

    @abc.abstractmethod
    def v_ref(self):
        """Reference speed (m/s): the sound speed is ``solver.c0_factor`` times it."""

    @abc.abstractmethod
    def spacing(self, target, layers):
        """Particle spacing dx that gives ``target`` particles in all, within 2%, with walls of
        ``layers`` layers; raises ValueError if no spacing does."""

    @abc.abstractmethod
    def build(self, dx, layers, rho0, b):
        """(``Particles``, rigid body or None) at spacing dx, for reference density rho0 and
        Tait stiffness B (the initial hydrostatic density)."""

    def observers(self):
        """Observers of this scene's series variables (``state.Observer``)."""
        return []

    def checks(self):
        """This scene's stability checks (``state.Check``), beside the guard's own."""
        return []

    def score(self, series, state):
        """Errors against the scene's reference from the series (dict of arrays) and the final
        ``State``: a dict of ``error_*`` (and other) attributes."""
        return {}
