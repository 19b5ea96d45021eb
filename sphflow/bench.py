"""``sphflow-bench``: throughput of the compiled step, apart from any run's output.

For each scene, size and thread count it builds the scene, compiles (or loads the cache),
takes a few warm-up steps and then times ``--steps`` steps and ``--steps`` single force
evaluations (neighbour sort + all rates), ``--repeats`` times, and reports medians:

  python -m sphflow.bench --scene dam_break --sizes 51800 --threads 1,2

Columns: compile_s, ms_per_eval (one force evaluation, neighbour search included),
ms_per_step (a symplectic step: two evaluations plus integration), the phases per step,
particle-steps and particle-evaluations per second, pair interactions per second, mean
neighbours, the bytes of particle arrays per particle and the process's peak RSS.
"""

import argparse
import csv
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

COLUMNS = ("scene", "size", "n_particles", "n_fluid", "threads", "compile_s", "ms_per_eval",
           "ms_per_step", "ms_neighbours", "ms_rates", "ms_integration",
           "mparticle_evals_per_s", "mparticle_steps_per_s", "mpairs_per_s", "mean_neighbours",
           "array_bytes_per_particle", "peak_rss_mb")


def bench_case(scene, size, threads, steps, warmup, repeats, extra=()):
    import numba
    import numpy as np

    from .config import run_spec
    from .core.rates import neighbour_count
    from .core.step import Stepper
    from .run import build, compile_core

    spec = run_spec([f"scene={scene}", f"size={size}", f"threads={threads}", *extra])
    numba.set_num_threads(threads)
    _, parts, params = build(spec)
    compile_s = compile_core(params)
    st = Stepper(parts.x, parts.y, parts.u, parts.v, parts.rho, parts.m, parts.kind,
                 parts.box, params)
    st.prepare()
    dt = st.next_dt()
    for _ in range(warmup):
        st.step(dt)
    per_eval, per_step, phases = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            st.evaluate()
        per_eval.append((time.perf_counter() - t0) / steps)
        st.timers = dict.fromkeys(st.timers, 0.0)
        t0 = time.perf_counter()
        for _ in range(steps):
            st.step(dt)
        per_step.append((time.perf_counter() - t0) / steps)
        phases.append({k: v / steps for k, v in st.timers.items()})
    counts = np.zeros(st.n, dtype=np.int64)
    g = st.grid
    neighbour_count(st.f, st.ik, st.cell_start, g.nx, g.ny, g.x0, g.y0, 1.0 / g.size,
                    params.h, counts)
    pairs = int(counts.sum())
    e = statistics.median(per_eval)
    s = statistics.median(per_step)
    arrays = sum(a.nbytes for a in (st.f, st.f_tmp, st.ik, st.ik_tmp, st.w, st.keys,
                                    st.order, st.cell_start, st.cursor))
    return {
        "scene": scene, "size": size, "n_particles": st.n, "n_fluid": parts.n_fluid,
        "threads": threads, "compile_s": compile_s, "ms_per_eval": 1e3 * e,
        "ms_per_step": 1e3 * s,
        **{f"ms_{k}": 1e3 * statistics.median(p[k] for p in phases) for k in st.timers},
        "mparticle_evals_per_s": st.n / e / 1e6, "mparticle_steps_per_s": st.n / s / 1e6,
        "mpairs_per_s": pairs / e / 1e6, "mean_neighbours": pairs / parts.n_fluid,
        "array_bytes_per_particle": arrays / st.n,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def _ints(text):
    return [int(v) for v in text.split(",") if v]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="sphflow-bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="dam_break")
    ap.add_argument("--sizes", default="51800", help="comma-separated sizes (presets or counts)")
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    ap.add_argument("--steps", type=int, default=10, help="timed steps (and evaluations)")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra config override, e.g. --set solver.delta=0")
    ap.add_argument("--csv", default=None, help="write the table to this CSV file")
    ap.add_argument("--cold", action="store_true",
                    help="compile into an empty Numba cache (cold compile time)")
    args = ap.parse_args(argv)
    threads = _ints(args.threads)
    if "numba" not in sys.modules:
        os.environ.setdefault("NUMBA_NUM_THREADS", str(max(max(threads), os.cpu_count() or 1)))
        if args.cold:
            os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sphflow-numba-")
    rows = []
    print(" ".join(f"{c:>12}" for c in COLUMNS[:5] + COLUMNS[5:]), flush=True)
    for size in args.sizes.split(","):
        for t in threads:
            row = bench_case(args.scene, size, t, args.steps, args.warmup, args.repeats,
                             args.set)
            rows.append(row)
            print(" ".join(f"{row[c]:>12.4g}" if isinstance(row[c], float) else
                           f"{row[c]!s:>12}" for c in COLUMNS), flush=True)
    for size in args.sizes.split(","):
        base = [r for r in rows if r["size"] == size and r["threads"] == 1]
        for r in rows:
            if base and r["size"] == size and r["threads"] > 1:
                print(f"speedup {size} x{r['threads']}: eval "
                      f"{base[0]['ms_per_eval'] / r['ms_per_eval']:.3f}, step "
                      f"{base[0]['ms_per_step'] / r['ms_per_step']:.3f}")
    if args.csv:
        path = Path(args.csv)
        with path.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=COLUMNS)
            writer.writeheader()
            writer.writerows(rows)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
