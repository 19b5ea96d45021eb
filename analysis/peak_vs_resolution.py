"""Is a forced entry's pressure peak a function of V t / dx alone? (issue 32, "the cheap
question"). Without gravity every numerical length scales with dx, so one run's records sample a
whole convergence curve in time: at V t / dx = 20 a run of spacing dx and one of dx / 2 (at
twice the time) see the same numerical problem. If the peak's errors of runs at different dx
collapse onto one curve of V t / dx, resolution near the spray root is the lever; if not,
something else is.

    sphflow -m scene=wedge_forced scene.gravity=false scene.deadrise=30 size=medium,large,400000
    python analysis/peak_vs_resolution.py OUT SWEEP/*

For every surface record from contact to 80% of Wagner's chine-wetting time: the side-averaged
profile in similarity variables (Cp = p / (0.5 rho V^2), eta = z / (V t)), its largest Cp and
that station's eta (the argmax), and the centroid of its top (eta weighted by Cp - 0.8 Cp_max
over the stations above 0.8 Cp_max: a steadier judge of a flat-topped peak's place); their
errors against Zhao & Faltinsen; V t / dx; and whether the floor's echo (2 x depth / c0 after
contact) has arrived. Writes OUT/peak_vs_resolution.csv (every record),
OUT/peak_vs_resolution.md (medians per run and bin of V t / dx, before the echo) and
OUT/peak_vs_resolution.png.
"""

import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphflow import theory  # noqa: E402
from sphflow.analysis.pressure import run_scene, surface_columns  # noqa: E402
from sphflow.reference import load_reference  # noqa: E402
from sphflow.scenes.wedge import both_sides  # noqa: E402

BINS = (3, 10, 20, 30, 40, 50, 60, 80, 100, 150)


def reference_peak(deadrise):
    """(Cp_max, eta_max) of Zhao & Faltinsen's similarity solution at ``deadrise`` degrees."""
    ref = load_reference("wedge_zhao_faltinsen1993_similarity")
    row = int(np.flatnonzero(np.isclose(ref["beta_deg"], deadrise))[0])
    return float(ref["Cp_max"][row]), float(ref["eta_max"][row])


def window_ends(scene, attrs):
    """(Wagner's chine-wetting time, the floor's echo 2 x depth / c0), s after contact."""
    t_chine = theory.chine_wetting_depth(scene.breadth, scene.deadrise, theory.WAGNER) / scene.v0
    echo = 2.0 * attrs["water_depth"] / attrs["c0"] if "water_depth" in attrs else math.inf
    return t_chine, echo


def peak_scores(cp, eta, ref):
    """The peak of one profile (stations with a NaN Cp skipped): its Cp_max, its eta (the
    argmax) and the centroid of its top, with their errors against ``ref`` = (Cp_max,
    eta_max); and the argmax's index."""
    cp_ref, eta_ref = ref
    top = int(np.nanargmax(cp))
    w = np.clip(np.where(np.isfinite(cp), cp, 0.0) - 0.8 * cp[top], 0.0, None)
    centroid = float(np.sum(w * eta) / np.sum(w))
    return {"cp_max": float(cp[top]), "eta_argmax": float(eta[top]), "eta_centroid": centroid,
            "error_cp_max": float(cp[top] / cp_ref - 1.0),
            "error_eta_argmax": float(eta[top] / eta_ref - 1.0),
            "error_eta_centroid": centroid / eta_ref - 1.0}, top


ERRORS = ("error_cp_max", "error_eta_argmax", "error_eta_centroid")


def bin_medians(rows, bins, keys=ERRORS):
    """(lo, hi, count, {key: median}) per bin [lo, hi) of V t / dx that holds any of ``rows``."""
    for lo, hi in zip(bins[:-1], bins[1:]):
        sel = [r for r in rows if lo <= r["vt_dx"] < hi]
        if sel:
            yield lo, hi, len(sel), {k: float(np.median([r[k] for r in sel])) for k in keys}


def records(run_dir):
    """One dict per surface record of a forced entry (see the module's docstring)."""
    scene = run_scene(run_dir)
    surface, attrs = surface_columns(run_dir)
    V, dx = scene.v0, attrs["dx"]
    ref = reference_peak(scene.deadrise)
    tau = np.asarray(surface["time"]) - scene.t_contact
    t_chine, echo = window_ends(scene, attrs)
    rows = np.flatnonzero((V * tau >= 3.0 * dx) & (tau <= 0.8 * t_chine))
    out = []
    for k, p, z in zip(rows, *both_sides(surface, rows)):
        cp, eta = p / (0.5 * attrs["rho0"] * V * V), z / (V * tau[k])
        scores, _ = peak_scores(cp, eta, ref)
        out.append({"run": str(run_dir), "n_particles": int(attrs["n_particles"]), "dx": dx,
                    "t_ms": 1e3 * tau[k], "vt_dx": V * tau[k] / dx,
                    "after_echo": bool(tau[k] >= echo), **scores})
    return out


def table(rows):
    """Medians per run and bin of V t / dx, records before the echo only."""
    lines = ["| particles | V t / dx | records | Cp_max | eta (argmax) | eta (centroid) |",
             "| ---: | --- | ---: | ---: | ---: | ---: |"]
    for n in sorted({r["n_particles"] for r in rows}):
        mine = [r for r in rows if r["n_particles"] == n and not r["after_echo"]]
        for lo, hi, count, med in bin_medians(mine, BINS):
            lines.append(f"| {n:,} | {lo}-{hi} | {count} | {100 * med['error_cp_max']:+.1f}% | "
                         f"{100 * med['error_eta_argmax']:+.1f}% | "
                         f"{100 * med['error_eta_centroid']:+.1f}% |")
    return "\n".join(lines) + "\n"


def figure(rows, out):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), sharex=True)
    keys = (("error_cp_max", "Cp_max"), ("error_eta_argmax", "eta_max (argmax)"),
            ("error_eta_centroid", "eta_max (centroid of the top)"))
    for n in sorted({r["n_particles"] for r in rows}):
        mine = [r for r in rows if r["n_particles"] == n]
        x = np.array([r["vt_dx"] for r in mine])
        late = np.array([r["after_echo"] for r in mine])
        for ax, (key, label) in zip(axes, keys):
            y = 100 * np.array([r[key] for r in mine])
            line, = ax.plot(x[~late], y[~late], ".", ms=4, label=f"{n:,} particles")
            ax.plot(x[late], y[late], "x", ms=4, color=line.get_color(), alpha=0.6)
            ax.set_title(f"{label} against Zhao & Faltinsen")
    for ax in axes:
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("V t / dx")
        ax.set_ylabel("error, %")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, title="x: after the floor's echo", title_fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv):
    out, runs = Path(argv[0]), [Path(d) for d in argv[1:]]
    out.mkdir(parents=True, exist_ok=True)
    rows = [r for d in runs for r in records(d)]
    with open(out / "peak_vs_resolution.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (out / "peak_vs_resolution.md").write_text(table(rows))
    figure(rows, out / "peak_vs_resolution.png")
    print(table(rows))
    print(f"wrote {out / 'peak_vs_resolution.csv'}, .md and .png")


if __name__ == "__main__":
    main(sys.argv[1:])
