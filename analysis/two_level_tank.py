"""Does water at rest stay at rest across a change of particle size? A hydrostatic tank whose
lower half has particles of half the spacing (the gather loop with a smoothing length per
particle, ``core.multires``), against the same tank uniformly coarse and uniformly fine.

    python analysis/two_level_tank.py --dx 0.01 --t-end 0.5 --bands 0,4,8
    python analysis/two_level_tank.py --t-end 0.5 --bands 0,4 --walls coarse,fine --no-uniform

For each tank: the largest fluid speed over the last half of the run in units of
sqrt(g D), the bottom row's mean pressure against rho0 g D, the fine particles that moved
more than a coarse spacing, and the loop's seconds. Walls are coarse everywhere (three layers),
or with ``--walls fine`` at the fine spacing beside the fine water (``graded``: and beside the
graded rows at theirs).
"""

import argparse
import math
import time

import numpy as np

G = 9.81
RHO0 = 1000.0
HDX = 1.3


def tank(dx, width, depth, fine_below=None, band=0, walls="coarse"):
    """Particles (x, y, m, kind) of a tank ``width`` x ``depth`` at spacing dx, the rows below
    ``fine_below`` at dx / 2 and then ``band`` rows whose spacing grows geometrically from
    dx / 2 to dx (each row its own spacing across the width, its mass rho0 times its area).
    ``walls``: ``coarse``, three layers at dx under and beside it; ``fine``, the walls beside
    the fine water (the floor, and the side walls below ``fine_below``) in six layers at
    dx / 2 (as thick as three coarse ones); ``graded``, those and the side walls beside each
    graded row at that row's spacing (as many layers as make 3 dx)."""
    from sphflow.core.fields import FLUID, WALL

    xs, ys, ms = [], [], []

    def put(px, py, area):
        xs.append(px)
        ys.append(py)
        ms.append(np.full(px.size, RHO0 * area))

    def lattice(x0, x1, y0, y1, d):
        gx, gy = np.meshgrid(np.arange(x0 + d / 2, x1, d), np.arange(y0 + d / 2, y1, d))
        put(gx.ravel(), gy.ravel(), d * d)

    graded = []  # (y, spacing) of each graded row
    if fine_below is None:
        lattice(0.0, width, 0.0, depth, dx)
    else:
        lattice(0.0, width, 0.0, fine_below, dx / 2)
        top = fine_below
        for k in range(1, band + 1):  # the graded rows
            d = dx / 2 * 2.0 ** (k / (band + 1))
            count = max(round(width / d), 1)
            sx = width / count
            put((np.arange(count) + 0.5) * sx, np.full(count, top + d / 2), sx * d)
            graded.append((top + d / 2, d))
            top += d
        lattice(0.0, width, top, depth, dx)
    n_fluid = sum(a.size for a in xs)

    def layers(d, count, y0, y1, floor):
        for layer in range(count):  # the floor (if ``floor``) and side walls from y0 to y1
            off = (layer + 0.5) * d
            if floor:  # first, as the tanks of the record were built
                wx = np.arange(-3 * dx + d / 2, width + 3 * dx, d)
                put(wx, np.full(wx.size, -off), d * d)
            wy = np.arange(y0 + d / 2, y1, d)
            put(np.concatenate([np.full(wy.size, -off), np.full(wy.size, width + off)]),
                np.concatenate([wy, wy]), d * d)

    if walls != "coarse" and fine_below is not None:
        layers(dx / 2, 6, 0.0, fine_below, True)
        above = fine_below
        if walls == "graded":  # beside each graded row, the side walls at its spacing
            for yc, d in graded:
                off = (np.arange(round(3 * dx / d)) + 0.5) * d
                put(np.concatenate([-off, width + off]), np.full(2 * off.size, yc), d * d)
            above = top
        layers(dx, 3, above, depth + 4 * dx, False)
    else:
        layers(dx, 3, 0.0, depth + 4 * dx, True)
    x, y = np.concatenate(xs), np.concatenate(ys)
    m = np.concatenate(ms)
    kind = np.full(x.size, WALL, dtype=np.int8)
    kind[:n_fluid] = FLUID
    return x, y, m, kind


def run(dx, width, depth, t_end, fine_below=None, uniform_dx=None, band=0, walls="coarse"):
    """The tank's scores (see the module)."""
    from sphflow.core.eos import density
    from sphflow.core.fields import FLUID, KIND, P, U, V, Y
    from sphflow.core.kernels import WENDLAND
    from sphflow.core.step import Params, Stepper

    d = uniform_dx or dx
    x, y, m, kind = tank(d, width, depth, fine_below, band, walls)
    c0 = 10.0 * math.sqrt(G * depth)
    p = RHO0 * G * np.clip(depth - y, 0.0, None)
    rho = np.array([density(pi, RHO0, RHO0 * c0 * c0 / 7.0) for pi in p])
    params = Params(h=HDX * d, c0=c0, rho0=RHO0, alpha=0.02, wall_alpha=0.02,
                    wall_viscosity="full", delta=0.1, kernel=WENDLAND, gx=0.0, gy=-G, cfl=0.25,
                    cfl_speed="relative", parallel="gather", strip_factor=1.5, block_width=8,
                    tensile=0.0, shifting=0.0, shifting_speed="local", shifting_walls="shift",
                    dx=d)
    box = (-4 * d, -4 * d, width + 4 * d, depth + 6 * d)
    st = Stepper(x, y, np.zeros_like(x), np.zeros_like(x), rho, m, kind, box, params,
                 own_h=fine_below is not None)
    st.prepare()
    start = st.snapshot()
    t, vmax, steps = 0.0, 0.0, 0
    t0 = time.perf_counter()
    while t < t_end:
        dt = st.next_dt()
        st.step(dt)
        t += dt
        steps += 1
        if t > t_end / 2:
            fluid = st.ik[KIND] == FLUID
            vmax = max(vmax, float(np.sqrt(st.f[U][fluid] ** 2 + st.f[V][fluid] ** 2).max()))
    loop = time.perf_counter() - t0
    fluid = st.ik[KIND] == FLUID
    moved = np.hypot(*(st.snapshot()[k] - start[k] for k in ("x", "y")))
    small = (m < RHO0 * d * d * 0.5)
    rows = fluid & (st.f[Y] < (d / 2 if fine_below is None else d / 4) * 1.01)
    bottom = float(st.w[P][rows].mean()) / (RHO0 * G * depth)
    return {"particles": int(fluid.sum()), "steps": steps, "loop_s": loop,
            "vmax_over_sqrt_gD": vmax / math.sqrt(G * depth), "bottom_p_over_rho_g_D": bottom,
            "fine_moved_over_dx": int((moved[small] > d).sum())}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dx", type=float, default=0.01, help="the coarse spacing, m")
    ap.add_argument("--width", type=float, default=0.2)
    ap.add_argument("--depth", type=float, default=0.2)
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--bands", default="0", help="comma-separated graded rows between levels")
    ap.add_argument("--walls", default="coarse",
                    help="comma-separated: coarse (3 layers at dx), fine (6 at dx/2 beside the "
                         "fine water), graded (fine, and beside the graded rows at theirs)")
    ap.add_argument("--no-uniform", action="store_true", help="skip the uniform tanks")
    a = ap.parse_args(argv)
    cases = {} if a.no_uniform else {"coarse": dict(), "fine": dict(uniform_dx=a.dx / 2)}
    kinds = a.walls.split(",")
    for walls in kinds:
        for band in (int(b) for b in a.bands.split(",")):
            name = "two levels" + (f", {band} graded rows" if band else ", abrupt")
            if len(kinds) > 1 or walls != "coarse":
                name += f", {walls} walls"
            cases[name] = dict(fine_below=a.depth / 2, band=band, walls=walls)
    print("| tank | fluid particles | steps | loop s | max speed / sqrt(g D) | bottom p / rho0 g D"
          " | fine particles moved > dx |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, kw in cases.items():
        r = run(a.dx, a.width, a.depth, a.t_end, **kw)
        print(f"| {name} | {r['particles']} | {r['steps']} | {r['loop_s']:.1f} | "
              f"{r['vmax_over_sqrt_gD']:.4f} | {r['bottom_p_over_rho_g_D']:.4f} | "
              f"{r['fine_moved_over_dx']} |", flush=True)


if __name__ == "__main__":
    main()
