"""Particles of their own size (issue 32's first piece): a smoothing length per particle.

A pair (i, j) of particles with smoothing lengths h_i and h_j uses their mean,
h_ij = (h_i + h_j) / 2, for everything in the pair that depends on h (``rates.pair_loop_at``):
the kernel and its gradient, the support 2 h_ij, the eta^2 = 0.01 h_ij^2 and the h of mu_ij,
the viscosity's and the density diffusion's factors (alpha c0 h_ij, 2 delta h_ij c0) and the
tensile correction's and the shifting's 1/W(dx_ij) = (h_ij / h)^2 / W(dx) (in 2D a kernel's
value at a fixed r / h goes as 1/h^2). The mean is symmetric, so a pair's terms are the same
seen from both of its particles and its forces are equal and opposite: momentum is conserved
to round-off. (Oger et al. 2006 ran wedge entries with a variable smoothing length and this
mean.) The other symmetric form, the mean of the two kernels, stirred a still tank across a
change of size three times as much (docs/record; ``analysis/prototypes/varh_mean_kernel.patch``).

Built: the pair loops' form (``rates.fluid_rates``, ``strips.fluid_rates_strips`` and
``fluid_rates_blocks`` with the literal ``varh`` and the particles' ``hs``; with every h_i
equal to the run's h each gives bitwise its uniform loop's rates), the walls' and bodies'
pressure (``rates.wall_pressure``, the same literal: a wall-fluid pair's kernel and support at
the mean h), the force on a body (``body.body_forces``, the same literal: each pair's force the
reaction of the fluid's), the gauges and the body's surface stations (``core.probe``, the same
literal: a point at the smallest h), the graded layout of a tank's water (``scenes.graded``),
``smoothing_lengths``, and the stepper's option (``Stepper(..., own_h=True)``: the h's after
every sort, the time step from the smallest; cells of about the smallest h, each with the reach
its pairs need). Measured (docs/record, "variable resolution"): an abrupt change of size stirs
a still tank; with wall layers at the spacing of the water beside them and about eight rows
graded from one spacing to the other, it stays as still as a uniformly fine tank
(``analysis/two_level_tank.py --walls``); a forced 30-degree wedge in a graded tank reads the
uniformly fine tank's pressure profile within 2.5% of Cp_max with 27-40% of its particles in
0.42-0.52 of the loop time (``analysis/refined_wedge.py``).

Not built yet (issue 32): the shifting's distances, the config's switch (``refine.*``) with the
scenes' regions and their wall and body layers at the local spacing
(``analysis/refined_wedge.py`` is the wedge's prototype), a grid per level (the stepper's cells
are the smallest h's everywhere, each with its own reach: ``cells.cell_reach``) and a time
step per level.
"""

import numba as nb

from .fields import M


@nb.njit(parallel=True, cache=True)
def smoothing_lengths(f, hdx, rho0, hs):
    """Each particle's smoothing length from its mass: h_i = hdx sqrt(m_i / rho0), its
    spacing in 2D being sqrt(m_i / rho0) (its area at the rest density), which it carries
    through every sort with its mass."""
    m = f[M]
    for i in nb.prange(m.size):
        hs[i] = hdx * (m[i] / rho0) ** 0.5
