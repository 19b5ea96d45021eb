# @package _global_
# Known remedies on the extreme wedge cases: density diffusion (solver.delta) and the tensile
# correction (solver.tensile, artificial stress) on and off, at a near-flat and a normal deadrise,
# at the experiment's and at four times its impact speed, run on into the thin jets (60 ms).
# Then: sphflow-analyze spacing <sweep dir>   (clumping, status and errors per job)
#       sphflow-analyze stability <sweep dir>
defaults:
  - override /scene: wedge
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene.deadrise: 5,20
      scene.v0: 5.05,20
      solver.delta: 0,0.1
      solver.tensile: 0,0.2
size: small
t_end: 0.06
output:
  dt: 0.005
  progress: "off"
