"""Compile seconds per compiled function, for a run of each scene with an empty Numba cache.

Each scene runs in a fresh subprocess whose NUMBA_CACHE_DIR is a new empty folder, so every
function it uses compiles. Numba's event API (``numba.core.event``, kind ``numba:compile``)
records each compilation's start and end; nested compilations (a callee typed inside its
caller, the gufunc of a ``prange`` loop) are subtracted from their caller, so ``self_s`` adds up
to the whole. One row per function: its specialisations (signatures compiled), its own seconds
and its seconds with what it compiled inside it. A second table sums the seconds by compiler
pass (``numba:run_pass``; LLVM's optimisation of the parallel gufuncs runs in the parfor
lowering pass).

    python analysis/compile_times.py [--scenes wedge,dam_break,wedge_forced] [--csv out.csv]
                                     [--processes N]

With ``--processes 1`` (the default) every kernel compiles in the run's own process, so the
table is whole; with more (``SPHFLOW_COMPILE_PROCESSES``, ``sphflow.precompile``) the helper
processes' compilations are not in the table, and the last line's compile_time_s is the
run's wall time to compile.

The run is the scene at ``size=tiny`` to ``t_end`` 2 ms unless ``--set`` gives them (a larger
size compiles nothing new, but for the sort by bands, which a run on two threads uses from
7,500 particles: ``--set size=small --set t_end=0.04`` is the default ``sphflow``). The last
line gives the run's own figure (``series.nc``'s ``compile_time_s``: the stepper and the
callbacks' warm-up) beside the events' total.
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

_CHILD = r"""
import json, sys, tempfile, time
from collections import defaultdict
from pathlib import Path
import numba.core.event as ev

compiles, passes = [], []


class Stack(ev.Listener):
    # exclusive seconds of nested events: each end subtracts its span from its parent's
    def __init__(self, sink, key):
        self.sink, self.key, self.stack = sink, key, []

    def on_start(self, event):
        self.stack.append([time.perf_counter(), 0.0, self.key(event)])

    def on_end(self, event):
        t0, inner, name = self.stack.pop()
        span = time.perf_counter() - t0
        if self.stack:
            self.stack[-1][1] += span
        # the nearest sphflow function that asked for it (Numba's own overloads are typed
        # inside the function that uses them)
        caller = next((k for *_, k in reversed(self.stack) if k.startswith("sphflow.")), "")
        self.sink.append((name, span - inner, span, caller))


def compile_key(event):
    d = event.data["dispatcher"]
    f = d.py_func
    return f"{f.__module__}.{f.__qualname__}"


def pass_key(event):
    return event.data["name"].split(" [")[0]  # "name [function]": by pass


ev.register("numba:compile", Stack(compiles, compile_key))
ev.register("numba:run_pass", Stack(passes, pass_key))

from sphflow.config import run_spec
from sphflow.run import run

overrides = sys.argv[1:]
t0 = time.perf_counter()
with tempfile.TemporaryDirectory() as tmp:
    outcome = run(run_spec([*overrides, "output.progress=off"]), Path(tmp))
    import xarray as xr
    with xr.open_dataset(Path(tmp) / "series.nc") as s:
        attrs = {"compile_time_s": float(s.attrs["compile_time_s"])}
print(json.dumps({"compiles": compiles, "passes": passes, "status": outcome.status,
                  "wall_s": time.perf_counter() - t0, **attrs}))
"""


def measure(overrides, t_end="0.002", processes=1):
    """The compile events of one run of ``overrides`` at size=tiny with an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, SPHFLOW_COMPILE_PROCESSES=str(processes))
        keys = {o.split("=", 1)[0] for o in overrides}
        defaults = [o for o in ("size=tiny", f"t_end={t_end}") if o.split("=")[0] not in keys]
        done = subprocess.run([sys.executable, "-c", _CHILD, *overrides, *defaults], env=env,
                              capture_output=True, text=True,
                              cwd=Path(__file__).resolve().parents[1])
    if done.returncode != 0:
        raise SystemExit(f"compile_times: the run of {overrides} failed:\n"
                         f"{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def by_function(compiles):
    """{function: [specialisations, self seconds, seconds with what it compiled inside}; a
    function of Numba's own (an overload of a builtin or of numpy) is named with the sphflow
    function that used it."""
    rows = defaultdict(lambda: [0, 0.0, 0.0])
    for name, own, span, caller in compiles:
        if not name.startswith("sphflow.") and caller:
            name = f"{name} (in {caller.removeprefix('sphflow.')})"
        r = rows[name]
        r[0] += 1
        r[1] += own
        r[2] += span
    return dict(sorted(rows.items(), key=lambda kv: -kv[1][1]))


def by_pass(passes):
    rows = defaultdict(float)
    for name, own, _span, _caller in passes:
        rows[name] += own
    return dict(sorted(rows.items(), key=lambda kv: -kv[1]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", default="wedge,dam_break,wedge_forced",
                    help="comma-separated scenes (default: %(default)s)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="an override for every run (repeatable), e.g. solver.parallel=gather")
    ap.add_argument("--passes", type=int, default=8, help="compiler passes listed per scene")
    ap.add_argument("--csv", type=Path, help="write the per-function rows here")
    ap.add_argument("--processes", type=int, default=1,
                    help="SPHFLOW_COMPILE_PROCESSES of the runs (default 1: the whole table)")
    args = ap.parse_args(argv)
    out_rows = []
    for scene in args.scenes.split(","):
        r = measure([f"scene={scene}", *args.set], processes=args.processes)
        funcs = by_function(r["compiles"])
        total = sum(v[1] for v in funcs.values())
        print(f"\n## {scene} {' '.join(args.set)} (status {r['status']})\n")
        print("| function | specialisations | self s | with nested s |")
        print("| --- | ---: | ---: | ---: |")
        for name, (n, own, span) in funcs.items():
            print(f"| `{name.removeprefix('sphflow.')}` | {n} | {own:.2f} | {span:.2f} |")
            out_rows.append({"scene": scene, "settings": " ".join(args.set), "function": name,
                             "specialisations": n, "self_s": round(own, 3),
                             "inclusive_s": round(span, 3)})
        print(f"| **all** | {sum(v[0] for v in funcs.values())} | **{total:.2f}** | |")
        print(f"\nthe run's compile_time_s {r['compile_time_s']:.2f}; the events' total "
              f"{total:.2f} s; the process {r['wall_s']:.2f} s")
        print("\n| compiler pass | s |\n| --- | ---: |")
        for name, s in list(by_pass(r["passes"]).items())[:args.passes]:
            print(f"| {name} | {s:.2f} |")
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(out_rows[0]))
            w.writeheader()
            w.writerows(out_rows)


if __name__ == "__main__":
    main()
