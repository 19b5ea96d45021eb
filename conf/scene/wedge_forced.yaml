# A rigid wedge driven down at constant speed v0: the slamming force of a prescribed motion.
# The wedge scene (wedge.yaml) with the keys that differ.
defaults:
  - wedge
  - _self_

name: wedge_forced
motion: forced      # constant speed v0, no dynamics
