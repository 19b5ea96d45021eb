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

    n: int = field(init=False)
    n_fluid: int = field(init=False)

    def __post_init__(self):
        self.n = self.x.size
        self.n_fluid = int(np.count_nonzero(self.kind == FLUID))

    def release_arrays(self):
        """Drop the arrays, keeping the counts, box, container and info: once a stepper holds
        its own copy, a run needs no second one (49 bytes a particle)."""
        self.x = self.y = self.u = self.v = self.rho = self.m = self.kind = None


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


def wall_behind(surface, dx, layers, closed=False):
    """Particles of a solid wall ``layers`` layers thick behind a surface: the polyline
    ``surface`` (vertices, shape (n, 2)) with the wall on its left as it is walked, closed
    into a polygon with ``closed``. Returns (x, y, share): positions and each particle's share
    of its layer's length (its volume is dx * share).

    Layer k is the surface moved (k + 1/2) dx into the wall, every corner mitred (the moved
    edges meet), and every layer has a particle on every corner, so the wall has no gap at a
    corner whatever its angle (a wedge's keel: the two sides' layers meet on the centreline).
    Along an edge the spacing is its length over a whole number near its length / dx; an open
    end gets its last particle half a spacing in, so that the particles' shares tile the
    layer. Particles closer than half a spacing (on the two arms of a corner sharper than about
    30 degrees, near its tip) are merged into one at their centroid carrying their shares, so
    that a symmetric surface keeps a symmetric wall and no volume is lost. Raises ValueError
    when an inner layer turns inside out (the body is thinner than the wall)."""
    xs, ys, shares = [], [], []
    for corner, moved, a0, n, step in _wall_edges(surface, dx, layers, closed):
        t = (a0 + np.arange(n)) * step / np.hypot(*moved)
        xs.append(corner[0] + t * moved[0])
        ys.append(corner[1] + t * moved[1])
        shares.append(np.full(n, step))
    return _merge_close(np.concatenate(xs), np.concatenate(ys), np.concatenate(shares),
                        0.5 * dx)


def wall_count(surface, dx, layers, closed=False):
    """The number of particles ``wall_behind`` places, counted without placing them where no
    corner is sharper than 60 degrees on the wall's side (two arms at 60 degrees or more keep
    their particles a spacing apart, so none are merged). The outline's geometry is worked out
    once per outline (a scene's spacing search counts thousands of spacings)."""
    pts, edges, geometry, sharp = _counted_outline(surface, closed)
    if sharp:
        return wall_behind(surface, dx, layers, closed)[0].size
    (_, _, spans), a0, tail = _layer_spans(pts, edges, dx, layers, closed, geometry)
    return int(np.maximum(1, np.round(spans / dx - a0 - tail)).sum())


_OUTLINES = {}  # (outline bytes, closed) -> what wall_count needs of it that dx does not change


def _counted_outline(surface, closed):
    pts, edges = _outline(surface, closed)
    key = (pts.shape, pts.tobytes(), closed)
    if key not in _OUTLINES:
        nxt = np.roll(edges, -1, axis=0) if closed else edges[1:]
        cur = edges if closed else edges[:-1]
        cos_turn = np.sum(cur * nxt, axis=1) / (np.hypot(*cur.T) * np.hypot(*nxt.T))
        towards_wall = cur[:, 0] * nxt[:, 1] - cur[:, 1] * nxt[:, 0] > 0.0
        sharp = bool(np.any(towards_wall & (cos_turn < -0.5)))  # an inner angle under 60 deg
        if len(_OUTLINES) > 64:
            _OUTLINES.clear()
        _OUTLINES[key] = (pts, edges, _outline_geometry(edges, closed), sharp)
    return _OUTLINES[key]


def _outline(surface, closed):
    pts = np.asarray(surface, dtype=float)
    return pts, (np.roll(pts, -1, axis=0) - pts) if closed else np.diff(pts, axis=0)


def _outline_geometry(edges, closed):
    """What the layers of an outline share whatever dx is: each corner's mitre (the corner's
    move per unit depth), and the offsets of the edges' first particles and of their ends, in
    spacings."""
    tangent = edges / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])  # the wall side
    if closed:
        before, after = np.roll(normal, 1, axis=0), normal
    else:
        before = np.vstack([normal[:1], normal])  # an open end: its edge's normal alone
        after = np.vstack([normal, normal[-1:]])
    mitre = (before + after) / (1.0 + np.sum(before * after, axis=1))[:, None]
    a0 = np.zeros(edges.shape[0])
    tail = np.zeros(edges.shape[0])
    if not closed:
        a0[0] = 0.5  # an open start: the first particle half a spacing in
        tail[-1] = -0.5  # an open end: the same
    return mitre, a0, tail


def _layer_spans(pts, edges, dx, layers, closed, geometry=None):
    """The corners and edge vectors of every layer, the edges' lengths (layers x edges) and
    the offsets of their first particles and of their ends, in spacings (``geometry``: the
    outline's ``_outline_geometry``, when it is at hand)."""
    mitre, a0, tail = geometry if geometry is not None else _outline_geometry(edges, closed)
    depth = (np.arange(layers) + 0.5) * dx
    corners = pts[None] + depth[:, None, None] * mitre[None]
    ends = np.roll(corners, -1, axis=1) if closed else corners[:, 1:]
    moved = ends - corners[:, :edges.shape[0]]
    if np.any(np.sum(moved * edges[None], axis=2) <= 0.0):
        raise ValueError(f"a wall layer turns inside out: the body is thinner than {layers} "
                         f"layers of {dx:.3g} m")
    return (corners, moved, np.hypot(moved[..., 0], moved[..., 1])), a0, tail


def _wall_edges(surface, dx, layers, closed):
    """(start corner, edge vector, offset of the first particle in spacings, particle count,
    spacing) of every edge of every layer of ``wall_behind``."""
    pts, edges = _outline(surface, closed)
    (corners, moved, spans), a0, tail = _layer_spans(pts, edges, dx, layers, closed)
    counts = np.maximum(1, np.round(spans / dx - a0 - tail)).astype(int)
    steps = spans / (a0 + counts + tail)
    return [(corners[k, e], moved[k, e], a0[e], counts[k, e], steps[k, e])
            for k in range(layers) for e in range(edges.shape[0])]


def _merge_close(x, y, share, gap):
    """Replace every group of points linked by distances under ``gap`` by one point at its
    share-weighted centroid carrying the group's share, until no two points are that close."""
    while True:
        i, j = _close_pairs(x, y, gap)
        if i.size == 0:
            return x, y, share
        group = np.arange(x.size)  # union-find over the close pairs

        def root(a):
            while group[a] != a:
                group[a] = group[group[a]]
                a = group[a]
            return a

        for a, b in zip(i, j):
            ra, rb = root(a), root(b)
            if ra != rb:
                group[max(ra, rb)] = min(ra, rb)
        labels = np.array([root(a) for a in range(x.size)])
        kept, inverse = np.unique(labels, return_inverse=True)
        total = np.bincount(inverse, weights=share)
        x = np.bincount(inverse, weights=share * x) / total
        y = np.bincount(inverse, weights=share * y) / total
        share = total


def _close_pairs(x, y, gap):
    """Index pairs (i < j) of points closer than ``gap`` (cells of size ``gap`` sorted by key
    find the candidates, a few vectorised passes)."""
    n = x.size
    if n < 2:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    cx = np.floor(x / gap).astype(np.int64)
    cy = np.floor(y / gap).astype(np.int64)
    cx -= cx.min() - 1
    cy -= cy.min() - 1
    width = int(cy.max()) + 2
    key = cx * width + cy
    order = np.argsort(key, kind="stable")
    sorted_keys = key[order]
    index = np.arange(n)
    found_i, found_j = [], []
    for ox in (-1, 0, 1):
        for oy in (-1, 0, 1):
            cell = key + ox * width + oy
            lo = np.searchsorted(sorted_keys, cell, "left")
            hi = np.searchsorted(sorted_keys, cell, "right")
            for r in range(int((hi - lo).max())):
                j = order[np.minimum(lo + r, n - 1)]
                near = (lo + r < hi) & (j > index) & ((x - x[j]) ** 2 + (y - y[j]) ** 2
                                                      < gap * gap)
                found_i.append(index[near])
                found_j.append(j[near])
    return np.concatenate(found_i), np.concatenate(found_j)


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
    not use. ``wall_viscosity`` is the scene's choice of ``solver.wall_viscosity`` when that
    key is null: ``full`` (the artificial viscosity acts on all of the relative velocity of a
    fluid-wall pair) or ``normal`` (on its part across the tank's walls only: free slip)."""

    name = "scene"
    driven = False
    wall_viscosity = "full"
    default_t_end: float
    default_output_dt: float

    def __init__(self, gravity, gauges=()):
        from ..gauges import parse_gauges

        self.gravity = bool(gravity)
        self.g = GRAVITY if self.gravity else 0.0  # the g of the physics (0: no gravity)
        self.gauge_specs = parse_gauges(gauges)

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

    def make_gauges(self, dx):
        """The ``gauges.Gauges`` of ``scene.gauges`` at spacing dx, or None without any;
        ConfigError for a gauge that is not on a wall or the body."""
        return None

    def surface_stations(self, dx):
        """A body scene's stations for ``surface.nc`` (``recorders.SurfaceRecorder``), or None."""
        return None

    def score(self, series, state, surface=None):
        """Errors against the scene's reference from the series (dict of arrays), the final
        ``State`` and, for a scene with a body, the surface records (``surface.nc`` as arrays):
        a dict of ``error_*`` (and other) attributes."""
        return {}
