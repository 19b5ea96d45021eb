# @package _global_
# Deadrise x impact speed x CFL of the free-falling wedge: which cases stay stable.
# Unstable jobs stop with status=unstable and the reason; the others go on.
# Then: sphflow-analyze report <sweep dir>
defaults:
  - override /scene: wedge
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene.deadrise: 5,10,20,45
      scene.v0: 5.05,10,20
      solver.cfl: 0.25,0.5,1.5
size: tiny
output:
  progress: "off"
