# The seed paper's claim, "the result of the parallel program is the same as the serial one":
# the default wedge on one and on several threads, every stored value compared bit for bit.
title: thread determinism
reference: the run on one thread, bit for bit
data: null
figure: determinism
scoring: bitwise
runs:
  quick: [[scene=wedge, size=tiny, threads=1], [scene=wedge, size=tiny, threads=2]]
  full: [[scene=wedge, size=small, threads=1], [scene=wedge, size=small, threads=2], [scene=wedge, size=small, threads=3]]
scores:
  values_differing:
    what: stored values (every variable of particles.nc and series.nc) that differ from the one-thread run's
    tolerance: {quick: 0, full: 0}
