"""The validation cases of sphflow/validation/: each loads, names its data and figure, and its
runs are valid sphflow commands; a score passes at or below its tolerance only."""

import math

import pytest

from sphflow.config import run_spec
from sphflow.validation import FIGURES, TIERS, _check, load_cases


def test_the_cases_are_those_the_readme_cites_in_its_order():
    assert list(load_cases()) == ["wedge_theory", "yettou_drop", "forced_force",
                                  "zhao_faltinsen_20deg", "zhao_faltinsen_30deg", "buchner_p1",
                                  "dam_break_front", "hydrostatic", "thread_determinism"]


@pytest.mark.parametrize("name", list(load_cases()))
def test_every_run_of_a_case_is_a_valid_sphflow_command(name):
    case = load_cases()[name]
    assert case.figure in FIGURES
    for tier in TIERS:
        for overrides in case.runs[tier]:
            run_spec(overrides)  # a bad key or value raises ConfigError
        for score in case.scores:
            assert case.tolerance(score, tier) >= 0
    assert all(c.startswith("sphflow ") for c in case.commands("full"))


def test_a_quick_tolerance_is_never_tighter_than_the_full_target():
    for case in load_cases().values():
        for score in case.scores:
            assert case.tolerance(score, "quick") >= case.tolerance(score, "full"), \
                (case.name, score)


def test_a_score_passes_at_or_below_its_tolerance_and_a_missing_one_fails():
    case = load_cases()["yettou_drop"]
    tol = case.tolerance("error_velocity_rms", "full")
    assert case.verdict("error_velocity_rms", tol, "full") == "pass"
    assert case.verdict("error_velocity_rms", 0.5 * tol, "full") == "pass"
    assert case.verdict("error_velocity_rms", 1.01 * tol, "full") == "fail"
    assert case.verdict("error_velocity_rms", None, "full") == "fail"
    assert case.verdict("error_velocity_rms", math.nan, "full") == "fail"


GOOD = {"title": "t", "reference": "r", "figure": "velocity", "data": None,
        "runs": {"quick": [["scene=wedge"]], "full": [["scene=wedge"]]},
        "scores": {"error_x": {"what": "w", "tolerance": {"quick": 0.1, "full": 0.1}}}}


@pytest.mark.parametrize("key, value, named", [
    ("figure", "nonsense", "figure"),
    ("scoring", "eyeball", "scoring"),
    ("data", "missing.csv", "data"),
    ("runs", {"quick": [["scene=wedge"]]}, "runs"),
    ("scores", {"error_x": {"what": "w", "tolerance": {"full": 0.1}}}, "scores.error_x"),
])
def test_a_bad_case_file_is_refused_naming_the_case_and_the_key(key, value, named):
    assert _check("mine", GOOD).name == "mine"
    with pytest.raises(ValueError, match=rf"validation case mine: {named} must be"):
        _check("mine", {**GOOD, key: value})
