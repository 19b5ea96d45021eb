import math

import numpy as np
import pytest

from sphflow.core.fields import AX, AY, BODY, FLUID, KIND, M, PID, U, V, X, Y
from tests.helpers import cloud


def _scene(dof="prescribed", v_body=-1.0, n_side=12, gy=0.0, tensile=0.0, rho_low=0.0):
    """A jittered fluid block with a small square body just above it."""
    st = cloud(n_side=n_side, seed=2, jitter=0.15, speed=0.2, rho_spread=(-rho_low, 0.01),
               body=dof, body_speed=v_body, alpha=0.02, gy=gy, tensile=tensile)
    return st, st.body


@pytest.mark.parametrize("tensile, rho_low", [(0.0, 0.0), (0.2, 0.01)])
def test_force_on_the_body_is_the_reaction_of_the_force_on_the_fluid(tensile, rho_low):
    st, body = _scene(tensile=tensile, rho_low=rho_low)
    st.prepare()
    fluid = st.ik[KIND] == FLUID
    m = st.f[M][fluid]
    on_fluid = np.array([np.sum(m * st.f[AX][fluid]), np.sum(m * st.f[AY][fluid])])
    assert np.abs(body.force[:2]).max() > 0  # the body is in contact
    np.testing.assert_allclose(body.force[:2], -on_fluid, rtol=1e-10,
                               atol=1e-12 * np.abs(on_fluid).max())


def test_placement_is_a_rigid_motion():
    st, body = _scene(dof="planar")
    body.state[:] = (0.07, 0.15, 0.3, 0.5, -1.0, 2.0)
    body.accel[:] = (0.1, -9.0, 4.0)
    body.place(st)
    sel = st.ik[KIND] == BODY
    rx, ry = st.f[X][sel] - 0.07, st.f[Y][sel] - 0.15
    r = np.hypot(rx, ry)
    lx, ly = body.lx[st.ik[PID][sel] - body.first], body.ly[st.ik[PID][sel] - body.first]
    np.testing.assert_allclose(r, np.hypot(lx, ly), rtol=1e-12)
    np.testing.assert_allclose(st.f[U][sel], 0.5 - 2.0 * ry, rtol=1e-12)
    np.testing.assert_allclose(st.f[V][sel], -1.0 + 2.0 * rx, rtol=1e-12)
    np.testing.assert_allclose(st.f[AY][sel], -9.0 + 4.0 * rx - 4.0 * ry, rtol=1e-12)
    np.testing.assert_allclose(st.f[AX][sel], 0.1 - 4.0 * ry - 4.0 * rx, rtol=1e-12)


def test_prescribed_body_keeps_its_speed_and_free_body_feels_gravity():
    st, body = _scene(dof="prescribed", v_body=-0.5)
    st.prepare()
    for _ in range(5):
        st.step(1e-5)
    assert body.state[4] == -0.5
    st, body = _scene(dof="heave", v_body=0.0, gy=-9.81, n_side=3)
    body.state[1] += 0.5  # far above the water: free flight
    body.place(st)
    st.prepare()
    for _ in range(10):
        st.step(1e-3)
    assert body.state[4] == pytest.approx(-9.81 * 0.01, rel=1e-12)
    assert body.state[0] == pytest.approx(body.start[0])  # heave: no surge
    assert math.isclose(body.state[2], 0.0)


def test_side_points_follow_the_rigid_motion_of_the_sides():
    from sphflow.core.body import side_points

    rng = np.random.default_rng(5)
    s = rng.uniform(0.0, 0.3, 7)
    side = rng.choice([-1.0, 1.0], 7)
    beta, xk, yk, th, xc, yc = 0.35, 0.4, 0.2, 0.1, 0.41, 0.3
    axc, ayc, alpha, omega = 0.5, -9.0, 2.0, 3.0
    x, y, tx, ty, ax, ay = side_points(s, side, math.cos(beta), math.sin(beta), xk, yk, th, xc,
                                       yc, axc, ayc, alpha, omega)
    # on the sides: the keel's frame rotated by the heel, the tangent up each side
    bx, by = side * s * math.cos(beta), s * math.sin(beta)
    np.testing.assert_allclose(x, xk + math.cos(th) * bx - math.sin(th) * by, atol=1e-15)
    np.testing.assert_allclose(y, yk + math.sin(th) * bx + math.cos(th) * by, atol=1e-15)
    np.testing.assert_allclose(np.hypot(tx, ty), 1.0, rtol=1e-15)
    np.testing.assert_allclose((x - xk) * ty - (y - yk) * tx, 0.0, atol=1e-15)
    # a rigid body's acceleration: a_c + alpha x r - omega^2 r from the centre of mass
    rx, ry = x - xc, y - yc
    np.testing.assert_allclose(ax, axc - alpha * ry - omega ** 2 * rx, rtol=1e-14)
    np.testing.assert_allclose(ay, ayc + alpha * rx - omega ** 2 * ry, rtol=1e-14)
