import math

import numba
import numpy as np
import pytest

from sphflow.core.kernels import CUBIC, KERNELS, SUPPORT, WENDLAND, kernel_f, kernel_w


@numba.njit
def _w(kernel, r, inv_h):
    return kernel_w(kernel, r, inv_h)


@numba.njit
def _f(kernel, r, inv_h):
    return kernel_f(kernel, r, inv_h)


KERNEL_IDS = [WENDLAND, CUBIC]


@pytest.mark.parametrize("kernel", KERNEL_IDS)
def test_kernel_integrates_to_one(kernel):
    # radial quadrature: int_0^{2h} W(r) 2 pi r dr = 1
    h = 0.7
    r = np.linspace(0.0, SUPPORT * h, 200_001)
    w = np.array([_w(kernel, ri, 1.0 / h) for ri in r])
    integral = np.trapezoid(w * 2.0 * math.pi * r, r)
    assert integral == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("kernel", KERNEL_IDS)
def test_kernel_vanishes_outside_support(kernel):
    h = 0.1
    for r in (SUPPORT * h, SUPPORT * h * 1.01, 5.0):
        assert _w(kernel, r, 1.0 / h) == 0.0
        assert _f(kernel, r, 1.0 / h) == 0.0


@pytest.mark.parametrize("kernel", KERNEL_IDS)
def test_gradient_factor_matches_derivative_and_is_negative(kernel):
    h = 0.3
    ih = 1.0 / h
    for q in np.linspace(0.05, 1.95, 39):
        r = q * h
        eps = 1e-7
        dwdr = (_w(kernel, r + eps, ih) - _w(kernel, r - eps, ih)) / (2 * eps)
        f = _f(kernel, r, ih)
        assert f < 0.0  # grad_i W_ij points from j to i with negative factor: W falls with r
        assert f * r == pytest.approx(dwdr, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("kernel", KERNEL_IDS)
def test_gradient_is_the_derivative_in_either_particle_and_antisymmetric(kernel):
    """grad_i W_ij = f(r_ij) (x_i - x_j) is the gradient of W(|x_i - x_j|) in x_i, taken here
    by central differences of the kernel value itself, and minus its gradient in x_j."""
    rng = np.random.default_rng(1)
    h = 0.05
    eps = 1e-7
    for _ in range(20):
        xi, xj = rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.05, 0.05, 2)
        if np.linalg.norm(xi - xj) > 1.9 * h:
            continue
        grad_i = _f(kernel, np.linalg.norm(xi - xj), 1 / h) * (xi - xj)
        grad_j = _f(kernel, np.linalg.norm(xj - xi), 1 / h) * (xj - xi)
        for axis in range(2):
            step = np.zeros(2)
            step[axis] = eps
            d_i = (_w(kernel, np.linalg.norm(xi + step - xj), 1 / h) -
                   _w(kernel, np.linalg.norm(xi - step - xj), 1 / h)) / (2 * eps)
            d_j = (_w(kernel, np.linalg.norm(xi - xj - step), 1 / h) -
                   _w(kernel, np.linalg.norm(xi - xj + step), 1 / h)) / (2 * eps)
            assert grad_i[axis] == pytest.approx(d_i, rel=1e-4, abs=1e-3)
            assert grad_j[axis] == pytest.approx(d_j, rel=1e-4, abs=1e-3)
        np.testing.assert_array_equal(grad_i, -grad_j)


@pytest.mark.parametrize("kernel", KERNEL_IDS)
def test_gradient_is_finite_at_zero_distance(kernel):
    assert math.isfinite(_f(kernel, 0.0, 10.0))


def test_kernel_names():
    assert KERNELS == {"wendland": WENDLAND, "cubic": CUBIC}
