"""Time to solution against the peer, PySPH 1.0b2: the same dam break, resolution and
non-dimensional time, alternating the two codes on the same cores.

    bash ../shared/peer/setup_pysph.sh         # once: PySPH into ~/.cache/pysph-venv (~6 min)
    python analysis/peer_compare.py OUT [--resolutions 40,80,160] [--rounds 2] [--threads 2]

For each resolution L/dx = k (L the column's width) and round, PySPH's own ``dam_break_2d``
(through ``../shared/peer/pysph_dam_break_2d.py``, column L = 1 m, ``--dx 1/k``) and sphflow's
``scene=dam_break`` (L = 0.146 m, the particle count of dx = L / k) run to T = t sqrt(2 g / L)
= 2.5, one after the other, the order swapped every round. Each code at its own defaults
(PySPH: WCSPH, Wendland quintic, PEC integrator, adaptive dt at CFL 0.3, one force evaluation
a step; sphflow: ``conf/``). The times compared are the time loops: PySPH's "Run took" and
sphflow's ``wall_time_s`` (neither includes compiling). Both fronts are scored by one function,
``sphflow.scenes.dam_break.front_errors``, against Koshizuka & Oka (1996) and Martin & Moyce
(1952): the foremost fluid particle's edge from the left wall over the column's width, where
the width is the particles' (PySPH's column is k + 1 spacings wide, sphflow's k).

PySPH 1.0b2 does not always get there: at L/dx = 80 it dies (SIGSEGV) at T = 2.43, at 160 its
adaptive step collapses at T = 1.3 and it crawls. Such a run is kept as failed (stopped after
``--peer-timeout`` seconds if it has not ended): its time is its log's from the first output to
the last, and for the comparison both codes are scored up to the earliest end reached at that
resolution (``error_front_rms_common``). The ratio compares the times to that end: where it is
before ``--t-end``, each sphflow run is followed, after all rounds, by one more to that end
(under ``OUT/sphflow_common/``; its time in ``wall_time_common_s``). PySPH's runs keep their own
times, each stopped at or just past that end.

Writes ``OUT/compare.csv`` (one row per run), ``OUT/peer.csv`` (PySPH's rows, the peer CSV of
``sphflow-analyze error --peer``), the sphflow runs under ``OUT/sphflow/`` and PySPH's under
``OUT/pysph/``, then ``sphflow-analyze error OUT/sphflow --error error_front_rms --peer
OUT/peer.csv`` (``OUT/sphflow/error_vs_time.png``: each run to its own end), and where some
run stopped early the same figure to each resolution's common end
(``OUT/sphflow_common/error_vs_time.png``, from the runs to that end and ``OUT/peer_common.csv``:
the fair one), and prints the medians and their ratios.
sphflow does not depend on PySPH: only this script runs it, in its own environment.
"""

import argparse
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import yaml

from sphflow.scenes.base import wall_layers
from sphflow.scenes.dam_break import DamBreak, front_errors
from sphflow.store import open_series
from sphflow.theory import GRAVITY

ROOT = Path(__file__).resolve().parents[1]
PEER = ROOT.parent / "shared" / "peer" / "pysph_dam_break_2d.py"
PYSPH_L = 1.0  # PySPH's column width, m
# Reads PySPH's outputs (in PySPH's environment): time and foremost fluid x of each, and from the
# first the column's first and last particle columns, the inner wall layer and the counts.
PYSPH_FRONTS = r"""
import glob, json, sys
import numpy as np
from pysph.solver.utils import load
files = sorted(glob.glob(sys.argv[1] + '/*_[0-9]*.npz'), key=lambda f: int(f[:-4].split('_')[-1]))
t, xmax = [], []
for k, name in enumerate(files):
    d = load(name)
    x = d['arrays']['fluid'].get('x')
    t.append(float(d['solver_data']['t']))
    xmax.append(float(x.max()))
    if k == 0:
        xb = d['arrays']['boundary'].get('x')
        first = dict(x0=float(x.min()), x1=float(x.max()), wall=float(xb[xb < x.min()].max()),
                     n_fluid=int(x.size), n_boundary=int(xb.size))
print(json.dumps(dict(t=t, xmax=xmax, **first)))
"""


def dam_break():
    """sphflow's dam-break scene as ``conf/`` sets it up."""
    conf = yaml.safe_load((ROOT / "conf" / "scene" / "dam_break.yaml").read_text())
    return DamBreak(**{key: v for key, v in conf.items() if key not in ("_target_", "name")})


def sphflow_size(k):
    """The particle count (fluid and walls) of sphflow's dam break at L / dx = k."""
    scene = dam_break()
    solver = yaml.safe_load((ROOT / "conf" / "solver" / "wcsph.yaml").read_text())
    return scene.count(scene.column / k, wall_layers(solver["h_dx"]))


def run_sphflow(out, k, threads, t_nondim, sub="sphflow"):
    """One sphflow run (under ``out / sub``): its row and its front history (T, Z)."""
    run_dir = out / sub / f"k{k}_{len(list((out / sub).glob(f'k{k}_*')))}"
    size = sphflow_size(k)
    scene = dam_break()
    t_end = t_nondim * scene.time_scale()
    cmd = [str(Path(sys.executable).with_name("sphflow")), "scene=dam_break", f"size={size}",
           f"threads={threads}", f"t_end={t_end:.9g}", "output.progress=off",
           f"hydra.run.dir={run_dir}"]
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    with open_series(run_dir) as s:
        a = dict(s.attrs)
        history = scene.front({"t": s.t.values, "front_x": s.front_x.values}, a["dx"])
    return {"code": "sphflow", "status": a["status"], "k": k, "L_dx": a["column_width"] / a["dx"],
            "n_particles": a["n_particles"], "n_fluid": a["n_fluid"],
            "wall_time_s": a["wall_time_s"], "steps": a["steps"],
            "force_evaluations": a["force_evaluations"],
            "t_final_nondim": a["t_final"] / scene.time_scale(),
            **{key: v for key, v in a.items() if key.startswith("error_front")},
            "path": str(run_dir)}, history


def _log_seconds(line):
    """Seconds of the day of a PySPH log line ('INFO|2026-12-15 05:39:17,506|...')."""
    clock = line.split("|")[1].split()[1]
    h, m, sec = clock.replace(",", ".").split(":")
    return 3600 * int(h) + 60 * int(m) + float(sec)


def run_pysph(out, k, threads, t_nondim, python, timeout=None):
    """One PySPH run: its row and its front history (T, Z). A run that crashes or passes
    ``timeout`` seconds (PySPH 1.0b2 can: its time step collapses, then it dies or crawls) is
    kept: its status says why, its time is the log's from the first output to the last, and
    its front is scored to the last output."""
    run_dir = out / "pysph" / f"k{k}_{len(list((out / 'pysph').glob(f'k{k}_*')))}"
    dx = PYSPH_L / k
    tf = t_nondim / math.sqrt(2.0 * GRAVITY / PYSPH_L)
    steps_guess = tf / (0.3 * 1.3 * dx / (10 * math.sqrt(2 * GRAVITY * 2 * PYSPH_L)))
    pfreq = max(1, int(steps_guess / 50))  # about fifty outputs: the front's history
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [python, str(PEER), "--openmp", "--dx", f"{dx:.9g}", "--tf", f"{tf:.9g}", "--pfreq",
           str(pfreq), "-d", str(run_dir)]
    try:
        res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
        log, code = res.stdout, res.returncode
    except subprocess.TimeoutExpired as err:
        log, code = (err.stdout or b"").decode(), None
    took = re.search(r"Run took: ([0-9.eE+-]+) secs", log)
    if code == 0 and took:
        status, seconds = "completed", float(took.group(1))
    else:
        status = (f"failed (stopped after {timeout:g} s)" if code is None else
                  f"failed (signal {-code})" if code < 0 else f"failed (exit {code})")
        lines = [ln for ln in (run_dir / "db2d_fixed.log").read_text().splitlines()
                 if "Writing output at time" in ln]
        seconds = _log_seconds(lines[-1]) - _log_seconds(lines[0])
    fronts = json.loads(subprocess.run([python, "-c", PYSPH_FRONTS, str(run_dir)], check=True,
                                       capture_output=True, text=True).stdout)
    prof = run_dir / "profile_info.csv"
    evals = (int(pd.read_csv(prof).query("function == 'acceleration_eval_0'")["calls"].sum())
             if prof.is_file() else -1)
    face = 0.5 * (fronts["wall"] + fronts["x0"])  # the wall's face: half-way to the fluid
    width = fronts["x1"] - fronts["x0"] + dx  # the particles' column: k + 1 spacings
    T = [t * math.sqrt(2.0 * GRAVITY / PYSPH_L) for t in fronts["t"]]
    Z = [(x + 0.5 * dx - face) / width for x in fronts["xmax"]]
    return {"code": "PySPH 1.0b2", "status": status, "k": k, "L_dx": width / dx,
            "n_particles": fronts["n_fluid"] + fronts["n_boundary"], "n_fluid": fronts["n_fluid"],
            "wall_time_s": seconds, "steps": evals, "force_evaluations": evals,
            "t_final_nondim": T[-1], **front_errors(T, Z, t_nondim), "path": str(run_dir)}, \
        (T, Z)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--resolutions", default="40,80,160", help="L/dx values, comma separated")
    ap.add_argument("--rounds", type=int, default=2, help="runs of each code per resolution")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--t-end", type=float, default=2.5, help="end time T = t sqrt(2 g / L)")
    ap.add_argument("--peer-timeout", type=float, default=1200,
                    help="seconds after which a PySPH run is stopped and kept as failed")
    ap.add_argument("--pysph", default=str(Path.home() / ".cache/pysph-venv/bin/python"),
                    help="PySPH's Python (../shared/peer/setup_pysph.sh installs it)")
    args = ap.parse_args(argv)
    try:
        ks = [int(k) for k in args.resolutions.split(",")]
    except ValueError:
        sys.exit(f"peer_compare: error: --resolutions={args.resolutions!r}: give whole L/dx "
                 f"values, comma separated (e.g. 40,80,160)")
    if not PEER.is_file():
        sys.exit(f"peer_compare: error: the peer's wrapper {str(PEER)!r} is missing (it comes "
                 f"with ../shared/peer/)")
    if not Path(args.pysph).is_file():
        sys.exit(f"peer_compare: error: --pysph={args.pysph!r} does not exist: run "
                 f"bash ../shared/peer/setup_pysph.sh first")
    for sub in ("sphflow", "pysph", "sphflow_common"):
        (args.out / sub).mkdir(parents=True, exist_ok=True)
    rows, histories = [], {}
    for r in range(args.rounds):
        for k in ks:
            runs = [lambda: run_pysph(args.out, k, args.threads, args.t_end, args.pysph,
                                      args.peer_timeout),
                    lambda: run_sphflow(args.out, k, args.threads, args.t_end)]
            for run in (runs if r % 2 == 0 else runs[::-1]):
                row, histories[len(rows)] = run()
                rows.append({"round": r, **row})
                print(f"round {r} L/dx {k:4d} {row['code']:12s} {row['n_particles']:7d} "
                      f"particles {row['wall_time_s']:8.1f} s {row['force_evaluations']:6d} "
                      f"evaluations, T {row['t_final_nondim']:.3f} {row['status']}, front "
                      f"error {100 * row.get('error_front_rms', math.nan):.2f}% (KO) "
                      f"{100 * row.get('error_front_rms_mm', math.nan):.2f}% (MM)", flush=True)
                pd.DataFrame(rows).to_csv(args.out / "compare.csv", index=False)
    table = pd.DataFrame(rows)
    # both codes scored to the same end: the earliest any run of that resolution reached
    t_common = table.groupby("k")["t_final_nondim"].transform("min")
    for i, (T, Z) in histories.items():
        common = front_errors(T, Z, t_common[i])
        table.loc[i, "t_common_nondim"] = t_common[i]
        table.loc[i, "error_front_rms_common"] = common.get("error_front_rms", math.nan)
        table.loc[i, "error_front_rms_mm_common"] = common.get("error_front_rms_mm", math.nan)
    # the time to the common end: where a run stopped early, sphflow runs again (as many
    # rounds) to that T, so that the ratio compares the two codes' times to the same T;
    # PySPH's runs keep their own (each stopped at, or within a step of, that end)
    table["wall_time_common_s"] = table["wall_time_s"]
    sphflow_rows = table["code"] == "sphflow"
    short = set(table.loc[sphflow_rows & (t_common < args.t_end - 1e-6), "k"])
    rerun = [k for k in ks if k in short]  # the resolutions where some run stopped early
    for k in rerun:
        mine = table.index[(table["k"] == k) & sphflow_rows]
        tc = float(t_common[mine[0]])
        for i in mine:
            row, _ = run_sphflow(args.out, k, args.threads, tc, sub="sphflow_common")
            table.loc[i, "wall_time_common_s"] = row["wall_time_s"]
            print(f"L/dx {k:4d} sphflow to the common end T = {tc:.3f}: "
                  f"{row['wall_time_s']:.1f} s", flush=True)
    table.to_csv(args.out / "compare.csv", index=False)
    peer = table[table["code"] != "sphflow"]
    peer.to_csv(args.out / "peer.csv", index=False)
    analyze = str(Path(sys.executable).with_name("sphflow-analyze"))
    subprocess.run([analyze, "error", str(args.out / "sphflow"), "--error", "error_front_rms",
                    "--peer", str(args.out / "peer.csv")], check=True)
    if rerun:  # the figure of the times and errors to each resolution's common end
        common = peer.assign(wall_time_s=peer["wall_time_common_s"],
                             error_front_rms=peer["error_front_rms_common"])
        common.to_csv(args.out / "peer_common.csv", index=False)
        own = table[sphflow_rows & ~table["k"].isin(rerun)]["path"]
        subprocess.run([analyze, "error", str(args.out / "sphflow_common"), *own, "--error",
                        "error_front_rms", "--peer", str(args.out / "peer_common.csv")],
                       check=True)
    med = table.groupby(["k", "code"]).median(numeric_only=True).unstack("code")
    print("\nmedians: loop s to the common end T; front error against KO and MM to it; the "
          "time ratio PySPH / sphflow")
    for k in ks:
        t, e, m = (med.loc[k, col] for col in ("wall_time_common_s", "error_front_rms_common",
                                               "error_front_rms_mm_common"))
        failed = (table["k"] == k) & ~table["status"].str.startswith("completed")
        print(f"L/dx {k} (to T = {med.loc[k, 't_common_nondim'].min():.3f}): PySPH "
              f"{t['PySPH 1.0b2']:.1f} s ({100 * e['PySPH 1.0b2']:.2f}%, "
              f"{100 * m['PySPH 1.0b2']:.2f}%), sphflow {t['sphflow']:.1f} s "
              f"({100 * e['sphflow']:.2f}%, {100 * m['sphflow']:.2f}%): "
              f"{t['PySPH 1.0b2'] / t['sphflow']:.2f}x"
              + (f"; {failed.sum()} run(s) failed" if failed.any() else ""))


if __name__ == "__main__":
    main()
