"""The assembled step on more threads than this machine has cores: results must not depend on
the thread count however many threads share the strips, the blocks, the gather loop and the sort
bands."""

import json
import os
import subprocess
import sys

_PROGRAM = r"""
import hashlib, json, sys
import numba
from sphflow.config import run_spec
from sphflow.core import step
from sphflow.run import build, make_stepper

step.BAND_SORT_WORK = 0  # the band-parallel sort at every thread count above 1
out = {}
for scene in ("dam_break", "wedge"):
    for parallel in ("strips", "gather", "blocks"):
        for threads in (1, 3, 7):
            numba.set_num_threads(threads)
            spec = run_spec([f"scene={scene}", "size=tiny", f"solver.parallel={parallel}",
                             "solver.block_width=3"])
            sc, parts, params = build(spec)
            st, _ = make_stepper(sc, parts, params)
            st.prepare()
            for _ in range(15):
                st.step(st.next_dt())
            digest = hashlib.sha256(st.f.tobytes() + st.ik.tobytes()).hexdigest()
            out[f"{scene} {parallel} {threads}"] = digest
print(json.dumps(out))
"""


def test_steps_are_bitwise_identical_on_1_3_and_7_threads():
    env = dict(os.environ, NUMBA_NUM_THREADS="7")
    done = subprocess.run([sys.executable, "-c", _PROGRAM], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    digests = json.loads(done.stdout.strip().splitlines()[-1])
    for scene in ("dam_break", "wedge"):
        for parallel in ("strips", "gather", "blocks"):
            got = {t: digests[f"{scene} {parallel} {t}"] for t in (1, 3, 7)}
            assert len(set(got.values())) == 1, (scene, parallel, got)
