"""Fingerprints of the solver's results, for checking that a change leaves them bitwise alone.

Prints a JSON object: for the dam break and the wedge (sizes tiny and small), each strategy
(strips, blocks, gather) and 1 and 2 threads, a hash of the stepper's arrays and time-step limits
after 40 steps; and for nine short whole runs (every scene, planar, tensile, a series stride,
the cubic kernel, free-slip walls), a hash of every data variable of both files with the run's
scores. Run it before and after a change and compare the two files:

    python analysis/bitwise_hashes.py > before.json   # on the old code
    python analysis/bitwise_hashes.py > after.json    # on the new code
    python analysis/bitwise_hashes.py --compare before.json after.json

Hashes depend on the machine and the Numba version: compare only files made on one machine.
"""

import hashlib
import json
import sys
import tempfile
from pathlib import Path

RUNS = [["scene=wedge"], ["scene=wedge_forced"], ["scene=wedge_yettou"], ["scene=dam_break"],
        ["scene=hydrostatic"], ["scene=wedge", "scene.dof=planar", "scene.heel=5"],
        ["scene=wedge", "solver.tensile=0.2", "output.series_stride=3"],
        ["scene=dam_break", "solver.delta=0", "solver.kernel=cubic"],
        ["scene=dam_break_buchner"]]  # free-slip walls (since 2026-12-15)
SCORES = ("steps", "t_final", "p_max", "force_evaluations")


def step_hashes():
    import numba
    import numpy as np

    from sphflow.config import run_spec
    from sphflow.preflight import plan
    from sphflow.run import build, make_stepper

    out = {}
    for scene in ("dam_break", "wedge"):
        for size in ("tiny", "small"):
            for parallel in ("strips", "blocks", "gather"):
                for threads in (1, 2):
                    numba.set_num_threads(threads)
                    run = plan(run_spec([f"scene={scene}", f"size={size}",
                                         f"solver.parallel={parallel}"]))
                    st, _ = make_stepper(run, *build(run))
                    st.prepare()
                    limits = [st.step(st.next_dt()) for _ in range(40)]
                    h = hashlib.sha256(st.f.tobytes() + st.ik.tobytes() +
                                       np.array(limits).tobytes())
                    out[f"step {scene} {size} {parallel} {threads}"] = h.hexdigest()[:16]
    return out


def run_hashes():
    import netCDF4
    import numba
    import numpy as np

    from sphflow.config import run_spec
    from sphflow.run import run

    numba.set_num_threads(2)
    out = {}
    for overrides in RUNS:
        spec = run_spec([*overrides, "size=tiny", "t_end=0.006", "output.dt=0.002",
                         "output.progress=off"])
        with tempfile.TemporaryDirectory() as tmp:
            outcome = run(spec, tmp)
            h = hashlib.sha256()
            scores = {}
            for name in ("particles.nc", "series.nc"):
                with netCDF4.Dataset(Path(tmp) / name) as ds:
                    for var in sorted(ds.variables):
                        h.update(var.encode())
                        values = np.asarray(ds[var][:])
                        if values.dtype == object:  # strings (gauge names): not the pointers
                            values = np.array([str(v) for v in values.ravel()])
                        h.update(values.tobytes())
                    scores.update({k: float(ds.getncattr(k)) for k in ds.ncattrs()
                                   if k.startswith("error_") or k in SCORES})
        out["run " + " ".join(overrides)] = [h.hexdigest()[:16], outcome.status, scores]
    return out


def compare(before, after):
    a, b = json.loads(Path(before).read_text()), json.loads(Path(after).read_text())
    differ = [k for k in sorted(set(a) & set(b)) if a[k] != b[k]]
    for k in differ:
        print(f"{k}: {a[k]} -> {b[k]}")
    for k in sorted(set(a) ^ set(b)):  # a case one file has (one added since, or dropped)
        print(f"{k}: only in {before if k in a else after}")
    common = len(set(a) & set(b))
    print(f"{common - len(differ)} of {common} the same" if differ else
          f"all {common} fingerprints in both the same")
    return 1 if differ else 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--compare"]:
        sys.exit(compare(*sys.argv[2:4]))
    json.dump({**step_hashes(), **run_hashes()}, sys.stdout, indent=1)
    print()
