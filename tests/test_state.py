"""The read-only state that callbacks and scenes read."""

import numpy as np
import pytest

from sphflow.core.fields import PID, X
from sphflow.simulation import Clock
from sphflow.state import State
from tests.helpers import DX, cloud


def _state(**kw):
    st = cloud(n_side=8, **kw)
    st.prepare()
    return st, State(st, Clock(1.0), DX)


def test_fields_are_read_only_views_of_the_current_buffers():
    st, state = _state()
    with pytest.raises(ValueError):
        state.x[0] = 1.0
    st.step(st.next_dt())  # the sort swaps the buffers
    np.testing.assert_array_equal(state.x, st.f[X])
    np.testing.assert_array_equal(state.pid, st.ik[PID])
    assert state.body is None and state.n == st.n and state.gravity == 0.0
    cell_start, grid = state.cells()  # the last sort's cells, also swapped by the sort
    np.testing.assert_array_equal(cell_start, st.cell_start)
    assert grid is st.grid and cell_start[-1] == st.n
    with pytest.raises(ValueError):
        cell_start[0] = 1


def test_totals_are_computed_once_per_step():
    st, state = _state()
    calls = []
    totals = st.totals
    st.totals = lambda: calls.append(1) or totals()
    first = state.totals
    assert state.totals is first and len(calls) == 1
    state._clock.step += 1
    assert state.totals["mass"] == pytest.approx(first["mass"]) and len(calls) == 2


def test_body_state_carries_the_body_and_its_energy():
    st, state = _state(body="planar", gy=-9.81)
    body = state.body
    assert (body.x, body.v, body.g) == (st.body.state[0], st.body.state[4], 9.81)
    kinetic = 0.5 * body.mass * (body.u ** 2 + body.v ** 2)
    assert body.kinetic_energy == pytest.approx(kinetic)
    assert body.energy == pytest.approx(kinetic + 0.5 * body.inertia * body.omega ** 2
                                        + body.mass * 9.81 * body.y)


def test_where_names_the_particle_by_its_fixed_index():
    st, state = _state()
    i = 5
    assert state.where(i).startswith(f"particle {st.ik[PID, i]} at x = ")
