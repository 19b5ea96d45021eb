"""Surge front of dam-break runs against the experiments: a figure and a table.

    python analysis/dam_break_front.py runs/validation/dam_break_small runs/validation/dam_break_medium
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from sphflow.reference import load_reference  # noqa: E402


def main(dirs):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for tag, name, marker in (("Koshizuka & Oka 1996", "dambreak_koshizuka_oka_1996_front", "o"),
                              ("Martin & Moyce 1952", "dambreak_martin_moyce_1952_a1p125in_front",
                               "s")):
        ref = load_reference(name)
        ax.plot(ref["T"], ref["Z"], marker, mfc="none", color="k", label=f"{tag} (experiment)")
    print(f"{'run':40s} {'particles':>9s} {'threads':>7s} {'wall_s':>8s} {'err_rms_KO':>10s} "
          f"{'err_max_KO':>10s} {'err_rms_MM':>10s}")
    for d in dirs:
        with xr.open_dataset(Path(d) / "series.nc") as s:
            a = s.attrs
            lc = a["column_width"]
            tt = s.t.values * np.sqrt(2 * a["gravity"] / lc)
            zz = s.front_x.values / lc
            ax.plot(tt, zz, label=f"sphflow, {a['n_particles']} particles")
            print(f"{str(d):40s} {a['n_particles']:9d} {a['threads']:7d} {a['wall_time_s']:8.1f} "
                  f"{a.get('error_front_rms', np.nan):10.4f} {a.get('error_front_max', np.nan):10.4f} "
                  f"{a.get('error_front_rms_mm', np.nan):10.4f}")
    ax.set_xlabel(r"$T = t\,\sqrt{2g/L}$")
    ax.set_ylabel(r"$Z = x_{front} / L$")
    ax.set_xlim(0, 3.2)
    ax.set_ylim(1, 4.2)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Dam break (column L x 2L): surge front")
    out = Path(dirs[0]) / "dam_break_front.png"
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
