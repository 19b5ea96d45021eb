import json
import os
import subprocess
import sys

from sphflow.core import compile_lock

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

_KERNEL = r"""
import json, sys, time
import numba, numpy as np
from sphflow.core import cells, compile_lock

a = np.zeros(4, dtype=np.int64)
sig = tuple(numba.typeof(x) for x in (a, a, a, a))
d = cells.counting_sort
if sys.argv[1] == "holder":  # takes the lock, says so, and compiles slowly under it
    with compile_lock.held(d, sig):
        print("locked", flush=True)
        time.sleep(2.0)
        type(d).compile.__wrapped__(d, sig)
else:  # compiles the same kernel as Numba is asked to
    d.compile(sig)
print(json.dumps([sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values())]))
"""


def test_numba_s_compile_is_wrapped_once():
    from numba.core import dispatcher

    compile_lock.install()  # a second install changes nothing
    assert dispatcher.Dispatcher.compile.sphflow_locked
    assert not getattr(dispatcher.Dispatcher.compile.__wrapped__, "sphflow_locked", False)


def test_a_kernel_another_process_is_compiling_is_waited_for_and_loaded(tmp_path):
    """While one process holds a kernel's lock and compiles it, another that needs the same
    kernel waits and then loads it from the cache: one compilation, not two (unlocked, the
    second would compile it during the first one's two seconds)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    holder = subprocess.Popen([sys.executable, "-c", _KERNEL, "holder"], env=env, cwd=ROOT,
                              stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "locked"
    other = subprocess.run([sys.executable, "-c", _KERNEL, "other"], env=env, cwd=ROOT,
                           capture_output=True, text=True, timeout=300)
    held_out = holder.communicate(timeout=300)[0]
    assert holder.returncode == 0 and other.returncode == 0, other.stderr[-2000:]
    assert json.loads(other.stdout.strip().splitlines()[-1]) == [1, 0]  # loaded, not compiled
    assert json.loads(held_out.strip().splitlines()[-1]) == [0, 1]  # the holder compiled it


def test_a_lock_this_process_holds_is_not_taken_again():
    """Inside its own lock (a recursive compilation) the same kernel and types pass straight
    through: a second flock of the file here would wait for itself."""
    import numba
    import numpy as np

    from sphflow.core import cells

    a = np.zeros(4, dtype=np.int64)
    sig = tuple(numba.typeof(x) for x in (a, a, a, a))
    with compile_lock.held(cells.counting_sort, sig):
        assert len(compile_lock._HELD) == 1
        with compile_lock.held(cells.counting_sort, sig):  # returns at once
            assert len(compile_lock._HELD) == 1
    assert not compile_lock._HELD
