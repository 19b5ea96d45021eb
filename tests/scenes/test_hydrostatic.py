import pytest
import xarray as xr


@pytest.mark.slow
@pytest.mark.xdist_group("hydrostatic_tank")
def test_settled_tank_pressure_is_hydrostatic(hydrostatic_tank):
    """Seed-scale check of issue 2: after settling, the RMS pressure error in the lower half of
    the water is under 2% of rho0 g H (default solver, size tiny; the run has wall gauges,
    which read the fluid and change nothing)."""
    with xr.open_dataset(hydrostatic_tank / "particles.nc") as ds:
        assert ds.attrs["error_pressure_rms"] < 0.02
    with xr.open_dataset(hydrostatic_tank / "series.nc") as s:
        # after settling (second half of the run) the mean pressure of the row next to the
        # bottom wall is within 4% of rho0 g (H - dx/2) (measured: 2.6% high at size tiny)
        late = s.t >= 0.5 * float(s.t[-1])
        mean = float(s.p_bottom[late].mean())
        assert abs(mean / float(s.p_bottom_theory[0]) - 1.0) < 0.04
        # the water stays nearly at rest: kinetic energy tiny next to the potential energy
        assert float(s.kinetic_energy.max()) < 1e-4 * float(s.potential_energy[0])
