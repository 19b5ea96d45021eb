"""Does the reading of the surface place the slamming peak? (issue 32, item 1: find what moves
the peak's place before building the refinement.)

The stations of ``surface.nc`` read the pressure on the wedge by the walls' model: a
Shepard-normalised kernel sum of the fluid particles in the support of a point on the wall,
each particle's pressure carried to the wall by the body force (``core.probe``). Across the
spray root, where the pressure falls to zero within a few spacings, that sum reaches up to two
smoothing lengths along the wall. This script reads the same snapshots three more ways, from
the particles of ``particles.nc`` (a run with snapshots in the similarity window), and scores
each profile's peak against Zhao & Faltinsen (1993) as ``peak_vs_resolution.py`` does:

- ``stations``: the run's own surface record at the snapshot's time;
- ``body``: the pressure of the body's particles in its outer layer (within ``dx`` of the
  surface, as the walls' model extrapolates it into the body), binned by arc length;
- ``first row``: the mean pressure of the fluid particles within ``dx`` of the surface,
  binned by arc length (no kernel sum along the wall);
- ``one-sided``: per station, a least-squares line p = a + b n through the fluid particles
  within 3 dx of the surface along its normal (n) and half a station's spacing plus dx along
  it, its value at the wall (a): a reading along the normal only.

Beside the peak's place (the argmax and the centroid of the stations above 0.8 Cp_max), the
table gives the top's edge: the largest eta where Cp is at least half its largest, where the
pressure falls at the spray root. If the four agree on the place, the place is in the
solution's pressure field (the solver), not in its reading.

    sphflow scene=wedge_forced scene.gravity=false scene.deadrise=30 size=large t_end=0.022 \\
        output.dt=0.001 output.precision=single hydra.run.dir=runs/peak_reading
    python analysis/peak_reading.py runs/peak_reading [MORE_RUNS] [--out DIR]

Writes OUT/peak_reading.csv (every snapshot and reading), OUT/peak_reading.md (medians per
bin of V t / dx before the floor's echo) and OUT/peak_reading.png (the profiles of the last
snapshot before the echo, and the peak's place against V t / dx).
"""

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import netCDF4  # noqa: E402
import numpy as np  # noqa: E402

from peak_vs_resolution import (ERRORS, bin_medians, peak_scores, reference_peak,  # noqa: E402
                                window_ends)
from sphflow.analysis.pressure import run_scene  # noqa: E402
from sphflow.core.fields import BODY, FLUID  # noqa: E402
from sphflow.scenes.wedge import both_sides  # noqa: E402

READINGS = ("stations", "body", "first row", "one-sided")
BINS = (10, 20, 30, 40, 50)


def side_frame(xs, ys, s):
    """(keel point, unit tangent from the keel, unit normal into the water) of one side's
    stations at positions (xs, ys) and arc lengths s."""
    t = np.array([xs[-1] - xs[0], ys[-1] - ys[0]])
    t /= np.hypot(*t)
    keel = np.array([xs[0], ys[0]]) - s[0] * t
    n = np.array([-t[1], t[0]])
    if n[1] > 0.0:  # the water is below the wedge's side
        n = -n
    return keel, t, n


def bin_mean(values, where, centres, half):
    """Mean of ``values`` within ``half`` of each of ``centres`` (NaN where none)."""
    out = np.full(centres.size, np.nan)
    for k, c in enumerate(centres):
        sel = np.abs(where - c) < half
        if sel.any():
            out[k] = values[sel].mean()
    return out


def one_sided(p, s, n, centres, half, reach):
    """Per station: the wall value of a least-squares line p = a + b n through the fluid
    particles within ``reach`` of the wall and ``half`` of the station along it."""
    out = np.full(centres.size, np.nan)
    near = n < reach
    p, s, n = p[near], s[near], n[near]
    for k, c in enumerate(centres):
        sel = np.abs(s - c) < half
        if sel.sum() >= 3 and np.ptp(n[sel]) > 0.0:
            b, a = np.polyfit(n[sel], p[sel], 1)
            out[k] = a
    return out


def surface_records(run_dir):
    """The columns of ``surface.nc`` (with the stations' positions) and its attributes."""
    with netCDF4.Dataset(Path(run_dir) / "surface.nc") as d:
        columns = {name: np.asarray(d[name][:], dtype=float)
                   for name in ("time", "s", "side", "p", "x", "y", "z")}
        return columns, {k: d.getncattr(k) for k in d.ncattrs()}


def readings(run_dir, surface, dx, keep):
    """{(snapshot, reading): (p per station, z per station, t)}, both sides averaged, of the
    snapshots of ``particles.nc`` at a surface record's time t for which ``keep(t)``."""
    side = surface["side"]
    out = {}
    with netCDF4.Dataset(Path(run_dir) / "particles.nc") as d:
        times = np.asarray(d["time"][:], dtype=float)
        kind = np.asarray(d["kind"][:])
        for k, t in enumerate(times):
            r = int(np.argmin(np.abs(surface["time"] - t)))
            if abs(surface["time"][r] - t) > 1e-9 or not keep(t):
                continue
            x, y, p = (np.asarray(d[name][k], float) for name in ("x", "y", "p"))
            per_side = {name: [] for name in READINGS[1:]}
            for sgn in (-1, 1):
                cols = np.flatnonzero(side == sgn)
                s_st = surface["s"][cols]
                keel, tang, nrm = side_frame(surface["x"][r][cols], surface["y"][r][cols], s_st)
                rel_x, rel_y = x - keel[0], y - keel[1]
                s_p = rel_x * tang[0] + rel_y * tang[1]
                n_p = rel_x * nrm[0] + rel_y * nrm[1]
                half = 0.5 * (s_st[1] - s_st[0])  # half the stations' spacing
                along = (s_p > -dx) & (s_p < s_st[-1] + dx)
                body = (kind == BODY) & along & (n_p < 0.0) & (n_p > -dx)
                fluid = (kind == FLUID) & along & (n_p >= 0.0) & (n_p < 3.0 * dx)
                row = fluid & (n_p < dx)
                per_side["body"].append(bin_mean(p[body], s_p[body], s_st, half + 0.5 * dx))
                per_side["first row"].append(bin_mean(p[row], s_p[row], s_st, half + 0.5 * dx))
                per_side["one-sided"].append(one_sided(p[fluid], s_p[fluid], n_p[fluid], s_st,
                                                       half + dx, 3.0 * dx))
            stations, z = (a[0] for a in both_sides(surface, [r]))
            out[(k, "stations")] = (stations, z, float(t))
            for name, (pl, pr) in per_side.items():
                out[(k, name)] = (np.where(np.isnan(pl) | np.isnan(pr), np.nan, 0.5 * (pl + pr)),
                                  z, float(t))
    return out


def score(run_dir):
    """One row per (snapshot, reading) in the similarity window (V t >= 10 dx, before 80% of
    Wagner's chine wetting): Cp_max, eta by argmax and by the centroid of the top, the top's
    edge, and their errors against Zhao & Faltinsen."""
    scene = run_scene(run_dir)
    surface, attrs = surface_records(run_dir)
    V, dx, rho0 = scene.v0, float(attrs["dx"]), float(attrs["rho0"])
    ref = reference_peak(scene.deadrise)
    t_chine, echo = window_ends(scene, attrs)

    def inside(t):
        tau = t - scene.t_contact
        return V * tau >= 10.0 * dx and tau <= 0.8 * t_chine

    rows, profiles = [], {}
    for (k, name), (p, z, t) in sorted(readings(run_dir, surface, dx, inside).items()):
        tau = t - scene.t_contact
        cp, eta = p / (0.5 * rho0 * V * V), z / (V * tau)
        scores, top = peak_scores(cp, eta, ref)
        edge = float(eta[np.flatnonzero(np.isfinite(cp) & (cp >= 0.5 * cp[top]))[-1]])
        profiles[(k, name)] = (eta, cp, tau)
        rows.append({"reading": name, "t_ms": 1e3 * tau, "vt_dx": V * tau / dx,
                     "after_echo": bool(tau >= echo),
                     **{key: scores[key] for key in ("cp_max", "eta_argmax", "eta_centroid")},
                     "eta_edge": edge, **{key: scores[key] for key in ERRORS}})
    return rows, profiles, ref, int(attrs["n_particles"])


def table(rows, n_particles):
    lines = [f"{n_particles:,} particles; medians per bin of V t / dx, snapshots before the "
             "floor's echo", "",
             "| reading | V t / dx | snapshots | Cp_max | eta (argmax) | eta (centroid) | "
             "eta of the top's edge |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for name in READINGS:
        mine = [r for r in rows if r["reading"] == name and not r["after_echo"]]
        for lo, hi, count, med in bin_medians(mine, BINS, ERRORS + ("eta_edge",)):
            lines.append(f"| {name} | {lo}-{hi} | {count} | {100 * med['error_cp_max']:+.1f}% | "
                         f"{100 * med['error_eta_argmax']:+.1f}% | "
                         f"{100 * med['error_eta_centroid']:+.1f}% | {med['eta_edge']:.3f} |")
    return "\n".join(lines) + "\n"


def figure(runs, ref, out):
    """Left: the readings' profiles at the last snapshot before the echo of the last run;
    middle and right: each reading's peak place (argmax) and top's edge against V t / dx, every
    run (``runs``: [(n_particles, rows, profiles)])."""
    cp_ref, eta_ref = ref
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(16, 4.4))
    n_last, rows, profiles = runs[-1]
    last = max(r["t_ms"] for r in rows if not r["after_echo"])
    for (k, name), (eta, cp, tau) in sorted(profiles.items()):
        if abs(1e3 * tau - last) < 1e-6:
            a.plot(eta, cp, ".-", ms=3, lw=1, label=name)
    a.plot([eta_ref], [cp_ref], "k*", ms=10, label="Zhao & Faltinsen peak")
    a.set_xlim(-1.0, 0.8)
    a.set_xlabel("eta = z / (V t)")
    a.set_ylabel("Cp = p / (0.5 rho V^2)")
    a.set_title(f"{n_last:,} particles, {last:.1f} ms after contact")
    a.legend(fontsize=8)
    markers = ".osd"
    for (n, rows, _), mk in zip(runs, markers):
        for name in READINGS:
            mine = [r for r in rows if r["reading"] == name]
            x = [r["vt_dx"] for r in mine]
            b.plot(x, [100 * r["error_eta_argmax"] for r in mine], marker=mk, ms=3, lw=0.6,
                   label=f"{name}, {n:,}")
            c.plot(x, [r["eta_edge"] for r in mine], marker=mk, ms=3, lw=0.6,
                   label=f"{name}, {n:,}")
    b.axhline(0.0, color="k", lw=0.8)
    b.set_ylabel("eta_max (argmax) error, %")
    b.set_title("the peak's place by each reading")
    c.axhline(eta_ref, color="k", lw=0.8, ls="--", label="Zhao & Faltinsen eta_max")
    c.set_ylabel("eta where Cp last >= 0.5 Cp_max")
    c.set_title("the top's edge (the spray root)")
    c.legend(fontsize=6, ncol=2)
    for ax in (a, b, c):
        ax.grid(alpha=0.3)
    for ax in (b, c):
        ax.set_xlabel("V t / dx")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", type=Path, nargs="+", help="run directories (coarsest first)")
    ap.add_argument("--out", type=Path, default=None, help="outputs' folder (the last run's)")
    a = ap.parse_args(argv)
    out = a.out or a.runs[-1]
    out.mkdir(parents=True, exist_ok=True)
    runs, text, every = [], "", []
    for run in a.runs:
        rows, profiles, ref, n = score(run)
        if not rows:
            raise SystemExit(f"peak_reading: no snapshot of {run} is in the similarity window "
                             "(run it with output.dt=0.001 to its echo, as the docstring says)")
        runs.append((n, rows, profiles))
        text += table(rows, n) + "\n"
        every += [{"n_particles": n, **r} for r in rows]
    with open(out / "peak_reading.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(every[0]))
        w.writeheader()
        w.writerows(every)
    (out / "peak_reading.md").write_text(text)
    figure(runs, ref, out / "peak_reading.png")
    print(text, end="")
    print(f"wrote {out / 'peak_reading.csv'}, .md and .png; reference Cp_max {ref[0]:.3f}, "
          f"eta_max {ref[1]:.3f}")


if __name__ == "__main__":
    main()
