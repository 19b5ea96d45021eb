"""Numba core: kernels, equation of state, cell sort, pair rates and integration.

Nothing here sees a config object or a file; every function takes arrays and numbers.
"""
