"""Row indices of the per-particle field arrays (struct of arrays as rows of one 2D array).

``f`` (float64, NF x N) holds the fields that move with the particles and are reordered by the
cell sort; ``w`` (float64, NW x N) holds work fields recomputed every step (not reordered);
``ik`` (int64, NI x N) holds integer fields (reordered).
"""

# f: reordered float fields; X0..RHO0 hold the start-of-step state during a symplectic step
X, Y, U, V, RHO, AX, AY, DRHO, M, X0, Y0, U0, V0, RHO0 = range(14)
NF = 14
# w: per-step work fields
P, PR, VMAX_MU = range(3)  # pressure, p / rho^2, per-particle max |mu_ij| (viscous dt limit)
NW = 3
# ik: reordered integer fields
KIND, PID = range(2)
NI = 2

FLUID, WALL, BODY = 0, 1, 2
