"""The similarity peak of forced wedge entries against resolution and run time, grouped by the
solver's setting.

For each run directory given (forced entries, `sphflow scene=wedge_forced scene.gravity=false
...`; `sphflow +experiment=peak_convergence` runs a sweep of them), the medians Cp_max and
eta_max over the similarity window (``Wedge.pressure_scores``, the same estimator as the run's
own attributes; computed from `surface.nc`, so a run the guard stopped after the window is
scored too) over Zhao & Faltinsen's values, against the particle count, and Cp_max's error
(signed) against the wall time of the run's time loop (`wall_time_s`: what a user waits for that
accuracy, less compilation), one line per deadrise and setting (the kernel and its h / dx,
c0 / v0, `solver.shifting`, `shifting_speed`, `shifting_walls`, and `wall_alpha` where it is not
alpha). Writes peak_convergence.png and peak_convergence.csv to OUT_DIR.

    python analysis/peak_convergence.py OUT_DIR RUN_DIR [RUN_DIR ...]

RESULTS.md, "The 30-degree peak against the dissipation, and shifting held off the walls" and
"The kernel's h / dx and the slamming peak".
"""

import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter  # noqa: E402

import numpy as np  # noqa: E402

from sphflow.analysis.pressure import wedge_pressure  # noqa: E402
from sphflow.store import open_series  # noqa: E402


def cp_at_height(profiles, eta):
    """The median over the similarity window of each record's Cp at the height eta = z / (V t)
    (linear between stations), from the window's profiles (``wedge_pressure``): beside Cp_max,
    whether a peak height off the reference's is a misplaced peak or a flat top that passes
    through the reference's point."""
    tau, cp, heights = profiles
    if tau.size == 0:
        return float("nan")
    return float(np.median([np.interp(eta, heights[k], cp[k]) for k in range(tau.size)]))


def run_row(run_dir):
    """The run's particle count, deadrise, setting (kernel, h / dx, c0 over v0, shifting, and
    wall_alpha where it is not alpha), wall time and similarity scores."""
    scores, profiles = wedge_pressure(run_dir)
    with open_series(run_dir) as s:
        a = s.attrs
        shifting = ("off" if float(a["shifting"]) == 0.0 else
                    f"C={float(a['shifting']):g} {a['shifting_speed']} {a['shifting_walls']}")
        h_dx = round(float(a["h"]) / float(a["dx"]), 3)
        c0_v0 = round(float(a["c0"]) / float(a["v0"]), 2)
        setting = f"{a['kernel']} h/dx {h_dx:g}, c0 {c0_v0:g} v0, shifting {shifting}"
        if float(a["wall_alpha"]) != float(a["alpha"]):
            setting += f", wall_alpha {float(a['wall_alpha']):g}"
        row = {"run": str(run_dir), "n_particles": int(a["n_particles"]),
               "deadrise": float(a["deadrise"]), "kernel": a["kernel"], "h_dx": h_dx,
               "c0_over_v0": c0_v0,
               "shifting": shifting, "setting": setting, "status": a["status"],
               "wall_time_s": float(a["wall_time_s"])}
    for key in ("cp_max", "eta_max", "cp_max_reference", "eta_max_reference"):
        row[key] = scores.get(key, float("nan"))
    row["cp_at_eta_reference"] = cp_at_height(profiles, row["eta_max_reference"])
    return row


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        sys.exit("usage: python analysis/peak_convergence.py OUT_DIR RUN_DIR [RUN_DIR ...]")
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    rows = sorted((run_row(Path(d)) for d in argv[1:]),
                  key=lambda r: (r["deadrise"], r["setting"], r["n_particles"]))
    with open(out / "peak_convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    groups = defaultdict(list)
    for r in rows:
        groups[(r["deadrise"], r["setting"])].append(r)
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.4))
    for (deadrise, setting), rs in groups.items():
        n = [r["n_particles"] for r in rs]
        style = ("-o" if rs[0]["shifting"] == "off" else "--s")
        label = f"{deadrise:g} deg, {setting}"
        cp = [r["cp_max"] / r["cp_max_reference"] for r in rs]
        axes[0].plot(n, cp, style, label=label)
        axes[1].plot(n, [r["eta_max"] / r["eta_max_reference"] for r in rs], style, label=label)
        axes[2].plot([r["wall_time_s"] for r in rs], [c - 1.0 for c in cp], style, label=label)
    for ax, name in zip(axes[:2], ("Cp_max", "eta_max")):
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.9", zorder=0)
        ax.set_xscale("log")
        ax.set_xlabel("particles")
        ax.set_ylabel(f"{name} / Zhao & Faltinsen")
        ax.grid(alpha=0.3, which="both")
    axes[2].axhline(0.0, color="k", lw=0.8)
    axes[2].axhspan(-0.1, 0.1, color="0.9", zorder=0)
    axes[2].set_xscale("log")
    axes[2].xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    axes[2].xaxis.set_major_formatter(ScalarFormatter())
    axes[2].xaxis.set_minor_formatter(NullFormatter())
    axes[2].set_xlabel("wall time of the time loop (wall_time_s), s")
    axes[2].set_ylabel("Cp_max / Zhao & Faltinsen - 1")
    axes[2].grid(alpha=0.3, which="both")
    axes[2].set_title("error against run time")
    axes[0].set_title("similarity peak (median over the window)")
    axes[1].set_title("its height z / (V t)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0.0, 0.05 + 0.025 * ((len(labels) + 2) // 3), 1.0, 1.0))
    fig.savefig(out / "peak_convergence.png", dpi=110)
    for r in rows:
        print(f"{r['deadrise']:g} deg {r['setting']:<52} {r['n_particles']:>8} "
              f"Cp_max {r['cp_max']:.3f} ({r['cp_max'] / r['cp_max_reference'] - 1:+.1%}) "
              f"eta_max {r['eta_max']:.3f} ({r['eta_max'] / r['eta_max_reference'] - 1:+.1%}) "
              f"Cp at the reference's eta "
              f"{r['cp_at_eta_reference'] / r['cp_max_reference'] - 1:+.1%} "
              f"{r['wall_time_s']:.0f} s {r['status']}")
    print(f"wrote {out / 'peak_convergence.png'} and {out / 'peak_convergence.csv'}")


if __name__ == "__main__":
    main()
