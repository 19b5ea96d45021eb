import numpy as np
import pytest
import xarray as xr

from sphflow.config import run_spec
from sphflow.run import EXIT_UNSTABLE, run


@pytest.mark.parametrize("scene, parallel, tensile", [
    ("dam_break", "gather", 0.0), ("hydrostatic", "gather", 0.0), ("dam_break", "strips", 0.0),
    ("wedge", "strips", 0.0), ("wedge", "strips", 0.2), ("dam_break", "gather", 0.2),
    ("wedge", "blocks", 0.0)])
def test_particles_are_bitwise_identical_for_one_and_two_threads(tmp_path, scene, parallel,
                                                                   tensile):
    data = []
    for threads in (1, 2):
        spec = run_spec([f"scene={scene}", "size=tiny", "t_end=0.01", "output.dt=0.005",
                         f"threads={threads}", "output.progress=off",
                         f"solver.parallel={parallel}", f"solver.tensile={tensile}"])
        out = tmp_path / f"t{threads}"
        out.mkdir()
        assert run(spec, out).status == "completed"
        with xr.open_dataset(out / "particles.nc") as ds:
            data.append({k: ds[k].values.copy() for k in ("x", "y", "u", "v", "rho", "p")})
    for key in data[0]:
        np.testing.assert_array_equal(data[0][key], data[1][key])


def test_a_blow_up_stops_with_status_unstable_and_keeps_the_files(tmp_path):
    # a sound speed of 0.3 m/s is far too soft for a 0.3 m column: density leaves its band
    spec = run_spec(["scene=dam_break", "size=tiny", "solver.c0=0.3", "output.progress=off"])
    outcome = run(spec, tmp_path)
    assert outcome.status == "unstable"
    assert outcome.exit_code == EXIT_UNSTABLE
    assert "density" in outcome.message
    for name in ("particles.nc", "series.nc"):
        with xr.open_dataset(tmp_path / name) as ds:
            assert ds.attrs["status"] == "unstable"
            assert "density" in ds.attrs["status_message"]


def test_a_completed_run_reports_its_compressibility_error(tmp_path):
    spec = run_spec(["scene=dam_break", "size=tiny", "t_end=0.02", "output.progress=off"])
    assert run(spec, tmp_path).status == "completed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        dev = max(float(s.rho_max.max()) - 1000.0, 1000.0 - float(s.rho_min.min())) / 1000.0
        assert s.attrs["error_density_max"] == pytest.approx(dev, rel=1e-12)
        assert 0.0 < s.attrs["error_density_max"] < 0.05
