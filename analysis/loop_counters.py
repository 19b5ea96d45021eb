"""Whole runs of two source trees, side by side, by the CPU's counters as well as the clock:
for a noisy shared machine, where the wall-clock loop of a one-second run moves by 10-30%
between minutes.

Each round runs ``sphflow ARGS t_end=SHORT`` and ``sphflow ARGS t_end=LONG`` in each tree
(old first in even rounds, new first in odd ones) under ``perf stat``, and takes the long run
less the short one, so that the start (imports, the cache's load, the scene's build) cancels:
task-clock (CPU seconds), user cycles and user instructions of the loop's extra steps, beside
the long run's own ``wall_time_s``. Instructions hardly move with the machine's load; cycles
and CPU time do, less than the clock.

    python analysis/loop_counters.py /tmp/old /work/main --rounds 4 -- threads=1

Needs ``perf`` (linux-perf) with user counters allowed.
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

EVENTS = ("task-clock", "cycles:u", "instructions:u")
WALL = "wall loop s (the long run's own)"


def counted_run(tree, args, t_end, out):
    """({event: count}, wall_time_s) of one run of ``sphflow`` in ``tree``."""
    import xarray as xr

    done = subprocess.run(["perf", "stat", "-x,", "-e", ",".join(EVENTS), sys.executable, "-m",
                           "sphflow.cli", *args, f"t_end={t_end}", "output.progress=off",
                           f"hydra.run.dir={out}"], cwd=tree, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"loop_counters: the run failed in {tree}:\n{done.stderr[-2000:]}")
    counts = {}
    for line in done.stderr.splitlines():
        parts = line.split(",")
        if len(parts) > 2 and parts[2] in EVENTS:
            counts[parts[2]] = float(parts[0])
    if set(counts) != set(EVENTS):
        raise SystemExit("loop_counters: perf gave no counts (is linux-perf installed and "
                         "perf_event_paranoid low enough?)")
    with xr.open_dataset(Path(out) / "series.nc") as s:
        return counts, float(s.attrs["wall_time_s"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--short", type=float, default=0.004, help="t_end of the short run, s")
    ap.add_argument("--long", type=float, default=0.04, help="t_end of the long run, s")
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    args = argv[cut + 1:]
    names = ("old", "new")
    got = {name: {k: [] for k in (WALL,) + EVENTS} for name in names}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            for name in (names if r % 2 == 0 else names[::-1]):
                tree = getattr(a, name)
                short, _ = counted_run(tree, args, a.short, Path(tmp) / f"{name}{r}s")
                long, wall = counted_run(tree, args, a.long, Path(tmp) / f"{name}{r}l")
                got[name][WALL].append(wall)
                for e in EVENTS:
                    got[name][e].append(long[e] - short[e])
    print("| measure (the counters: long run less short) | old | new | new/old |")
    print("| --- | ---: | ---: | ---: |")
    for k in got["old"]:
        old, new = statistics.median(got["old"][k]), statistics.median(got["new"][k])
        print(f"| {k} | {old:.4g} | {new:.4g} | {new / old:.3f} |")
    print(f"\n{a.rounds} rounds; medians; new = {a.new}, old = {a.old}")


if __name__ == "__main__":
    main()
