"""A rehearsal of a run's calls into the core that compiles nothing: it finds which kernels
Numba's cache lacks, with the exact signatures the run will ask for.

Inside ``rehearsing()``, a sphflow kernel called from Python (Numba's dispatch finding no
compiled version for the argument types, or ``step.specialise``) is loaded from Numba's cache
where the cache has it; where it has not, the call is noted in ``Rehearsal.missing`` and run
as plain Python instead (``twin``: the kernel's own code, whose calls to other kernels are
plain Python too), so the rehearsal goes on down the same path with valid results. What the
rehearsal leaves compiled in memory is only what the cache held. ``sphflow.precompile``
compiles the missing kernels on several cores at once.
"""

import threading
import types as pytypes
from contextlib import contextmanager

from numba.core.dispatcher import Dispatcher

_active = threading.local()


class Rehearsal:
    """The kernels a rehearsal found missing from the cache: ``missing``, a list of
    (dispatcher, signature) in the order of their first call."""

    def __init__(self):
        self.missing = []
        self._twins = {}  # dispatcher -> its plain-Python twin
        self._namespaces = {}  # module name -> the twins' globals

    def entry(self, dispatcher, sig):
        """What to call for ``dispatcher`` with the argument types ``sig``: its compiled entry
        point, from memory or the cache, or (noted as missing) its twin."""
        if sig in dispatcher.overloads or cached(dispatcher, sig):
            return dispatcher.compile(sig)  # in memory, or loaded from the cache
        if (dispatcher, sig) not in self.missing:  # a few dozen at most
            self.missing.append((dispatcher, sig))
        return self.twin(dispatcher)

    def twin(self, dispatcher):
        """The kernel as a plain Python function, calling the other kernels' twins."""
        twin = self._twins.get(dispatcher)
        if twin is None:
            f = dispatcher.py_func
            twin = self._twins[dispatcher] = pytypes.FunctionType(
                f.__code__, self._namespace(f), f.__name__, f.__defaults__, f.__closure__)
        return twin

    def _namespace(self, f):
        ns = self._namespaces.get(f.__module__)
        if ns is None:  # registered before it is filled: twins of one module share it
            ns = self._namespaces[f.__module__] = dict(f.__globals__)
            for name, value in list(ns.items()):
                if isinstance(value, Dispatcher):
                    ns[name] = self.twin(value)
        return ns


def cached(dispatcher, sig):
    """Whether Numba's cache holds ``dispatcher`` compiled for ``sig`` on this machine (its
    index, read without loading the code)."""
    cache = dispatcher._cache
    index = getattr(cache, "_cache_file", None)
    if index is None:  # caching off for it
        return False
    return cache._index_key(sig, dispatcher.targetctx.codegen()) in index._load_index()


def current():
    """The rehearsal in progress in this thread, or None."""
    return getattr(_active, "rehearsal", None)


def ours(dispatcher):
    return dispatcher.py_func.__module__.startswith("sphflow.")


_compile_for_args = Dispatcher._compile_for_args


def _rehearsed_compile_for_args(self, *args, **kws):
    """Numba's dispatch, on finding no compiled version: inside a rehearsal, a sphflow
    kernel's entry (loaded, or its twin) instead of a compilation."""
    rehearsal = current()
    if rehearsal is None or kws or not ours(self):
        return _compile_for_args(self, *args, **kws)
    return rehearsal.entry(self, tuple(self.typeof_pyval(a) for a in args))


@contextmanager
def rehearsing():
    """A ``Rehearsal`` of the calls made inside the block (see the module's docstring)."""
    if current() is not None:
        raise RuntimeError("a rehearsal is already in progress")
    rehearsal = Rehearsal()
    _active.rehearsal = rehearsal
    Dispatcher._compile_for_args = _rehearsed_compile_for_args
    try:
        yield rehearsal
    finally:
        _active.rehearsal = None
        Dispatcher._compile_for_args = _compile_for_args
