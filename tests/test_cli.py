"""The sphflow command line, through a subprocess as a user runs it."""

import os
import subprocess
import sys

import pytest
import xarray as xr

from sphflow.cli import split_argv


def sphflow(*args, cwd):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, "-m", "sphflow.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def test_split_argv_separates_flags_and_overrides():
    overrides, flags, multirun, info = split_argv(["-m", "threads=1,2", "--cfg", "job"])
    assert overrides == ["threads=1,2"] and multirun and info
    assert flags == ["-m", "--cfg", "job"]


def test_a_run_writes_both_files_and_says_where(tmp_path):
    res = sphflow("scene=hydrostatic", "size=tiny", "t_end=0.02", "output.dt=0.01",
                  "hydra.run.dir=out", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "wrote" in res.stderr and "out" in res.stderr
    out = tmp_path / "out"
    assert (out / ".hydra" / "config.yaml").is_file()
    assert (out / "sphflow.log").is_file()
    with xr.open_dataset(out / "particles.nc") as ds:
        assert ds.attrs["status"] == "completed"
        assert ds.sizes["time"] == 3  # t = 0, 0.01, 0.02


def test_default_run_directory_is_runs_date_time(tmp_path):
    res = sphflow("scene=hydrostatic", "size=tiny", "t_end=0.001", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    runs = list((tmp_path / "runs").glob("*/*/particles.nc"))
    assert len(runs) == 1


@pytest.mark.parametrize("args, key", [
    (["scene=nosuch"], "scene"),
    (["size=0"], "size"),
    (["size=-3"], "size"),
    (["size=lots"], "size"),
    (["threads=0"], "threads"),
    (["threads=two"], "threads"),
    (["t_end=-1"], "t_end"),
    (["solver.cfl=0"], "solver.cfl"),
    (["solver.kernl=cubic"], "solver.kernl"),
    (["output.dt=0"], "output.dt"),
    (["scene.mass=abc"], "scene.mass"),
    (["scene.deadrise=90"], "scene.deadrise"),
    (["scene=dam_break", "scene.gravity=maybe"], "scene.gravity"),
    (["scene.nosuch=1"], "scene.nosuch"),
    (["solver.parallel=omp"], "solver.parallel"),
    (["+nonsense=1"], "nonsense"),  # an added key the run would never read
    (["+scene.nosuch=1"], "scene.nosuch"),
    (["++solver.kernl=cubic"], "solver.kernl"),
])
def test_bad_input_is_one_line_naming_the_key(tmp_path, args, key):
    res = sphflow(*args, cwd=tmp_path)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert key in lines[0] and lines[0].startswith("sphflow: error:")
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "runs").exists()


def test_a_bad_compile_processes_variable_is_one_line_before_anything_is_written(tmp_path):
    env = dict(os.environ, SPHFLOW_COMPILE_PROCESSES="two")
    res = subprocess.run([sys.executable, "-m", "sphflow.cli", "size=tiny"], cwd=tmp_path,
                         env=env, capture_output=True, text=True, timeout=120)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith("sphflow: error: SPHFLOW_COMPILE_PROCESSES='two'")
    assert not (tmp_path / "runs").exists()


def test_help_lists_groups_and_keys(tmp_path):
    res = sphflow("--help", cwd=tmp_path)
    assert res.returncode == 0
    for word in ("scene", "dam_break", "hydrostatic", "solver", "threads", "size", "t_end"):
        assert word in res.stdout


@pytest.mark.slow
def test_deadrise_sweep_runs_every_job_with_its_theory_error(tmp_path):
    res = sphflow("-m", "scene.deadrise=10,45", "size=tiny", "t_end=0.004",
                  "hydra.sweep.dir=sweep", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    for job, deadrise in (("0", 10.0), ("1", 45.0)):
        with xr.open_dataset(tmp_path / "sweep" / job / "series.nc") as s:
            assert s.attrs["deadrise"] == deadrise
            assert "error_velocity_theory" in s.attrs


@pytest.mark.slow
def test_parallel_launcher_keeps_jobs_times_threads_within_the_cores(tmp_path):
    res = sphflow("-m", "hydra/launcher=parallel", "scene=hydrostatic", "size=tiny",
                  "t_end=0.002", "threads=1,2", "hydra.sweep.dir=j", cwd=tmp_path)
    assert (tmp_path / "j" / "0" / "particles.nc").is_file()  # threads=1 x 2 jobs fits
    if (os.cpu_count() or 1) <= 2:
        assert "threads must be at most" in (tmp_path / "j" / "1" / "error.txt").read_text()
        assert res.returncode != 0


@pytest.mark.slow
def test_submitit_local_launcher_runs_the_jobs(tmp_path):
    res = sphflow("-m", "hydra/launcher=submitit_local", "scene=hydrostatic", "size=tiny",
                  "t_end=0.002", "threads=1", "hydra.sweep.dir=k", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(tmp_path / "k" / "0" / "series.nc") as s:
        assert s.attrs["status"] == "completed"


@pytest.mark.parametrize("args, key", [
    (["t_end=1e-7"], "t_end"),
    (["scene=hydrostatic", "size=tiny", "output.dt=1e-8"], "output.dt"),
    (["scene.breadth=2.6"], "scene.breadth"),
    (["guard.rho_band=0"], "guard.rho_band"),
    (["repeat=-1"], "repeat"),
])
def test_values_that_need_the_scene_are_checked_before_any_run(tmp_path, args, key):
    res = sphflow(*args, cwd=tmp_path)
    assert res.returncode == 2 and key in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "runs").exists()
