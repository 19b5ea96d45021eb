# @package _global_
# Free-falling wedges at four deadrise angles against momentum theory (the seed paper's Fig. 5
# and beyond). Then: sphflow-analyze velocity <sweep dir>
defaults:
  - override /scene: wedge
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene.deadrise: 10,20,30,45
output:
  progress: "off"
