# Yettou, Desrochers & Champoux (2006) drop test: deadrise 25 deg, measured velocity to 40 ms.
# Experiment: shared/reference/wedge_yettou2006_25deg_velocity.csv (copy in sphflow/data).
# The wedge scene (wedge.yaml) with the keys that differ.
defaults:
  - wedge
  - _self_

name: wedge_yettou
deadrise: 25.0         # degrees
reference: yettou2006  # score against the experiment
