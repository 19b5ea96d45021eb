"""Which compiled function spends the instructions (or cycles) of a run: ``perf record`` of one
run of ``sphflow`` per source tree, with Numba's compiled code named.

perf cannot name the code Numba compiles at run time; it reads names from
``/tmp/perf-<pid>.map`` where a process writes them. Each run here is a child that runs the
command line in-process and, at its end, writes that map: every compiled function of every
dispatcher, its address from the code library, its size up to the next one. The report then
sums perf's samples per sphflow function (its gufuncs and inlined helpers included) and per
shared object, for each tree side by side. Counts are sampled (some thousands of samples):
differences under a few percent of a function's count are noise; ``loop_counters.py`` counts
whole runs exactly.

    python analysis/jit_profile.py /tmp/old /work/main [--event cycles:u] -- threads=1 t_end=0.04

Needs ``perf`` (linux-perf) with user counters allowed. A tree's cache should be warm (run it
once) so that the profile is of the run, not of the compilation.
"""

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

_CHILD = r"""
import atexit, gc, os, sys

def write_map():
    from numba.core.dispatcher import Dispatcher
    rows, seen = [], set()
    for d in gc.get_objects():
        if not isinstance(d, Dispatcher):
            continue
        for cres in list(d.overloads.values()):
            lib = cres.library
            if id(lib) in seen:
                continue
            seen.add(id(lib))
            functions = []
            for attr in ("_final_module", "_shared_module"):  # compiled here, or from the cache
                module = getattr(lib, attr, None)
                if module is not None:
                    functions += [fn.name for fn in module.functions if not fn.is_declaration]
            for name in functions:
                try:
                    address = lib.get_pointer_to_function(name)
                except Exception:  # inlined or internal: no address of its own
                    continue
                if address:
                    rows.append((address, f"{d.py_func.__module__}.{d.py_func.__name__}"))
    rows.sort()
    with open(f"/tmp/perf-{os.getpid()}.map", "w") as f:
        for k, (address, name) in enumerate(rows):
            size = rows[k + 1][0] - address if k + 1 < len(rows) else 4096
            f.write(f"{address:x} {max(1, min(size, 1 << 20)):x} {name}\n")

atexit.register(write_map)
sys.argv = ["sphflow"] + sys.argv[1:]
from sphflow.cli import main
main()
"""


def profile(tree, args, event, out):
    """{name: samples' period} of one run in ``tree``: Numba's functions by their sphflow
    function, everything else by its shared object."""
    data = Path(out) / "perf.data"
    done = subprocess.run(["perf", "record", "-q", "-e", event, "-o", str(data), sys.executable,
                           "-c", _CHILD, *args, "output.progress=off",
                           f"hydra.run.dir={Path(out) / 'run'}"], cwd=tree,
                          capture_output=True, text=True, env=_env(tree))
    if done.returncode != 0:
        raise SystemExit(f"jit_profile: the run failed in {tree}:\n{done.stderr[-2000:]}")
    report = subprocess.run(["perf", "report", "-i", str(data), "--stdio", "--sort", "dso,sym",
                             "--show-total-period"], capture_output=True, text=True).stdout
    totals = collections.Counter()
    for line in report.splitlines():
        parts = line.split(None, 3)
        if line.startswith("#") or len(parts) < 4 or not parts[1].isdigit():
            continue
        dso, sym = parts[2], parts[3]
        name = sym.split("]", 1)[-1].strip() if dso == "[JIT]" or "sphflow." in sym else dso
        if dso == "[JIT]" and not name.startswith("sphflow."):
            name = "[JIT] unnamed"
        totals[re.sub(r"\s+", " ", name)] += int(parts[1])
    return totals


def _env(tree):
    return {**os.environ, "PYTHONPATH": str(Path(tree).resolve())}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trees", type=Path, nargs="+")
    ap.add_argument("--event", default="instructions:u")
    ap.add_argument("--top", type=int, default=20)
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = ap.parse_args(argv[:cut])
    args = argv[cut + 1:]
    got = []
    for tree in a.trees:
        with tempfile.TemporaryDirectory() as out:
            got.append(profile(tree, args, a.event, out))
    names = sorted(set().union(*got), key=lambda k: -max(g.get(k, 0) for g in got))
    head = " | ".join(str(t) for t in a.trees)
    ratio = " | new/old" if len(got) == 2 else ""
    print(f"| {a.event} | {head}{ratio} |")
    print("| --- |" + " ---: |" * (len(got) + (len(got) == 2)))
    for name in ["total"] + names[:a.top]:
        values = [sum(g.values()) if name == "total" else g.get(name, 0) for g in got]
        cells = " | ".join(f"{v:.4g}" for v in values)
        if len(got) == 2:
            cells += f" | {values[1] / values[0]:.3f}" if values[0] else " | "
        print(f"| {name} | {cells} |")


if __name__ == "__main__":
    main()
