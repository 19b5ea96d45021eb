# The free-falling 25-degree wedge of Yettou, Desrochers & Champoux (2006): its downward
# velocity from first contact to 40 ms against the drop test's.
title: 25-degree wedge drop
reference: Yettou et al. (2006), drop test, velocity history
data: wedge_yettou2006_25deg_velocity.csv
figure: velocity
runs:
  quick: [[scene=wedge_yettou, size=small]]
  full: [[scene=wedge_yettou, size=medium]]
scores:
  error_velocity_rms:
    what: RMS of the velocity's difference from the experiment over 0-40 ms, fraction of v0
    tolerance: {quick: 0.055, full: 0.05}
