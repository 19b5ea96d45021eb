# @package _global_
# The similarity peak of forced wedge entries (constant speed, no gravity) against resolution
# and the kernel's h / dx: 20 and 30 deg, 51,800 and 200,000 particles, h_dx 1.3 (the default)
# and 2.0 (a smaller peak excess at 51,800 particles, a peak that falls through the reference
# at 400,000: analysis/RESULTS.md, "The kernel's h / dx and the slamming peak"). About 12 min
# on 2 cores (size=400000 in place of the sizes: 30 min). Then:
#   python analysis/peak_convergence.py OUT_DIR <sweep dir>/*
defaults:
  - override /scene: wedge_forced
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene.deadrise: 20,30
      size: medium,large
      solver.h_dx: 1.3,2.0
scene:
  gravity: false
output:
  progress: "off"
