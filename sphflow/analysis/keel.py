"""How far the fluid of a wedge run got into the wedge: the check of issue 16 on stored runs."""

import math

import numpy as np

from ..core.fields import FLUID
from ..core.guard import wedge_depths
from ..store import open_particles, open_series


def deepest_fluid(run_dir):
    """The deepest fluid particle inside the wedge's geometric triangle over every snapshot of
    a heave-only wedge run, in particle spacings (negative: all the fluid stayed outside).
    The wall model reaches 0.5 (1 - cos beta) dx into the keel's tip."""
    with open_particles(run_dir) as p, open_series(run_dir) as s:
        a = p.attrs
        beta = math.radians(a["deadrise"])
        height = 0.5 * a["breadth"] * math.tan(beta)
        fluid = p.kind.values == FLUID
        deepest = -np.inf
        for k, t in enumerate(p.time.values):
            keel = np.interp(t, s.t.values, s.body_z.values) + a["water_depth"]
            x = np.ascontiguousarray(p.x.values[k][fluid])
            depth = np.empty(x.size)
            wedge_depths(x, np.ascontiguousarray(p.y.values[k][fluid]), 0.5 * a["tank_width"],
                         keel, 0.0, math.tan(beta), height, depth)
            deepest = max(deepest, float(depth.max()) / a["dx"])
        return deepest
