# Forced entry without gravity at constant speed: the similarity solution's pressure peak
# (its height Cp_max and its place eta_max = z / (V t)) at 20 degrees.
title: slamming peak, 20 degrees
reference: Zhao & Faltinsen (1993), similarity solution
data: wedge_zhao_faltinsen1993_similarity.csv
figure: pressure
runs:
  quick: [[scene=wedge_forced, scene.gravity=false, size=medium]]
  full: [[scene=wedge_forced, scene.gravity=false, size=400000]]
scores:
  error_cp_max:
    what: the peak's height Cp_max = p / (0.5 rho V^2), |relative error|
    tolerance: {quick: 0.65, full: 0.15}
  error_eta_max:
    what: the peak's place eta_max = z / (V t), |relative error|
    tolerance: {quick: 0.15, full: 0.15}
