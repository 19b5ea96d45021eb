"""``sphflow-bench``: throughput of the compiled step, apart from any run's output.

For each size and strategy (``--parallel gather,strips``) it builds the scene, compiles (or
loads the cache) and takes a few warm-up steps; then, ``--repeats`` times and interleaved over
all cases, it times ``--steps`` single force evaluations (neighbour sort + all rates) and
``--steps`` steps at each thread count, and reports medians:

  python -m sphflow.bench --scene dam_break --sizes 51800 --threads 1,2

Columns: compile_s, ms_per_eval (one force evaluation, neighbour search included),
ms_per_step (a symplectic step: two evaluations plus integration), the same for the fastest
repeat (``_min``: the least disturbed on a shared machine), the phases per step (and
``ms_body`` for a scene with a rigid body, which is built and timed with it, ``ms_shifting``
with ``--set solver.shifting=C``),
particle-steps and particle-evaluations per second (all particles, and fluid particle-steps:
walls cost little, and their share falls as N grows), pair interactions per second, mean
neighbours, the bytes of particle arrays per particle, the process's peak RSS (of the whole
process, which builds every case first: for memory per particle, bench one size at a time) and
the cores this process may use (for reading a speedup curve measured elsewhere), and
``pair_loop_bound``: the speedup the pair loop could reach on that many threads if its time were
its work, counted (not timed) from how the strategy shares out the pairs (``strips.shared_speedup``;
strips and blocks: each colour's blocks; gather: the particles). ``--count`` prints only the
counted columns, without timing, for thread counts this machine does not have.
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

from .config import available_cores

COLUMNS = ("scene", "size", "parallel", "n_particles", "n_fluid", "threads", "compile_s",
           "ms_per_eval", "ms_per_step", "ms_per_eval_min", "ms_per_step_min", "ms_neighbours",
           "ms_rates", "ms_integration", "ms_shifting", "ms_body",
           "mparticle_evals_per_s", "mparticle_steps_per_s", "mfluid_steps_per_s",
           "mpairs_per_s", "mean_neighbours", "array_bytes_per_particle", "peak_rss_mb",
           "cores", "pair_loop_bound")
# --count: the columns that need no timing
COUNT_COLUMNS = ("scene", "size", "parallel", "n_particles", "n_fluid", "threads",
                 "mean_neighbours", "pair_loop_bound")


class Case:
    """One scene, size and strategy: built and compiled once, then timed at each thread count
    in turn (the stepper does not depend on the thread count)."""

    def __init__(self, scene, size, parallel, warmup, extra=()):
        from .config import run_spec
        from .preflight import plan
        from .run import build, make_stepper

        run = plan(run_spec(case_overrides(scene, size, parallel, extra)))
        parts, body = build(run)
        self.scene, self.size, self.parallel = scene, size, parallel
        self.params = run.params
        self.n_fluid = parts.n_fluid
        st, self.compile_s = make_stepper(run, parts, body)  # with the wedge, if any
        st.prepare()
        self.dt = st.next_dt()
        for _ in range(warmup):
            st.step(self.dt)
        self.stepper = st
        self.samples = {}  # threads -> list of (per_eval, per_step, phases)
        self._neighbours = None
        self._block_work = None

    def neighbours(self):
        """Neighbours within the support of every fluid particle (counted once, after the
        warm-up steps)."""
        if self._neighbours is None:
            import numpy as np

            from .core.rates import neighbour_count

            st = self.stepper
            self._neighbours = np.zeros(st.n, dtype=np.int64)
            neighbour_count(st.f, st.ik, st.cell_start, st.grid, self.params.h,
                            self._neighbours)
        return self._neighbours

    def block_work(self):
        """Strips and blocks: (pairs, fluid particles) of every block (``strips.block_pairs``,
        ``strips.block_weights``), the grid's blocks and the visiting orders; counted once,
        after the warm-up steps."""
        if self._block_work is None:
            import numpy as np

            from .core import strips

            st, p = self.stepper, self.params
            g = st.grid
            rows = strips.strip_rows(p.strip_factor, g.reach)
            cols = g.nx if p.parallel == "strips" else p.block_width * g.reach
            orders, counts = strips.block_orders(g.nx, g.ny, rows, cols)
            pairs = np.zeros(counts.sum(), dtype=np.int64)
            strips.block_pairs(st.f, st.ik, st.cell_start, g, p.h, rows, cols, pairs)
            weights = np.zeros_like(pairs)
            strips.block_weights(st.ik, st.cell_start, g.nx, g.ny, rows, cols, weights)
            self._block_work = (pairs, weights, orders, counts,
                                strips.strip_orders(g.ny, rows))
        return self._block_work

    def pair_loop_bound(self, threads):
        """``strips.shared_speedup`` of this case's pair loop on ``threads``, each thread's
        share of the pairs as the loop deals them out: gather and strips, contiguous near-equal
        runs of iterations (Numba's static schedule of a prange) over the particles or over
        each colour's strips in visiting order; blocks, ``strips.share_cuts``."""
        import numpy as np

        from .core import strips

        if self.params.parallel == "gather":
            return strips.shared_speedup([[s.sum() for s in np.array_split(self.neighbours(),
                                                                           threads)]])
        work, weights, orders, counts, strip_orders = self.block_work()
        if self.params.parallel == "strips":  # strip 2 k + c is the k-th of colour c
            return strips.shared_speedup([
                [s.sum() for s in np.array_split(
                    work[2 * strip_orders[c][strip_orders[c] >= 0] + c], threads)]
                for c in range(2)])
        cuts = np.zeros((4, threads + 1), dtype=np.int64)
        strips.share_cuts(weights, orders, counts, threads, cuts)
        return strips.shared_speedup([[work[orders[c, cuts[c, t]:cuts[c, t + 1]]].sum()
                                       for t in range(threads)] for c in range(4)])

    def count_row(self, threads):
        """The columns that need no timing (``COUNT_COLUMNS``) at ``threads``."""
        st = self.stepper
        return {"scene": self.scene, "size": self.size, "parallel": self.parallel,
                "n_particles": st.n, "n_fluid": self.n_fluid, "threads": threads,
                "mean_neighbours": int(self.neighbours().sum()) / self.n_fluid,
                "pair_loop_bound": self.pair_loop_bound(threads)}

    def time(self, threads, steps):
        """One repeat at ``threads``: ``steps`` force evaluations, then ``steps`` steps."""
        import numba

        numba.set_num_threads(threads)
        st = self.stepper
        t0 = time.perf_counter()
        for _ in range(steps):
            st.evaluate()
        per_eval = (time.perf_counter() - t0) / steps
        st.timers = dict.fromkeys(st.timers, 0.0)
        t0 = time.perf_counter()
        for _ in range(steps):
            st.step(self.dt)
        per_step = (time.perf_counter() - t0) / steps
        phases = {k: v / steps for k, v in st.timers.items()}
        self.samples.setdefault(threads, []).append((per_eval, per_step, phases))

    def row(self, threads):
        """Medians over the repeats at ``threads``, and the counted columns."""
        st = self.stepper
        pairs = int(self.neighbours().sum())
        runs = self.samples[threads]
        e = statistics.median(r[0] for r in runs)
        s = statistics.median(r[1] for r in runs)
        arrays = sum(a.nbytes for a in (st.f, st.f_tmp, st.ik, st.ik_tmp, st.w, st.keys,
                                        st.order, st.sorted_keys, st.cell_start, st.cell_start_old,
                                        st.cursor, st.band_bounds, st.band_n))
        return {
            **self.count_row(threads),
            "compile_s": self.compile_s, "ms_per_eval": 1e3 * e, "ms_per_step": 1e3 * s,
            "ms_per_eval_min": 1e3 * min(r[0] for r in runs),
            "ms_per_step_min": 1e3 * min(r[1] for r in runs),
            **{f"ms_{k}": 1e3 * statistics.median(r[2][k] for r in runs) for k in st.timers},
            "mparticle_evals_per_s": st.n / e / 1e6, "mparticle_steps_per_s": st.n / s / 1e6,
            "mfluid_steps_per_s": self.n_fluid / s / 1e6,
            "mpairs_per_s": pairs / e / 1e6,
            "array_bytes_per_particle": arrays / st.n,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "cores": available_cores(),
        }


def bench(scene, sizes, threads, parallels, steps, warmup, repeats, extra=(), count=False):
    """Rows of medians for every size x strategy x thread count. The repeats are interleaved
    (repeat 1 of every case, then repeat 2, ...) so that a noisy spell on a shared machine
    falls on all cases alike; ratios between them are what to read. With ``count``, only the
    counted columns (``COUNT_COLUMNS``), and nothing is timed."""
    # built for the most threads timed: what the stepper compiles (the sort by bands) may
    # depend on it
    built = (*extra, f"threads={max(threads)}") if not count else extra
    cases = [Case(scene, size, par, warmup, built) for size in sizes for par in parallels]
    if count:
        return [case.count_row(t) for case in cases for t in threads]
    import numba

    before = numba.get_num_threads()
    try:
        for _ in range(repeats):
            for case in cases:
                for t in threads:
                    case.time(t, steps)
    finally:
        numba.set_num_threads(before)
    return [case.row(t) for case in cases for t in threads]


def case_overrides(scene, size, parallel, extra=()):
    """The config overrides of one benchmark case."""
    return [f"scene={scene}", f"size={size}", f"solver.parallel={parallel}", *extra]


def _counts(key, text, least, many=True):
    """Whole numbers >= ``least`` from an option (comma-separated if ``many``), or one
    UsageError line."""
    from .preflight import UsageError

    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values or min(values) < least or (not many and len(values) > 1):
        what = "comma-separated whole numbers" if many else "a whole number"
        raise UsageError(f"{key}={text!r} is not allowed; {key} must be {what} >= {least}")
    return values


def _check(args, sizes, parallels):
    """Every other option of the command line, before anything is built or timed: step
    counts, each case's config (scene, size, strategy, --set) and the CSV path."""
    from .preflight import UsageError, check_command_line, check_writable_file

    for key in ("steps", "repeats", "warmup"):
        _counts(f"--{key}", str(getattr(args, key)), 0 if key == "warmup" else 1, many=False)
    if not sizes or not parallels:
        raise UsageError("--sizes and --parallel must each name at least one value")
    for size in sizes:
        for par in parallels:
            check_command_line(case_overrides(args.scene, size, par, args.set),
                               multirun=False, output=False)
    if args.csv:
        check_writable_file("--csv", args.csv)


def _print_row(row, columns):
    cells = (row.get(c, "") for c in columns)  # ms_body only for scenes with a body
    print(" ".join(f"{v:>12.4g}" if isinstance(v, float) else f"{v!s:>12}" for v in cells),
          flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="sphflow-bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="dam_break")
    ap.add_argument("--sizes", default="51800", help="comma-separated sizes (presets or counts)")
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    ap.add_argument("--parallel", default="gather,strips",
                    help="comma-separated strategies (solver.parallel): gather, strips, blocks")
    ap.add_argument("--steps", type=int, default=10, help="timed steps (and evaluations)")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra config override, e.g. --set solver.delta=0")
    ap.add_argument("--csv", default=None, help="write the table to this CSV file")
    ap.add_argument("--cold", action="store_true",
                    help="compile into an empty Numba cache (cold compile time)")
    ap.add_argument("--count", action="store_true",
                    help="time nothing: print the counted columns (pair_loop_bound) for any "
                         "--threads, more than this machine has included")
    args = ap.parse_args(argv)
    sizes = [v for v in args.sizes.split(",") if v]
    parallels = [v for v in args.parallel.split(",") if v]
    from .preflight import UsageError, reserve_numba_threads

    try:
        threads = _counts("--threads", args.threads, 1)
        if "numba" not in sys.modules:  # before the checks, which import it
            reserve_numba_threads(1 if args.count else max(threads))
            if args.cold:
                os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="sphflow-numba-")
        _check(args, sizes, parallels)
    except UsageError as err:
        print(f"sphflow-bench: {err}", file=sys.stderr)
        return 2
    rows = bench(args.scene, sizes, threads, parallels, args.steps, args.warmup, args.repeats,
                 args.set, count=args.count)
    columns = COUNT_COLUMNS if args.count else COLUMNS
    print(" ".join(f"{c:>12}" for c in columns), flush=True)
    for row in rows:
        _print_row(row, columns)
    for r in rows if not args.count else ():
        base = [b for b in rows if (b["size"], b["parallel"], b["threads"]) ==
                (r["size"], r["parallel"], 1)]
        if base and r["threads"] > 1:
            b = base[0]
            print(f"speedup {r['size']} {r['parallel']} x{r['threads']}: eval "
                  f"{b['ms_per_eval'] / r['ms_per_eval']:.3f}, step "
                  f"{b['ms_per_step'] / r['ms_per_step']:.3f} (medians); eval "
                  f"{b['ms_per_eval_min'] / r['ms_per_eval_min']:.3f}, step "
                  f"{b['ms_per_step_min'] / r['ms_per_step_min']:.3f} (fastest repeats)")
    if args.csv:
        path = Path(args.csv)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
