"""The pressure at a wall point: Shepard interpolation from the fluid, with the body force."""

import numpy as np
import pytest

from sphflow.core.fields import P, RHO
from tests.helpers import cloud


def _read(st, x, y, ax=0.0, ay=0.0):
    n = np.size(x)
    return st.probe(np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float)),
                    np.full(n, ax), np.full(n, ay))


def test_a_uniform_pressure_reads_exactly_and_a_dry_point_reads_nan():
    st = cloud(n_side=12, wall_layers=3, speed=0.0)
    st.f[RHO] = 1003.0  # the same density everywhere: one pressure
    st.prepare()
    fluid_p = st.w[P][st.ik[0] == 0][0]
    got = _read(st, [0.06, 0.03, 0.06], [0.0, 0.05, 0.5])  # at the wall, inside, far above
    np.testing.assert_allclose(got[:2], fluid_p, rtol=1e-12)
    assert np.isnan(got[2])


def test_the_body_force_carries_the_pressure_to_the_wall_point():
    # a lattice of fluid at rho0 (p = 0) under gravity: at the bottom face y = 0 the reading is
    # rho0 g times the kernel-weighted mean height of the fluid in the support, which lies
    # between the first row (dx/2) and the second (3 dx/2); a wall accelerating upwards at g
    # doubles g - a, so it reads twice as much
    st = cloud(n_side=12, wall_layers=3, speed=0.0, jitter=0.0, rho_spread=(0.0, 0.0),
               gy=-9.81)
    st.prepare()
    at_rest = _read(st, 0.06, 0.0)[0]
    assert 1000.0 * 9.81 * 0.005 < at_rest < 1000.0 * 9.81 * 0.015
    assert _read(st, 0.06, 0.0, ay=9.81)[0] == pytest.approx(2.0 * at_rest, rel=1e-12)
    assert _read(st, 0.06, 0.0, ay=-9.81)[0] == pytest.approx(0.0, abs=1e-9)  # free fall


def test_a_gauge_reads_the_mean_of_its_sample_points_and_a_dry_point_as_zero():
    # two gauges: a 3-point sensor along the bottom (one end dry: beyond the fluid) and a point
    # high above the water, dry; the compiled reading is the probe's, point by point, with a
    # dry point's NaN read as 0, summed in the points' order and divided by their number
    st = cloud(n_side=12, wall_layers=3, speed=0.0, gy=-9.81)
    st.prepare()
    x, y = np.array([0.10, 0.06]), np.array([0.0, 0.5])
    tx, ty = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    ax, ay = np.zeros(2), np.array([0.0, 1.0])
    offsets, owner = np.array([-0.02, 0.0, 0.5, 0.0]), np.array([0, 0, 0, 1])
    count = np.bincount(owner)
    got = st.gauges(x, y, tx, ty, ax, ay, offsets, owner, count)
    points = st.probe(x[owner] + offsets * tx[owner], y[owner] + offsets * ty[owner],
                      ax[owner].copy(), ay[owner].copy())
    assert np.isnan(points[2]) and not np.isnan(points[0])  # the far end is dry
    expected = np.bincount(owner, weights=np.where(np.isnan(points), 0.0, points)) / count
    assert got[1] == 0.0 and got[0] != 0.0  # the dry gauge reads 0, the wet one does not
    np.testing.assert_array_equal(got, expected)
