import meshio
import numpy as np
import xarray as xr

from sphflow.analysis.vtk import export_vtk
from sphflow.config import run_spec
from sphflow.run import run


def test_vtk_export_holds_every_snapshot(tmp_path):
    spec = run_spec(["scene=hydrostatic", "size=tiny", "t_end=0.004", "output.dt=0.002",
                     "output.progress=off"])
    assert run(spec, tmp_path).status == "completed"
    pvd = export_vtk(tmp_path)
    text = pvd.read_text()
    assert text.count("<DataSet") == 3
    mesh = meshio.read(tmp_path / "vtk" / "particles_0002.vtu")
    with xr.open_dataset(tmp_path / "particles.nc") as p:
        np.testing.assert_allclose(mesh.points[:, 0], p.x.values[2])
        np.testing.assert_allclose(mesh.point_data["p"], p.p.values[2])
        assert mesh.point_data["velocity"].shape == (p.sizes["particle"], 3)
