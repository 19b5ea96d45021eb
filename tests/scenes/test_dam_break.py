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


def test_buchner_features_are_read_off_a_history_as_the_data_define_them():
    from sphflow.scenes.dam_break import BUCHNER, _features

    ref = load_reference(BUCHNER)
    got = _features(ref["time"], ref["P1"])
    assert got["arrival"] == pytest.approx(2.49148)  # first above 0.1 rho g H
    assert got["first_peak"] == pytest.approx(0.68698) and got["second_peak"] > 0.87
    assert 0.53 < got["plateau"] < 0.55


def test_buchner_scores_a_history_against_the_data():
    scene = make_scene("dam_break_buchner")
    ref = load_reference("dambreak_buchner2002_P1_pressure")

    class State:
        gravity = 9.81

        class constants:
            rho0 = 1000.0

    T = np.linspace(0.0, 7.0, 14001)
    exact = np.interp(T, ref["time"], ref["P1"]) * 1000.0 * 9.81 * 0.6
    gauges = np.c_[exact, 1.1 * exact]  # P1 as the data, P1_low 10% high
    out = scene.score({"t": T * scene.t_scale, "gauge_p": gauges}, State)
    assert out["error_gauge_rms"] < 0.01 and out["error_gauge_plateau"] < 0.01
    assert out["error_gauge_plateau_P1_low"] == pytest.approx(0.1, rel=0.02)
    assert out["error_gauge_arrival"] < 0.02


def test_front_errors_of_any_history_are_relative_to_the_data():
    from sphflow.scenes.dam_break import front_errors

    ko = load_reference("dambreak_koshizuka_oka_1996_front")
    errors = front_errors(ko["T"], 1.1 * ko["Z"])  # 10% ahead everywhere
    assert abs(errors["error_front_rms"] - 0.1) < 1e-12
    assert abs(errors["error_front_max"] - 0.1) < 1e-12
    assert "error_front_rms_mm" in errors
    short = front_errors(ko["T"], 1.1 * ko["Z"], t_max_nondim=0.0)  # only T = 0 is scored
    assert abs(short["error_front_rms"] - 0.1) < 1e-12


@pytest.mark.slow
def test_free_slip_walls_bring_buchner_s_front_to_the_gauge_on_time(spec_for, tmp_path):
    """At ~2,000 particles the walls' friction (``full``) delays P1's rise (at 0.2 H) to
    T = 3.01 against the data's 2.49; free slip (the scene's default) brings it to 2.64
    (measured): within 10%, and at least 0.2 earlier."""
    from sphflow.scenes.dam_break import gauge_arrival

    arrival = {}
    for walls in ("full", "normal"):
        spec = spec_for("scene=dam_break_buchner", "size=tiny", "t_end=0.75",
                        f"solver.wall_viscosity={walls}", "output.progress=off")
        (tmp_path / walls).mkdir()
        assert run(spec, tmp_path / walls).status == "completed"
        with xr.open_dataset(tmp_path / walls / "series.nc") as s:
            assert s.attrs["wall_viscosity"] == walls
            T = s.t.values / np.sqrt(0.6 / 9.81)
            p = s.gauge_p.sel(gauge="P1").values / (1000.0 * 9.81 * 0.6)
        arrival[walls] = np.nan_to_num(gauge_arrival(T, p), nan=np.inf)  # never: latest
    assert abs(arrival["normal"] / 2.49148 - 1.0) < 0.10, arrival
    assert arrival["full"] > arrival["normal"] + 0.2, arrival
