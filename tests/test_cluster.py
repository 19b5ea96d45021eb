"""A SLURM request is checked against the cluster's sinfo before anything is submitted: one
line naming the key; none without SLURM."""

import subprocess
import sys

import pytest

from sphflow.cluster import SlurmError, check, partitions, requested

SINFO = "debug* 2 23081\nbig 64+ 512000\nbig 32 256000\n"


def fake_sinfo(stdout=SINFO, returncode=0):
    def run(cmd, **kwargs):
        assert cmd[0] == "sinfo"
        return subprocess.CompletedProcess(cmd, returncode, stdout, "")
    return run


def test_partitions_take_each_partitions_largest_node_and_mark_the_default():
    found = partitions(fake_sinfo())
    assert found == {"debug": (2, 23081, True), "big": (64, 512000, False)}
    assert partitions(fake_sinfo(returncode=1)) is None

    def missing(cmd, **kwargs):
        raise FileNotFoundError(cmd[0])
    assert partitions(missing) is None


def test_the_request_is_the_command_lines_over_the_launchers_config():
    want = requested(["hydra/launcher=slurm", "hydra.launcher.mem_gb=2", "threads=1"])
    assert want == {"partition": None, "cpus_per_task": 16, "mem_gb": 2}


@pytest.mark.parametrize("overrides, named", [
    (["hydra.launcher.partition=nosuch"], "hydra.launcher.partition='nosuch' is not allowed; "
     "hydra.launcher.partition must be one of debug, big"),
    (["hydra.launcher.cpus_per_task=4"], "hydra.launcher.cpus_per_task=4 is not allowed; "
     "hydra.launcher.cpus_per_task must be at most 2 (the CPUs of a node of partition debug)"),
    (["hydra.launcher.partition=big", "hydra.launcher.mem_gb=600"],
     "hydra.launcher.mem_gb=600 is not allowed; hydra.launcher.mem_gb must be at most 500.0"),
])
def test_a_request_the_cluster_cannot_meet_is_one_line_naming_the_key(overrides, named):
    with pytest.raises(SlurmError, match="^" + named.replace("(", r"\(").replace(")", r"\)")):
        check(["hydra/launcher=slurm", "hydra.launcher.cpus_per_task=1", *overrides],
              partitions(fake_sinfo()))


def test_a_request_that_fits_passes_and_no_slurm_is_one_line_too():
    check(["hydra.launcher.cpus_per_task=2", "hydra.launcher.mem_gb=16"],
          partitions(fake_sinfo()))
    check(["hydra.launcher.partition=big", "hydra.launcher.cpus_per_task=64"],
          partitions(fake_sinfo()))
    with pytest.raises(SlurmError, match="needs SLURM on this machine"):
        check([], None)


def test_the_sphflow_command_refuses_a_bad_slurm_request_before_writing(tmp_path):
    sweep = tmp_path / "sweep"
    res = subprocess.run([sys.executable, "-m", "sphflow", "-m", "hydra/launcher=slurm",
                          "hydra.launcher.partition=nosuch", "size=tiny",
                          f"hydra.sweep.dir={sweep}"], capture_output=True, text=True,
                         cwd=tmp_path, env={"PATH": "/usr/bin:/bin"}, timeout=120)
    assert res.returncode == 2
    line = res.stderr.strip()
    assert line.startswith("sphflow: error: ") and len(line.splitlines()) == 1
    assert not sweep.exists()


def _slurm_is_up():
    found = partitions()
    return bool(found) and subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True,
                                          text=True).stdout.strip() in ("idle", "mixed")


@pytest.mark.slow
@pytest.mark.skipif(not _slurm_is_up(), reason="no SLURM here: `bash analysis/slurm_one_node.sh` "
                    "starts one (.ci/run does)")
def test_a_sweep_through_slurm_is_bitwise_the_local_launchers(tmp_path):
    from sphflow.validation.__main__ import values_differing

    sweep = ["threads=1,2", "size=tiny", "t_end=0.01"]
    slurm = ["hydra/launcher=slurm", "hydra.launcher.cpus_per_task=1", "hydra.launcher.mem_gb=1",
             "hydra.launcher.timeout_min=10"]
    for name, extra in (("local", []), ("slurm", slurm)):
        res = subprocess.run([sys.executable, "-m", "sphflow", "-m", *extra, *sweep,
                              f"hydra.sweep.dir={tmp_path / name}"], capture_output=True,
                             text=True, cwd=tmp_path, timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
    for job in ("0", "1"):
        assert (tmp_path / "slurm" / job / "series.nc").is_file()
        assert values_differing(tmp_path / "local" / job, tmp_path / "slurm" / job) == 0
