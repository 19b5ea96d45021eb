"""Numba core: kernels, equation of state, cell sort, pair rates and integration.

Nothing here sees a config object or a file; every function takes arrays and numbers.

How the core is compiled (what a first run waits for; ``analysis/compile_times.py`` measures
it per function):

- Small helpers that take numbers (kernels, the pair terms, the equation of state, a cell's
  stencil) are ``forceinline``: LLVM inlines them into their callers, so the pair loops run as
  one body. They are not inlined by Numba (``inline="always"``), which types and lowers a copy
  of the helper in every caller and made the parallel loops' own passes slow (the strip loop
  alone compiled for 17-24 s that way).
- A helper that takes arrays reads and writes them element by element (``f[X, j]``): a row
  view made inside a helper costs two atomic reference counts per call, which LLVM cannot
  remove once the helper is inlined into a loop (the strip loop ran 2.7x slower so).
- Each ``parallel=True`` function builds a gufunc per ``prange`` (0.3-0.8 s of compilation
  each, even for a trivial loop), so a pass is parallel only where its work is a pass over the
  particles in the time loop; a pass done once a run, or over a few hundred points, is serial.
  The pair loop of the strips is one serial function (``strips._cell_block``) that the
  parallel loop calls once per strip or block.
- No numpy method or slice assignment on arrays where a loop does: their overloads compile
  their own helpers (``ndarray.max``: 0.6 s; ``a[:] = b``: 3 s, for its error message).
"""
