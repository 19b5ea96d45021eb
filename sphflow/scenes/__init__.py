"""Scenes: particle layouts, reference speeds, observables, checks and reference scores.

A scene is chosen by its config (``conf/scene/<name>.yaml``), whose ``_target_`` names the
class; ``make_scene`` builds it from a validated run.
"""

from hydra.utils import get_class


def make_scene(target, params):
    """The scene of class ``target`` ("module.Class", the config's ``_target_``) with its
    keyword arguments ``params`` (the other keys of the scene config)."""
    return get_class(target)(**params)
