import numpy as np
import pytest
import xarray as xr

from sphflow.reference import load_reference
from sphflow.run import run
from tests.helpers import scene as make_scene


def test_reference_data_are_koshizuka_oka():
    ko = load_reference("dambreak_koshizuka_oka_1996_front")
    assert "Koshizuka" in ko["source"]
    assert ko["T"][0] == 0.0 and ko["Z"][0] == 1.0


def test_score_is_zero_for_a_front_that_follows_the_data():
    scene = make_scene("dam_break")
    dx = 0.146 / 40
    ko = load_reference("dambreak_koshizuka_oka_1996_front")
    lc = scene.column_width(dx)
    t = ko["T"] / np.sqrt(2 * 9.81 / lc)
    errors = scene.front_errors({"t": t, "front_x": ko["Z"] * lc}, dx)
    assert errors["error_front_rms"] < 1e-12


@pytest.mark.slow
def test_surge_front_follows_koshizuka_oka_at_tiny_size(spec_for, tmp_path):
    """The front at ~2,000 particles to T = 2.5 stays within 12% RMS of the experiment
    (measured 7.1% at small size; see README)."""
    spec = spec_for("scene=dam_break", "size=tiny", "output.progress=off")
    assert run(spec, tmp_path).status == "completed"
    with xr.open_dataset(tmp_path / "series.nc") as s:
        attrs = s.attrs
        front = s.front_x.values
    assert attrs["error_front_rms"] < 0.12
    assert np.all(np.diff(front) >= -1e-9 * front.max())  # the front never runs backwards much
    assert front[-1] / attrs["column_width"] > 2.5  # it has really moved: Z(2.5) > 2.5
