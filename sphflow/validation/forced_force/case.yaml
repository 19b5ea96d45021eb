# A 20-degree wedge driven down at 5.05 m/s: the vertical force in the early entry against
# momentum theory (von Karman to Wagner).
title: forced entry, force
reference: momentum theory, von Karman (1929) to Wagner (1932)
data: null
figure: force
runs:
  quick: [[scene=wedge_forced, size=small]]
  full: [[scene=wedge_forced, size=medium]]
scores:
  error_force_theory:
    what: RMS distance of the force outside the von Karman - Wagner band, fraction of the largest Wagner force
    tolerance: {quick: 0.035, full: 0.03}
