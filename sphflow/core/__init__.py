"""Numba core: kernels, equation of state, cell sort, pair rates and integration.

Nothing here sees a config object or a file; every function takes arrays and numbers.

How the core is compiled (what a first run waits for; ``analysis/compile_times.py`` measures
it per function):

- The pair loop of the strips is one serial function (``strips._cell_block``) that the parallel
  loop calls once per strip or block. Inlined into the parallel loop (as it was), it gave the
  parfor passes a huge body to work through: that loop alone compiled for 17-24 s; now it and
  its gufunc take about 5 s.
- Small hot helpers (kernels, the pair terms, the equation of state, a cell's stencil) stay
  ``inline="always"`` (Numba inlines their code into the caller). LLVM's inlining of separately
  compiled helpers (``forceinline``) compiled a few seconds faster but ran the pair loop and
  the wall pressure 8-40% slower on two threads, and a helper that makes a row view costs two
  atomic reference counts per call there.
- Each ``parallel=True`` function builds a gufunc per ``prange`` (0.3-0.8 s of compilation
  each, even for a trivial loop), so a pass is parallel only where its work is a pass over the
  particles in the time loop; a pass done once a run, or over a few hundred points, is serial.
- No numpy method or slice assignment on arrays where a loop does: their overloads compile
  their own helpers (``ndarray.max``: 0.6 s; ``a[:] = b``: 3 s, for its error message).
- Processes that share the cache compile a kernel once between them (``compile_lock``): the
  others wait for it and load it.
"""

from .compile_lock import install as _install_compile_lock

_install_compile_lock()  # one compilation of a kernel at a time across processes
