# As at 20 degrees, at 30: the peak's place converges slowly (as about dx^0.3; issue 32,
# variable resolution, is the lever).
title: slamming peak, 30 degrees
reference: Zhao & Faltinsen (1993), similarity solution
data: wedge_zhao_faltinsen1993_similarity.csv
figure: pressure
runs:
  quick: [[scene=wedge_forced, scene.gravity=false, scene.deadrise=30, size=medium]]
  full: [[scene=wedge_forced, scene.gravity=false, scene.deadrise=30, size=large]]
scores:
  error_cp_max:
    what: the peak's height Cp_max = p / (0.5 rho V^2), |relative error|
    tolerance: {quick: 0.4, full: 0.15}
  error_eta_max:
    what: the peak's place eta_max = z / (V t), |relative error|
    tolerance: {quick: 0.3, full: 0.15}
