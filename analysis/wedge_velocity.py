"""Wedge velocity and force histories of runs against momentum theory and experiment.

    python analysis/wedge_velocity.py runs/validation/yettou_small runs/validation/yettou_medium
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from sphflow import theory  # noqa: E402
from sphflow.reference import load_reference  # noqa: E402


def main(dirs):
    fig, (ax, axf) = plt.subplots(1, 2, figsize=(11, 4.4))
    first = None
    print(f"{'run':36s} {'particles':>9s} {'deadrise':>8s} {'wall_s':>7s} {'err_theory':>10s} "
          f"{'err_exp_rms':>11s} {'err_exp_max':>11s}")
    for d in dirs:
        with xr.open_dataset(Path(d) / "series.nc") as s:
            a = s.attrs
            t = s.t.values - a["t_contact"]
            label = (f"sphflow {a['n_particles']} particles, {a['deadrise']:g} deg"
                     + ("" if a["gravity"] else ", no gravity"))
            ax.plot(1e3 * t, -s.body_w.values, label=label)
            axf.plot(1e3 * t, s.body_fz.values / 1e3, label=label)
            first = first or a
            print(f"{str(d):36s} {a['n_particles']:9d} {a['deadrise']:8g} {a['wall_time_s']:7.1f} "
                  f"{a.get('error_velocity_theory', np.nan):10.4f} "
                  f"{a.get('error_velocity_rms', np.nan):11.4f} "
                  f"{a.get('error_velocity_max', np.nan):11.4f}")
    tt = np.linspace(0, float(first["t_end"]) - first["t_contact"], 400)
    for k, name, style in ((theory.VON_KARMAN, "von Karman", "--"), (theory.WAGNER, "Wagner", ":")):
        v, _ = theory.free_fall(tt, first["deadrise"], first["body_mass"], first["v0"], k,
                                g=first["gravity"], breadth=first["breadth"])
        ax.plot(1e3 * tt, v, "k" + style, label=f"momentum theory, {name}"
                + ("" if first["gravity"] else " (g = 0)"))
        fz = first["body_mass"] * (np.gradient(-v, tt) + first["gravity"])
        axf.plot(1e3 * tt, fz / 1e3, "k" + style, label=f"theory, {name}")
    if abs(first["deadrise"] - 25.0) < 1e-9:
        ref = load_reference("wedge_yettou2006_25deg_velocity")
        ax.plot(ref["t_ms"], ref["v_down_m_per_s"], "o", mfc="none", color="k",
                label="Yettou et al. 2006 (experiment)")
    ax.set_xlabel("time after first contact (ms)")
    ax.set_ylabel("downward velocity of the wedge (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Free-falling wedge: velocity")
    axf.set_xlabel("time after first contact (ms)")
    axf.set_ylabel("vertical hydrodynamic force (kN per m)")
    axf.grid(alpha=0.3)
    axf.legend(fontsize=8)
    axf.set_title("Force on the wedge")
    fig.tight_layout()
    out = Path(dirs[0]) / "wedge_velocity.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
