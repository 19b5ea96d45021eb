"""A sweep's SLURM submission checked before anything is submitted or written: the partition,
the CPUs per task and the memory that ``hydra/launcher=slurm`` asks for, against what the
cluster's ``sinfo`` reports. A request the cluster cannot meet gets one line naming the key
(``hydra.launcher.partition``, ``hydra.launcher.cpus_per_task``, ``hydra.launcher.mem_gb``)
and what is allowed, in place of sbatch's traceback after the sweep has begun."""

import subprocess

import yaml

from .config import conf_dir

KEYS = ("partition", "cpus_per_task", "mem_gb")


class SlurmError(Exception):
    """A SLURM request the cluster cannot meet; ``str`` is one line."""


def partitions(run=subprocess.run):
    """{partition: (largest CPUs of a node, largest memory of a node in MB, default?)} from
    ``sinfo``; None when SLURM's commands are not on the PATH."""
    try:
        out = run(["sinfo", "-h", "-o", "%P %c %m"], capture_output=True, text=True,
                  timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    found = {}
    for line in out.stdout.splitlines():
        name, cpus, mem = line.split()
        default = name.endswith("*")
        name = name.rstrip("*")
        cpus, mem = int(cpus.rstrip("+")), int(mem.rstrip("+"))
        old = found.get(name, (0, 0, False))
        found[name] = (max(old[0], cpus), max(old[1], mem), old[2] or default)
    return found


def requested(overrides):
    """The launcher's partition, cpus_per_task and mem_gb: the command line's, else
    ``conf/hydra/launcher/slurm.yaml``'s."""
    values = yaml.safe_load((conf_dir() / "hydra" / "launcher" / "slurm.yaml").read_text())
    values = {k: values.get(k) for k in KEYS}
    for item in overrides:
        key, _, value = item.partition("=")
        if key.startswith("hydra.launcher.") and key.split(".", 2)[2] in KEYS:
            values[key.split(".", 2)[2]] = yaml.safe_load(value)
    return values


def check(overrides, found):
    """Raise SlurmError when the request of ``overrides`` does not fit the cluster ``found``
    (``partitions()``)."""
    if found is None:
        raise SlurmError("hydra/launcher=slurm needs SLURM on this machine, and sinfo is not "
                         "on the PATH (hydra/launcher=submitit_local runs the same jobs here)")
    want = requested(overrides)
    name = want["partition"]
    if name is None:
        defaults = [p for p, (_, _, d) in found.items() if d]
        if not defaults:
            raise SlurmError("hydra.launcher.partition=null is not allowed; the cluster has no "
                             f"default partition: hydra.launcher.partition must be one of "
                             f"{', '.join(found)}")
        name = defaults[0]
    if name not in found:
        raise SlurmError(f"hydra.launcher.partition={name!r} is not allowed; "
                         f"hydra.launcher.partition must be one of {', '.join(found)}")
    cpus, mem_mb, _ = found[name]
    if want["cpus_per_task"] is not None and int(want["cpus_per_task"]) > cpus:
        raise SlurmError(f"hydra.launcher.cpus_per_task={want['cpus_per_task']} is not allowed; "
                         f"hydra.launcher.cpus_per_task must be at most {cpus} (the CPUs of a "
                         f"node of partition {name})")
    if want["mem_gb"] is not None and float(want["mem_gb"]) * 1024 > mem_mb:
        raise SlurmError(f"hydra.launcher.mem_gb={want['mem_gb']} is not allowed; "
                         f"hydra.launcher.mem_gb must be at most {mem_mb / 1024:.1f} (the memory "
                         f"of a node of partition {name})")
