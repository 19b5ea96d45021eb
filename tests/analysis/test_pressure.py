import csv
import math
import shutil
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from sphflow.analysis import pressure
from sphflow.analysis.__main__ import main as analyze_main
from sphflow.config import run_spec
from sphflow.run import run
from tests.helpers import completed_run


@pytest.fixture(scope="module")
def wedge_run(tmp_path_factory):
    """A tiny free-fall wedge to 30 ms with snapshots every 10 ms."""
    return completed_run(tmp_path_factory.mktemp("wedge"), "scene=wedge", "size=tiny",
                         "t_end=0.03", "output.dt=0.01")


def test_jets_are_the_fluid_above_the_calm_surface_beyond_the_chines(wedge_run, tmp_path):
    wedge_run = Path(shutil.copytree(wedge_run, tmp_path / "run"))  # edited below: a copy
    with xr.open_dataset(wedge_run / "series.nc") as s:
        a = s.attrs
        keel = float(s.body_z.values[-1]) + a["water_depth"]
    chine = keel + 0.5 * a["breadth"] * math.tan(math.radians(a["deadrise"]))
    high = 0.2 * a["rho0"] * a["v0"] ** 2
    before = pressure.jet_pressure(wedge_run, 0.03)
    with netCDF4.Dataset(wedge_run / "particles.nc", "a") as ds:
        kind = ds["kind"][:]
        x = ds["x"][-1, :]
        xc = float(x[kind == 2].mean())
        fluid = np.flatnonzero(kind == 0)
        # three fluid particles moved: outside a chine just above the calm surface (a jet),
        # above the keel over the deck (a jet), and under the calm surface (not a jet)
        for k, (px, py, p) in enumerate([(xc + 0.6 * a["breadth"], a["water_depth"] + 0.01,
                                          2 * high),
                                         (xc, chine + 0.05, 0.5 * high),
                                         (xc + 0.6 * a["breadth"], a["water_depth"] - 0.05,
                                          5 * high)]):
            i = fluid[k]
            ds["x"][-1, i], ds["y"][-1, i], ds["p"][-1, i] = px, py, p
    after = pressure.jet_pressure(wedge_run, 0.03)
    assert after["t"] == pytest.approx(0.03)
    n0 = before["n_jet"]
    assert after["n_jet"] == n0 + 2
    above = (0 if n0 == 0 else before["jet_fraction_high"] * n0) + 1
    assert after["jet_fraction_high"] == pytest.approx(above / (n0 + 2))
    assert after["jet_p_max"] == pytest.approx(max(2 * high, np.nan_to_num(before["jet_p_max"])))


def test_gauge_noise_is_the_deviation_from_the_running_mean(tmp_path):
    spec = run_spec(["scene=hydrostatic", "size=tiny", "t_end=0.05", "output.progress=off",
                     "scene.gauges=[{name: A, x: 0.0, y: 0.1}]"])
    assert run(spec, tmp_path).status == "completed"
    with netCDF4.Dataset(tmp_path / "series.nc", "a") as ds:
        t = ds["t"][:]
        # a slow trend plus a fast ripple of amplitude 50 Pa (period 1 ms, window 10 ms)
        ds["gauge_p"][:, 0] = 1000.0 + 2e4 * t + 50.0 * np.sin(2 * np.pi * t / 1e-3)
    noise = pressure.gauge_noise(tmp_path, 0.01)
    assert noise["A"] == pytest.approx(50.0 / math.sqrt(2), rel=0.1)
    assert math.isnan(pressure.gauge_noise(tmp_path, 0.01, start=0.04)["A"])  # too short


def test_pressure_and_movie_commands_write_their_files(wedge_run, capsys):
    assert analyze_main(["pressure", str(wedge_run)]) == 0
    csv = (wedge_run / "pressure.csv").read_text()
    assert "noise_R10" in csv and "jet_fraction_high" in csv
    assert analyze_main(["movie", str(wedge_run), "--fps", "5"]) == 0
    from PIL import Image

    with Image.open(wedge_run / "movie.gif") as gif:
        assert gif.n_frames == 4  # 0, 10, 20, 30 ms
    assert "movie.gif" in capsys.readouterr().out


def test_a_movie_format_without_its_writer_is_one_line_and_exit_2(wedge_run, capsys,
                                                                  monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    assert analyze_main(["movie", str(wedge_run), "--format", "mp4"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["sphflow-analyze: error: --format=mp4: mp4 needs ffmpeg on the PATH (or use "
                   "--format gif)"]
    assert not (wedge_run / "movie.mp4").exists()


def synthetic_member(rng, phase, records=40, stations=60, noise=0.5, record_dt=5e-4):
    """A forced entry's window in similarity variables: records at times shifted by the
    lattice's ``phase`` (a contact time), each a profile Cp = 5 + 2 exp(-((eta - 0.42) / 0.1)^2)
    (the peak 7 at 0.42) on stations offset by the phase, plus independent noise."""
    tau = 0.015 + record_dt * np.arange(records) - 0.4 * phase * record_dt
    eta = np.linspace(-1.0, 0.6, stations)[None, :] + 0.01 * phase + 0.0 * tau[:, None]
    cp = 5.0 + 2.0 * np.exp(-((eta - 0.42) / 0.1) ** 2) + rng.normal(0.0, noise, eta.shape)
    peak = np.argmax(cp, axis=1)
    k = np.arange(records)
    scores = {"cp_max": float(np.median(cp[k, peak])), "eta_max": float(np.median(eta[k, peak]))}
    return scores, (tau, cp, eta)


def test_the_ensemble_mean_profile_averages_out_the_noise_its_runs_maxima_pick_up():
    rng = np.random.default_rng(3)
    members = [synthetic_member(rng, phase) for phase in np.linspace(0.0, 0.875, 8)]
    out, _ = pressure.similarity_ensemble(members, 5e-4, reference=(7.0, 0.42))
    assert out["n_runs"] == 8 and out["ensemble_records"] == 40
    # each run's median of its records' largest values is biased up by the noise
    cps = [m[0]["cp_max"] for m in members]
    assert out["cp_max_mean"] == pytest.approx(np.mean(cps))
    assert out["cp_max_std"] == pytest.approx(np.std(cps, ddof=1))
    assert out["error_cp_max_mean"] > 0.05
    assert out["error_cp_max_std"] == pytest.approx(out["cp_max_std"] / 7.0)
    # the mean profile's peak is the true one
    assert abs(out["error_cp_max_ensemble"]) < 0.04
    assert out["eta_max_ensemble"] == pytest.approx(0.42, abs=0.03)
    assert out["error_eta_max_mean"] == pytest.approx(out["eta_max_mean"] / 0.42 - 1.0)


def test_an_ensemble_uses_only_the_records_every_run_has():
    rng = np.random.default_rng(0)
    a = synthetic_member(rng, 0.0, noise=0.0)
    b = synthetic_member(rng, 0.5, records=30, noise=0.0)
    out, (tau, grid, cp) = pressure.similarity_ensemble([a, b], 5e-4)
    assert out["ensemble_records"] == 30 and tau.size == 30 and cp.shape == (30, grid.size)
    assert "error_cp_max_mean" not in out  # no reference given


def test_the_runs_of_an_ensemble_share_everything_but_the_drop_height():
    spec = run_spec(["scene=wedge_forced", "size=tiny", "scene.drop_height=0.002"])
    same = run_spec(["scene=wedge_forced", "size=tiny", "scene.drop_height=0.004",
                     "output.progress=off"])
    other = run_spec(["scene=wedge_forced", "size=tiny", "solver.h_dx=2.0"])
    key = pressure.ensemble_key(spec.config_yaml)
    assert key == pressure.ensemble_key(same.config_yaml)
    assert key != pressure.ensemble_key(other.config_yaml)


@pytest.mark.slow
@pytest.mark.xdist_group("forced_entry_30")
def test_the_pressure_command_writes_the_ensemble_of_runs_that_differ_in_drop_height(
        forced_entry_30, tmp_path):
    runs = [Path(shutil.copytree(forced_entry_30, tmp_path / "drop0.0"))]  # written to below
    (out := tmp_path / "drop0.005").mkdir()
    runs.append(completed_run(out, "scene=wedge_forced", "scene.deadrise=30",
                              "scene.gravity=false", "size=25000", "t_end=0.026",
                              "scene.drop_height=0.005"))
    assert analyze_main(["pressure", *map(str, runs)]) == 0
    rows = list(csv.DictReader(open(runs[0] / "pressure_ensemble.csv")))
    assert len(rows) == 1 and int(rows[0]["n_runs"]) == 2
    cps = []
    for run_dir in runs:
        with xr.open_dataset(run_dir / "series.nc") as s:
            cps.append(s.attrs["cp_max"])
    assert float(rows[0]["cp_max_mean"]) == pytest.approx(np.mean(cps))
    assert float(rows[0]["cp_max_reference"]) == 6.927
    assert 0 < int(rows[0]["ensemble_records"])
    assert (runs[0] / "pressure_ensemble.png").stat().st_size > 0


def test_an_ensemble_does_not_depend_on_the_order_of_its_runs_or_its_records_jitter():
    """Records are written at the first step after each record time: their times jitter by a
    step. Matched to common times, a run's record counts once, whatever the order."""
    rng = np.random.default_rng(5)
    members = []
    for phase in np.linspace(0.0, 0.875, 8):
        scores, (tau, cp, eta) = synthetic_member(rng, phase)
        # contact times spread over a whole record interval, and a step's jitter
        shift = -0.6 * phase * 5e-4 + rng.uniform(0.0, 0.2 * 5e-4, tau.size)
        members.append((scores, (tau + shift, cp, eta)))
    first, _ = pressure.similarity_ensemble(members, 5e-4)
    again, _ = pressure.similarity_ensemble(members[::-1], 5e-4)
    for key in ("cp_max_ensemble", "eta_max_ensemble", "ensemble_records"):
        assert again[key] == pytest.approx(first[key], rel=1e-12)
    assert first["ensemble_records"] >= 38


def test_a_free_fall_is_drawn_in_its_own_speed_and_depth_and_not_scored(tmp_path):
    # small: the keel is three spacings deep before 80% of the chine wetting (tiny: never)
    wedge_run = completed_run(tmp_path, "scene=wedge", "size=small", "t_end=0.025",
                              "output.dt=0.025")
    tau, cp, eta = pressure.free_fall_profiles(wedge_run)
    with xr.open_dataset(wedge_run / "series.nc") as s:
        t, down, keel = s.t.values, -s.body_w.values, s.body_z.values
        dx, rho0, t0 = s.attrs["dx"], s.attrs["rho0"], s.attrs["t_contact"]
    with xr.open_dataset(wedge_run / "surface.nc") as surf:
        rows = np.flatnonzero(np.isin(surf.time.values - t0, tau))
        side = surf.side.values
        p, z = surf.p.values[rows], surf.z.values[rows]
    speed, depth = np.interp(tau, t - t0, down), -np.interp(tau, t - t0, keel)
    assert tau.size > 3 and rows.size == tau.size and np.all(depth >= 3.0 * dx - 1e-12)
    assert speed[-1] < 0.95 * speed[0]  # the wedge slows: its own speed, not v0
    both = 0.5 * (p[:, side < 0] + p[:, side > 0])
    assert np.allclose(cp, both / (0.5 * rho0 * speed[:, None] ** 2))
    assert np.allclose(eta, 0.5 * (z[:, side < 0] + z[:, side > 0]) / depth[:, None])
    rows = pressure.pressure_figure([wedge_run], wedge_run / "pressure_free.png")
    assert "cp_max" not in rows[0]  # a free fall has no similarity window to score
