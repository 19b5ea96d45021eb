# @package _global_
# The spread of a forced entry's similarity scores (Cp_max, eta_max against Zhao & Faltinsen)
# over the phase of the wedge's particle lattice against the water's: the keel starts 0 to
# 7 mm above the calm surface (within one spacing at size=medium, dx = 7.5 mm; the contact
# time follows, t_contact = drop_height / v0), 20 and 30 deg, 16 runs, 5.5 min on 2 cores.
# At another size give drop heights within its spacing (series.nc's dx), e.g. size=large
# scene.drop_height=0,0.0005,...,0.0035. Then
#   sphflow-analyze pressure <sweep dir>
# writes pressure_ensemble.csv: per deadrise, the runs' mean and standard deviation of
# Cp_max and eta_max and the peak of their mean profile (analysis/RESULTS.md, "The spread
# of the similarity scores over the lattice's phase").
defaults:
  - override /scene: wedge_forced
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      scene.deadrise: 20,30
      scene.drop_height: 0,0.001,0.002,0.003,0.004,0.005,0.006,0.007
scene:
  gravity: false
size: medium
output:
  progress: "off"
