"""sphflow: a Numba-parallel weakly-compressible SPH solver wrapped in Hydra experiment pipelines."""

__version__ = "0.1.0"
