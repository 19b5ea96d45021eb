# @package _global_
# Convergence at scale: the 20-degree default drop and Yettou's 25-degree drop from 2,500 to a
# million particles (about 45 minutes on 2 cores, most of it the two million-particle runs).
# Then: sphflow-analyze error <sweep dir> --error error_velocity_theory   (both scenes)
#       sphflow-analyze error <sweep dir> --error error_velocity_rms      (Yettou, experiment)
#       python analysis/convergence_scale.py <sweep dir>   (each run against the finest one,
#                                                           the time per fluid particle-step)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene: wedge,wedge_yettou
      size: 2500,10000,40000,160000,1000000
output:
  progress: "off"
  dt: 0.01
