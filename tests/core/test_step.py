"""The assembled stepper: its phases, time step, views and bookkeeping, and results that do not
depend on the thread count however many threads share the strips, the blocks, the gather loop
and the sort bands (more threads than this machine has cores)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from sphflow.core import rates
from sphflow.core.fields import FLUID, KIND, M, PID, RHO, U, X
from sphflow.core.step import WALL_LITERALS, specialise
from tests.helpers import cloud


def test_a_step_takes_two_evaluations_and_keeps_every_particle():
    st = cloud(n_side=12, wall_layers=3, gy=-9.81, delta=0.1, parallel="strips")
    st.prepare()
    assert st.evaluations == 0  # the first evaluation (prepare) is not a step's
    before = st.snapshot()
    mass = st.f[M].sum()
    st.step(st.next_dt())
    st.step(st.next_dt())
    assert st.evaluations == 4
    assert sorted(st.ik[PID]) == list(range(st.n))  # a permutation: no particle lost
    after = st.snapshot()
    walls = st.kind() != FLUID
    np.testing.assert_array_equal(after["x"][walls], before["x"][walls])  # walls stay
    assert not np.array_equal(after["x"][~walls], before["x"][~walls])  # the fluid moves
    assert st.f[M].sum() == pytest.approx(mass, rel=1e-14)  # mass moves with the particles
    assert set(st.timers) == {"neighbours", "rates", "integration"}  # no body, no body timer
    assert all(v > 0 for v in st.timers.values())


def test_snapshot_and_kind_undo_the_cell_sort():
    st = cloud(n_side=10, wall_layers=2)
    x0 = st.f[X][np.argsort(st.ik[PID])].copy()
    st.prepare()
    assert not np.array_equal(st.ik[PID], np.arange(st.n))  # the sort did reorder
    np.testing.assert_array_equal(st.snapshot()["x"], x0)  # original order, unchanged values
    kinds = st.kind()
    assert (kinds[st.ik[PID]] == st.ik[KIND]).all()


def test_time_step_is_the_cfl_of_the_smallest_limit():
    st = cloud(n_side=10, cfl=0.3)
    st.prepare()
    vmax, amax, mumax = st.limits
    p = st.params
    want = 0.3 * min(p.h / (p.c0 + max(vmax, mumax)), np.sqrt(p.h / amax))
    assert st.next_dt() == pytest.approx(want, rel=1e-15)
    st.f[RHO, 0] = np.nan  # a broken particle is the guard's business, not dt's
    st.prepare()
    assert np.isfinite(st.next_dt())


def test_the_relative_time_step_does_not_see_a_uniform_translation():
    # relative: c0 + the pairs' largest approach, which moving the whole cloud does not change;
    # absolute: c0 + max(|v|, mu), which the translation's speed shrinks
    dts = {}
    for rule in ("relative", "absolute"):
        for drift in (0.0, 10.0):
            st = cloud(n_side=10, cfl_speed=rule)
            st.f[U] += drift
            st.prepare()
            dts[rule, drift] = st.next_dt()
            vmax, amax, mumax = st.limits
            p = st.params
            speed = mumax if rule == "relative" else max(vmax, mumax)
            want = p.cfl * min(p.h / (p.c0 + speed), np.sqrt(p.h / amax))
            assert dts[rule, drift] == pytest.approx(want, rel=1e-15)
    assert dts["relative", 10.0] == pytest.approx(dts["relative", 0.0], rel=1e-9)
    assert dts["absolute", 10.0] < 0.75 * dts["absolute", 0.0]
    assert dts["relative", 0.0] >= dts["absolute", 0.0]


def test_specialise_takes_the_literals_by_name():
    st = cloud(n_side=4)
    args = st._wall_args()
    entry = specialise(rates.wall_pressure, args, WALL_LITERALS)
    entry(*args)  # callable with the same arguments
    with pytest.raises(TypeError, match="kernal"):
        specialise(rates.wall_pressure, args, ("kernal", "varh"))
    with pytest.raises(TypeError):
        specialise(rates.wall_pressure, args[:-1], WALL_LITERALS)


_PROGRAM = r"""
import hashlib, json
import numba
from sphflow.core import step
from tests.helpers import stepper_for

step.BAND_SORT_WORK = 0  # the band-parallel sort at every thread count above 1
out = {}
for scene in ("dam_break", "wedge"):
    for parallel in ("strips", "gather", "blocks"):
        for threads in (1, 3, 7):
            numba.set_num_threads(threads)
            st = stepper_for(f"scene={scene}", "size=tiny", f"solver.parallel={parallel}",
                             "solver.block_width=3")
            st.prepare()
            for _ in range(15):
                st.step(st.next_dt())
            digest = hashlib.sha256(st.f.tobytes() + st.ik.tobytes()).hexdigest()
            out[f"{scene} {parallel} {threads}"] = digest
print(json.dumps(out))
"""


@pytest.mark.slow
def test_steps_are_bitwise_identical_on_1_3_and_7_threads():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env = dict(os.environ, NUMBA_NUM_THREADS="7")
    done = subprocess.run([sys.executable, "-c", _PROGRAM], env=env, capture_output=True,
                          text=True, timeout=600, cwd=root)
    assert done.returncode == 0, done.stderr[-2000:]
    digests = json.loads(done.stdout.strip().splitlines()[-1])
    for scene in ("dam_break", "wedge"):
        for parallel in ("strips", "gather", "blocks"):
            got = {t: digests[f"{scene} {parallel} {t}"] for t in (1, 3, 7)}
            assert len(set(got.values())) == 1, (scene, parallel, got)


def test_the_walls_viscosity_is_compiled_in_only_where_it_differs_from_the_fluid_s():
    from sphflow.core.rates import WALLS_AS_FLUID, WALLS_OWN_ALPHA, WALLS_SLIP

    assert cloud(n_side=4, wall_layers=3).walls == WALLS_AS_FLUID  # wall_alpha = alpha
    assert cloud(n_side=4, wall_layers=3, wall_alpha=0.05).walls == WALLS_OWN_ALPHA
    assert cloud(n_side=4, wall_layers=3, wall_viscosity="normal").walls == WALLS_SLIP


def test_free_slip_walls_need_the_tank_they_belong_to():
    from sphflow.core.step import Stepper
    from tests.helpers import params

    one = np.ones(1)
    with pytest.raises(ValueError, match="container"):
        Stepper(0.5 * one, 0.5 * one, 0 * one, 0 * one, 1000 * one, one, np.zeros(1, np.int8),
                (0.0, 0.0, 1.0, 1.0), params(wall_viscosity="normal"))


def test_the_updating_sort_leaves_the_run_bitwise_unchanged_and_is_used(monkeypatch):
    from sphflow.core import cells, step

    monkeypatch.setattr(step, "BAND_SORT_WORK", 10**12)  # the serial sorts only
    calls, changed = [], []
    resort = cells.resort

    def counted(keys, sorted_keys, *rest):
        changed.append(int((keys != sorted_keys).sum()))  # particles that changed cells
        calls.append(resort(keys, sorted_keys, *rest))
        return calls[-1]

    out = []
    for updating in (False, True):  # always the counting sort / the updating sort if it can
        monkeypatch.setattr(cells, "resort", counted if updating else lambda *a: False)
        st = cloud(n_side=30, seed=3, wall_layers=3, rho_spread=(-0.005, 0.01), alpha=0.1,
                   delta=0.1, gy=-9.81)
        st.prepare()
        for _ in range(6):
            st.step(st.next_dt())
        out.append((st.f.copy(), st.ik.copy(), st.cell_start.copy()))
    assert len(calls) == 12 and all(calls)  # two sorts a step, none fell back
    assert sum(changed) > 0
    for a, b in zip(*out):
        np.testing.assert_array_equal(a, b)
