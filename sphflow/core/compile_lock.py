"""One compilation of a kernel at a time across processes that share Numba's cache.

Numba's cache lets processes share compiled kernels, but not the work of compiling them: two
processes that need the same missing kernel at the same time (the jobs of a parallel sweep on
one node or over a shared filesystem, the workers of the test suite) both compile it. Here
every sphflow kernel's compilation of a signature takes a lock file in the cache's folder
(``locks/``) first: the first process compiles and writes the cache; the others wait, then
load what it wrote. A signature already compiled in the process takes no lock. The lock is an
advisory ``flock``, released by the system when its holder dies; where there is none (no
``fcntl``, a read-only cache folder, a filesystem that refuses it) kernels compile as Numba
compiles them, unlocked. A kernel's callees lock in their turn inside their caller's lock:
the call graph has no cycle, so neither can the waits (and a lock this process holds already
is not taken again).
"""

import hashlib
import os
from contextlib import contextmanager

try:
    import fcntl
except ImportError:  # no flock (Windows): unlocked
    fcntl = None

PACKAGE = "sphflow."
_HELD = set()  # the lock files this process holds (a recursive compilation takes none again)


@contextmanager
def held(dispatcher, args):
    """The lock of ``dispatcher`` for the argument types ``args``, held while the block runs
    (or no lock where none can be taken, or where this process holds it already)."""
    handle = path = None
    try:
        folder = os.path.join(dispatcher._cache.cache_path, "locks")
        fn = dispatcher.py_func
        key = f"{fn.__module__}.{fn.__qualname__}{tuple(str(a) for a in args)}"
        path = os.path.join(folder, hashlib.sha1(key.encode()).hexdigest()[:20] + ".lock")
        if path not in _HELD:  # a second flock of the same file here would wait for itself
            os.makedirs(folder, exist_ok=True)
            handle = open(path, "a")
            fcntl.flock(handle, fcntl.LOCK_EX)
            _HELD.add(path)
    except (OSError, AttributeError):  # no lock here: compile as Numba does
        if handle is not None:
            handle.close()
        handle = None
    try:
        yield
    finally:
        if handle is not None:
            _HELD.discard(path)
            handle.close()  # closing releases the flock


def install():
    """Wrap Numba's ``Dispatcher.compile`` once per process so that cached sphflow kernels
    compile under ``held``; other functions are left as they are."""
    from numba.core import dispatcher, sigutils
    from numba.core.caching import NullCache

    original = dispatcher.Dispatcher.compile
    if fcntl is None or getattr(original, "sphflow_locked", False):
        return

    def compile(self, sig):
        if isinstance(self._cache, NullCache) or \
                not self.py_func.__module__.startswith(PACKAGE):
            return original(self, sig)
        args, _ = sigutils.normalize_signature(sig)
        if tuple(args) in self.overloads:  # compiled or loaded here already
            return original(self, sig)
        with held(self, args):
            return original(self, sig)

    compile.sphflow_locked = True
    compile.__wrapped__ = original
    dispatcher.Dispatcher.compile = compile
