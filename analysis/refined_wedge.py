"""Is a forced wedge entry with fine particles only near the wedge as accurate as one fine
everywhere, and how much cheaper? A prototype of issue 32's refinement, before its config keys:
the uniform run at ``--size`` (its spacing dx_f; strips and gather), the uniform run at the
coarse spacing ``ratio**levels`` dx_f, and the graded layout (``scenes.graded``: the region
around the wedge at dx_f, ``--rows`` graded rows per level, the rest coarse; the wedge's
layers at dx_f, the tank's walls coarse) run with a smoothing length per particle
(``Stepper(own_h=True)``, the strips and the gather loops; the probes of ``surface.nc`` at the
finest h).

    python analysis/refined_wedge.py --size 25000 --t-end 0.026 --out runs/refined
    python analysis/refined_wedge.py --size 100000 --levels 1,2 --t-end 0.03 --out runs/refined

Prints one row per run: fluid particles, finest spacing, steps, loop seconds, Cp_max and
eta_max (medians over the similarity window, and their errors against Zhao & Faltinsen 1993)
and the RMS difference of the window's mean Cp(eta) from the uniform fine run's, in units of
its Cp_max. Every run is written under ``--out`` as a run directory (``sphflow-analyze``
reads it).
"""

import argparse
import copy
import dataclasses
import math
import time
from pathlib import Path

import numpy as np


def region_of(scene, dx_f, t_end):
    """The refined region (x0, x1, y0) the forced wedge needs by ``t_end``: 1.25 times Wagner's
    wetted half-width then (at most the chine's), plus ten fine spacings, either side of the
    keel, and from the surface down to the keel's depth then plus half that half-width."""
    from sphflow import theory

    tau = max(t_end - scene.t_contact, 0.0)
    depth = scene.v0 * tau
    c_max = theory.chine_wetting_depth(scene.breadth, scene.deadrise, theory.WAGNER)
    c = 0.5 * scene.breadth * min(depth / c_max, 1.0) if c_max > 0 else 0.5 * scene.breadth
    half = 1.25 * c + 10.0 * dx_f
    xk = 0.5 * scene.width
    return xk - half, xk + half, scene.depth - depth - 0.5 * half


def refined_particles(scene, dx_c, levels, ratio, rows, layers, rho0, region):
    """The particles and body of the wedge scene with its water graded (see the module)."""
    from sphflow.core.body import RigidBody
    from sphflow.core.fields import BODY, FLUID, WALL
    from sphflow.scenes import graded
    from sphflow.scenes.base import Lattice, Particles, tank_walls

    dx_f = dx_c / ratio ** levels
    W, D = scene.width, scene.depth  # whole coarse spacings (the caller's copy of the scene)
    x, y, area = graded.positions(graded.pieces(W, D, dx_c, region, levels, ratio, rows))
    n_fluid = x.size
    wx, wy = [], []
    for lat in tank_walls(round(W / dx_c), round(scene.wall_height / dx_c), layers):
        px, py = Lattice(lat.x0 * dx_c, lat.y0 * dx_c, lat.nx, lat.ny, WALL).positions(dx_c)
        wx.append(px)
        wy.append(py)
    wx, wy = np.concatenate(wx), np.concatenate(wy)
    lx, ly, share = scene.body_offsets(dx_f, layers)
    xk, yk = 0.5 * W, D + scene.drop_height
    yc = scene.centroid_offset()
    bx, by = xk + lx, yk + ly  # no heel
    n = n_fluid + wx.size + bx.size
    xs = np.concatenate([x, wx, bx])
    ys = np.concatenate([y, wy, by])
    kind = np.concatenate([np.full(n_fluid, FLUID), np.full(wx.size, WALL),
                           np.full(bx.size, BODY)]).astype(np.int8)
    rho = np.full(n, rho0)
    m = rho * np.concatenate([area, np.full(wx.size, dx_c * dx_c), dx_f * share])
    v = np.zeros(n)
    v[kind == BODY] = -scene.v_release
    box = scene.box(dx_c, layers)
    parts = Particles(xs, ys, np.zeros(n), v, rho, m, kind, box, dx_c, (0.0, W, 0.0),
                      {"tank_width": W, "water_depth": D, "wedge_particles": bx.size,
                       "deadrise": scene.deadrise, "breadth": scene.breadth,
                       "body_mass": scene.mass, "v0": scene.v0, "t_contact": scene.t_contact,
                       "dx_coarse": dx_c, "dx_fine": dx_f})
    body = RigidBody(n_fluid + wx.size, lx, ly - yc, scene.mass, scene.inertia(), xk, yk + yc,
                     0.0, -scene.v_release, "prescribed", scene.g)
    return parts, body


def run_refined(spec, plan_f, levels, ratio, rows, out_dir, parallel="strips"):
    """The refined run of the fine plan ``plan_f``'s scene into ``out_dir`` with the pair loop
    ``parallel``: its simulation."""
    from sphflow.core.step import Stepper
    from sphflow.run import provenance, simulation, threads_in_use

    dx_f = plan_f.dx
    dx_c = dx_f * ratio ** levels
    scene = copy.copy(plan_f.scene)
    scene.width = scene.spacings(scene.width, dx_c) * dx_c  # whole coarse spacings, so
    scene.depth = scene.surface(dx_c)  # the fine and coarse roundings agree
    region = region_of(scene, dx_f, plan_f.t_end)
    p = plan_f.params
    params = dataclasses.replace(p, h=p.h * ratio ** levels, dx=dx_c, parallel=parallel)
    parts, body = refined_particles(scene, dx_c, levels, ratio, rows, plan_f.layers, p.rho0,
                                    region)
    plan = dataclasses.replace(plan_f, scene=scene, params=params)  # dx: the finest
    with threads_in_use(spec.threads):
        t0 = time.perf_counter()
        st = Stepper(parts.x, parts.y, parts.u, parts.v, parts.rho, parts.m, parts.kind,
                     parts.box, params, body=body, container=parts.container, own_h=True)
        compile_s = time.perf_counter() - t0
        attrs = {**provenance(spec, plan, parts), "refine_levels": levels,
                 "refine_ratio": ratio, "refine_rows": rows}
        out_dir.mkdir(parents=True, exist_ok=True)
        sim, _ = simulation(spec, plan, st, parts, out_dir, attrs, compile_s)
        sim.run()
    return sim


def mean_profile(out_dir, scene, rho0, dx):
    """The similarity window's mean Cp at 40 heights eta from 0.05 to 2."""
    from sphflow.store import open_surface

    with open_surface(out_dir) as surface:
        _, cp, eta = scene.similarity_profiles(surface, rho0, dx)
    grid = np.linspace(0.05, 2.0, 40)
    rows = [np.interp(grid, e, c, left=np.nan, right=np.nan) for c, e in zip(cp, eta)]
    return np.nanmean(np.array(rows), axis=0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="25000", help="the uniform fine run's particle count")
    ap.add_argument("--deadrise", type=float, default=30.0)
    ap.add_argument("--t-end", type=float, default=0.026)
    ap.add_argument("--levels", default="1", help="comma-separated refinement levels")
    ap.add_argument("--ratio", type=int, default=2)
    ap.add_argument("--rows", type=int, default=8)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--parallel", default="strips,gather",
                    help="comma-separated pair loops of the refined runs")
    ap.add_argument("--skip-uniform", action="store_true", help="only the refined runs")
    ap.add_argument("--out", default="runs/refined")
    a = ap.parse_args(argv)
    from sphflow.config import run_spec
    from sphflow.preflight import plan as plan_of
    from sphflow.run import run
    from sphflow.store import open_series

    base = ["scene=wedge_forced", f"scene.deadrise={a.deadrise}", "scene.gravity=false",
            f"t_end={a.t_end}", "output.progress=off", "output.checkpoint_minutes=0"]
    if a.threads:
        base.append(f"threads={a.threads}")
    out = Path(a.out)
    spec_f = run_spec(base + [f"size={a.size}"])
    plan_f = plan_of(spec_f)
    scene = plan_f.scene
    rows = []

    def row(name, directory, dx):
        with open_series(directory) as series:  # its scores, steps and loop seconds
            s = dict(series.attrs)
        prof = mean_profile(directory, scene, plan_f.params.rho0, dx)
        rows.append((name, int(s["n_fluid"]), dx, int(s["steps"]), float(s["wall_time_s"]), s,
                     prof))

    uniform = [("uniform fine, strips", spec_f),
               ("uniform fine, gather", run_spec(base + [f"size={a.size}",
                                                         "solver.parallel=gather"]))]
    levels = [int(v) for v in a.levels.split(",")]
    for lv in levels:  # the coarse spacing's uniform run, at about its count
        n_c = scene.count(plan_f.dx * a.ratio ** lv, plan_f.layers)
        uniform.append((f"uniform coarse x{a.ratio ** lv}", run_spec(base + [f"size={n_c}"])))
    for k, (name, spec) in enumerate(uniform if not a.skip_uniform else []):
        d = out / f"uniform_{k}"
        d.mkdir(parents=True, exist_ok=True)
        outcome = run(spec, d)
        row(name, d, plan_of(spec).dx)
        print(f"{name}: {outcome.status}", flush=True)
    for parallel in a.parallel.split(","):
        for lv in levels:
            d = out / f"refined_{lv}_{parallel}"
            sim = run_refined(spec_f, plan_f, lv, a.ratio, a.rows, d, parallel)
            row(f"graded, {lv} level(s) of x{a.ratio}, {a.rows} rows, {parallel}", d, plan_f.dx)
            print(f"refined {lv} {parallel}: {sim.status} {sim.message or ''}", flush=True)
    ref_prof = next((r[6] for r in rows if r[0] == "uniform fine, strips"), None)
    print("| run | particles | finest dx mm | steps | loop s | Cp_max (error) | eta_max (error) "
          "| RMS Cp(eta) - uniform fine's / Cp_max |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, n, dx, steps, loop, s, prof in rows:
        rms = (math.sqrt(np.nanmean((prof - ref_prof) ** 2)) / np.nanmax(ref_prof)
               if ref_prof is not None else math.nan)
        cp, eta = float(s.get("cp_max", math.nan)), float(s.get("eta_max", math.nan))
        cp_err = cp / float(s.get("cp_max_reference", math.nan)) - 1.0
        eta_err = eta / float(s.get("eta_max_reference", math.nan)) - 1.0
        print(f"| {name} | {n:,} | {1e3 * dx:.2f} | {steps} | {loop:.1f} | {cp:.3f} "
              f"({100 * cp_err:+.1f}%) | {eta:.3f} ({100 * eta_err:+.1f}%) | {rms:.3f} |",
              flush=True)


if __name__ == "__main__":
    main()
