"""Checkpoints and restarts: the file (whole or refused), the state it restores, and runs that
go on where they stopped (killed, interrupted or completed) bitwise as if never stopped."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import netCDF4
import numba
import numpy as np
import pytest
import xarray as xr

from sphflow import checkpoint
from sphflow.config import run_spec
from sphflow.run import run

ROOT = Path(__file__).resolve().parents[1]
BASE = ["scene=wedge", "size=tiny", "output.dt=0.004", "output.progress=off"]


def _data(run_dir):
    """Every data variable of both files of a run."""
    out = {}
    for name in ("particles.nc", "series.nc"):
        with netCDF4.Dataset(Path(run_dir) / name) as ds:
            out.update({f"{name}:{v}": np.asarray(ds[v][:]) for v in ds.variables})
    return out


def assert_same_data(a, b):
    da, db = _data(a), _data(b)
    assert sorted(da) == sorted(db)
    for key in da:
        np.testing.assert_array_equal(da[key], db[key], err_msg=key)


def _sphflow(*args, cwd, env=None):
    return subprocess.run([sys.executable, "-m", "sphflow.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def test_a_checkpoint_reads_back_whole_and_refuses_damage_and_other_layouts(tmp_path):
    rng = np.random.default_rng(1)
    saved = checkpoint.Saved(rng.normal(size=(checkpoint.F_ROWS, 5)), rng.normal(size=(4, 5)),
                             rng.integers(0, 9, size=(2, 5)), {"state": np.arange(6.0)},
                             {"clock": {"t": 0.1, "step": 7, "dt": 1e-3}}, "scene: x\n")
    path = tmp_path / checkpoint.FILE
    checkpoint.write(path, saved)
    back = checkpoint.read(path)
    for name in ("f", "w", "ik"):
        np.testing.assert_array_equal(getattr(back, name), getattr(saved, name))
    assert back.values == saved.values and back.step == 7 and back.config == saved.config
    assert not (tmp_path / "checkpoint.nc.tmp").exists()  # written through a renamed copy
    with netCDF4.Dataset(path, "a") as ds:
        ds["f"][0, 0] = 123.0  # one value changed: the checksum catches it
    with pytest.raises(checkpoint.CheckpointError, match="damaged"):
        checkpoint.read(path)
    checkpoint.write(path, saved)
    with netCDF4.Dataset(path, "a") as ds:
        ds.setncattr("state_layout", checkpoint.LAYOUT + 1)
    with pytest.raises(checkpoint.CheckpointError, match="state layout"):
        checkpoint.read(path)
    path.write_bytes(b"\x89HDF\r\n" + b"\0" * 100)  # truncated
    with pytest.raises(checkpoint.CheckpointError, match="cannot be read"):
        checkpoint.read(path)
    with pytest.raises(checkpoint.CheckpointError, match="no checkpoint.nc"):
        checkpoint.read(tmp_path / "nowhere" / checkpoint.FILE)


def test_a_capture_to_write_at_once_shares_the_state_and_one_kept_copies_it(tmp_path):
    from types import SimpleNamespace

    from tests.helpers import cloud

    st = cloud(n_side=6)
    st.prepare()
    sim = SimpleNamespace(stepper=st, clock=SimpleNamespace(t=0.0, step=0, dt=0.0),
                          loop_time_so_far=lambda: 0.0, output_time=0.0, callbacks=[])
    kept, shared = checkpoint.capture(sim, "c"), checkpoint.capture(sim, "c", copy=False)
    for name in ("f", "w", "ik"):
        assert np.shares_memory(getattr(shared, name), getattr(st, name))
        assert not np.shares_memory(getattr(kept, name), getattr(st, name))
    checkpoint.write(tmp_path / "a.nc", kept)
    checkpoint.write(tmp_path / "b.nc", shared)
    a, b = (checkpoint.read(tmp_path / name) for name in ("a.nc", "b.nc"))
    assert a.meta["sha256"] == b.meta["sha256"]
    np.testing.assert_array_equal(b.f, st.f[:checkpoint.F_ROWS])
    np.testing.assert_array_equal(b.w, st.w)
    np.testing.assert_array_equal(b.ik, st.ik)


def test_a_completed_run_extended_equals_the_longer_run(tmp_path):
    """The first end time (5 ms) is not a snapshot time, so its last step was shortened to
    land on it: the checkpoint holds the state before that step, which the longer run takes
    at full length."""
    long, short = tmp_path / "long", tmp_path / "short"
    long.mkdir()
    short.mkdir()
    assert run(run_spec([*BASE, "t_end=0.012"]), long).status == "completed"
    first = min(2, numba.config.NUMBA_NUM_THREADS)  # not "all cores": what the test says
    assert run(run_spec([*BASE, "t_end=0.005", f"threads={first}"]), short).status == \
        "completed"
    saved = checkpoint.read(short / checkpoint.FILE)
    assert saved.t < 0.005  # before the landing step
    spec = run_spec([*BASE, "t_end=0.012", f"resume={short}", "threads=1"])
    assert run(spec, short, saved).status == "completed"
    assert_same_data(long, short)
    with xr.open_dataset(short / "series.nc") as s:
        segments = json.loads(s.attrs["segments"])
        assert s.attrs["steps"] == segments[-1]["end_step"]
    assert [seg["status"] for seg in segments] == ["completed", "completed"]
    assert segments[0]["t_end"] == 0.005 and segments[1]["t_start"] == saved.t
    assert [seg["threads"] for seg in segments] == [first, 1]


def test_a_resumed_run_restores_every_carried_value(tmp_path):
    spec = run_spec([*BASE, "t_end=0.006", "scene.dof=planar", "scene.heel=4"])
    assert run(spec, tmp_path).status == "completed"
    saved = checkpoint.read(tmp_path / checkpoint.FILE)
    carried = saved.values["callbacks"]
    assert set(carried) >= {"Guard", "EnergyGuard", "SeriesRecorder", "SnapshotWriter",
                            "RunRecord"}
    assert carried["Guard"]["p_max"] > 0 and carried["EnergyGuard"]["e0"] is not None
    assert carried["SnapshotWriter"]["next"] == pytest.approx(0.008)
    assert saved.body["state"][2] != 0.0  # the planar body's heel
    assert saved.values["stepper"]["evaluations"] == 2 * saved.step


# Runs the command line and kills its own process (SIGKILL: nothing is flushed or closed) at a
# set point: KILL_STEPS steps after the KILL_AFTER-th checkpoint written to a path containing
# KILL_IN, or with KILL_FSYNC, at that fsync of a checkpoint write (after its data, before the
# rename). Checkpoints every step (output.checkpoint_minutes tiny) make the point a step count.
_KILL = r"""
import os, signal, sys
from sphflow import checkpoint, cli
from sphflow.core.step import Stepper

after, steps = int(os.environ.get("KILL_AFTER", 0)), int(os.environ.get("KILL_STEPS", 0))
where, at_fsync = os.environ.get("KILL_IN", ""), int(os.environ.get("KILL_FSYNC", 0))
seen = {"written": 0, "steps": 0, "fsync": 0}
write, step, fsync = checkpoint.write, Stepper.step, checkpoint.os.fsync


def counted_write(path, saved):
    write(path, saved)
    seen["written"] += where in str(path)


def counted_step(self, dt):
    if after and seen["written"] >= after:
        seen["steps"] += 1
        if seen["steps"] > steps:
            os.kill(os.getpid(), signal.SIGKILL)
    return step(self, dt)


def counted_fsync(fd):
    seen["fsync"] += 1
    if seen["fsync"] == at_fsync:
        os.kill(os.getpid(), signal.SIGKILL)
    fsync(fd)


checkpoint.write, Stepper.step, checkpoint.os.fsync = counted_write, counted_step, counted_fsync
sys.exit(cli.main(sys.argv[1:]))
"""
EVERY_STEP = "output.checkpoint_minutes=0.000001"


def _killed(*args, cwd, **kill):
    env = dict(os.environ, **{k: str(v) for k, v in kill.items()})
    return subprocess.run([sys.executable, "-c", _KILL, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_sigkill_mid_run_then_resume_gives_the_run_never_stopped(tmp_path):
    args = ["scene=wedge", "size=tiny", "t_end=0.02", "output.dt=0.005", "output.progress=off"]
    done = _sphflow(*args, "hydra.run.dir=whole", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    killed = _killed(*args, "threads=1", EVERY_STEP, "hydra.run.dir=killed", cwd=tmp_path,
                     KILL_AFTER=20, KILL_STEPS=7)  # 7 steps past the 20th checkpoint
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    with xr.open_dataset(tmp_path / "killed" / "series.nc") as s:
        assert s.attrs["status"] == "running"  # it really was killed mid-run
    with xr.open_dataset(tmp_path / "whole" / "series.nc") as s:
        assert 19 <= checkpoint.read(tmp_path / "killed" / checkpoint.FILE).step < \
            s.attrs["steps"] - 7
    resumed = _sphflow("resume=killed", "threads=2", "output.checkpoint_minutes=10",
                       cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert_same_data(tmp_path / "whole", tmp_path / "killed")
    with xr.open_dataset(tmp_path / "killed" / "series.nc") as s:
        statuses = [seg["status"] for seg in json.loads(s.attrs["segments"])]
    assert statuses == ["killed", "completed"]


@pytest.mark.slow
def test_sigkill_during_a_checkpoint_write_keeps_the_previous_one(tmp_path):
    args = ["scene=wedge", "size=tiny", "t_end=0.02", "output.dt=0.005", "output.progress=off"]
    done = _sphflow(*args, "hydra.run.dir=whole", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    # a checkpoint write fsyncs its data, then the folder after the rename: the 5th fsync is
    # the third checkpoint's data
    killed = _killed(*args, EVERY_STEP, "hydra.run.dir=killed", cwd=tmp_path, KILL_FSYNC=5)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    assert (tmp_path / "killed" / "checkpoint.nc.tmp").exists()  # the one being written
    before = checkpoint.read(tmp_path / "killed" / checkpoint.FILE)  # the previous one, whole
    assert before.step > 0
    resumed = _sphflow("resume=killed", "output.checkpoint_minutes=10", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert_same_data(tmp_path / "whole", tmp_path / "killed")


@pytest.mark.slow
def test_a_sweep_resumed_runs_again_only_its_killed_and_failed_jobs(tmp_path):
    sweep = ["-m", "scene=hydrostatic", "size=tiny", "t_end=0.3", "solver.cfl=3.5,0.2,0.25",
             "output.progress=off", "output.checkpoint_minutes=0.002", "hydra.sweep.dir=sw"]
    # the sweep's process dies in its third job, 5 steps after that job's first checkpoint
    # (0.12 s into a job of some 1,650 steps, 1.2 s here)
    killed = _killed(*sweep, cwd=tmp_path, KILL_AFTER=1, KILL_STEPS=5,
                     KILL_IN=f"sw{os.sep}2{os.sep}")
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    status = {}
    for job in ("0", "1", "2"):
        with xr.open_dataset(tmp_path / "sw" / job / "series.nc") as s:
            status[job] = s.attrs["status"]
    assert status == {"0": "unstable", "1": "completed", "2": "running"}
    completed_before = (tmp_path / "sw" / "1" / "series.nc").stat().st_mtime_ns
    again = subprocess.run([sys.executable, "-m", "sphflow.cli", *sweep, "resume=true"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert "already, skipped" in again.stderr
    assert (tmp_path / "sw" / "1" / "series.nc").stat().st_mtime_ns == completed_before
    segments = {}
    for job in ("0", "1", "2"):
        with xr.open_dataset(tmp_path / "sw" / job / "series.nc") as s:
            status[job] = s.attrs["status"]
            segments[job] = [seg["status"] for seg in json.loads(s.attrs["segments"])]
    assert status == {"0": "unstable", "1": "completed", "2": "completed"}
    assert segments == {"0": ["unstable"], "1": ["completed"], "2": ["killed", "completed"]}
    report = subprocess.run([sys.executable, "-m", "sphflow.analysis", "report", "sw"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert report.returncode == 0, report.stderr
    table = (tmp_path / "sw" / "runs.md").read_text()
    assert "killed, completed" in table


def test_resume_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path):
    made = _sphflow(*BASE, "t_end=0.004", "hydra.run.dir=r", cwd=tmp_path)
    assert made.returncode == 0, made.stderr
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "r").iterdir()}
    for args, words in ((["resume=r", "scene.deadrise=30"], "scene.deadrise"),
                        (["resume=r", "solver.cfl=0.3"], "solver.cfl"),
                        (["resume=r", "t_end=0.001"], "before the checkpoint"),
                        (["resume=nowhere"], "no checkpoint.nc"),
                        (["resume=true"], "for sweeps")):
        res = _sphflow(*args, cwd=tmp_path)
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and lines[0].startswith("sphflow: error:")
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "r").iterdir()} == before
    good = (tmp_path / "r" / checkpoint.FILE).read_bytes()
    with netCDF4.Dataset(tmp_path / "r" / checkpoint.FILE, "a") as ds:
        ds.setncattr("state_layout", checkpoint.LAYOUT + 1)
    for damage, words in ((None, "state layout"), (good[:len(good) // 2], "cannot be read")):
        if damage is not None:
            (tmp_path / "r" / checkpoint.FILE).write_bytes(damage)
        res = _sphflow("resume=r", "t_end=0.01", cwd=tmp_path)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and words in lines[0], res.stderr
