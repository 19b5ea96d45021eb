import pytest

from sphflow.config import (SIZE_PRESETS, ConfigError, compose_config, parse_size, run_spec,
                            scene_names, validate)


def test_defaults_compose_and_validate():
    spec = run_spec()
    assert spec.scene == "wedge"
    assert spec.size == "small" and spec.n_target == SIZE_PRESETS["small"]
    assert spec.kernel == "wendland" and spec.h_dx == 1.3 and spec.cfl == 0.5
    assert spec.threads >= 1
    assert "scene:" in spec.config_yaml


def test_size_presets_and_integers():
    assert SIZE_PRESETS["medium"] == 51_800
    assert parse_size("tiny") == ("tiny", 2_000)
    assert parse_size(51800) == ("51800", 51_800)
    assert parse_size("12000") == ("12000", 12_000)


@pytest.mark.parametrize("value", [0, -5, 3.5, "big", True, 10**9])
def test_bad_sizes_are_refused(value):
    with pytest.raises(ConfigError, match="size"):
        parse_size(value)


def test_scene_names_come_from_conf():
    assert {"dam_break", "hydrostatic", "wedge", "wedge_yettou", "wedge_forced"} <= set(
        scene_names())


@pytest.mark.parametrize("override, key", [
    ("threads=0", "threads"),
    ("t_end=-1", "t_end"),
    ("output.dt=0", "output.dt"),
    ("solver.cfl=0", "solver.cfl"),
    ("solver.cfl=4.5", "solver.cfl"),
    ("solver.kernel=gauss", "solver.kernel"),
    ("solver.h_dx=0.5", "solver.h_dx"),
    ("solver.delta=-0.1", "solver.delta"),
    ("solver.tensile=-0.2", "solver.tensile"),
    ("solver.tensile=2", "solver.tensile"),
    ("solver.c0=-3", "solver.c0"),
    ("solver.wall_alpha=-0.1", "solver.wall_alpha"),
    ("solver.wall_viscosity=slippy", "solver.wall_viscosity"),
    ("solver.shifting_walls=slide", "solver.shifting_walls"),
    ("solver.shifting_speed=fast", "solver.shifting_speed"),
    ("solver.shifting=-1", "solver.shifting"),
    ("solver.shifting=21", "solver.shifting"),
    ("solver.cfl_speed=fast", "solver.cfl_speed"),
    ("solver.parallel=blocks solver.block_width=1", "solver.block_width"),
    ("solver.block_width=100001", "solver.block_width"),
    ("output.progress=loud", "output.progress"),
    ("output.series_stride=0", "output.series_stride"),
    ("scene=dam_break scene.column_width=-1", "scene.column_width"),
    ("scene.deadrise=0", "scene.deadrise"),
    ("scene.deadrise=90", "scene.deadrise"),
    ("scene.deadrise=-10", "scene.deadrise"),
    ("scene.mass=-94", "scene.mass"),
    ("scene.breadth=3.0", "scene.breadth"),
    ("scene.dof=roll", "scene.dof"),
    ("scene.motion=fly", "scene.motion"),
    ("scene=wedge_forced scene.v0=0", "scene.v0"),
])
def test_bad_values_name_their_key(override, key):
    with pytest.raises(ConfigError) as err:
        validate(compose_config(override.split()))
    assert err.value.key == key
    assert "\n" not in str(err.value)
    assert key in str(err.value) and "must be" in str(err.value)


def test_wall_viscosity_null_is_the_scene_s_choice_and_is_recorded_as_such():
    from omegaconf import OmegaConf

    for overrides, want in ((["scene=dam_break"], "full"), (["scene=wedge"], "full"),
                            (["scene=dam_break_buchner"], "normal"),
                            (["scene=dam_break_buchner", "solver.wall_viscosity=full"], "full"),
                            (["scene=dam_break", "solver.wall_viscosity=normal"], "normal")):
        spec = run_spec(overrides)
        assert spec.wall_viscosity == want, overrides
        # a checkpoint's config holds the value the run used, not null
        assert OmegaConf.create(spec.config_yaml).solver.wall_viscosity == want
    spec = run_spec(["solver.alpha=0.2"])
    assert spec.wall_alpha == 0.2  # null: the fluid's alpha
    assert run_spec(["solver.alpha=0.2", "solver.wall_alpha=0.05"]).wall_alpha == 0.05


def test_shifting_walls_defaults_to_shifting_every_particle_and_can_hold():
    assert run_spec([]).shifting_walls == "shift"
    spec = run_spec(["solver.shifting=4", "solver.shifting_walls=hold"])
    assert (spec.shifting, spec.shifting_walls) == (4.0, "hold")


def _experiments():
    from sphflow.config import conf_dir

    return sorted(p.stem for p in (conf_dir() / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("name", _experiments())
def test_every_experiment_s_sweep_composes_and_validates_at_each_value(name):
    """Each value a named experiment sweeps (``conf/experiment``) names a key the config has
    (Hydra refuses an unknown one) and gives a valid run: a typo in a sweep is found here, not
    an hour into it."""
    from hydra import compose, initialize_config_dir

    from sphflow.config import conf_dir, register

    register()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+experiment={name}"],
                      return_hydra_config=True)
    params = dict(cfg.hydra.sweeper.params)
    assert params, f"{name} sweeps nothing"
    for key, values in params.items():
        for value in str(values).split(","):
            run_spec([f"+experiment={name}", f"{key}={value}"])
