"""The ``sphflow`` command: the only place that turns a composed config into a run.

Before Hydra starts, the command line is checked (``preflight.check_command_line``): unknown
keys (added ones, ``+key=value``, too) and group options, wrong types and out-of-range values
of a single run give one line naming the key, the value and what is allowed, exit status 2, and
no run directory. In a sweep (``-m``) the keys and options are checked up front; a bad value in
one job fails that job alone (its directory keeps the error and ``status = failed``) while the
other jobs run.

Numba fixes its thread pool at import, so the pool is sized here, before the first import, to
the most threads any job of the command asks for.
"""

import logging
import os
import sys
from pathlib import Path

from omegaconf import OmegaConf

from .config import ConfigError, available_cores, conf_dir, register, validate
from .precompile import processes as compile_processes
from .preflight import (UsageError, check_command_line, resume_command_line,
                        size_numba_pool)

log = logging.getLogger("sphflow")

# Hydra's flags; those in _INFO_FLAGS print something and run nothing
_VALUE_FLAGS = {"--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd",
                "--package", "-p", "--experimental-rerun", "--cfg", "-c"}
_INFO_FLAGS = {"--help", "-h", "--hydra-help", "--version", "--cfg", "-c", "--info", "-i",
               "--shell-completion", "-sc", "--resolve"}
_MULTIRUN_FLAGS = {"--multirun", "-m"}


def split_argv(argv):
    """(overrides, flags, multirun, info) of a command line."""
    overrides, flags = [], []
    multirun = info = False
    it = iter(argv)
    for arg in it:
        if arg.startswith("-"):
            flags.append(arg)
            if arg in _VALUE_FLAGS:
                flags.append(next(it, ""))
            multirun |= arg in _MULTIRUN_FLAGS
            info |= arg in _INFO_FLAGS or arg.startswith("--info")
        else:
            overrides.append(arg)
    return overrides, flags, multirun, info


def _check_thread_budget(hc, threads):
    """Jobs run side by side (joblib launcher) must not ask for more threads than the cores."""
    launcher = hc.launcher
    if "joblib" not in str(launcher.get("_target_", "")):
        return
    n_jobs = launcher.get("n_jobs") or 1
    cores = available_cores()
    n_jobs = cores if n_jobs < 0 else n_jobs
    if n_jobs * threads > cores:
        raise ConfigError("threads", threads, f"at most {cores // n_jobs} with "
                          f"hydra.launcher.n_jobs={n_jobs} on {cores} cores")


_CLAIMED = {}


def claim_dir(pattern):
    """Resolver ``${sphflow_dir:PATTERN}``: the strftime PATTERN of now, created here and now so
    that two commands started in the same second never share a directory (the second gets a
    suffix _2, _3, ...). The same PATTERN gives the same directory for the whole process."""
    import time

    if pattern not in _CLAIMED:
        base = time.strftime(pattern)
        path, k = base, 1
        while True:
            try:
                os.makedirs(path)
                break
            except FileExistsError:
                k += 1
                path = f"{base}_{k}"
        _CLAIMED[pattern] = path
    return _CLAIMED[pattern]


def _register_resolvers():
    if not OmegaConf.has_resolver("sphflow_dir"):
        OmegaConf.register_new_resolver("sphflow_dir", claim_dir)


def _resume_job(spec, out_dir):
    """How a job of a sweep run again with ``resume=true`` goes on: None to skip it (it
    completed to its end time), a ``checkpoint.Saved`` to continue it (it was killed or
    interrupted and left a checkpoint of the same physics), or False to start it again (it
    failed, stopped unstable, never ran or left no checkpoint)."""
    from .checkpoint import FILE, CheckpointError, read
    from .preflight import plan, resume_conflict
    from .store import SERIES_FILE, open_series

    status = t_final = None
    if (out_dir / SERIES_FILE).is_file():
        try:
            with open_series(out_dir) as series:
                status, t_final = series.attrs.get("status"), series.attrs.get("t_final")
        except (OSError, ValueError):
            pass
    t_end = plan(spec).t_end
    if status == "completed" and t_final is not None and abs(t_final - t_end) <= 1e-9 * t_end:
        return None
    if status in ("running", "interrupted", "completed"):
        try:
            saved = read(out_dir / FILE)
        except CheckpointError:
            return False
        conflict = resume_conflict(saved, spec)
        if conflict:
            raise ConfigError("resume", spec.resume, f"a sweep of the same runs ({conflict})")
        return saved
    return False


def _task(cfg):
    """Hydra task: one run into Hydra's output directory (continued from its checkpoint with
    ``resume``)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .checkpoint import FILE, read
    from .run import run
    from .store import ERROR_FILE, write_error

    hc = HydraConfig.get()
    out_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        spec = validate(cfg)
        _check_thread_budget(hc, spec.threads)
        saved = None
        if spec.resume is not None and multirun:
            saved = _resume_job(spec, out_dir)
            if saved is None:
                print(f"sphflow: completed: {out_dir} (already, skipped)", file=sys.stderr)
                return "completed"
            if saved is False:
                saved = None
                for stale in (FILE, ERROR_FILE):
                    (out_dir / stale).unlink(missing_ok=True)
        elif spec.resume is not None:
            saved = read(out_dir / FILE)  # checked by the command line before Hydra started
        outcome = run(spec, out_dir, saved)  # checks times and sizes before it writes anything
    except ConfigError as err:
        write_error(out_dir, "failed", err)
        log.error("job %s failed: %s", hc.job.num if multirun else "", err)
        if multirun:
            raise
        print(f"sphflow: error: {err}", file=sys.stderr)
        sys.exit(2)
    except OSError as err:  # e.g. a full disk: the files so far are closed by run()
        msg = f"cannot write the output in {out_dir}: {err.strerror or err}"
        log.error(msg)
        if multirun:
            raise
        print(f"sphflow: error: {msg}", file=sys.stderr)
        sys.exit(1)
    print(f"sphflow: {outcome.status}: wrote {out_dir}", file=sys.stderr)
    if outcome.status != "completed":
        write_error(out_dir, outcome.status, outcome.message)
        if outcome.status == "interrupted":  # a signal stops the whole sweep, not one job
            sys.exit(outcome.exit_code)
        if multirun:
            raise RuntimeError(f"{outcome.status}: {outcome.message}")
        sys.exit(outcome.exit_code)
    return outcome.status


def main(argv=None):
    """Console entry point of ``sphflow``."""
    import hydra

    argv = sys.argv[1:] if argv is None else list(argv)
    overrides, flags, multirun, info = split_argv(argv)
    size_numba_pool(overrides)
    if not info:
        try:
            compile_processes()  # SPHFLOW_COMPILE_PROCESSES, before anything is written
        except ConfigError as err:
            print(f"sphflow: error: {err}", file=sys.stderr)
            return 2
        try:
            if not multirun and any(o.split("=", 1)[0] == "resume" for o in overrides):
                resumed = resume_command_line(overrides)
                if resumed is None:
                    print("sphflow: completed: nothing to resume, the run has reached its end "
                          "time (give a later t_end to go on)", file=sys.stderr)
                    return 0
                argv = [*flags, *resumed]
            else:
                check_command_line(overrides, multirun)
        except UsageError as err:
            print(f"sphflow: error: {err}", file=sys.stderr)
            return 2
    register()
    _register_resolvers()
    app = hydra.main(config_path=str(conf_dir()), config_name="config", version_base="1.3")(_task)
    sys.argv = [sys.argv[0], *argv]
    app()
    return 0


if __name__ == "__main__":
    sys.exit(main())
