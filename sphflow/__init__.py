"""sphflow: a Numba-parallel weakly-compressible SPH solver in Hydra experiment pipelines."""

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"

# Let readers (notebooks, sphflow-analyze) open the NetCDF/HDF5 files of a run that is still
# writing them; the writer syncs after every snapshot, so what they read is consistent.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")


def _numba_cache_dir():
    """A Numba cache folder keyed by the core's source: Numba invalidates a cached function
    only when its own file changes, not when a constant it imports (a field index, a kernel
    id) does; a folder per source version makes a stale cache impossible, and keeps caches
    out of a possibly read-only site-packages."""
    digest = hashlib.sha1(__version__.encode())
    for path in sorted((Path(__file__).parent / "core").glob("*.py")):
        digest.update(path.read_bytes())
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "sphflow", "numba", digest.hexdigest()[:16])


os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())
if "numba" in sys.modules:  # imported before sphflow, it read its config before the line above
    from numba.core import config as _numba_config

    _numba_config.reload_config()
