"""The graded layout of a tank's water (``scenes.graded``)."""

import numpy as np
import pytest

from sphflow.scenes import graded

W, D, DX = 1.2, 0.6, 0.01
REGION = (0.45, 0.75, 0.45)


def _nearest(x, y):
    """Each particle's distance to its nearest other particle."""
    out = np.empty(x.size)
    for i in range(0, x.size, 1000):
        d2 = (x[i:i + 1000, None] - x[None]) ** 2 + (y[i:i + 1000, None] - y[None]) ** 2
        d2[d2 == 0.0] = np.inf
        out[i:i + 1000] = np.sqrt(d2.min(axis=1))
    return out


@pytest.mark.parametrize("levels", [1, 2])
def test_the_particles_fill_the_water_once_at_their_own_spacing(levels):
    pieces = graded.pieces(W, D, DX, REGION, levels)
    x, y, area = graded.positions(pieces)
    assert x.size == graded.count(pieces)
    assert area.sum() == pytest.approx(W * D, rel=1e-12)  # the masses add up to the water's
    assert (x > 0).all() and (x < W).all() and (y > 0).all() and (y < D).all()
    spacing = np.sqrt(area)
    # no two particles closer than 0.9 of their spacing, none further than 1.02 from its
    # nearest: neither a gap nor an overlap where rings, corners and lattices meet
    ratio = _nearest(x, y) / spacing
    assert ratio.min() > 0.9 and ratio.max() < 1.02
    fine = DX / 2 ** levels
    inside = (x > REGION[0]) & (x < REGION[1]) & (y > REGION[2])
    np.testing.assert_allclose(spacing[inside], fine, rtol=1e-9)  # the region is all fine
    assert spacing.max() == pytest.approx(DX, rel=1e-9)
    # each ring a few percent thicker than the one inside it: no jump of size
    steps = np.unique(np.round([p.d / fine for p in pieces], 9))
    assert steps[0] == 1.0 and steps[-1] == 2 ** levels
    assert (steps[1:] / steps[:-1]).max() < 1.15


def test_the_rings_grade_from_one_spacing_to_the_next():
    t = graded.ring_thicknesses(0.005, 0.01, 8, 0.06)
    assert t.sum() == pytest.approx(0.06, rel=1e-12)
    assert (np.diff(t) > 0).all() and 0.005 < t[0] and t[-1] < 0.01 * 1.05
    assert graded.band_gaps([0.01, 0.005], 8, 0.01) == pytest.approx([0.06])  # 5.74 dx
    # two levels: one stretch for both bands, their total whole coarse spacings
    two = graded.band_gaps([0.01, 0.005, 0.0025], 8, 0.01)
    assert sum(two) == pytest.approx(0.09) and two[0] / two[1] == pytest.approx(13.49 / 22.98,
                                                                               rel=1e-3)


def test_without_levels_the_water_is_the_uniform_lattice():
    (piece,) = graded.pieces(W, D, DX, REGION, 0)
    assert (piece.nx, piece.ny, piece.d) == (120, 60, DX)


def test_a_region_whose_rings_reach_a_wall_is_refused_in_one_line():
    with pytest.raises(ValueError, match="do not fit in the water"):
        graded.pieces(W, D, DX, (0.02, 0.5, 0.3), 1)
