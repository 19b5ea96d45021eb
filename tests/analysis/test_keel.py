import math

from sphflow.analysis.keel import deepest_fluid
from sphflow.config import run_spec
from sphflow.run import run


def test_deepest_fluid_before_contact_is_the_gap_under_the_keel(tmp_path):
    # the keel released 5 cm above the calm surface: in 0.3 ms it falls about 1.5 mm, so all
    # the fluid stays at least (5 cm - 1.5 mm) + dx/2 below it, that times cos(beta) from a side
    spec = run_spec(["scene=wedge", "size=tiny", "t_end=3e-4", "output.progress=off",
                     "scene.drop_height=0.05"])
    assert run(spec, tmp_path).status == "completed"
    import xarray as xr

    with xr.open_dataset(tmp_path / "particles.nc") as p:
        dx = p.attrs["dx"]
    gap = (0.05 - 0.002 + 0.5 * dx) * math.cos(math.radians(20.0)) / dx
    deepest = deepest_fluid(tmp_path)
    assert -gap - 1.0 < deepest < -gap
