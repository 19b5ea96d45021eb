# Buchner's (2002) dam break: the pressure history at gauge P1 (0.2 H up the downstream wall).
title: dam break, gauge P1
reference: Buchner (2002), pressure at P1
data: dambreak_buchner2002_P1_pressure.csv
figure: gauges
runs:
  quick: [[scene=dam_break_buchner, size=small]]
  full: [[scene=dam_break_buchner, size=medium]]
scores:
  error_gauge_arrival:
    what: the time p first exceeds 0.1 rho g H, |relative error|
    tolerance: {quick: 0.05, full: 0.05}
  error_gauge_plateau:
    what: the mean of p over T = t sqrt(g/H) = 3.3-5, |relative error|
    tolerance: {quick: 0.1, full: 0.1}
  error_gauge_first_peak:
    what: the largest p before T = 3.3, |relative error|
    tolerance: {quick: 0.15, full: 0.15}
