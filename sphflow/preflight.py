"""The checks made before a run, shared by ``sphflow``, ``sphflow-bench`` and the job itself:
the command line (keys, group options, values, the output place), the size of Numba's thread
pool, and the ``Plan`` of a run (scene, particle spacing, numerical parameters, end time and
snapshot interval), computed once per run. Nothing here compiles, lays out particles or writes.

A bad command line raises ``UsageError`` and a bad value ``config.ConfigError``; both print as
one line naming the key, the value and what is allowed.
"""

import os
import sys
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

from .config import (ConfigError, RunSpec, compose_config, conf_dir, group_options, register,
                     validate)

class UsageError(Exception):
    """A bad command line; ``str`` is the one line shown to the user."""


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


def check_command_line(overrides, multirun, output=True):
    """Check keys and group options of the command line (added keys, ``+key=value``, too);
    for a single run, also compose the config, validate every value and plan the run; with
    ``output``, that runs/ can be written. Returns the ``Plan`` of a single run (None for a
    sweep, whose jobs check their own values). Raises UsageError with one line."""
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
    # a single run's whole config, composed once: when it composes, every key it sets exists
    # (composition refuses unknown keys; only +key=value adds one, which the check below
    # refuses), so the groups' config need not be composed apart; when it does not, the
    # checks below name the cause
    cfg = None
    if not multirun and not any(o.input_line.startswith("+") for o in parsed):
        try:
            cfg = compose_config([o.input_line for o in parsed])
        except (HydraException, OmegaConfBaseException):
            cfg = None
    if cfg is None:
        try:
            base = compose_config(group_choices)
        except (HydraException, OmegaConfBaseException) as err:
            raise UsageError(str(err).strip().splitlines()[0]) from None
        for ov in parsed:
            key = ov.key_or_group
            if key.startswith("hydra") or key in groups:
                continue
            if not _key_exists(base, key):  # +key=value adds nothing the run would read
                raise UsageError(f"unknown key '{key}'; the keys there are: "
                                 f"{_allowed_keys(base, key)}")
    for ov in parsed:
        if ov.key_or_group in ("hydra.run.dir", "hydra.sweep.dir"):
            check_writable(ov.key_or_group, ov.get_value_element_as_str())
    if output:
        check_writable("the current directory (for runs/)", ".")
    if multirun:
        if "hydra/launcher=slurm" in [o.input_line.lstrip("+") for o in parsed]:
            from .cluster import SlurmError, check, partitions

            try:
                check([o.input_line for o in parsed], partitions())
            except SlurmError as err:
                raise UsageError(str(err)) from None
        return None  # every job of a sweep checks its own values (a bad one fails it alone)
    if cfg is None:
        try:
            cfg = compose_config([o.input_line for o in parsed])
        except (HydraException, OmegaConfBaseException) as err:
            raise UsageError(_explain(err, parsed)) from None
    try:
        return plan(validate(cfg))
    except ConfigError as err:
        raise UsageError(str(err)) from None


def _takes_a_file(folder):
    """Raise OSError unless the nearest existing folder of ``folder`` takes a file (tried for
    real; permission bits alone say nothing to root)."""
    import tempfile

    probe = Path(folder).absolute()
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise NotADirectoryError(f"{probe} is a file")
    with tempfile.TemporaryFile(dir=probe):
        pass


def check_writable(key, path):
    """Refuse an output folder that cannot hold files."""
    try:
        _takes_a_file(path)
    except OSError as err:
        raise UsageError(f"{key}={path!r} cannot be written ({err.strerror or err}); choose a "
                         "writable directory") from None


def check_writable_file(key, path):
    """Refuse a file to write that cannot be: a folder of that name, or one in a place that
    cannot take a file. An existing file is fine (it is replaced)."""
    if Path(path).is_dir():
        raise UsageError(f"{key}={path!r} is a folder; name a file to write")
    try:
        _takes_a_file(Path(path).absolute().parent)
    except OSError as err:
        raise UsageError(f"{key}={path!r} cannot be written ({err.strerror or err}); choose a "
                         "file in a writable directory") from None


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
    """Size Numba's thread pool for the most threads any job of the command line asks for."""
    reserve_numba_threads(min(max_threads(overrides), 1024))


# -- resuming a run ------------------------------------------------------------------------
def resume_command_line(overrides):
    """For ``resume=RUN_DIR`` on the command line of one run: the command line that continues
    it (the run's own overrides, the new ones on top, ``hydra.run.dir=RUN_DIR``), after the
    checks (a readable checkpoint of this sphflow's layout, no key that changes the physics
    changed, an end time not before the checkpoint). Returns None when the run has already
    reached its end time. Raises UsageError with one line; nothing is written."""
    import yaml

    from .checkpoint import FILE, CheckpointError, read

    parsed = _parse(overrides)
    given = {ov.key_or_group: ov for ov in parsed}
    value = given["resume"].get_value_element_as_str()
    if value.lower() in ("true", "false", "null"):
        raise UsageError(f"resume={value} is not allowed; resume must be a run directory "
                         "(resume=true is for sweeps, with -m)")
    run_dir = Path(value)
    try:
        saved = read(run_dir / FILE)
    except CheckpointError as err:
        raise UsageError(f"resume={value} is not allowed; resume must be a run directory with "
                         f"a checkpoint that can be resumed ({err})") from None
    old_overrides = run_dir / ".hydra" / "overrides.yaml"
    old = yaml.safe_load(old_overrides.read_text()) if old_overrides.is_file() else []
    kept = [o for o in old if not _override_key(o).startswith("hydra")
            and _override_key(o) not in given and _override_key(o) != "resume"]
    merged = [*kept, *[ov.input_line for ov in parsed if ov.key_or_group != "hydra.run.dir"],
              f"hydra.run.dir={run_dir}"]
    run = check_command_line(merged, multirun=False)
    pinned = pinned_values(saved, run.spec, given)
    if pinned:  # a default changed since the run began: it goes on with its own values
        merged = [*merged[:-1], *pinned, merged[-1]]
        run = check_command_line(merged, multirun=False)
    conflict = resume_conflict(saved, run.spec)
    if conflict:
        raise UsageError(conflict)
    from .store import open_series

    try:
        with open_series(run_dir) as series:
            done = (series.attrs.get("status") == "completed"
                    and abs(float(series.attrs.get("t_final", -1)) - run.t_end)
                    <= 1e-9 * run.t_end)
    except (OSError, ValueError):
        done = False
    return None if done else merged


def _override_key(text):
    return str(text).lstrip("+~").partition("=")[0]


def _physics_values(config_yaml, saved=False):
    """The keys a checkpoint must match (``config.physics_config``) as {dotted key: value};
    for a checkpoint's config (``saved``), a key added since it was written
    (``config.LATER_KEYS``) has the value that reproduces it."""
    from .config import LATER_KEYS, physics_config

    def flat(cfg, prefix=""):
        out = {}
        for key, value in cfg.items():
            name = f"{prefix}{key}"
            out.update(flat(value, name + ".") if isinstance(value, dict) else {name: value})
        return out

    values = flat(OmegaConf.to_container(physics_config(OmegaConf.create(config_yaml))))
    return {**LATER_KEYS, **values} if saved else values


def pinned_values(saved, spec, given):
    """Overrides that keep a resumed run's own values where a default has changed since it
    began (e.g. ``solver.cfl``, 0.25 before 2026-12-15): every scalar key of the checkpoint's
    config that the new command line does not name (``given``) and that now composes to
    another value."""
    old, new = _physics_values(saved.config, saved=True), _physics_values(spec.config_yaml)
    out = []
    for key, value in old.items():
        if key in given or new.get(key) == value or isinstance(value, (list, dict)):
            continue
        text = "null" if value is None else str(value).lower() if isinstance(value, bool) \
            else repr(value) if isinstance(value, float) else str(value)
        out.append(f"{key}={text}")
    return out


def resume_conflict(saved, spec):
    """One line if the run ``spec`` cannot continue the checkpoint ``saved``: a key that
    changes the physics or the files differs (only ``config.RESUMABLE_KEYS`` may), or the end
    time is before the checkpoint; None if it can."""
    from .config import RESUMABLE_KEYS

    old, new = _physics_values(saved.config, saved=True), _physics_values(spec.config_yaml)
    for key in sorted(set(old) | set(new)):
        if old.get(key) != new.get(key):
            return (f"{key}={new.get(key)!r} is not allowed; the run being resumed has "
                    f"{key}={old.get(key)!r}, and a resumed run may change only "
                    f"{', '.join(k for k in RESUMABLE_KEYS if k != 'resume')}")
    t_end = spec.t_end if spec.t_end is not None else plan(spec).t_end
    if t_end < saved.t:
        return (f"t_end={t_end!r} is not allowed; t_end must not be before the checkpoint "
                f"(t = {saved.t:.6g} s)")
    return None


# -- the plan of one run ------------------------------------------------------------------
@dataclass(frozen=True)
class Plan:
    """What a run will be, before anything is laid out or compiled: the scene, the particle
    spacing ``dx``, the wall ``layers``, the numerical parameters, the end time and the
    snapshot interval (s)."""

    spec: RunSpec
    scene: object
    dx: float
    layers: int
    params: object
    t_end: float
    output_dt: float
    gauges: object = None  # gauges.Gauges of the scene's gauges, or None
    surface_dt: object = None  # s between surface.nc records (a scene with a body), or None


_PLANS = {}  # config (resolved YAML) -> its Plan: the command-line check's plan serves the job


def plan(spec: RunSpec) -> Plan:
    """The plan of the run ``spec``, computed once per config. Raises ConfigError for a size
    the scene cannot lay out and for an end time or snapshot interval shorter than a step."""
    if spec.config_yaml not in _PLANS:
        _PLANS[spec.config_yaml] = _make_plan(spec)
    return _PLANS[spec.config_yaml]


def _make_plan(spec):
    from .core.kernels import KERNELS
    from .core.step import Params
    from .scenes import make_scene
    from .scenes.base import wall_layers
    from .theory import GRAVITY

    scene = make_scene(spec.scene_target, spec.scene_params)
    layers = wall_layers(spec.h_dx)
    try:
        dx = scene.spacing(spec.n_target, layers)
    except ValueError as err:
        raise ConfigError("size", spec.size, f"a count this scene can lay out ({err})") from None
    c0 = spec.c0 if spec.c0 is not None else spec.c0_factor * scene.v_ref()
    params = Params(h=spec.h_dx * dx, c0=float(c0), rho0=spec.rho0, alpha=spec.alpha,
                    wall_alpha=spec.wall_alpha, wall_viscosity=spec.wall_viscosity,
                    delta=spec.delta, kernel=KERNELS[spec.kernel], gx=0.0,
                    gy=-GRAVITY if spec.gravity else 0.0, cfl=spec.cfl,
                    cfl_speed=spec.cfl_speed, parallel=spec.parallel,
                    strip_factor=spec.strip_factor, block_width=spec.block_width,
                    tensile=spec.tensile, shifting=spec.shifting,
                    shifting_speed=spec.shifting_speed, shifting_walls=spec.shifting_walls,
                    dx=dx)
    # end time and snapshot interval must each span at least one time step (the first
    # step's acoustic limit)
    dt0 = params.cfl * params.h / (params.c0 + scene.v_ref())
    t_end = spec.t_end if spec.t_end is not None else scene.default_t_end
    out_dt = spec.output_dt if spec.output_dt is not None else scene.default_output_dt
    if t_end < dt0:
        raise ConfigError("t_end", t_end, f"at least one time step ({dt0:.3g} s here)")
    if out_dt < dt0:
        raise ConfigError("output.dt", out_dt, f"at least one time step ({dt0:.3g} s here)")
    surface_dt = None
    if scene.surface_stations(dx) is not None:
        surface_dt = spec.surface_dt if spec.surface_dt is not None else scene.default_surface_dt
    return Plan(spec, scene, dx, layers, params, float(t_end), float(out_dt),
                scene.make_gauges(dx), surface_dt)
