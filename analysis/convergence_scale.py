"""Convergence at scale: every run of a resolution sweep against the sweep's finest run of the
same scene, and the time per fluid particle-step.

    sphflow +experiment=convergence_scale          # 2,500 to 1,000,000 particles, two scenes
    python analysis/convergence_scale.py SWEEP_DIR

For each wedge scene in the sweep, the body's downward velocity after contact is compared with
the finest run's on the finest run's times: ``diff_finest`` is the RMS difference over v0 (the
discretisation error, if the finest run is close to converged), with its observed order in dx
(fit over all runs but the finest), beside the errors against theory (``error_velocity_theory``)
and the experiment (``error_velocity_rms``) that each run stores. ``us_per_fluid_step`` is the
loop's wall time per step and fluid particle, in microseconds, and ``us_<phase>`` its share in
each timed phase (``us_other``: the callbacks and the loop itself); ``us_per_particle_step``
counts the walls' and the body's particles too, so that their falling share with size is not
held against a small run. Writes
``SWEEP_DIR/convergence_scale.csv`` and prints it.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from sphflow.analysis import open_sweep
from sphflow.store import open_series


PHASES = ("rates", "neighbours", "integration", "body", "output")


def _phase_seconds(run_dir):
    """The run's ``time_<phase>_s`` of every phase (NaN where it has none)."""
    with open_series(run_dir) as s:
        return {phase: float(s.attrs.get(f"time_{phase}_s", np.nan)) for phase in PHASES}


def velocity_after_contact(run_dir):
    """(t - t_contact, downward body velocity, v0) of a wedge run."""
    with open_series(run_dir) as s:
        a = s.attrs
        return s.t.values - a["t_contact"], -s.body_w.values, float(a["v0"])


def scale_table(table):
    """The sweep's completed wedge runs with ``diff_finest``, ``order_finest`` (per scene),
    ``us_per_fluid_step`` and ``us_per_particle_step``."""
    ok = table[table["status"] == "completed"].copy()
    per = 1e6 / (ok["steps"] * ok["n_fluid"])
    ok["us_per_fluid_step"] = ok["wall_time_s"] * per
    # walls and body counted as particles: their falling share is not held against a size
    ok["us_per_particle_step"] = ok["wall_time_s"] * 1e6 / (ok["steps"] * ok["n_particles"])
    seconds = pd.DataFrame([_phase_seconds(p) for p in ok["path"]], index=ok.index)
    phases = 0.0
    for phase in PHASES:
        ok[f"us_{phase}"] = seconds[phase] * per
        phases = phases + ok[f"us_{phase}"].fillna(0.0)
    ok["us_other"] = ok["us_per_fluid_step"] - phases  # the callbacks and the loop itself
    out = []
    for _, grp in ok.groupby("scene", sort=True):
        grp = grp.sort_values("dx", ascending=False)
        finest = grp.iloc[-1]
        tf, vf, v0 = velocity_after_contact(finest["path"])
        keep = tf >= 0.0
        tf, vf = tf[keep], vf[keep]
        diffs = []
        for _, r in grp.iterrows():
            t, v, _ = velocity_after_contact(r["path"])
            sel = tf <= t.max()
            d = (np.interp(tf[sel], t, v) - vf[sel]) / v0
            diffs.append(float(np.sqrt(np.mean(d * d))))
        grp = grp.assign(diff_finest=diffs)
        coarse = grp.iloc[:-1]
        order = (float(np.polyfit(np.log(coarse["dx"]), np.log(coarse["diff_finest"]), 1)[0])
                 if len(coarse) > 1 else float("nan"))
        out.append(grp.assign(order_finest=order))
    return pd.concat(out, ignore_index=True) if out else ok.iloc[0:0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep", type=Path)
    args = ap.parse_args(argv)
    if not args.sweep.is_dir():
        sys.exit(f"convergence_scale: error: SWEEP_DIR={str(args.sweep)!r} is not a directory")
    table = scale_table(open_sweep(args.sweep))
    cols = [c for c in ("scene", "n_particles", "n_fluid", "dx", "steps", "wall_time_s",
                        "us_per_fluid_step", "us_per_particle_step",
                        *(f"us_{p}" for p in PHASES), "us_other",
                        "error_velocity_theory", "error_velocity_rms",
                        "diff_finest", "order_finest") if c in table]
    table[cols].to_csv(args.sweep / "convergence_scale.csv", index=False)
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(table[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))


if __name__ == "__main__":
    main()
