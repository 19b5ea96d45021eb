import numpy as np
import pytest

from sphflow.core.fields import U, V, X, Y
from sphflow.core.step import Params, Stepper


def _single_particle(u=1.0, v=2.0, gy=-9.81):
    """One fluid particle alone: no neighbours, so only gravity acts."""
    params = Params(h=0.013, c0=20.0, gy=gy)
    one = np.ones(1)
    return Stepper(np.array([0.5]), np.array([0.5]), u * one, v * one, 1000.0 * one,
                   0.1 * one, np.zeros(1, dtype=np.int8), (0.0, 0.0, 1.0, 1.0), params)


def test_free_flight_is_exact_under_constant_gravity():
    st = _single_particle()
    st.prepare()
    t = 0.0
    for _ in range(50):
        dt = 1e-3
        st.step(dt)
        t += dt
    assert st.f[U, 0] == pytest.approx(1.0, abs=1e-14)
    assert st.f[V, 0] == pytest.approx(2.0 - 9.81 * t, rel=1e-12)
    assert st.f[X, 0] == pytest.approx(0.5 + t, rel=1e-12)
    assert st.f[Y, 0] == pytest.approx(0.5 + 2.0 * t - 0.5 * 9.81 * t * t, rel=1e-12)


def test_time_step_follows_the_cfl_limits():
    st = _single_particle(u=0.0, v=0.0, gy=-9.81)
    st.prepare()
    p = st.params
    # no velocity: the acoustic limit and the force limit sqrt(h / g)
    expected = p.cfl * min(p.h / p.c0, np.sqrt(p.h / 9.81))
    assert st.next_dt() == pytest.approx(expected)
