"""Measured reference data shipped with the package (copies of ``shared/reference/*.csv``).

Each file starts with ``#`` lines naming its source, then a header line.
"""

from importlib import resources

import numpy as np


def load_reference(name):
    """Columns of ``sphflow/data/<name>.csv`` as a dict of float arrays, plus ``source``."""
    text = resources.files("sphflow").joinpath("data", f"{name}.csv").read_text()
    lines = text.splitlines()
    source = " ".join(line.lstrip("# ") for line in lines if line.startswith("#"))
    rows = [line for line in lines if line and not line.startswith("#")]
    header = rows[0].split(",")
    values = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    out = {col: values[:, k] for k, col in enumerate(header)}
    out["source"] = source
    return out
