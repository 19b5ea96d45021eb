"""The ``sphflow`` command: the only place that turns a composed config into a run.

Before Hydra starts, the command line is checked: unknown keys and group options, wrong types
and out-of-range values of a single run give one line naming the key, the value and what is
allowed, exit status 2, and no run directory. In a sweep (``-m``) the keys and options are
checked up front; a bad value in one job fails that job alone (its directory keeps the error and
``status = failed``) while the other jobs run.

Numba fixes its thread pool at import, so the pool is sized here, before the first import, to
the most threads any job of the command asks for.
"""

import logging
import os
import sys
from pathlib import Path

from omegaconf import OmegaConf

from .config import (ConfigError, available_cores, compose_config, conf_dir, group_options,
                     register, validate)

log = logging.getLogger("sphflow")

# Hydra's flags; those in _INFO_FLAGS print something and run nothing
_VALUE_FLAGS = {"--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd",
                "--package", "-p", "--experimental-rerun", "--cfg", "-c"}
_INFO_FLAGS = {"--help", "-h", "--hydra-help", "--version", "--cfg", "-c", "--info", "-i",
               "--shell-completion", "-sc", "--resolve"}
_MULTIRUN_FLAGS = {"--multirun", "-m"}


class UsageError(Exception):
    """A bad command line; ``str`` is the one line shown to the user."""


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


def _parse(overrides):
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    parser = OverridesParser.create()
    try:
        return parser.parse_overrides(overrides)
    except OverrideParseException as err:
        first = str(err).strip().splitlines()[0]
        raise UsageError(f"cannot read the command line: {first}") from None


def _values(ov):
    """Every value a parsed override takes (one for a plain override, several for a sweep)."""
    if ov.is_sweep_override():
        return [str(v) for v in ov.sweep_string_iterator()]
    return [ov.get_value_element_as_str()]


def _key_exists(cfg, key):
    node = cfg
    for part in key.split("."):
        if not OmegaConf.is_config(node) or part not in node:
            return False
        node = node[part]
    return True


def _allowed_keys(cfg, key):
    parent = key.rsplit(".", 1)[0] if "." in key else ""
    node = OmegaConf.select(cfg, parent) if parent else cfg
    if not OmegaConf.is_dict(node):
        return ""
    names = sorted(k for k in node.keys() if not str(k).startswith("_"))
    return ", ".join(f"{parent + '.' if parent else ''}{k}" for k in names)


def check_overrides(overrides, multirun, output=True):
    """Check keys and group options of the command line; for a single run, also compose the
    config and validate every value; with ``output``, that runs/ can be written. Raises
    UsageError with one line."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    register()
    parsed = _parse(overrides)
    groups = {name: group_options(name) for name in ("scene", "solver", "experiment")}
    group_choices = []
    for ov in parsed:
        key = ov.key_or_group
        if key.startswith("hydra") or ov.is_delete():
            continue
        if key in groups:
            for value in _values(ov):
                if value not in groups[key]:
                    raise UsageError(f"{key}={value} is not known; {key} must be one of "
                                     f"{', '.join(groups[key]) or '(none available)'}")
            group_choices.append(f"{ov.get_key_element()}={_values(ov)[0]}")
    try:
        base = compose_config(group_choices)
    except (HydraException, OmegaConfBaseException) as err:
        raise UsageError(str(err).strip().splitlines()[0]) from None
    for ov in parsed:
        key = ov.key_or_group
        if key.startswith("hydra") or key in groups or ov.is_add() or ov.is_force_add():
            continue
        if not _key_exists(base, key):
            raise UsageError(f"unknown key '{key}'; the keys there are: "
                             f"{_allowed_keys(base, key)}")
    for ov in parsed:
        if ov.key_or_group in ("hydra.run.dir", "hydra.sweep.dir"):
            _check_writable(ov.key_or_group, ov.get_value_element_as_str())
    if output:
        _check_writable("the current directory (for runs/)", ".")
    if multirun:
        return  # every job of a sweep checks its own values (a bad one fails that job alone)
    try:
        cfg = compose_config([o.input_line for o in parsed])
    except (HydraException, OmegaConfBaseException) as err:
        raise UsageError(_explain(err, parsed)) from None
    try:
        spec = validate(cfg)
        from .run import check_times, plan

        scene, _, _, params = plan(spec)
        check_times(spec, scene, params)
    except ConfigError as err:
        raise UsageError(str(err)) from None


def _check_writable(key, path):
    """Refuse an output place that cannot hold files: its nearest existing folder must take
    a file (tried for real; permission bits alone say nothing to root)."""
    import tempfile

    probe = Path(path).absolute()
    while not probe.exists():
        probe = probe.parent
    try:
        if not probe.is_dir():
            raise NotADirectoryError(f"{probe} is a file")
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as err:
        raise UsageError(f"{key}={path!r} cannot be written ({err.strerror or err}); choose a "
                         "writable directory") from None


def _explain(err, parsed):
    """One line for a composition error (mostly OmegaConf type errors)."""
    cause = err.__cause__ or err
    key = getattr(cause, "full_key", None)
    if key:
        value = next((ov.get_value_element_as_str() for ov in parsed
                      if ov.key_or_group == key), "?")
        msg = str(cause).strip().splitlines()[0]
        return f"{key}={value} is not allowed: {msg}"
    return str(err).strip().splitlines()[0]


def max_threads(overrides):
    """The most threads any job of the command line (or of a named experiment it selects)
    asks for (0 if it asks for none)."""
    values = []
    try:
        parsed = _parse(overrides)
    except UsageError:
        return 0
    for ov in parsed:
        if ov.key_or_group == "threads":
            values += _values(ov)
        elif ov.key_or_group == "experiment":
            path = conf_dir() / "experiment" / f"{_values(ov)[0]}.yaml"
            if path.is_file():
                params = OmegaConf.select(OmegaConf.load(path), "hydra.sweeper.params") or {}
                values += str(params.get("threads", "")).split(",")
    best = 0
    for v in values:
        try:
            best = max(best, int(float(v)))
        except ValueError:
            pass
    return best


def reserve_numba_threads(want):
    """Size Numba's thread pool for ``want`` threads (at least the machine's cores) before
    Numba is imported; a NUMBA_NUM_THREADS the user set, or an imported Numba, is left alone."""
    if "NUMBA_NUM_THREADS" in os.environ or "numba" in sys.modules:
        return
    os.environ["NUMBA_NUM_THREADS"] = str(max(os.cpu_count() or 1, want))  # the pool, not a use


def size_numba_pool(overrides):
    reserve_numba_threads(min(max_threads(overrides), 1024))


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


def _write_error(out_dir, status, message):
    """``error.txt`` of a job that did not complete (read by ``sphflow.analysis.open_sweep``)."""
    (out_dir / "error.txt").write_text(f"status: {status}\nerror: {message}\n")


def _task(cfg):
    """Hydra task: one run into Hydra's output directory."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .run import run

    hc = HydraConfig.get()
    out_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        spec = validate(cfg)
        _check_thread_budget(hc, spec.threads)
        outcome = run(spec, out_dir)  # checks times and sizes before it writes anything
    except ConfigError as err:
        _write_error(out_dir, "failed", err)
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
        _write_error(out_dir, outcome.status, outcome.message)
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
            check_overrides(overrides, multirun)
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
