"""The checks before a run: the command line, the thread pool and the plan of a run."""

import pytest

from sphflow import preflight
from sphflow.config import ConfigError, run_spec
from sphflow.preflight import UsageError, check_command_line, max_threads, plan


def test_max_threads_reads_sweeps_and_ranges():
    assert max_threads(["threads=1,2,16"]) == 16
    assert max_threads(["threads=range(1,5)"]) == 4
    assert max_threads(["size=tiny"]) == 0


@pytest.mark.parametrize("overrides, key", [
    (["+nonsense=1"], "nonsense"), (["+scene.nosuch=2"], "scene.nosuch"),
    (["++output.nosuch=3"], "output.nosuch"), (["solver.kernl=cubic"], "solver.kernl")])
def test_unknown_keys_are_refused_however_they_are_written(overrides, key):
    with pytest.raises(UsageError, match=f"unknown key '{key}'"):
        check_command_line(overrides, multirun=False, output=False)


def test_known_keys_may_be_forced_and_named_experiments_added():
    assert check_command_line(["++solver.cfl=0.2"], multirun=False, output=False) is not None
    assert check_command_line(["+experiment=deadrise"], multirun=True, output=False) is None
    with pytest.raises(UsageError, match="experiment=nosuch is not known"):
        check_command_line(["+experiment=nosuch"], multirun=True, output=False)


def test_the_plan_of_a_run_is_computed_once(monkeypatch):
    calls = []
    make = preflight._make_plan
    monkeypatch.setattr(preflight, "_make_plan", lambda spec: calls.append(spec) or make(spec))
    overrides = ["scene=hydrostatic", "size=1234", "solver.cfl=0.2"]
    checked = check_command_line(overrides, multirun=False, output=False)
    assert plan(run_spec(overrides)) is checked  # the job reuses the command line's plan
    assert len(calls) == 1
    assert checked.params.cfl == 0.2 and checked.t_end == 1.0  # the scene's default end time


def test_a_plan_checks_the_values_that_need_the_scene():
    with pytest.raises(ConfigError) as err:
        plan(run_spec(["scene=hydrostatic", "t_end=1e-9"]))
    assert err.value.key == "t_end" and "time step" in str(err.value)


def test_a_checkpoint_from_before_a_later_key_resumes_at_its_old_value():
    from types import SimpleNamespace

    from omegaconf import OmegaConf

    from sphflow.config import LATER_KEYS

    spec = run_spec(["scene=wedge", "size=tiny"])
    old = OmegaConf.create(spec.config_yaml)
    for key in LATER_KEYS:
        parent, _, leaf = key.rpartition(".")
        del old[parent][leaf]
    saved = SimpleNamespace(config=OmegaConf.to_yaml(old), t=0.0)
    # a later key whose default is not the value of old (cfl_speed: relative since
    # 2026-12-15) is pinned to the old one, as a changed default is
    pinned = preflight.pinned_values(saved, spec, given={"resume": None})
    assert pinned == ["solver.cfl_speed=absolute"]
    assert preflight.resume_conflict(saved, spec) is not None
    spec = run_spec(["scene=wedge", "size=tiny", *pinned])
    assert preflight.resume_conflict(saved, spec) is None
    changed = run_spec(["scene=wedge", "size=tiny", "solver.shifting=1", *pinned])
    assert "solver.shifting=1.0 is not allowed" in preflight.resume_conflict(saved, changed)


def test_a_resumed_run_keeps_its_own_value_of_a_default_that_changed_since():
    from types import SimpleNamespace

    from omegaconf import OmegaConf

    spec = run_spec(["scene=wedge", "size=tiny"])
    old = OmegaConf.create(spec.config_yaml)
    old.solver.cfl = 0.25  # the default before 2026-12-15
    old.solver.kernel = "cubic"
    saved = SimpleNamespace(config=OmegaConf.to_yaml(old), t=0.0)
    pinned = preflight.pinned_values(saved, spec, given={"resume": None})
    assert sorted(pinned) == ["solver.cfl=0.25", "solver.kernel=cubic"]
    assert preflight.resume_conflict(saved, spec) is not None
    assert preflight.resume_conflict(saved, run_spec(["scene=wedge", "size=tiny", *pinned])) \
        is None
    # a key the command line names is not pinned: the conflict check decides
    assert preflight.pinned_values(saved, spec, given={"solver.cfl": None}) == \
        ["solver.kernel=cubic"]


def test_a_buchner_checkpoint_from_before_free_slip_resumes_with_the_walls_it_had():
    from types import SimpleNamespace

    from omegaconf import OmegaConf

    spec = run_spec(["scene=dam_break_buchner", "size=tiny"])
    old = OmegaConf.create(spec.config_yaml)
    del old.solver["wall_alpha"]  # the keys came later: read as null and full
    del old.solver["wall_viscosity"]
    old.scene.wall_height = 1.5  # the default before free slip
    saved = SimpleNamespace(config=OmegaConf.to_yaml(old), t=0.0)
    pinned = preflight.pinned_values(saved, spec, given={"resume": None})
    assert sorted(pinned) == ["scene.wall_height=1.5", "solver.wall_viscosity=full"]
    resumed = run_spec(["scene=dam_break_buchner", "size=tiny", *pinned])
    assert preflight.resume_conflict(saved, resumed) is None
