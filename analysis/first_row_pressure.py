"""The pressure the fluid particles next to a wedge's side carry, against the surface records'
interpolation, in similarity variables: is a low or flat peak the interpolation's or the
particles'?

For each snapshot time of a forced entry's `particles.nc` (default 0.02 and 0.03 s), the fluid
particles within BAND x dx of the right side (the line through the right-hand stations of
`surface.nc`, on the water's side), binned by dx along the side: the largest bin mean of
Cp = p / (0.5 rho0 V^2) and its height eta = z / (V t); beside it, the largest Cp of the
surface record nearest in time and its eta. Prints one line per time and band.

    python analysis/first_row_pressure.py RUN_DIR [T ...]

RESULTS.md, "The kernel's h / dx and the slamming peak; the small wedge's jets".
"""

import sys

import numpy as np

from sphflow.core.fields import FLUID
from sphflow.store import open_particles, open_surface

BANDS = (1.0, 1.5, 2.5)


def right_side(surface, k):
    """The right side's stations of record k: s, x, y, z, p (arrays along the side)."""
    right = np.flatnonzero(surface["side"].values > 0)
    s = surface["s"].values[right]
    x, y, z, p = (surface[v].values[k, right] for v in ("x", "y", "z", "p"))
    return s, x, y, z, p


def first_rows(x, y, p, s, sx, sy, sz, band, dx):
    """Bin means of the fluid pressure within band x dx of the side, by dx along it: (z of the
    bin centres, mean p, number of particles used)."""
    origin = np.array([sx[0], sy[0]])
    along = np.array([sx[-1] - sx[0], sy[-1] - sy[0]])
    along /= np.hypot(*along)
    normal = np.array([along[1], -along[0]])
    rx, ry = x - origin[0], y - origin[1]
    s_p = s[0] + rx * along[0] + ry * along[1]
    d = rx * normal[0] + ry * normal[1]
    on_side = (s_p > s[0]) & (s_p < s[-1])
    if np.median(d[on_side & (np.abs(d) < 3.0 * dx)]) < 0.0:
        d = -d  # the water is on the other side of this normal
    near = on_side & (d > 0.0) & (d < band * dx)
    edges = np.arange(s[0], s[-1] + dx, dx)
    which = np.digitize(s_p[near], edges) - 1
    sums = np.bincount(which, weights=p[near], minlength=edges.size)[:edges.size - 1]
    counts = np.bincount(which, minlength=edges.size)[:edges.size - 1]
    centres = 0.5 * (edges[1:] + edges[:-1])
    z = np.interp(centres, s, sz)
    with np.errstate(invalid="ignore"):
        return z, sums / counts, int(near.sum())


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        sys.exit(__doc__)
    run = argv[0]
    times = [float(t) for t in argv[1:]] or [0.02, 0.03]
    with open_particles(run) as parts, open_surface(run) as surface:
        a = surface.attrs
        V, dx, rho0, t0 = a["v0"], a["dx"], a["rho0"], a["t_contact"]
        fluid = parts["kind"].values == FLUID
        for t in times:
            k = int(np.argmin(np.abs(parts["time"].values - t)))
            ks = int(np.argmin(np.abs(surface["time"].values - t)))
            tp, ts = float(parts["time"].values[k]), float(surface["time"].values[ks])
            x, y, p = (parts[v].values[k][fluid] for v in ("x", "y", "p"))
            s, sx, sy, sz, sp = right_side(surface, ks)
            q = 0.5 * rho0 * V * V
            for band in BANDS:
                z, pm, n = first_rows(x, y, p, s, sx, sy, sz, band, dx)
                j = int(np.nanargmax(pm))
                print(f"t = {tp:.4f} s, fluid within {band:g} dx of the side ({n} particles): "
                      f"Cp_max {pm[j] / q:.2f} at eta {z[j] / (V * (tp - t0)):.3f}")
            j = int(np.argmax(sp))
            print(f"t = {ts:.4f} s, surface.nc (interpolated at the wall): "
                  f"Cp_max {sp[j] / q:.2f} at eta {sz[j] / (V * (ts - t0)):.3f}")


if __name__ == "__main__":
    main()
