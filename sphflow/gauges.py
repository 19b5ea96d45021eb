"""Pressure gauges: named points on the tank's walls or on a body, read every series sample.

A gauge is given in ``scene.gauges`` as ``{name, x, y}`` on a tank wall (the point on the inner
face of the left wall x = 0, the right wall x = the tank's width, or the bottom y = 0) or as
``{name, s, side}`` on a body (``s`` along its ``left`` or ``right`` side from the keel, moving
with it), each with an optional ``size``: the sensor's length along the wall (m), over which the
reading is averaged (0: a point). A reading is the fluid pressure interpolated at the wall point
(``core.probe``); a dry part of a sensor reads 0 (the air's gauge pressure). In ``series.nc``:
``gauge_p (t, gauge)`` Pa and the points ``gauge_x``, ``gauge_y (t, gauge)`` m, with the
coordinate ``gauge`` (the names).
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .config import ConfigError
from .state import Observe

SIDES = ("left", "right")


@dataclass(frozen=True)
class GaugeSpec:
    """One gauge as configured: on a tank wall (x, y) or on a body (s, side)."""

    name: str
    size: float = 0.0
    x: Optional[float] = None
    y: Optional[float] = None
    s: Optional[float] = None
    side: Optional[str] = None

    @property
    def on_body(self):
        return self.s is not None


def parse_gauges(items, key="scene.gauges"):
    """The ``GaugeSpec`` of each item of ``scene.gauges`` (dicts); ConfigError naming the bad
    entry otherwise."""
    specs, names = [], set()
    for k, item in enumerate(items or []):
        where = f"{key}[{k}]"
        if not isinstance(item, dict):
            raise ConfigError(where, item, "a mapping {name, x, y[, size]} or {name, s, side"
                                           "[, size]}")
        unknown = set(item) - {"name", "size", "x", "y", "s", "side"}
        if unknown:
            raise ConfigError(f"{where}.{sorted(unknown)[0]}", item[sorted(unknown)[0]],
                              "absent: a gauge has name, size and x, y or s, side")
        name = item.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise ConfigError(f"{where}.name", name, "a name no other gauge has")
        names.add(name)
        size = _number(f"{where}.size", item.get("size", 0.0), "a sensor length >= 0 in m")
        if "s" in item or "side" in item:
            if item.get("side") not in SIDES:
                raise ConfigError(f"{where}.side", item.get("side"), "left or right")
            s = _number(f"{where}.s", item.get("s"), "a distance >= 0 in m from the keel")
            specs.append(GaugeSpec(name, size, s=s, side=item["side"]))
        else:
            x = _number(f"{where}.x", item.get("x"), "a position in m on a wall", low=None)
            y = _number(f"{where}.y", item.get("y"), "a position in m on a wall", low=None)
            specs.append(GaugeSpec(name, size, x=x, y=y))
    return tuple(specs)


def _number(key, value, allowed, low=0.0):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or (low is not None and value < low):
        raise ConfigError(key, value, allowed)
    return float(value)


class Gauges:
    """The gauges of a run. ``locate(state)`` gives, for every gauge, its point (x, y), the
    unit tangent of the wall there (tx, ty) and the wall's acceleration (ax, ay); each
    sensor's footprint is sampled at points at most half a spacing apart along the tangent."""

    def __init__(self, specs, locate, dx):
        self.names = [g.name for g in specs]
        self.locate = locate
        offsets, owner = [], []
        for k, g in enumerate(specs):
            n = max(1, math.ceil(g.size / (0.5 * dx))) if g.size > 0 else 1
            offsets.append((np.arange(n) + 0.5) / n * g.size - 0.5 * g.size)
            owner.append(np.full(n, k))
        self.offsets = np.concatenate(offsets)
        self.owner = np.concatenate(owner)
        self.count = np.bincount(self.owner, minlength=len(specs))

    def read(self, state):
        """(pressures, x, y) of every gauge in the current state."""
        x, y, tx, ty, ax, ay = (np.asarray(v, dtype=float) for v in self.locate(state))
        # a dry point reads the air's gauge pressure, 0
        return state.gauges(x, y, tx, ty, ax, ay, self.offsets, self.owner, self.count), x, y

    def observer(self):
        def values(state):
            p, x, y = self.read(state)
            return {"gauge_p": p, "gauge_x": x, "gauge_y": y}

        return Observe({"gauge_p": ("Pa", "fluid pressure at the gauge", "gauge"),
                        "gauge_x": ("m", "horizontal position of the gauge", "gauge"),
                        "gauge_y": ("m", "vertical position of the gauge", "gauge")}, values)


def wall_locator(specs, width, layout_width, height, key="scene.gauges"):
    """``locate`` for gauges on the walls of a tank ``width`` wide (nominal; laid out
    ``layout_width`` wide) and ``height`` high: fixed points on the inner faces, the tangent
    along the face, no acceleration. ConfigError for a gauge off the walls or on a body."""
    tol = 1e-9 * max(width, height)
    xs, ys, txs, tys = [], [], [], []
    for k, g in enumerate(specs):
        if g.on_body:
            raise ConfigError(f"{key}[{k}].s", g.s, "absent: this scene has no body")
        if abs(g.x) <= tol and -tol <= g.y <= height:
            xs.append(0.0), ys.append(g.y), txs.append(0.0), tys.append(1.0)
        elif abs(g.x - width) <= tol and -tol <= g.y <= height:
            xs.append(layout_width), ys.append(g.y), txs.append(0.0), tys.append(1.0)
        elif abs(g.y) <= tol and -tol <= g.x <= width + tol:
            xs.append(min(g.x, layout_width)), ys.append(0.0), txs.append(1.0), tys.append(0.0)
        else:
            raise ConfigError(f"{key}[{k}].x", g.x, f"on a wall: x = 0 or x = {width:g} (with "
                              f"0 <= y <= {height:g}) or y = 0")
    fixed = [np.array(v) for v in (xs, ys, txs, tys)]
    zeros = np.zeros(len(specs))
    return lambda state: (*fixed, zeros, zeros)
