"""The config schema (dataclasses in Hydra's ConfigStore) and the checks of every value.

The YAML files of ``conf/`` hold every default (one place each); the dataclasses here hold the
types only (``MISSING`` values). Types are enforced by OmegaConf when Hydra composes the config;
ranges and choices are checked by ``validate``, which turns a composed config into a plain
``RunSpec`` or raises ``ConfigError`` naming the key, the value and what is allowed.

Scenes: each ``conf/scene/*.yaml`` names its class in ``_target_`` (Hydra's convention); a
variant inherits a scene (``defaults: [wedge]``) and changes keys. ``SCENE_SCHEMAS`` is the one
registry of scene classes and their schemas. Nothing here imports Numba.
"""

import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf

SIZE_PRESETS = {"tiny": 2_000, "small": 10_000, "medium": 51_800, "large": 200_000}
MIN_SIZE = 200
MAX_SIZE = 50_000_000
KERNEL_NAMES = ("wendland", "cubic")
PARALLEL_NAMES = ("gather", "strips", "blocks")
SHIFTING_SPEEDS = ("local", "max")
SHIFTING_WALLS = ("shift", "hold")
CFL_SPEEDS = ("relative", "absolute")
WALL_VISCOSITIES = ("full", "normal")
PRECISION_NAMES = ("double", "single")  # particles.nc: float64 | float32
PROGRESS_MODES = ("auto", "bar", "log", "off")


def conf_dir() -> Path:
    """The Hydra config directory: the repository's ``conf/`` in a source checkout or an
    editable install, else the copy shipped inside the package."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "conf", here / "conf"):
        if (candidate / "config.yaml").is_file():
            return candidate
    raise FileNotFoundError("sphflow's conf/ directory is missing from the installation")


def available_cores():
    """Cores this process may run on (the affinity mask: SLURM and cgroups respected)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def group_options(group):
    """The options of a config group (the YAML files of ``conf/<group>/``; none if absent)."""
    return sorted(p.stem for p in (conf_dir() / group).glob("*.yaml"))


def scene_names():
    return group_options("scene")


# -- schema: types only, the values are in conf/; each key's description is its doc ----------
def key(doc):
    """A schema field: no value here (``MISSING``: the value is in ``conf/``), and the
    description the configuration reference prints (``config_reference``)."""
    return field(default=MISSING, metadata={"doc": doc})


def doc_of(schema, name):
    """The description of the key ``name`` of the dataclass ``schema`` ("" if none)."""
    found = {f.name: f for f in fields(schema)}.get(name)
    return "" if found is None else found.metadata.get("doc", "")


@dataclass
class OutputConf:
    dt: Optional[float] = key(
        "physical time between particle snapshots, s (also one at t = 0 and at the end); "
        "null: the scene's `output_dt`")
    series_stride: int = key("steps between the samples of `series.nc`")
    progress: str = key(
        "`auto` (a bar on a terminal, a log line every 5 s otherwise), `bar`, `log` or `off`")
    checkpoint_minutes: float = key(
        "wall-clock minutes between checkpoints (`checkpoint.nc`; one also at the end and on "
        "Ctrl-C or SIGTERM); `0`: none")
    surface_dt: Optional[float] = key(
        "scenes with a body: physical time between the records of `surface.nc` (the pressure "
        "along the body), s; null: the scene's `surface_dt`")
    precision: str = key(
        "the fields of `particles.nc`: `double` (float64) or `single` (float32: half the "
        "bytes; `time` stays double)")
    compression: int = key(
        "`particles.nc` through netCDF4's zlib (with the byte shuffle) at this level, 1 to 9; "
        "`0`: none")


@dataclass
class SolverConf:
    kernel: str = key("`wendland` (Wendland C2) or `cubic` (cubic B-spline), both of support 2h")
    h_dx: float = key(
        "smoothing length h over particle spacing dx, 1.0 to 2.5 (the walls' layers follow "
        "the support)")
    cfl: float = key(
        "dt = cfl x min(h / (c0 + speed), sqrt(h / max acceleration)); up to 4 is allowed, "
        "to explore the stability limit (about 1.0-1.2)")
    cfl_speed: str = key(
        "the speed added to c0 in the step: `relative` (the pairs' largest approach "
        "max mu_ij, Monaghan 1992) or `absolute` (max(speed, mu_ij))")
    c0_factor: float = key(
        "sound speed c0 = factor x the scene's reference speed (wedges: 2 v0; tanks: the "
        "free-fall speed over the water depth)")
    c0: Optional[float] = key("explicit sound speed, m/s; overrides `c0_factor` when set")
    alpha: float = key("Monaghan's artificial viscosity alpha")
    wall_alpha: Optional[float] = key(
        "the artificial viscosity of fluid-wall and fluid-body pairs; null: `solver.alpha`")
    wall_viscosity: Optional[str] = key(
        "what that viscosity acts on: `full` (all of v_ij: a friction along the walls) or "
        "`normal` (tank walls: v_ij's part along the wall's normal, free slip; bodies keep "
        "`full`); null: the scene's (`normal` for dam_break_buchner, else `full`)")
    delta: float = key(
        "density diffusion (delta-SPH, Molteni & Colagrossi 2009, hydrostatic part removed "
        "as Fourtakas et al. 2019); `0` switches it off (the seed paper's formulation)")
    rho0: float = key("reference density, kg/m^3")
    parallel: str = key(
        "`strips` (the seed paper's: strips of height H > 2sh, each pair once, strips of one "
        "colour at a time), `gather` (each particle sums its neighbours) or `blocks` (the "
        "strips cut into blocks, four colours: more parallel work for many threads)")
    strip_factor: float = key("s of the strips (and blocks): floor(s) + 1 cell rows of 2h")
    block_width: int = key("`blocks`: cell columns (of 2h) per block, 2 or more")
    tensile: float = key(
        "tensile correction: Monaghan's (2000) artificial stress eps x |p| / rho^2 where the "
        "pressure is negative (0.2 is Monaghan's value); `0`: off, compiled out")
    shifting: float = key(
        "particle shifting that respects the free surface (Sun et al. 2017 form), its "
        "coefficient C; `0`: off, compiled out")
    shifting_speed: str = key(
        "the speed in the shifting's coefficient: `local` (each particle's own, Skillen et "
        "al. 2013) or `max` (the flow's largest, Sun et al. 2017)")
    shifting_walls: str = key(
        "where the shifting acts: `shift` (every fluid particle) or `hold` (a fluid particle "
        "with a wall or body particle within its support stays put)")


@dataclass
class GuardConf:
    rho_band: float = key("the run stops when a fluid density leaves rho0 (1 +- rho_band)")
    max_move: float = key(
        "the run stops when a particle moves more than this many support radii (2h) in one "
        "step")
    dt_floor: float = key("the run stops when dt falls below dt_floor x h / c0")
    energy_growth: float = key(
        "the run stops when the total energy grows above its start by more than this x the "
        "largest kinetic energy, where nothing drives the flow")


@dataclass
class Config:
    scene: Any = key(
        "the scene, a config group (`conf/scene/`): wedge, wedge_yettou, wedge_forced, "
        "dam_break, dam_break_buchner or hydrostatic")
    solver: SolverConf = field(default_factory=SolverConf)
    threads: Optional[int] = key(
        "Numba threads for the run; null: all cores (more than the cores is allowed, with a "
        "warning)")
    size: Any = key(
        "`tiny` (~2,000), `small` (~10,000), `medium` (51,800), `large` (~200,000), or a "
        "whole number: the total particle count (fluid + walls), met within 2%")
    t_end: Optional[float] = key("physical end time, s; null: the scene's `t_end`")
    repeat: int = key("repetition index for timing sweeps (`-m repeat=0,1,2`); changes nothing "
                      "else")
    resume: Optional[str] = key(
        "a run directory to continue from its checkpoint (`sphflow resume=RUN_DIR "
        "[t_end=...]`); `true` with `-m`: resume a sweep in place")
    output: OutputConf = field(default_factory=OutputConf)
    guard: GuardConf = field(default_factory=GuardConf)


@dataclass
class SceneConf:
    _target_: str = key("the scene's class (Hydra's convention), `module.Class`")
    name: str = key("the scene's name in the files (its `conf/scene/` file)")
    gravity: bool = key("gravity on (9.81 m/s^2, -y)")
    gauges: List[Any] = key(
        "pressure gauges, a list: `{name, x, y, size}` on a tank wall (x = 0, the tank's "
        "width, or y = 0) or `{name, s, side, size}` on a body (`s` m from the keel up its "
        "`left` or `right` side); `size`: the sensor's length, averaged over (0: a point). "
        "On the command line: `'scene.gauges=[{name:P1,x:3.22,y:0.12}]'`")


@dataclass
class HydrostaticConf(SceneConf):
    width: float = key("tank width, m")
    depth: float = key("water depth H, m")
    t_end: float = key("default end time, s")
    output_dt: float = key("default time between snapshots, s")


@dataclass
class DamBreakConf(SceneConf):
    column_width: float = key("the water column's width L, m")
    column_height: float = key("the water column's height, m")
    tank_length: float = key("the tank's length, m")
    wall_height: float = key("the tank walls' height, m")
    t_end_nondim: float = key(
        "default end time in the scene's time unit (dam_break: T = t sqrt(2g/L); "
        "dam_break_buchner: T = t sqrt(g/H))")
    output_dt_nondim: float = key("default time between snapshots in that unit")


@dataclass
class WedgeConf(SceneConf):
    deadrise: float = key("deadrise angle, degrees, strictly between 0 and 90")
    breadth: float = key("chine-to-chine breadth, m (narrower than the tank)")
    mass: float = key("kg per metre of depth")
    v0: float = key("downward speed at first contact, m/s (the constant speed when forced)")
    drop_height: float = key(
        "keel above the calm surface at t = 0, m (released so that it meets the water at v0)")
    tank_width: float = key("tank width, m")
    water_depth: float = key("water depth, m")
    dof: str = key("`heave` (vertical only, the seed paper's) or `planar` (surge, heave and "
                   "pitch about the centre of mass)")
    heel: float = key("initial heel angle, degrees (for asymmetric entries with `dof=planar`)")
    motion: str = key("`free` or `forced` (driven down at the constant speed v0)")
    reference: Optional[str] = key(
        "`yettou2006`: score the velocity against Yettou et al.'s 25-degree drop; null: none")
    t_end: float = key("default end time, s")
    output_dt: float = key("default time between snapshots, s")
    surface_dt: float = key("default time between the records of `surface.nc`, s")


# The one registry: scene class (the ``_target_`` of its YAML files) -> its schema.
SCENE_SCHEMAS = {
    "sphflow.scenes.hydrostatic.Hydrostatic": HydrostaticConf,
    "sphflow.scenes.dam_break.DamBreak": DamBreakConf,
    "sphflow.scenes.dam_break.DamBreakBuchner": DamBreakConf,
    "sphflow.scenes.wedge.Wedge": WedgeConf,
}

# (low, high, low_open, high_open, what) of numeric scene keys; other numeric keys: positive
_POSITIVE = (0.0, None, True, False, "a positive number")
SCENE_RULES = {
    "deadrise": (0.0, 90.0, True, True, "an angle in degrees strictly between 0 and 90"),
    "drop_height": (0.0, None, False, False, "a height >= 0 in m"),
    "v0": (0.0, 100.0, False, False, "a speed from 0 to 100 m/s"),
    "heel": (-60.0, 60.0, False, False, "an angle in degrees from -60 to 60"),
}
SCENE_CHOICES = {"dof": ("heave", "planar"), "motion": ("free", "forced"),
                 "reference": (None, "yettou2006")}


def register():
    """Store the top-level schema (it types ``solver`` and ``output``; each scene is typed by
    its dataclass in ``validate``, which keeps ``sphflow --help`` free of schema groups)."""
    ConfigStore.instance().store(name="sphflow_schema", node=Config)


def _typed_scene(scene):
    """The scene config merged into the schema of its class: wrong types, unknown keys and
    keys without a value raise."""
    from omegaconf.errors import OmegaConfBaseException

    target = scene.get("_target_")
    if target not in SCENE_SCHEMAS:
        raise ConfigError("scene._target_", target, "one of " + ", ".join(SCENE_SCHEMAS))
    schema = SCENE_SCHEMAS[target]
    try:
        typed = OmegaConf.merge(OmegaConf.structured(schema), scene)
    except OmegaConfBaseException as err:
        key = str(getattr(err, "key", None) or getattr(err, "full_key", "?"))
        types = {f.name: f.type for f in fields(schema)}
        kind = getattr(types.get(key), "__name__", str(types.get(key, "a known key")))
        value = scene[key] if key in scene else None
        raise ConfigError(f"scene.{key}", value, f"of type {kind}") from None
    for key in sorted(OmegaConf.missing_keys(typed)):
        raise ConfigError(f"scene.{key}", "???", "given a value (it has no default)")
    return typed


def compose_config(overrides=()):
    """The config Hydra composes for ``overrides`` (without running anything)."""
    from hydra import compose, initialize_config_dir

    register()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def run_spec(overrides=()):
    """The validated ``RunSpec`` for command-line style ``overrides`` (for scripts and tests)."""
    return validate(compose_config(overrides))


# -- validation ---------------------------------------------------------------------------
class ConfigError(ValueError):
    """A bad config value: ``str(err)`` is one line naming the key, the value and what is
    allowed."""

    def __init__(self, key, value, allowed):
        self.key = key
        self.value = value
        self.allowed = allowed
        super().__init__(f"{key}={value!r} is not allowed; {key} must be {allowed}")

    def __reduce__(self):  # picklable, for launchers that run jobs in other processes
        return (ConfigError, (self.key, self.value, self.allowed))


@dataclass(frozen=True)
class RunSpec:
    """A validated run, in plain Python values."""

    scene: str  # the scene's name (its conf/scene/ file)
    scene_target: str  # the scene class, "module.Class"
    scene_params: dict  # the scene class's keyword arguments
    gravity: bool
    size: str
    n_target: int
    threads: int
    t_end: Optional[float]
    output_dt: Optional[float]
    series_stride: int
    progress: str
    kernel: str
    h_dx: float
    cfl: float
    cfl_speed: str
    c0_factor: float
    c0: Optional[float]
    alpha: float
    wall_alpha: float
    wall_viscosity: str  # the scene's when the config's is null
    delta: float
    rho0: float
    parallel: str
    strip_factor: float
    block_width: int
    tensile: float
    shifting: float
    shifting_speed: str
    shifting_walls: str
    guard: dict
    config_yaml: str
    checkpoint_minutes: float = 0.0
    resume: Optional[str] = None
    surface_dt: Optional[float] = None
    precision: str = "double"
    compression: int = 0


def _number(key, value, allowed, low=None, high=None, low_open=False, integer=False,
            optional=False):
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, value, allowed)
    if integer and int(value) != value:
        raise ConfigError(key, value, allowed)
    if value != value or value in (float("inf"), float("-inf")):
        raise ConfigError(key, value, allowed)
    if low is not None and (value < low or (low_open and value == low)):
        raise ConfigError(key, value, allowed)
    if high is not None and value > high:
        raise ConfigError(key, value, allowed)
    return int(value) if integer else float(value)


def _choice(key, value, choices):
    """``value`` if it is one of ``choices`` (None among them reads "null"), else ConfigError."""
    if value not in choices:
        raise ConfigError(key, value, "one of " + ", ".join(
            "null" if c is None else c for c in choices))
    return value


def parse_size(value):
    """Particle count of a ``size`` value: a preset name or a whole number."""
    allowed = (f"a preset ({', '.join(SIZE_PRESETS)}) or a whole number of particles from "
               f"{MIN_SIZE} to {MAX_SIZE}")
    if isinstance(value, str):
        if value in SIZE_PRESETS:
            return value, SIZE_PRESETS[value]
        try:
            value = int(value)
        except ValueError:
            raise ConfigError("size", value, allowed) from None
    n = _number("size", value, allowed, MIN_SIZE, MAX_SIZE, integer=True)
    return str(n), n


def validate(cfg) -> RunSpec:
    """Check every value of a composed config and return the run it describes."""
    _choice("scene", cfg.scene.name, scene_names())
    scene = _typed_scene(cfg.scene)
    params = {k: v for k, v in OmegaConf.to_container(scene, resolve=True).items()
              if k not in ("name", "_target_")}
    from .gauges import parse_gauges

    parse_gauges(params.get("gauges"))
    for key, value in params.items():
        if key in ("gravity", "gauges"):
            continue
        if key in SCENE_CHOICES:
            _choice(f"scene.{key}", value, SCENE_CHOICES[key])
            continue
        low, high, low_open, high_open, what = SCENE_RULES.get(key, _POSITIVE)
        value = _number(f"scene.{key}", value, what, low, high, low_open=low_open)
        if high_open and value == high:
            raise ConfigError(f"scene.{key}", value, what)
    if "tank_width" in params and params["breadth"] >= params["tank_width"]:
        raise ConfigError("scene.breadth", params["breadth"],
                          f"narrower than the tank (scene.tank_width = {params['tank_width']})")
    if params.get("motion") == "forced" and params.get("v0", 1.0) <= 0.0:
        raise ConfigError("scene.v0", params["v0"], "a positive speed for a forced entry")
    size, n_target = parse_size(cfg.size)
    cores = available_cores()
    threads = _number("threads", cfg.threads, "a whole number from 1 to 1024 (or null: all "
                      "cores)", 1, 1024, integer=True, optional=True) or cores
    _number("repeat", cfg.repeat, "a whole number >= 0 (a repetition index)", 0, integer=True)
    t_end = _number("t_end", cfg.t_end, "a positive time in s (or null: the scene's "
                    "default)", 0.0, low_open=True, optional=True)
    out = cfg.output
    output_dt = _number("output.dt", out.dt, "a positive time in s (or null: the scene's "
                        "default)", 0.0, low_open=True, optional=True)
    stride = _number("output.series_stride", out.series_stride, "a whole number >= 1", 1,
                     integer=True)
    progress = _choice("output.progress", out.progress, PROGRESS_MODES)
    checkpoint_minutes = _number("output.checkpoint_minutes", out.checkpoint_minutes,
                                 "a number of minutes >= 0 (0: no checkpoints)", 0.0)
    surface_dt = _number("output.surface_dt", out.surface_dt, "a positive time in s (or null: "
                         "the scene's default)", 0.0, low_open=True, optional=True)
    resume = None if cfg.resume is None else str(cfg.resume)
    s = cfg.solver
    kernel = _choice("solver.kernel", s.kernel, KERNEL_NAMES)
    h_dx = _number("solver.h_dx", s.h_dx, "a number from 1.0 to 2.5", 1.0, 2.5)
    cfl = _number("solver.cfl", s.cfl, "a number in (0, 4] (0.2-0.3 is safe)", 0.0, 4.0,
                  low_open=True)
    cfl_speed = _choice("solver.cfl_speed", s.cfl_speed, CFL_SPEEDS)
    c0_factor = _number("solver.c0_factor", s.c0_factor, "a number from 1 to 1000", 1.0,
                        1000.0)
    c0 = _number("solver.c0", s.c0, "a positive speed in m/s (or null: c0_factor times the "
                 "scene's reference speed)", 0.0, low_open=True, optional=True)
    alpha = _number("solver.alpha", s.alpha, "a number from 0 to 10", 0.0, 10.0)
    wall_alpha = _number("solver.wall_alpha", s.wall_alpha, "a number from 0 to 10 (or null: "
                         "solver.alpha)", 0.0, 10.0, optional=True)
    wall_alpha = alpha if wall_alpha is None else wall_alpha
    wall_viscosity = _choice("solver.wall_viscosity", s.wall_viscosity,
                             WALL_VISCOSITIES + (None,))
    if wall_viscosity is None:  # the scene's; recorded as such, so a checkpoint holds it
        from .scenes import get_class

        wall_viscosity = get_class(cfg.scene._target_).wall_viscosity
        cfg = OmegaConf.merge(cfg, {"solver": {"wall_viscosity": wall_viscosity}})
    delta = _number("solver.delta", s.delta, "a number from 0 to 1 (0: off)", 0.0, 1.0)
    rho0 = _number("solver.rho0", s.rho0, "a positive density in kg/m^3", 0.0, low_open=True)
    parallel = _choice("solver.parallel", s.parallel, PARALLEL_NAMES)
    strip_factor = _number("solver.strip_factor", s.strip_factor, "a number from 1 to 8", 1.0,
                           8.0)
    block_width = _number("solver.block_width", s.block_width, "a whole number from 2 to "
                          "100000 (cell columns per block)", 2, 100_000, integer=True)
    tensile = _number("solver.tensile", s.tensile, "a number from 0 to 1 (0: off; 0.2 is "
                      "Monaghan's)", 0.0, 1.0)
    shifting = _number("solver.shifting", s.shifting, "a number from 0 to 20 (0: off; 1-4 is "
                       "usual)", 0.0, 20.0)
    shifting_speed = _choice("solver.shifting_speed", s.shifting_speed, SHIFTING_SPEEDS)
    shifting_walls = _choice("solver.shifting_walls", s.shifting_walls, SHIFTING_WALLS)
    gd = cfg.guard
    guard = {
        "rho_band": _number("guard.rho_band", gd.rho_band, "a number in (0, 1)", 0.0, 1.0,
                            low_open=True),
        "max_move": _number("guard.max_move", gd.max_move, "a positive number of cells",
                            0.0, low_open=True),
        "dt_floor": _number("guard.dt_floor", gd.dt_floor, "a number in [0, 1)", 0.0, 1.0),
        "energy_growth": _number("guard.energy_growth", gd.energy_growth,
                                 "a positive number", 0.0, low_open=True),
    }
    return RunSpec(
        scene=scene.name, scene_target=scene._target_, scene_params=params,
        gravity=bool(scene.gravity), size=size,
        n_target=n_target, threads=threads, t_end=t_end, output_dt=output_dt,
        series_stride=stride, progress=progress, kernel=kernel, h_dx=h_dx, cfl=cfl,
        cfl_speed=cfl_speed, c0_factor=c0_factor, c0=c0, alpha=alpha, wall_alpha=wall_alpha,
        wall_viscosity=wall_viscosity, delta=delta, rho0=rho0, parallel=parallel,
        strip_factor=strip_factor, block_width=block_width, tensile=tensile, shifting=shifting,
        shifting_speed=shifting_speed, shifting_walls=shifting_walls, guard=guard,
        config_yaml=OmegaConf.to_yaml(cfg, resolve=True),
        checkpoint_minutes=checkpoint_minutes, resume=resume, surface_dt=surface_dt,
        precision=_choice("output.precision", out.precision, PRECISION_NAMES),
        compression=_number("output.compression", out.compression, "a whole number from 0 "
                            "(off) to 9 (netCDF4's zlib level)", 0, 9, integer=True),
    )


# keys a resumed run may change: they change neither the physics nor the files' records
RESUMABLE_KEYS = ("threads", "t_end", "repeat", "resume", "output.progress",
                  "output.checkpoint_minutes")
# keys added since checkpoints began, each with the value that gives the runs made before it:
# a checkpoint whose config lacks one is read as having that value (preflight._physics_values)
LATER_KEYS = {"solver.shifting": 0.0, "solver.shifting_speed": "local",
              "solver.shifting_walls": "shift",
              "output.precision": "double", "output.compression": 0,
              "solver.wall_alpha": None, "solver.wall_viscosity": "full",
              "solver.cfl_speed": "absolute"}


def physics_config(cfg):
    """The config without the keys a resumed run may change (``RESUMABLE_KEYS``): what a
    checkpoint must match."""
    out = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    for key in RESUMABLE_KEYS:
        parent, _, leaf = key.rpartition(".")
        node = OmegaConf.select(out, parent) if parent else out
        if node is not None and leaf in node:
            del node[leaf]
    return out
