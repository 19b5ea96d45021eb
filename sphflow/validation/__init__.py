"""Validation as code: each case is a folder of this package holding a ``case.yaml`` (its
title, its reference and the file of its data in ``sphflow/data/``, the ``sphflow`` runs of each
tier, the scores and their tolerances, and the figure it draws). ``sphflow-validate`` runs the
cases of a tier and writes ``validation.md`` and one figure per case (``__main__``).

A score is a run attribute that the scene computes against its reference (``Scene.score``:
``error_velocity_rms``, ``error_cp_max``, ...), read from the first run of the case; a case with
``scoring: bitwise`` instead counts the stored values of its later runs that differ from its
first run's. A score passes at or below its tier's tolerance; a score the run did not produce
(a run that failed, or ended before its window) fails.

Tiers: ``full`` (the sizes the README's figures come from; its tolerances are the physics
targets) and ``quick`` (small sizes, a few minutes in all: the CI's smoke test). A quick
tolerance guards against regressions: 1.5 times the quick score of 2026-12-21, rounded up, and
never tighter than the full tier's target.
"""

import math
import shlex
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml

TIERS = ("quick", "full")
SCORINGS = ("attributes", "bitwise")
FIGURES = ("velocity", "force", "pressure", "gauges", "front", "hydrostatic", "determinism")


@dataclass(frozen=True)
class Case:
    """One validation case, as its ``case.yaml`` says."""

    name: str  # the folder's name
    title: str
    reference: str
    data: str | None  # the reference data's file in sphflow/data/, or None (theory)
    figure: str
    scoring: str
    runs: dict  # tier -> list of override lists, one per run
    scores: dict  # score name -> {"what": ..., "tolerance": {tier: value}}

    def commands(self, tier):
        """The ``sphflow`` command of each run of ``tier``, as a user would type it."""
        return ["sphflow " + " ".join(shlex.quote(o) for o in run) for run in self.runs[tier]]

    def tolerance(self, score, tier):
        return float(self.scores[score]["tolerance"][tier])

    def verdict(self, score, value, tier):
        """"pass" when ``value`` is a number at or below the tolerance, else "fail"."""
        ok = value is not None and math.isfinite(value) and value <= self.tolerance(score, tier)
        return "pass" if ok else "fail"


def cases_dir():
    return Path(str(resources.files("sphflow.validation")))


def _check(name, entry):
    """A ``case.yaml``'s content as a Case, or ValueError naming the case and the bad key."""
    def bad(key, allowed):
        return ValueError(f"validation case {name}: {key} must be {allowed}")

    for key in ("title", "reference", "figure", "runs", "scores"):
        if key not in entry:
            raise bad(key, "given")
    if entry["figure"] not in FIGURES:
        raise bad("figure", "one of " + ", ".join(FIGURES))
    scoring = entry.get("scoring", "attributes")
    if scoring not in SCORINGS:
        raise bad("scoring", "one of " + ", ".join(SCORINGS))
    runs = entry["runs"]
    if set(runs) != set(TIERS) or not all(isinstance(r, list) and r for r in runs.values()):
        raise bad("runs", "a list of runs (override lists) for each of " + ", ".join(TIERS))
    for score, spec in entry["scores"].items():
        if set(spec.get("tolerance", {})) != set(TIERS) or not spec.get("what"):
            raise bad(f"scores.{score}", "given a 'what' and a tolerance for each of "
                      + ", ".join(TIERS))
    data = entry.get("data")
    if data is not None and not resources.files("sphflow").joinpath("data", data).is_file():
        raise bad("data", "a file of sphflow/data/")
    return Case(name, entry["title"], entry["reference"], data, entry["figure"], scoring,
                {t: [list(map(str, run)) for run in runs[t]] for t in TIERS},
                dict(entry["scores"]))


def load_cases():
    """Every case of the package, by name (its folder), in the order of ``CASE_ORDER``."""
    found = {}
    for folder in sorted(cases_dir().iterdir()):
        path = folder / "case.yaml"
        if path.is_file():
            found[folder.name] = _check(folder.name, yaml.safe_load(path.read_text()))
    order = [n for n in CASE_ORDER if n in found] + sorted(set(found) - set(CASE_ORDER))
    return {n: found[n] for n in order}


# the README's order: the seed paper's case first, the cheap checks last
CASE_ORDER = ("wedge_theory", "yettou_drop", "forced_force", "zhao_faltinsen_20deg",
              "zhao_faltinsen_30deg", "buchner_p1", "dam_break_front", "hydrostatic",
              "thread_determinism")
