import numpy as np
import pytest

from sphflow.config import scene_names
from sphflow.core.eos import tait_b
from sphflow.core.fields import FLUID, WALL
from sphflow.scenes.base import (Lattice, Scene, _wall_edges, hydrostatic_density,
                                 spacing_for_count, wall_behind, wall_count, wall_layers)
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
    n, n_fluid = parts.n, parts.n_fluid
    parts.release_arrays()  # what a run does once its stepper holds a copy
    assert (parts.x, parts.kind, parts.n, parts.n_fluid) == (None, None, n, n_fluid)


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


def _distance_to_segment(px, py, a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    t = np.clip(((px - a[0]) * (b[0] - a[0]) + (py - a[1]) * (b[1] - a[1])) /
                np.sum((b - a) ** 2), 0.0, 1.0)
    return np.hypot(px - a[0] - t * (b[0] - a[0]), py - a[1] - t * (b[1] - a[1]))


def test_a_straight_wall_is_layers_of_even_spacing_ending_half_a_spacing_in():
    dx = 0.1
    x, y, share = wall_behind([(0.0, 0.0), (1.0, 0.0)], dx, 3)  # wall above (on the left)
    assert x.size == 30 and np.allclose(share, 0.1)
    for k in range(3):
        row = np.sort(x[np.isclose(y, (k + 0.5) * dx)])
        np.testing.assert_allclose(row, (np.arange(10) + 0.5) * dx)
    assert wall_count([(0.0, 0.0), (1.0, 0.0)], dx, 3) == 30


@pytest.mark.parametrize("deadrise", [5.0, 20.0, 30.0, 45.0, 60.0, 80.0])
def test_a_wedge_wall_has_a_particle_under_the_keel_in_every_layer(deadrise):
    dx, layers = 0.01, 3
    tb = np.tan(np.radians(deadrise))
    surface = [(-0.3, 0.3 * tb), (0.0, 0.0), (0.3, 0.3 * tb)]
    x, y, share = wall_behind(surface, dx, layers)
    cos_b = np.cos(np.radians(deadrise))
    for k in range(layers):  # the layers meet on the centreline, (k + 1/2) dx from each side
        assert np.any(np.isclose(x, 0.0, atol=1e-12) & np.isclose(y, (k + 0.5) * dx / cos_b))
    depth = np.minimum(_distance_to_segment(x, y, surface[0], surface[1]),
                       _distance_to_segment(x, y, surface[1], surface[2]))
    assert depth.min() > 0.49 * dx and depth.max() < layers * dx  # inside the wall
    gaps = np.hypot(x[:, None] - x[None], y[:, None] - y[None]) + 9 * np.eye(x.size)
    assert gaps.min() >= 0.5 * dx  # the arms of a sharp keel are thinned, never overlapping
    assert gaps.min(axis=1).max() < 1.3 * dx  # and every particle has a near neighbour
    if deadrise <= 60.0:  # the arms never come near each other: nothing merged
        n_layer = [np.sum(np.isclose(depth, (k + 0.5) * dx, atol=1e-9)) for k in range(layers)]
        assert sum(n_layer) == x.size and all(n % 2 == 1 for n in n_layer)  # 2 arms + corner
    unmerged = sum(n * step for *_, n, step in _wall_edges(surface, dx, layers, False))
    assert share.sum() == pytest.approx(unmerged, rel=1e-12)  # merging keeps the volume
    np.testing.assert_allclose(np.sort(x), np.sort(-x), atol=1e-12)  # symmetric
    assert np.all(share > 0.6 * dx) and wall_count(surface, dx, layers) == x.size


def test_a_closed_wall_covers_every_corner_and_refuses_a_body_thinner_than_itself():
    dx = 0.1
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]  # counter-clockwise: wall inside
    x, y, _ = wall_behind(square, dx, 2, closed=True)
    for k in range(2):
        d = (k + 0.5) * dx
        for cx, cy in ((d, d), (1 - d, d), (1 - d, 1 - d), (d, 1 - d)):
            assert np.any(np.isclose(x, cx) & np.isclose(y, cy)), (k, cx, cy)
    assert wall_count(square, dx, 2, closed=True) == x.size
    with pytest.raises(ValueError, match="thinner"):
        wall_behind(square, 0.3, 3, closed=True)
