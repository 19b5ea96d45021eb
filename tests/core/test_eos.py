import numba
import numpy as np
import pytest

from sphflow.core.eos import GAMMA, density, pressure, tait_b


@numba.njit
def _p(rho, rho0, b):
    return pressure(rho, rho0, b)


@numba.njit
def _rho(p, rho0, b):
    return density(p, rho0, b)


def test_stiffness_is_rho0_c0_squared_over_gamma():
    assert GAMMA == 7
    assert tait_b(1000.0, 20.0) == pytest.approx(1000.0 * 400.0 / 7.0)


def test_pressure_is_zero_at_rest_density_and_follows_tait():
    b = tait_b(1000.0, 30.0)
    assert _p(1000.0, 1000.0, b) == 0.0
    for rho in (990.0, 1003.0, 1050.0):
        assert _p(rho, 1000.0, b) == pytest.approx(b * ((rho / 1000.0) ** 7 - 1.0), rel=1e-13)


def test_density_inverts_pressure():
    b = tait_b(1000.0, 25.0)
    for p in np.linspace(-0.5 * b, 3 * b, 17):
        assert _p(_rho(p, 1000.0, b), 1000.0, b) == pytest.approx(p, rel=1e-10, abs=1e-6)


def test_sound_speed_from_slope():
    # dp/drho at rho0 equals c0^2
    c0 = 40.0
    b = tait_b(1000.0, c0)
    d = 1e-4
    slope = (_p(1000.0 + d, 1000.0, b) - _p(1000.0 - d, 1000.0, b)) / (2 * d)
    assert slope == pytest.approx(c0 * c0, rel=1e-6)
