"""Each validation figure draws its runs: a PNG whose panels are not empty."""

import shutil

import numpy as np
import pytest
from PIL import Image

from sphflow.validation.figures import DRAW, draw
from tests.helpers import completed_run


def _ink(path):
    """The fraction of non-white pixels in the top and the bottom half of a PNG."""
    a = np.asarray(Image.open(path).convert("L"), dtype=float)
    half = a.shape[0] // 2
    return [(a[:half] < 250).mean(), (a[half:] < 250).mean()]


@pytest.fixture(scope="module")
def forced(tmp_path_factory):
    return completed_run(tmp_path_factory.mktemp("forced"), "scene=wedge_forced",
                         "size=tiny", "t_end=0.01")


@pytest.fixture(scope="module")
def tank(tmp_path_factory):
    return completed_run(tmp_path_factory.mktemp("tank"), "scene=hydrostatic", "size=tiny",
                         "t_end=0.02")


@pytest.mark.parametrize("figure, runs", [("force", "forced"), ("velocity", "forced"),
                                          ("hydrostatic", "tank"), ("determinism", "forced")])
def test_a_figure_draws_its_runs(figure, runs, request, tmp_path):
    run = request.getfixturevalue(runs)
    dirs = [run]
    if figure == "determinism":
        copy = tmp_path / "copy"
        shutil.copytree(run, copy, copy_function=shutil.copyfile)
        dirs.append(copy)
    draw(figure, dirs, tmp_path / f"{figure}.png")
    top, bottom = _ink(tmp_path / f"{figure}.png")
    assert top > 0.02 and bottom > 0.005


def test_every_figure_a_case_may_name_has_a_drawing():
    from sphflow.validation import FIGURES

    assert set(FIGURES) == set(DRAW)
