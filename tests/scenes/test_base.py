import numpy as np
import pytest

from sphflow.config import scene_names
from sphflow.core.eos import tait_b
from sphflow.core.fields import FLUID, WALL
from sphflow.scenes.base import Lattice, Scene, hydrostatic_density, spacing_for_count, wall_layers
from tests.helpers import scene as make_scene


def test_wall_layers_cover_the_kernel_support():
    assert wall_layers(1.3) == 3
    assert wall_layers(1.0) == 2
    assert wall_layers(1.6) == 4


def test_lattice_positions_are_square_centres():
    x, y = Lattice(0.0, 1.0, 3, 2, FLUID).positions(0.5)
    np.testing.assert_allclose(sorted(set(x)), [0.25, 0.75, 1.25])
    np.testing.assert_allclose(sorted(set(y)), [1.25, 1.75])


@pytest.mark.parametrize("name", scene_names())
@pytest.mark.parametrize("target", [2_000, 10_000, 51_800])
def test_particle_count_is_within_two_percent(name, target):
    scene = make_scene(name)
    assert isinstance(scene, Scene)
    layers = wall_layers(1.3)
    dx = scene.spacing(target, layers)
    assert abs(scene.count(dx, layers) - target) <= 0.02 * target
    parts, body = scene.build(dx, layers, 1000.0, tait_b(1000.0, 20.0))
    assert parts.n == scene.count(dx, layers)
    assert 0 < parts.n_fluid < parts.n
    assert np.any(parts.kind == WALL)
    assert (body is None) == (not name.startswith("wedge"))  # only the wedges have a body


@pytest.mark.parametrize("name", scene_names())
def test_every_scene_declares_what_it_adds_to_a_run(name):
    scene = make_scene(name)
    assert scene.v_ref() > 0 and scene.default_t_end > 0 and scene.default_output_dt > 0
    for obs in scene.observers():
        assert obs.variables and all(len(meta) == 2 for meta in obs.variables.values())
    assert isinstance(scene.checks(), list) and isinstance(scene.driven, bool)
    assert scene.driven == (name == "wedge_forced")


def test_spacing_refuses_an_impossible_count():
    with pytest.raises(ValueError, match="within 2%"):
        spacing_for_count(lambda dx: 4 if dx > 0.5 else 400, 40, 1.0)


def test_hydrostatic_density_gives_hydrostatic_tait_pressure():
    b = tait_b(1000.0, 30.0)
    y = np.linspace(0, 0.5, 11)
    rho = hydrostatic_density(y, 0.5, 1000.0, b, 9.81)
    p = b * ((rho / 1000.0) ** 7 - 1)
    np.testing.assert_allclose(p, 1000.0 * 9.81 * (0.5 - y), rtol=1e-10, atol=1e-8)


def test_fluid_and_walls_never_overlap():
    scene = make_scene("dam_break")
    dx = scene.spacing(2000, 3)
    parts, _ = scene.build(dx, 3, 1000.0, tait_b(1000.0, 20.0))
    pts = np.round(np.c_[parts.x, parts.y] / dx, 6)
    assert len({tuple(p) for p in pts}) == parts.n
