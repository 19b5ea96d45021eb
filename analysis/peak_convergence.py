"""The similarity peak of forced wedge entries against resolution, grouped by the shifting.

For each run directory given (forced entries, `sphflow scene=wedge_forced scene.gravity=false
...`), the medians Cp_max and eta_max over the similarity window (``Wedge.pressure_scores``,
the same estimator as the run's own attributes; computed from `surface.nc`, so a run the guard
stopped after the window is scored too) over Zhao & Faltinsen's values, against the particle
count, one line per deadrise and shifting setting (`solver.shifting`, `shifting_speed`,
`shifting_walls`). Writes peak_convergence.png and peak_convergence.csv to OUT_DIR.

    python analysis/peak_convergence.py OUT_DIR RUN_DIR [RUN_DIR ...]

RESULTS.md, "The 30-degree peak against the dissipation, and shifting held off the walls".
"""

import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sphflow.analysis.pressure import wedge_pressure  # noqa: E402
from sphflow.store import open_series  # noqa: E402


def run_row(run_dir):
    """The run's particle count, deadrise, shifting setting and similarity scores."""
    scores, _ = wedge_pressure(run_dir)
    with open_series(run_dir) as s:
        a = s.attrs
        shifting = ("off" if float(a["shifting"]) == 0.0 else
                    f"C={float(a['shifting']):g} {a['shifting_speed']} {a['shifting_walls']}")
        row = {"run": str(run_dir), "n_particles": int(a["n_particles"]),
               "deadrise": float(a["deadrise"]), "shifting": shifting, "status": a["status"]}
    for key in ("cp_max", "eta_max", "cp_max_reference", "eta_max_reference"):
        row[key] = scores.get(key, float("nan"))
    return row


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        sys.exit("usage: python analysis/peak_convergence.py OUT_DIR RUN_DIR [RUN_DIR ...]")
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    rows = sorted((run_row(Path(d)) for d in argv[1:]),
                  key=lambda r: (r["deadrise"], r["shifting"], r["n_particles"]))
    with open(out / "peak_convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    groups = defaultdict(list)
    for r in rows:
        groups[(r["deadrise"], r["shifting"])].append(r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    for (deadrise, shifting), rs in groups.items():
        n = [r["n_particles"] for r in rs]
        style = "-o" if shifting == "off" else "--s"
        label = f"{deadrise:g} deg, {shifting}"
        axes[0].plot(n, [r["cp_max"] / r["cp_max_reference"] for r in rs], style, label=label)
        axes[1].plot(n, [r["eta_max"] / r["eta_max_reference"] for r in rs], style, label=label)
    for ax, name in zip(axes, ("Cp_max", "eta_max")):
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.9", zorder=0)
        ax.set_xscale("log")
        ax.set_xlabel("particles")
        ax.set_ylabel(f"{name} / Zhao & Faltinsen")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    axes[0].set_title("similarity peak (median over the window)")
    axes[1].set_title("its height z / (V t)")
    fig.tight_layout()
    fig.savefig(out / "peak_convergence.png", dpi=110)
    for r in rows:
        print(f"{r['deadrise']:g} deg {r['shifting']:<22} {r['n_particles']:>8} "
              f"Cp_max {r['cp_max']:.3f} ({r['cp_max'] / r['cp_max_reference'] - 1:+.1%}) "
              f"eta_max {r['eta_max']:.3f} ({r['eta_max'] / r['eta_max_reference'] - 1:+.1%}) "
              f"{r['status']}")
    print(f"wrote {out / 'peak_convergence.png'} and {out / 'peak_convergence.csv'}")


if __name__ == "__main__":
    main()
