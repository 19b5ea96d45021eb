"""Time two source trees of sphflow side by side: ``sphflow-bench`` of each, alternated in
rounds on the same machine, and the ratio of their times per step.

    python analysis/side_by_side.py OLD_TREE NEW_TREE [--rounds 4] -- --scene wedge --sizes small

Each round runs ``python -m sphflow.bench ARGS`` once in each tree (its ``sphflow`` imported from
that tree: the tree is the working directory), old first in even rounds and new first in odd
ones, so a drift of the machine's load falls on both. Per case (scene, size, strategy,
threads) it prints each tree's median over the rounds of ``ms_per_step`` and of its fastest
repeat ``ms_per_step_min``, and new / old for both. A git worktree makes the old tree:
``git worktree add /tmp/old HEAD~3``.
"""

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

KEY = ("scene", "size", "parallel", "threads")


def bench(tree, args, out):
    done = subprocess.run([sys.executable, "-m", "sphflow.bench", *args, "--csv", str(out)],
                          cwd=tree, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"side_by_side: sphflow-bench failed in {tree}:\n{done.stderr[-2000:]}")
    with open(out) as fh:
        return list(csv.DictReader(fh))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=4)
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    args = argv[cut + 1:]  # after --: the arguments of sphflow-bench
    times = {"old": defaultdict(list), "new": defaultdict(list)}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            for name in (("old", "new") if r % 2 == 0 else ("new", "old")):
                tree = getattr(a, name)
                for row in bench(tree, args, Path(tmp) / f"{name}{r}.csv"):
                    key = tuple(row[k] for k in KEY)
                    times[name][key].append((float(row["ms_per_step"]),
                                             float(row["ms_per_step_min"])))
    print("| scene | size | parallel | threads | old ms/step | new ms/step | new/old | "
          "old min | new min | new/old (min) |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for key in times["old"]:
        old = [statistics.median(v) for v in zip(*times["old"][key])]
        new = [statistics.median(v) for v in zip(*times["new"][key])]
        print(f"| {' | '.join(key)} | {old[0]:.3f} | {new[0]:.3f} | {new[0] / old[0]:.3f} | "
              f"{old[1]:.3f} | {new[1]:.3f} | {new[1] / old[1]:.3f} |")


if __name__ == "__main__":
    main()
