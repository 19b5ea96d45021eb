import numpy as np
import pytest

from sphflow.core.eos import tait_b
from sphflow.core.fields import FLUID, WALL
from sphflow.scenes import SCENES, make_scene
from sphflow.scenes.base import Block, hydrostatic_density, spacing_for_count, wall_layers


def test_wall_layers_cover_the_kernel_support():
    assert wall_layers(1.3) == 3
    assert wall_layers(1.0) == 2
    assert wall_layers(1.6) == 4


def test_block_positions_are_cell_centres():
    x, y = Block(0.0, 1.0, 3, 2, FLUID).positions(0.5)
    np.testing.assert_allclose(sorted(set(x)), [0.25, 0.75, 1.25])
    np.testing.assert_allclose(sorted(set(y)), [1.25, 1.75])


@pytest.mark.parametrize("name", sorted(SCENES))
@pytest.mark.parametrize("target", [2_000, 10_000, 51_800])
def test_particle_count_is_within_two_percent(name, target):
    scene = make_scene(name)
    layers = wall_layers(1.3)
    dx = scene.spacing(target, layers)
    assert abs(scene.count(dx, layers) - target) <= 0.02 * target
    parts = scene.particles(dx, layers, 1000.0, tait_b(1000.0, 20.0), True)
    assert parts.n == scene.count(dx, layers)
    assert 0 < parts.n_fluid < parts.n
    assert np.all(parts.kind[parts.n_fluid:] == WALL) or np.any(parts.kind == WALL)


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
    parts = scene.particles(dx, 3, 1000.0, tait_b(1000.0, 20.0), True)
    pts = np.round(np.c_[parts.x, parts.y] / dx, 6)
    assert len({tuple(p) for p in pts}) == parts.n
