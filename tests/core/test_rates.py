import numba
import numpy as np
import pytest

from sphflow.core.fields import AX, AY, DRHO, FLUID, KIND, M, P, PR, RHO, TR, U, V, WALL, X, Y
from sphflow.core.step import Stepper
from tests.helpers import cloud, params, same_on_thread_counts


def _cloud(n_side=14, walls=False, **overrides):
    """A jittered block of fluid with random velocities and densities (and optionally walls)."""
    return cloud(n_side=n_side, wall_layers=3 if walls else 0, **overrides)


@pytest.mark.parametrize("kernel", [1, 2])
@pytest.mark.parametrize("delta, tensile", [(0.0, 0.0), (0.1, 0.0), (0.1, 0.2)])
def test_pair_forces_conserve_linear_and_angular_momentum(kernel, delta, tensile):
    st = _cloud(kernel=kernel, delta=delta, tensile=tensile)
    st.f[RHO] -= 5.0  # about half the particles under tension, so the correction acts
    st.prepare()
    f = st.f
    m = f[M]
    fx, fy = m * f[AX], m * f[AY]
    scale = np.sum(np.abs(fx)) + np.sum(np.abs(fy))
    assert abs(fx.sum()) < 1e-12 * scale
    assert abs(fy.sum()) < 1e-12 * scale
    torque = np.sum(f[X] * fy - f[Y] * fx)
    assert abs(torque) < 1e-11 * scale * f[X].max()


def test_fluid_at_rest_has_no_density_rate_and_uniform_pressure_no_force():
    st = _cloud()
    st.f[U] = 0.0
    st.f[V] = 0.0
    st.f[RHO] = 1000.0
    st.prepare()
    assert np.all(st.f[DRHO] == 0.0)
    np.testing.assert_array_equal(st.w[P], 0.0)
    assert np.all(st.f[AX] == 0.0) and np.all(st.f[AY] == 0.0)


def test_compression_raises_density():
    st = _cloud()
    cx, cy = st.f[X].mean(), st.f[Y].mean()
    st.f[U] = -(st.f[X] - cx)  # converging flow
    st.f[V] = -(st.f[Y] - cy)
    st.prepare()
    interior = (np.abs(st.f[X] - cx) < 0.03) & (np.abs(st.f[Y] - cy) < 0.03)
    assert np.all(st.f[DRHO][interior] > 0.0)


def test_wall_pressure_is_hydrostatic_extrapolation_and_never_negative():
    st = _cloud(walls=True, gy=-9.81)
    st.f[U] = 0.0
    st.f[V] = 0.0
    st.prepare()
    kind = st.ik[KIND]
    pw = st.w[P][kind == WALL]
    assert np.all(pw >= 0.0)
    # a deeper wall layer carries more pressure than the one above it (gravity term)
    yw = st.f[Y][kind == WALL]
    top, second = pw[np.isclose(yw, -0.005)], pw[np.isclose(yw, -0.015)]
    assert second[5:-5].mean() > top[5:-5].mean()


def test_rates_do_not_depend_on_the_thread_count():
    def rates():
        st = _cloud(n_side=30, delta=0.1, walls=True, gy=-9.81)
        st.prepare()
        return st.f.copy()

    same_on_thread_counts(rates, (1, numba.config.NUMBA_NUM_THREADS))


def _pair(distance_dx, tensile, rho=990.0):
    """Two fluid particles ``distance_dx`` spacings apart at a density below rho0 (tension)."""
    dx = 0.01
    x = np.array([0.0, distance_dx * dx])
    y = np.zeros(2)
    zero = np.zeros(2)
    rho = np.full(2, rho)
    st = Stepper(x, y, zero, zero, rho, rho * dx * dx, np.zeros(2, np.int8),
                 (-0.05, -0.05, 0.05, 0.05), params(dx, alpha=0.0, tensile=tensile))
    st.prepare()
    left = int(np.argmin(st.f[X]))
    return st.f[AX, left]  # > 0: pulled towards the other particle


def test_tensile_correction_turns_a_close_pair_under_tension_from_attraction_to_repulsion():
    assert _pair(0.4, 0.0) > 0.0  # the tensile instability: tension pulls the pair together
    assert _pair(0.4, 0.2) < 0.0  # the artificial stress pushes it apart
    # at the nominal spacing and beyond, the correction only softens the tension
    for d in (1.0, 1.5):
        plain, corrected = _pair(d, 0.0), _pair(d, 0.2)
        assert 0.0 < corrected < plain
    assert _pair(1.5, 0.2) > 0.9 * _pair(1.5, 0.0)
    # under compression there is nothing to correct
    assert _pair(0.4, 0.2, rho=1010.0) == _pair(0.4, 0.0, rho=1010.0)


def test_artificial_stress_is_eps_times_tension_and_zero_on_walls():
    st = _cloud(walls=True, tensile=0.2)
    st.w[TR] = 123.0  # stale values (the work rows are not reordered with the particles)
    st.prepare()
    fluid = st.ik[KIND] == FLUID
    tension = fluid & (st.w[P] < 0.0)
    assert tension.any() and (fluid & (st.w[P] > 0.0)).any()
    np.testing.assert_array_equal(st.w[TR][~tension], 0.0)
    np.testing.assert_allclose(st.w[TR][tension], -0.2 * st.w[PR][tension], rtol=1e-15)


def test_viscosity_acts_on_approaching_pairs_only():
    # Monaghan's Pi_ij = -alpha c0 mu_ij / rho_bar, mu_ij = h v_ij . x_ij / (r^2 + 0.01 h^2),
    # only where v_ij . x_ij < 0; computed without a branch, a receding pair or one at rest
    # must keep p_i/rho_i^2 + p_j/rho_j^2 exactly and report mu = 0
    from sphflow.core import rates
    from sphflow.core.eos import tait_b
    from sphflow.core.fields import FLUID
    from sphflow.core.kernels import WENDLAND

    h, c0, alpha = 0.013, 20.0, 0.1
    c = rates.Constants(h=h, c0=c0, rho0=1000.0, b=tait_b(1000.0, c0), alpha=alpha, delta=0.0,
                        gx=0.0, gy=0.0, eps=0.0, inv_wdx=0.0, alpha_wall=alpha, wx0=0.0,
                        wx1=0.0, wy0=0.0)
    lc = rates.pair_loop(c)
    dx, dy, rhoi, rhoj, pri, prj = 0.01, 0.004, 1001.0, 999.0, 2.0e-3, 1.5e-3
    r2 = dx * dx + dy * dy
    for du, dv in ((-0.3, -0.1), (0.3, 0.1), (0.0, 0.0), (0.1, -0.25)):
        _, vdotr, coef, mu = rates.pair_terms(WENDLAND, False, rates.WALLS_AS_FLUID, r2, dx, dy,
                                              du, dv, pri, prj, rhoi, rhoj, 0.0, 0.0, FLUID, 0.0,
                                              0.0, lc)
        assert vdotr == du * dx + dv * dy
        if vdotr < 0.0:
            mu_want = -h * vdotr / (r2 + 0.01 * h * h)
            assert mu == pytest.approx(mu_want, rel=1e-12) and mu > 0.0
            assert coef == pytest.approx(pri + prj + alpha * c0 * mu_want / (0.5 * (rhoi + rhoj)),
                                         rel=1e-12)
        else:
            assert coef == pri + prj and mu == 0.0


def _slip_loop():
    """The pair loop of a tank whose inside is x in [0, 1], y >= 0 (its walls' normals)."""
    from sphflow.core import rates
    from sphflow.core.eos import tait_b

    c = rates.Constants(h=0.013, c0=20.0, rho0=1000.0, b=tait_b(1000.0, 20.0), alpha=0.1,
                        delta=0.0, gx=0.0, gy=0.0, eps=0.0, inv_wdx=0.0, alpha_wall=0.1,
                        wx0=0.0, wx1=1.0, wy0=0.0)
    return rates.pair_loop(c)


def test_slip_walls_take_the_normal_of_the_face_behind_which_a_wall_particle_sits():
    from sphflow.core.rates import normal_approach

    lc = _slip_loop()
    du, dv, dx, dy = -0.3, -0.2, 0.008, 0.006
    # floor (normal +y), left and right walls (+x, -x), a corner (the diagonal)
    assert normal_approach(0.5, -0.005, dx, dy, du, dv, lc) == pytest.approx(dv * dy)
    assert normal_approach(-0.005, 0.3, dx, dy, du, dv, lc) == pytest.approx(du * dx)
    assert normal_approach(1.005, 0.3, dx, dy, du, dv, lc) == pytest.approx(du * dx)
    assert normal_approach(-0.005, -0.005, dx, dy, du, dv, lc) == pytest.approx(
        0.5 * (du + dv) * (dx + dy))
    # a particle on the inner face has no face behind it: the whole v_ij . x_ij
    assert normal_approach(0.0, 0.3, dx, dy, du, dv, lc) == du * dx + dv * dy


@pytest.mark.parametrize("walls", ["full", "slip"])
def test_slip_walls_damp_the_approach_across_a_wall_not_the_sliding_along_it(walls):
    from sphflow.core.fields import BODY
    from sphflow.core.kernels import WENDLAND
    from sphflow.core.rates import WALLS_OWN_ALPHA, WALLS_SLIP

    slip = walls == "slip"
    mode = WALLS_SLIP if slip else WALLS_OWN_ALPHA
    dx, dy, r2 = 0.008, 0.006, 0.008 ** 2 + 0.006 ** 2  # fluid above and right of the floor's
    xw, yw = 0.5, -0.003                                # particle
    pri, prj, rho = 2.0e-3, 1.5e-3, 1000.0
    lc = _slip_loop()
    # sliding left along the floor: an oblique approach to the floor particle
    _, vdotr, coef, mu = rates_pair(WENDLAND, mode, r2, dx, dy, -0.4, 0.0, pri, prj, rho, WALL,
                                    xw, yw, lc)
    assert vdotr < 0.0
    if slip:
        assert mu == 0.0 and coef == pri + prj  # no friction
    else:
        assert mu > 0.0 and coef > pri + prj
    # moving down onto the floor: damped either way, by the normal part with slip
    _, vdotr, coef, mu = rates_pair(WENDLAND, mode, r2, dx, dy, -0.4, -0.2, pri, prj, rho, WALL,
                                    xw, yw, lc)
    approach = -0.2 * dy if slip else vdotr
    assert mu == pytest.approx(-lc.h * approach / (r2 + lc.eta2), rel=1e-12)
    # a body particle keeps the whole v_ij . x_ij, and a fluid pair too
    for kind in (FLUID, BODY):
        _, vdotr, _, mu = rates_pair(WENDLAND, mode, r2, dx, dy, -0.4, 0.0, pri, prj, rho, kind,
                                     xw, yw, lc)
        assert mu == pytest.approx(-lc.h * vdotr / (r2 + lc.eta2), rel=1e-12)


def test_a_wall_alpha_of_its_own_weighs_the_wall_pairs_only():
    from sphflow.core import rates
    from sphflow.core.eos import tait_b
    from sphflow.core.kernels import WENDLAND

    c = rates.Constants(h=0.013, c0=20.0, rho0=1000.0, b=tait_b(1000.0, 20.0), alpha=0.1,
                        delta=0.0, gx=0.0, gy=0.0, eps=0.0, inv_wdx=0.0, alpha_wall=0.03,
                        wx0=0.0, wx1=1.0, wy0=0.0)
    lc = rates.pair_loop(c)
    dx, dy, r2 = 0.008, 0.006, 0.008 ** 2 + 0.006 ** 2
    visc = {}
    for mode in (rates.WALLS_AS_FLUID, rates.WALLS_OWN_ALPHA):
        for kind in (FLUID, WALL):
            _, _, coef, _ = rates_pair(WENDLAND, mode, r2, dx, dy, -0.4, 0.0, 0.0, 0.0, 1000.0,
                                       kind, 0.5, -0.003, lc)
            visc[mode, kind] = coef
    assert visc[rates.WALLS_AS_FLUID, WALL] == visc[rates.WALLS_AS_FLUID, FLUID]
    assert visc[rates.WALLS_OWN_ALPHA, FLUID] == visc[rates.WALLS_AS_FLUID, FLUID]
    assert visc[rates.WALLS_OWN_ALPHA, WALL] == pytest.approx(0.3 * visc[rates.WALLS_AS_FLUID,
                                                                          FLUID], rel=1e-12)


def rates_pair(kernel, walls, r2, dx, dy, du, dv, pri, prj, rho, wall, xw, yw, lc):
    from sphflow.core.rates import pair_terms

    return pair_terms(kernel, False, walls, r2, dx, dy, du, dv, pri, prj, rho, rho, 0.0, 0.0,
                      wall, xw, yw, lc)


def test_free_slip_floor_keeps_a_sliding_sheet_moving_and_the_full_viscosity_brakes_it():
    # a sheet of water sliding at 0.5 m/s over a floor, no gravity: with free slip the floor
    # takes (almost) none of its momentum; the full viscosity acts as a friction
    def slide(wall_viscosity):
        st = cloud(n_side=20, wall_layers=3, jitter=0.0, speed=0.0, rho_spread=(0.0, 0.0),
                   wall_viscosity=wall_viscosity)
        fluid = st.ik[KIND] == FLUID
        st.f[U][fluid] = 0.5
        st.prepare()
        for _ in range(150):
            st.step(st.next_dt())
        fluid = st.ik[KIND] == FLUID
        return st.f[U][fluid].mean()

    slip, full = slide("normal"), slide("full")
    assert slip > 0.4995 and full < slip - 0.003, (slip, full)
