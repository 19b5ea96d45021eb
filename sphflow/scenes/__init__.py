"""Scenes: particle layouts, reference speeds, observables and reference scores."""

from .dam_break import DamBreak
from .hydrostatic import Hydrostatic

SCENES = {cls.name: cls for cls in (Hydrostatic, DamBreak)}


def make_scene(name, **params):
    """The scene called ``name`` with its geometry parameters."""
    return SCENES[name](**params)
