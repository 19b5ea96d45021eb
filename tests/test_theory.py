import math

import numpy as np
import pytest

from sphflow import theory


def test_added_mass_of_von_karman_and_wagner():
    zeta = 0.1
    beta = 20.0
    c_vk = zeta / math.tan(math.radians(beta))
    assert theory.added_mass(zeta, beta, theory.VON_KARMAN) == pytest.approx(
        0.5 * 1000 * math.pi * c_vk ** 2)
    assert theory.added_mass(zeta, beta, theory.WAGNER) == pytest.approx(
        0.5 * 1000 * math.pi * (math.pi / 2 * c_vk) ** 2)


def test_free_fall_without_gravity_conserves_momentum():
    t = np.linspace(0, 0.04, 50)
    for k in (theory.VON_KARMAN, theory.WAGNER):
        v, z = theory.free_fall(t, 25.0, 94.0, 5.05, k, g=0.0)
        total = (94.0 + theory.added_mass(z, 25.0, k)) * v
        np.testing.assert_allclose(total, 94.0 * 5.05, rtol=1e-6)  # RK4 + interpolation
        assert v[0] == 5.05 and np.all(np.diff(v) < 0)


def test_wagner_slows_the_wedge_more_than_von_karman_and_gravity_speeds_it():
    t = np.linspace(0, 0.03, 31)[1:]
    vk, _ = theory.free_fall(t, 20.0, 94.0, 5.05, theory.VON_KARMAN)
    wg, _ = theory.free_fall(t, 20.0, 94.0, 5.05, theory.WAGNER)
    vk0, _ = theory.free_fall(t, 20.0, 94.0, 5.05, theory.VON_KARMAN, g=0.0)
    assert np.all(wg < vk)
    assert np.all(vk > vk0)


def test_values_past_chine_wetting_are_nan():
    zc = theory.chine_wetting_depth(1.2, 20.0, theory.WAGNER)
    assert zc == pytest.approx(0.6 * math.tan(math.radians(20)) / (math.pi / 2))
    v, z = theory.free_fall(np.array([0.01, 0.5]), 20.0, 94.0, 5.05, theory.WAGNER,
                            breadth=1.2)
    assert np.isfinite(v[0]) and np.isnan(v[1])


def test_forced_force_is_the_rate_of_added_momentum():
    t = np.linspace(0.001, 0.02, 20)
    v = 3.0
    for k in (theory.VON_KARMAN, theory.WAGNER):
        ma = theory.added_mass(v * t, 20.0, k)
        dmdt = np.gradient(ma, t, edge_order=2)
        np.testing.assert_allclose(theory.forced_force(t, 20.0, v, k), dmdt * v, rtol=1e-6)


def test_band_distance_is_zero_inside():
    d = theory.band_distance(np.array([1.0, 2.5, 4.0]), np.array([2.0] * 3), np.array([3.0] * 3))
    np.testing.assert_allclose(d, [1.0, 0.0, 1.0])
