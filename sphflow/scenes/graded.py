"""A graded layout of a tank's water (issue 32): particles of the tank's spacing dx, and a
region at the free surface whose particles are ``ratio**levels`` times finer, joined to the
coarse water by rows whose spacing grows geometrically from one level's to the next.

The region is a box (x0, x1) x (y0, surface), widened to the coarse lattice: the finest
particles fill it on their lattice. Around its two sides and its bottom (its top is the free
surface) lie ``rows`` rings per level, each ring one row of particles, its thickness t the next
of a geometric series from the finer spacing to the coarser one (both excluded, but for a ring
at the coarser spacing where the next level's rings follow), its particles spaced t along it.
The rings' total is rounded to the nearest whole number of coarse spacings and every ring
stretched (or squeezed) by one factor to fill it exactly (by at most half a coarse spacing
over the rings' total: 9% for one level of eight rows, 6% for two), so that the last ring ends
on the coarse lattice, which fills what is left. The region's lattice and the coarse one each
fill their boxes exactly, and the particles' areas (each its mass over rho0) add up to the
water's.

In the still tank of the record (``analysis/two_level_tank.py``) an abrupt change of size
stirred the water and about eight graded rows kept it as still as a uniformly fine tank; eight
rows per level are the default. The prototype wedge (``analysis/refined_wedge.py``) lays the
wedge's layers at the finest spacing in such a region; the config keys are not built yet.
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Piece:
    """``count`` particles, each of area ``area``: a lattice of nx x ny at spacing d from the
    corner (x0, y0) (``row`` False), or one row of ``count`` particles spaced ``step`` from
    (x0, y0) along x (``vertical`` False) or along y, all of thickness d."""

    x0: float
    y0: float
    d: float
    nx: int
    ny: int
    row: bool = False
    vertical: bool = False
    step: float = 0.0

    @property
    def count(self):
        return self.nx * self.ny

    @property
    def area(self):
        return self.d * (self.step if self.row else self.d)

    def positions(self):
        if self.row:
            k = (np.arange(self.count) + 0.5) * self.step
            along = np.full(self.count, 0.5 * self.d)
            return (self.x0 + along, self.y0 + k) if self.vertical else (self.x0 + k,
                                                                          self.y0 + along)
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="xy")
        return self.x0 + (ix.ravel() + 0.5) * self.d, self.y0 + (iy.ravel() + 0.5) * self.d


def _series(fine, coarse, rows, closed=False):
    k = np.arange(1, rows + 1 + int(closed))
    return fine * (coarse / fine) ** (k / (rows + 1))


def ring_thicknesses(fine, coarse, rows, gap, closed=False):
    """``rows`` thicknesses growing geometrically from ``fine`` to ``coarse`` (both excluded;
    with ``closed`` one more ring, at ``coarse``: a band whose outside is the next band, not the
    coarse lattice), stretched to add up to ``gap``."""
    t = _series(fine, coarse, rows, closed)
    return t * (gap / t.sum())


def band_gaps(spacings, rows, dx):
    """Each band's total thickness, finest first: the series of its rings, all stretched (or
    squeezed) by one factor so that the last ring's outside lands on the coarse lattice, the
    nearest whole number of spacings dx from the region's box."""
    levels = len(spacings) - 1
    natural = [float(_series(spacings[k], spacings[k - 1], rows, k > 1).sum())
               for k in range(levels, 0, -1)]
    total = sum(natural)
    stretch = max(1, round(total / dx)) * dx / total
    return [g * stretch for g in natural]


def pieces(width, depth, dx, region, levels, ratio=2, rows=8):
    """The pieces of the water (0, width) x (0, depth) at spacing dx (width and depth whole
    spacings) with the region (x0, x1, y0) at dx / ratio**levels: see the module. Raises
    ValueError if the region and its rings do not fit inside the water, clear of its walls and
    floor by a coarse spacing."""
    if levels < 1:
        return [Piece(0.0, 0.0, dx, round(width / dx), round(depth / dx))]
    x0, x1, y0 = region
    bx0 = math.floor(x0 / dx + 1e-9) * dx  # the region's box on the coarse lattice
    bx1 = math.ceil(x1 / dx - 1e-9) * dx
    by0 = math.floor(y0 / dx + 1e-9) * dx
    spacings = [dx / ratio ** k for k in range(levels + 1)]
    gaps = band_gaps(spacings, rows, dx)
    reach = sum(gaps)
    if bx0 - reach < dx - 1e-9 * dx or bx1 + reach > width - dx + 1e-9 * dx or \
            by0 - reach < dx - 1e-9 * dx or by0 >= depth:
        raise ValueError(f"the refined region ({x0:.4g}, {x1:.4g}) x ({y0:.4g}, surface) and "
                         f"its {levels} level(s) of {rows} graded rows ({reach:.4g} m) do not "
                         f"fit in the water (0, {width:.4g}) x (0, {depth:.4g}) clear of its "
                         f"walls")
    fine = spacings[-1]
    out = [Piece(bx0, by0, fine, round((bx1 - bx0) / fine), round((depth - by0) / fine))]
    a0, a1, b0 = bx0, bx1, by0  # the inside of the next ring
    for k, gap in zip(range(levels, 0, -1), gaps):
        for t in ring_thicknesses(spacings[k], spacings[k - 1], rows, gap, k > 1):
            length = a1 - a0 + 2 * t  # the bottom row, under the corners too
            n = max(1, round(length / t))
            out.append(Piece(a0 - t, b0 - t, t, n, 1, row=True, step=length / n))
            height = depth - b0
            n = max(1, round(height / t))
            for xs in (a0 - t, a1):
                out.append(Piece(xs, b0, t, 1, n, row=True, vertical=True, step=height / n))
            a0, a1, b0 = a0 - t, a1 + t, b0 - t
    a0, a1, b0 = (round(v / dx) for v in (a0, a1, b0))  # the coarse lattice around it
    nx, ny = round(width / dx), round(depth / dx)
    out += [Piece(0.0, 0.0, dx, nx, b0),  # below, then beside
            Piece(0.0, b0 * dx, dx, a0, ny - b0), Piece(a1 * dx, b0 * dx, dx, nx - a1, ny - b0)]
    return [p for p in out if p.count > 0]


def count(parts):
    return sum(p.count for p in parts)


def positions(parts):
    """(x, y, area) of every particle of the pieces, in their order."""
    xy = [p.positions() for p in parts]
    area = np.concatenate([np.full(p.count, p.area) for p in parts])
    return np.concatenate([a for a, _ in xy]), np.concatenate([b for _, b in xy]), area
