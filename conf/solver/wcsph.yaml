# Weakly-compressible SPH of the seed paper: continuity, momentum with Monaghan viscosity, Tait EOS.
kernel: wendland   # wendland (Wendland C2) | cubic (cubic B-spline); support 2h
h_dx: 1.3          # smoothing length over particle spacing
cfl: 0.5           # dt = cfl * min(h / (c0 + speed), sqrt(h / |a|)); 0.5: the errors of 0.25 in half the time (+experiment=cfl), half the stability limit (1.0-1.2)
cfl_speed: relative  # the speed added to c0: relative (the pairs' largest approach max |mu_ij|, Monaghan 1992, DualSPHysics) | absolute (max(|v|, |mu_ij|), the rule before 2026-12-15)
c0_factor: 10.0    # sound speed = c0_factor * the scene's reference speed
c0: null           # explicit sound speed in m/s (overrides c0_factor)
alpha: 0.1         # Monaghan artificial viscosity
wall_alpha: null   # the same between fluid and walls or bodies; null = alpha
wall_viscosity: null  # the scene's (dam_break_buchner: normal; the others: full) | full (the viscosity of a fluid-wall pair on all of v_ij: a friction along the walls) | normal (tank walls: on v_ij's part along the wall's normal only, free slip; bodies keep full)
delta: 0.1         # density diffusion (Molteni & Colagrossi 2009, hydrostatic part removed); 0 = off (the paper)
rho0: 1000.0       # reference density, kg/m^3
shifting: 0.0      # particle shifting (Sun et al. 2017 form, free surface respected): dr = -C h |u| dt sum [1 + 0.2 (W/W(dx))^4] grad W V; C here; 0 = off (compiled out)
shifting_speed: local  # the shifting's speed: local (each particle's |u|, Skillen et al. 2013) | max (the flow's largest, Sun et al. 2017)
shifting_walls: shift  # shift (every fluid particle) | hold (a fluid particle with a wall or body particle within its support is not shifted: quieter wedge gauges than shift, analysis/RESULTS.md)
tensile: 0.0       # tensile correction: artificial stress eps under negative pressure (Monaghan 2000; 0.2 typical); 0 = off
parallel: strips   # strips (the paper's: pairs once, strips by colour; the faster here) | gather (each particle sums its neighbours) | blocks (strips cut into blocks: 4 colours, more parallel work for many threads)
strip_factor: 1.5  # strips and blocks: height H > 2 s h, i.e. floor(s) + 1 cell rows of 2h
block_width: 8     # blocks: cell columns (of 2h) per block, at least 2
