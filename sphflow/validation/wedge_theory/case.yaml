# The seed paper's case: a 20-degree wedge falling freely into the tank, its velocity against
# momentum theory (the band between von Karman's added mass and Wagner's).
title: 20-degree wedge, free fall
reference: momentum theory, von Karman (1929) to Wagner (1932)
data: null
figure: velocity
runs:
  quick: [[scene=wedge, size=small]]
  full: [[scene=wedge, size=medium]]
scores:
  error_velocity_theory:
    what: RMS distance of the velocity outside the von Karman - Wagner band, fraction of v0
    tolerance: {quick: 0.015, full: 0.015}
