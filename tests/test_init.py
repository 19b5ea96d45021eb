"""The package's import: Numba's cache folder, keyed by the core's source."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("first", ["sphflow", "numba"])
def test_the_kernels_cache_in_the_folder_of_their_source_whatever_is_imported_first(first,
                                                                                    tmp_path):
    """With ``import numba`` before sphflow (a notebook's usual order), Numba has read its
    config already; the package makes it read the cache folder again, so that the kernels do
    not cache beside their source."""
    other = "numba" if first == "sphflow" else "sphflow"
    code = (f"import {first}, {other}, os\n"
            "from sphflow.core import rates\n"
            "print(os.environ['NUMBA_CACHE_DIR'])\n"
            "print(rates.fluid_rates._cache._cache_path)\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    folder, path = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, text=True,
                                  capture_output=True, check=True).stdout.split()
    assert folder.startswith(str(tmp_path / "sphflow" / "numba"))
    assert path.startswith(folder)
