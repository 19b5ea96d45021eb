# Water at rest in a tank for 1 s: the pressure in the lower half against rho0 g (H - y).
title: hydrostatic tank
reference: hydrostatics, p = rho0 g (H - y)
data: null
figure: hydrostatic
runs:
  quick: [[scene=hydrostatic, size=tiny]]
  full: [[scene=hydrostatic, size=small]]
scores:
  error_pressure_rms:
    what: RMS of the pressure's difference from rho0 g (H - y) in the lower half after 1 s, fraction of rho0 g H
    tolerance: {quick: 0.03, full: 0.03}
