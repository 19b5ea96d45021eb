"""Time two source trees of sphflow side by side, alternated in rounds on the same machine:
``sphflow-bench`` (time per step) or, with ``--runs``, whole runs of the command line (the
loop's ``wall_time_s`` and ``compile_time_s`` of ``series.nc``); and the ratio new / old.

    python analysis/side_by_side.py OLD_TREE NEW_TREE [--rounds 4] -- --scene wedge --sizes small
    python analysis/side_by_side.py OLD_TREE NEW_TREE --runs -- scene=dam_break size=medium

Each round runs the command once in each tree (its ``sphflow`` imported from that tree: the
tree is the working directory), old first in even rounds and new first in odd ones, so a drift
of the machine's load falls on both. Per case it prints each tree's median over the rounds and
new / old, and the median of each round's own new / old (the pair run back to back sees the
same machine; each round's figures go to stderr as it ends). For the bench: ``ms_per_step``
and its fastest repeat ``ms_per_step_min``, per (scene, size, strategy, threads). With
``--cold`` each run compiles into an empty Numba cache (``compile_time_s`` is then the first
run's compilation). A git worktree makes the old tree: ``git worktree add /tmp/old HEAD~3``.
"""

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

KEY = ("scene", "size", "parallel", "threads")


def _call(tree, cmd, env):
    done = subprocess.run([sys.executable, *cmd], cwd=tree, capture_output=True, text=True,
                          env=env)
    if done.returncode != 0:
        raise SystemExit(f"side_by_side: {' '.join(cmd[:3])} failed in {tree}:\n"
                         f"{done.stderr[-2000:]}")


def bench(tree, args, out, env):
    """{case: (ms_per_step, ms_per_step_min)} of one sphflow-bench."""
    _call(tree, ["-m", "sphflow.bench", *args, "--csv", str(out)], env)
    with open(out) as fh:
        return {tuple(r[k] for k in KEY): (float(r["ms_per_step"]), float(r["ms_per_step_min"]))
                for r in csv.DictReader(fh)}


def whole_run(tree, args, out, env):
    """{the run: (wall_time_s, compile_time_s)} of one sphflow run."""
    import xarray as xr

    _call(tree, ["-m", "sphflow.cli", *args, "output.progress=off", f"hydra.run.dir={out}"],
          env)
    with xr.open_dataset(Path(out) / "series.nc") as s:
        return {(" ".join(args),): (float(s.attrs["wall_time_s"]),
                                    float(s.attrs["compile_time_s"]))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--runs", action="store_true", help="whole runs of the command line")
    ap.add_argument("--cold", action="store_true", help="an empty Numba cache for every call")
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    args = argv[cut + 1:]  # after --: the arguments of sphflow-bench or of sphflow
    measure, names = (whole_run, ("loop s", "compile s")) if a.runs else \
        (bench, ("ms/step", "ms/step min"))
    times = {"old": defaultdict(list), "new": defaultdict(list)}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            for name in (("old", "new") if r % 2 == 0 else ("new", "old")):
                env = dict(os.environ)
                if a.cold:
                    env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(dir=tmp)
                out = Path(tmp) / f"{name}{r}" if a.runs else Path(tmp) / f"{name}{r}.csv"
                for key, values in measure(getattr(a, name), args, out, env).items():
                    times[name][key].append(values)
            for key in times["new"]:  # each round as it ends: the machine's drift shows
                o, n = times["old"][key][-1][0], times["new"][key][-1][0]
                print(f"round {r}: {' '.join(key)}: old {o:.4g}, new {n:.4g}, new/old "
                      f"{n / o:.3f}", file=sys.stderr, flush=True)
    print(f"| case | old {names[0]} | new {names[0]} | new/old | old {names[1]} | "
          f"new {names[1]} | new/old |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for key in times["old"]:
        old = [statistics.median(v) for v in zip(*times["old"][key])]
        new = [statistics.median(v) for v in zip(*times["new"][key])]
        print(f"| {' '.join(key)} | {old[0]:.3f} | {new[0]:.3f} | {new[0] / old[0]:.3f} | "
              f"{old[1]:.3f} | {new[1]:.3f} | {new[1] / old[1]:.3f} |")
    for key in times["old"]:
        paired = [n[0] / o[0] for o, n in zip(times["old"][key], times["new"][key])]
        print(f"\n{' '.join(key)}: median of the rounds' own new/old "
              f"{statistics.median(paired):.3f} (of {len(paired)}; lowest {min(paired):.3f}, "
              f"highest {max(paired):.3f})")
    print(f"\n{a.rounds} rounds; medians; new = {a.new}, old = {a.old}")


if __name__ == "__main__":
    main()
