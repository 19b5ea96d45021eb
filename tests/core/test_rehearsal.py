import numpy as np
import pytest

from sphflow.core import cells, integrate
from sphflow.core.fields import FLUID, NF, NI, RHO, U
from sphflow.core.rehearsal import cached, current, rehearsing


def _keys_int32(n=200, ncells=17, seed=3):
    rng = np.random.default_rng(seed)
    # int32: a signature no run uses, so neither memory nor the cache holds it
    return (rng.integers(0, ncells, n).astype(np.int32), np.zeros(ncells + 1, dtype=np.int32),
            np.zeros(ncells, dtype=np.int32), np.zeros(n, dtype=np.int32))


def test_a_kernel_the_cache_lacks_runs_as_python_and_is_noted_not_compiled():
    keys, start, cursor, order = _keys_int32()
    before = len(cells.counting_sort.overloads)
    with rehearsing() as r:
        assert current() is r
        cells.counting_sort(keys, start, cursor, order)
    assert current() is None
    assert len(cells.counting_sort.overloads) == before  # nothing compiled
    assert [d for d, _ in r.missing] == [cells.counting_sort]
    assert not cached(*r.missing[0])
    np.testing.assert_array_equal(order, np.argsort(keys, kind="stable"))  # a real result
    np.testing.assert_array_equal(start[1:], np.cumsum(np.bincount(keys, minlength=17)))


def test_a_kernel_compiled_already_runs_compiled_and_is_not_missing():
    f = np.zeros((NF, 30))
    f[RHO] = 1000.0
    f[U] = np.linspace(0.0, 1.0, 30)
    ik = np.zeros((NI, 30), dtype=np.int64)
    ik[0] = FLUID
    want = integrate.fluid_totals(f, ik, -9.81, 0.0, 1000.0, 1e5)  # compiles (or loads) it
    with rehearsing() as r:
        got = integrate.fluid_totals(f, ik, -9.81, 0.0, 1000.0, 1e5)
    assert r.missing == [] and got == want


def test_the_twin_of_a_kernel_calls_the_twins_of_the_kernels_it_calls():
    with rehearsing() as r:
        twin = r.twin(integrate.corrector)
    # corrector calls fold_limits and reduce_limits: plain functions in its namespace
    assert twin.__globals__["fold_limits"] is r.twin(integrate.fold_limits)
    assert not hasattr(twin.__globals__["reduce_limits"], "overloads")


def test_rehearsals_do_not_nest_and_leave_numbas_dispatch_as_it_was():
    from numba.core.dispatcher import Dispatcher

    dispatch = Dispatcher._compile_for_args
    with rehearsing():
        with pytest.raises(RuntimeError, match="already"):
            with rehearsing():
                pass
    assert Dispatcher._compile_for_args is dispatch
