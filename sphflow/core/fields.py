"""Row indices of the per-particle field arrays (struct of arrays as rows of one 2D array).

``f`` (float64, NF x N) holds the fields that move with the particles and are reordered by the
cell sort; ``w`` (float64, NW x N) holds work fields recomputed every step (not reordered);
``ik`` (int64, NI x N) holds integer fields (reordered).
"""

# f: float fields. The cell sort gathers rows [0, REORDER_STEP) at the start of a step and rows
# [0, REORDER_HALF) at the half step; the others are rewritten before they are read (X0..RHO0
# by the half-step sort's predictor, DRHO by every evaluation), so they need not follow the
# particles.
X, Y, U, V, RHO, AX, AY, M, X0, Y0, U0, V0, RHO0, DRHO = range(14)
NF = 14
REORDER_STEP = 8  # X .. M: the state, and AX, AY (walls' and bodies' own accelerations)
REORDER_HALF = 13  # plus X0 .. RHO0, the start-of-step copies the corrector needs
# w: per-step work fields
# pressure, p / rho^2, per-particle max |mu_ij| (viscous dt limit), artificial stress R / rho^2
P, PR, VMAX_MU, TR = range(4)
NW = 4
# ik: reordered integer fields
KIND, PID = range(2)
NI = 2

FLUID, WALL, BODY = 0, 1, 2
