"""Scenes: particle layouts, reference speeds, observables and reference scores."""

from .dam_break import DamBreak
from .hydrostatic import Hydrostatic
from .wedge import Wedge

SCENES = {"hydrostatic": Hydrostatic, "dam_break": DamBreak, "wedge": Wedge,
          "wedge_yettou": Wedge, "wedge_forced": Wedge}


def make_scene(name, **params):
    """The scene called ``name`` (a file of conf/scene/) with its parameters."""
    return SCENES[name](**params)
