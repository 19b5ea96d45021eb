# @package _global_
# Resolution sweep of the 25-degree drop test: error against the experiment and wall time.
# Then: sphflow-analyze error <sweep dir>   (error_velocity_rms against wall_time_s, order in dx)
defaults:
  - override /scene: wedge_yettou
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      size: 2500,5000,10000,20000,40000
output:
  progress: "off"
