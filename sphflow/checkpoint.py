"""Checkpoints: the complete state of a run in ``checkpoint.nc``, and the run continued from it.

A checkpoint holds what the next steps read, in the solver's own order and precision: the
particle fields that carry the state (``f`` rows X .. M: positions, velocities, density, the
walls' and bodies' own accelerations, mass), the work fields (``w``: pressure and the terms
the guard and a snapshot read) and the integer fields (``ik``: kind and the fixed particle
index, whose order is the cell sort's); the time-step limits, the force evaluations and the
phase timers of the stepper; the rigid body; the clock (t, step, the last dt); and every
callback's carried values (the next snapshot time, the guard's running maxima and energy
reference, the records written, the run's segments so far). The arrays of ``f`` not saved are
rewritten by the next step before they are read, and the cell sort's bookkeeping is rebuilt by
a serial sort, whose order equals the band-parallel sort's: so the continuation is bitwise the
run that was not stopped.

The file is written to ``checkpoint.nc.tmp``, synced and renamed, so a crash during the write
leaves the previous checkpoint whole; a SHA-256 of the arrays and values, and the state's
layout number, are checked when it is read back.
"""

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import netCDF4
import numpy as np

from . import __version__
from .core.fields import NI, NW, REORDER_STEP
from .simulation import Callback, WallTimeInterval

FILE = "checkpoint.nc"
LAYOUT = 1  # the layout of the saved state; a checkpoint of another layout is refused
F_ROWS = REORDER_STEP  # f rows X .. M: the state (the others are rewritten before they are read)


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed: missing, damaged or of another layout."""


@dataclass
class Saved:
    """The state of a run at the end of a step."""

    f: np.ndarray  # (F_ROWS, n) float64, cell-sorted order
    w: np.ndarray  # (NW, n) float64
    ik: np.ndarray  # (NI, n) int64
    body: dict  # state, accel, force, start arrays of the rigid body (empty without one)
    values: dict  # clock, stepper scalars and timers, the callbacks' carried values
    config: str = ""  # the run's resolved config (YAML)
    meta: dict = field(default_factory=dict)

    @property
    def t(self):
        return self.values["clock"]["t"]

    @property
    def step(self):
        return self.values["clock"]["step"]


def capture(sim, config, copy=True):
    """The ``Saved`` state of a simulation at the end of its current step; with
    ``copy=False`` its arrays are views of the stepper's, for a state written before the next
    step (a million-particle run then needs no second 112 MB of state to write one)."""
    st = sim.stepper
    body = {}
    if st.body is not None:
        b = st.body
        body = {"state": b.state.copy(), "accel": b.accel.copy(), "force": b.force.copy(),
                "start": b.start.copy()}
    clock = sim.clock
    values = {
        "clock": {"t": clock.t, "step": clock.step, "dt": clock.dt},
        "stepper": {"limits": list(map(float, st.limits)), "evaluations": st.evaluations,
                    "timers": dict(st.timers)},
        "simulation": {"loop_time": sim.loop_time_so_far(), "output_time": sim.output_time},
        "callbacks": {type(cb).__name__: cb.carried(sim) for cb in sim.callbacks},
    }
    keep = np.copy if copy else np.asarray
    return Saved(keep(st.f[:F_ROWS]), keep(st.w), keep(st.ik), body, values, config)


def restore(sim, saved):
    """Put a saved state back into the simulation's stepper and clock (the callbacks take
    their values when the loop starts: ``Simulation.run``)."""
    st = sim.stepper
    if saved.f.shape != (F_ROWS, st.n) or saved.ik.shape != (NI, st.n):
        raise CheckpointError(f"the checkpoint holds {saved.f.shape[1]} particles, the run "
                              f"{st.n}")
    st.f[:F_ROWS] = saved.f
    st.w[:] = saved.w
    st.ik[:] = saved.ik
    st.in_cell_order = False  # the next sort is serial: the same order, fresh bookkeeping
    s = saved.values["stepper"]
    st.limits = tuple(s["limits"])
    st.evaluations = s["evaluations"]
    st.timers.update(s["timers"])
    if st.body is not None:
        for name, value in saved.body.items():
            getattr(st.body, name)[:] = value
    c = saved.values["clock"]
    sim.clock.t, sim.clock.step, sim.clock.dt = c["t"], c["step"], c["dt"]
    sim.resumed = saved


def _digest(f, w, ik, body, values, config):
    h = hashlib.sha256()
    for a in (f, w, ik, *(body[k] for k in sorted(body))):
        h.update(np.ascontiguousarray(a))  # the buffer itself: no copy of the state
    h.update(json.dumps(values, sort_keys=True).encode())
    h.update(config.encode())
    return h.hexdigest()


def write(path, saved):
    """Write ``saved`` to ``path`` through a synced temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    from .store import _ensure_room

    _ensure_room(tmp, saved.f.nbytes + saved.w.nbytes + saved.ik.nbytes)
    ds = netCDF4.Dataset(tmp, "w", format="NETCDF4")
    try:
        ds.createDimension("particle", saved.f.shape[1])
        for name, arr, dims in (("f", saved.f, "f_row"), ("w", saved.w, "w_row"),
                                ("ik", saved.ik, "ik_row")):
            ds.createDimension(dims, arr.shape[0])
            var = ds.createVariable(name, arr.dtype, (dims, "particle"))
            var[:] = arr
        for name, arr in saved.body.items():
            ds.createDimension(f"body_{name}_n", arr.size)
            ds.createVariable(f"body_{name}", "f8", (f"body_{name}_n",))[:] = arr
        ds.setncatts({
            "title": "sphflow checkpoint", "sphflow_version": __version__,
            "state_layout": LAYOUT, "values": json.dumps(saved.values, sort_keys=True),
            "config": saved.config, "body": json.dumps(sorted(saved.body)),
            "sha256": _digest(saved.f, saved.w, saved.ik, saved.body, saved.values,
                              saved.config)})
        ds.sync()
    finally:
        ds.close()
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


_LAST_READ = {}  # the last checkpoint read: the command line's check serves the job


def read(path):
    """The ``Saved`` state in ``path``; CheckpointError (one line) when it is missing, cannot
    be read, fails its checksum or has another state layout. The last file read is kept (by
    path, size and modification time), so the command line's check and the job read it once."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no {path.name} in {path.parent}")
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _LAST_READ:
        saved = _read(path)
        _LAST_READ.clear()
        _LAST_READ[key] = saved
    return _LAST_READ[key]


def _read(path):
    try:
        with netCDF4.Dataset(path) as ds:
            ds.set_auto_mask(False)  # plain arrays, read once (no masked copy)
            meta = {k: ds.getncattr(k) for k in ds.ncattrs()}
            if meta.get("state_layout") != LAYOUT:
                raise CheckpointError(
                    f"{path.name} has state layout {meta.get('state_layout')} (sphflow "
                    f"{meta.get('sphflow_version', '?')}); this sphflow ({__version__}) reads "
                    f"layout {LAYOUT}")
            f, w, ik = (ds[name][:] for name in ("f", "w", "ik"))
            body = {name: ds[f"body_{name}"][:] for name in json.loads(meta["body"])}
            values = json.loads(meta["values"])
            config = meta["config"]
    except CheckpointError:
        raise
    except (OSError, RuntimeError, KeyError, IndexError, ValueError) as err:
        raise CheckpointError(f"{path.name} cannot be read ({err})") from None
    if f.shape[0] != F_ROWS or w.shape[0] != NW or ik.shape[0] != NI:
        raise CheckpointError(f"{path.name} holds fields of another shape")
    if _digest(f, w, ik, body, values, config) != meta.get("sha256"):
        raise CheckpointError(f"{path.name} is damaged (its checksum does not match)")
    return Saved(f, w, ik, body, values, config, meta)


class Checkpoint(Callback):
    """Writes ``checkpoint.nc`` every ``minutes`` of wall time and at the end of a run that
    completed or was interrupted at the end of a step (a run stopped unstable or failed keeps
    its last checkpoint). ``config``: the run's resolved config, kept with the state. Placed
    after the recorders, so that a checkpoint comes after the step's records; it flushes
    them first.

    The checkpoint of a completed run is the state just before its last step, the step that
    was shortened to land on the end time: a longer run (``resume`` with a later ``t_end``)
    takes that step again at its full length, as a run that was never stopped would."""

    output = True

    def __init__(self, path, minutes, config, flush=()):
        self.path = Path(path)
        self.schedule = WallTimeInterval(60.0 * minutes)
        self.config = config
        self.flush = list(flush)
        self.written = 0
        self.seconds = 0.0
        self.before_last = None  # the state before the step that lands on the end time

    def __call__(self, sim, saved=None):
        import time

        t0 = time.perf_counter()
        for writer in self.flush:
            writer.flush()
        write(self.path, saved or capture(sim, self.config, copy=False))
        self.written += 1
        self.seconds += time.perf_counter() - t0

    def before_last_step(self, sim):
        self.before_last = capture(sim, self.config)

    def finalize(self, sim):
        if sim.status == "completed" and self.before_last is not None:
            saved = self.before_last
            record = saved.values["callbacks"].get("RunRecord")
            if record:  # the segment reached the end time
                record["segments"][-1].update(status="completed", end_step=sim.clock.step,
                                              t_end=sim.clock.t)
            self(sim, saved)
        elif sim.status == "completed" or (sim.status == "interrupted" and not sim.in_step):
            self(sim)
