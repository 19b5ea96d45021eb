"""First contact of the wedge at every deadrise and resolution (issue 16), beyond what CI runs.

For deadrise 5 to 60 degrees, free fall and forced entry, and sizes from tiny to 1,000,000
particles, runs 2 ms through the first contact and prints one line per run: its status (a guard
trip is "unstable" with its message), the deepest fluid particle inside the geometric wedge over
the snapshots (in spacings; the wall model reaches 0.5 (1 - cos beta) dx at the keel's tip), the
steps and the loop's wall time. Writes the table to keel_sweep.csv in OUT_DIR (default: the
current directory).

    python analysis/keel_sweep.py [OUT_DIR] [--sizes tiny,small,...] [--deadrise 5,10,...]

The CI-sized part of the sweep is tests/scenes/test_wedge.py (tiny, small and 100,000).
"""

import argparse
import csv
import math
import sys
import tempfile
import time
from pathlib import Path

import xarray as xr

from sphflow.analysis.keel import deepest_fluid
from sphflow.config import run_spec
from sphflow.run import run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir", nargs="?", default=".")
    ap.add_argument("--sizes", default="tiny,small,medium,100000,large,400000,1000000")
    ap.add_argument("--deadrise", default="5,10,20,30,45,60")
    ap.add_argument("--scenes", default="wedge,wedge_forced")
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    print("scene deadrise size n_particles status deepest_dx allowed_dx steps wall_s message",
          flush=True)
    for size in args.sizes.split(","):
        for scene_name in args.scenes.split(","):
            for deadrise in args.deadrise.split(","):
                overrides = [f"scene={scene_name}", f"scene.deadrise={deadrise}", f"size={size}",
                             "t_end=0.002", "output.dt=0.0005", "output.progress=off"]
                spec = run_spec(overrides)
                with tempfile.TemporaryDirectory() as tmp:
                    t0 = time.perf_counter()
                    outcome = run(spec, tmp)
                    with xr.open_dataset(Path(tmp) / "series.nc") as s:
                        n, wall = s.attrs["n_particles"], s.attrs["wall_time_s"]
                    deepest = deepest_fluid(tmp)
                row = {"scene": scene_name, "deadrise": float(deadrise), "size": size,
                       "n_particles": n, "status": outcome.status, "deepest_dx": deepest,
                       "allowed_dx": 0.5 * (1 - math.cos(math.radians(float(deadrise)))) + 0.1,
                       "steps": outcome.steps, "wall_s": wall,
                       "total_s": time.perf_counter() - t0, "message": outcome.message}
                rows.append(row)
                print(f"{scene_name} {deadrise} {size} {n} {outcome.status} {deepest:.3f} "
                      f"{row['allowed_dx']:.3f} {outcome.steps} {wall:.1f} {outcome.message}",
                      flush=True)
    with (out / "keel_sweep.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    bad = [r for r in rows if r["status"] != "completed" or not r["deepest_dx"] < r["allowed_dx"]]
    print(f"{len(rows) - len(bad)} of {len(rows)} runs completed with the fluid outside")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
