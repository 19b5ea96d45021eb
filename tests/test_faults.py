"""Faults: signals stop a run cleanly, SIGKILL leaves readable files, concurrent sweeps keep
apart, unwritable output is refused up front."""

import signal
import subprocess
import sys
import time

import pytest
import xarray as xr


@pytest.fixture
def start(tmp_path):
    """Start a long run in the background; whatever the test does, it is killed at the end."""
    procs = []

    def _start(*extra):
        cmd = [sys.executable, "-m", "sphflow.cli", "scene=dam_break", "size=tiny",
               "t_end=20", "output.dt=0.002", "output.progress=log", "hydra.run.dir=out",
               *extra]
        proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        procs.append(proc)
        return proc

    yield _start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=60)


def _wait_for_snapshots(proc, out, count=2, timeout=180):
    start = time.time()
    while time.time() - start < timeout:
        assert proc.poll() is None, proc.communicate()
        if (out / "particles.nc").is_file():
            try:
                with xr.open_dataset(out / "particles.nc") as p:
                    if p.sizes["time"] >= count:
                        return
            except (OSError, ValueError, KeyError):
                pass
        time.sleep(0.3)
    pytest.fail("no snapshots appeared")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_the_run_with_status_interrupted(tmp_path, start, sig):
    proc = start()
    _wait_for_snapshots(proc, tmp_path / "out")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    for name in ("particles.nc", "series.nc"):
        with xr.open_dataset(tmp_path / "out" / name) as ds:
            assert ds.attrs["status"] == "interrupted"
            assert signal.Signals(sig).name in ds.attrs["status_message"]
            assert ds.sizes["time" if name == "particles.nc" else "t"] >= 2


def test_sigkill_leaves_files_readable_up_to_the_last_flush(tmp_path, start):
    proc = start()
    _wait_for_snapshots(proc, tmp_path / "out", count=3)
    proc.kill()
    proc.communicate(timeout=60)
    with xr.open_dataset(tmp_path / "out" / "particles.nc") as p:
        assert p.attrs["status"] == "running"
        assert p.sizes["time"] >= 3
        assert bool(p.x.isel(time=2).notnull().all())
    with xr.open_dataset(tmp_path / "out" / "series.nc") as s:
        assert s.attrs["status"] == "running"


def test_two_sweeps_started_together_write_apart(tmp_path):
    cmd = [sys.executable, "-m", "sphflow.cli", "-m", "scene=hydrostatic", "size=tiny",
           "t_end=0.002,0.003"]
    procs = [subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for _ in range(2)]
    try:
        for p in procs:
            p.communicate(timeout=300)
            assert p.returncode == 0
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    files = sorted((tmp_path / "runs" / "multirun").glob("*/*/*/particles.nc"))
    assert len(files) == 4
    assert len({f.parent.parent for f in files}) == 2


@pytest.mark.parametrize("where", ["/proc/sphflow_out", "/etc/hostname/out"])
def test_an_unwritable_output_directory_is_refused(tmp_path, where):
    res = subprocess.run([sys.executable, "-m", "sphflow.cli", "scene=hydrostatic",
                          "size=tiny", f"hydra.run.dir={where}"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0 and "cannot be written" in res.stderr
