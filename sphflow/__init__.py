"""sphflow: a Numba-parallel weakly-compressible SPH solver wrapped in Hydra experiment pipelines."""

import os

# Let readers (notebooks, sphflow-analyze) open the NetCDF/HDF5 files of a run that is still
# writing them; the writer syncs after every snapshot, so what they read is consistent.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

__version__ = "0.1.0"
