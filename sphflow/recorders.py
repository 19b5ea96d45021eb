"""The output callbacks of the time loop: the series recorder, the snapshot writer and the run
record that writes the final attributes (status, timings, scores) and closes the files.

They only record: the values come from the state, the observers and the guard; the files and
their variables are defined in ``store``.
"""

import json
import logging
import time

import numpy as np

from .simulation import Callback, IterationInterval, TimeInterval
from .state import Observe
from .store import SERIES_VARS

log = logging.getLogger("sphflow")

FLUID_TOTALS = Observe(
    {k: SERIES_VARS[k] for k in ("kinetic_energy", "potential_energy", "internal_energy",
                                 "mass", "rho_min", "rho_max", "max_speed")},
    lambda state: {**state.totals, "max_speed": state.limits[0]})
FLUID_TOTALS.__doc__ = "The fluid's energies, mass, density extremes and largest speed."


def series_variables(observers):
    """The variables of ``series.nc`` for these observers: ``store.SERIES_VARS`` first, in
    their order, then the observers' own (with a third item, the dimension beside ``t``)."""
    out = dict(SERIES_VARS)
    for obs in observers:
        out.update(obs.variables)
    return out


class SeriesRecorder(Callback):
    """One row of ``series.nc`` every ``stride`` steps: t, step, dt of the step and every
    observer's values; at the end, the last state if it was not recorded (an extra row, which
    a run continued from a checkpoint drops: ``rows`` counts the others)."""

    def __init__(self, writer, observers, stride):
        self.writer = writer
        self.observers = list(observers)
        self.schedule = IterationInterval(stride)
        self.last_step = None
        self.rows = 0  # rows written on the schedule

    def warm_up(self, sim):
        for obs in self.observers:
            obs(sim.state)

    def __call__(self, sim):
        self._record(sim)
        self.rows += 1

    def _record(self, sim):
        state = sim.state
        row = {"t": state.t, "step": state.step, "dt": state.dt}
        for obs in self.observers:
            row.update(obs(state))
        self.writer.append(row)
        self.last_step = state.step

    def finalize(self, sim):
        if self.last_step != sim.clock.step:
            self._record(sim)
        self.writer.flush()

    def carried(self, sim):
        return {"last_step": self.last_step, "rows": self.rows}

    def carry(self, values):
        self.last_step, self.rows = values["last_step"], values["rows"]

    def columns(self):
        """Every row so far, as numpy arrays by variable."""
        return self.writer.columns()


class SnapshotWriter(Callback):
    """A particle snapshot in ``particles.nc`` at t = 0, every ``interval`` seconds of physical
    time (the steps land on those times) and at the end (an extra one if the end is not on the
    schedule, which a run continued from a checkpoint drops: ``records`` counts the others)."""

    output = True

    def __init__(self, writer, interval):
        self.writer = writer
        self.schedule = TimeInterval(interval)
        self.seconds = 0.0  # wall time spent writing
        self.records = 0  # snapshots written on the schedule

    def __call__(self, sim):
        self._write(sim)
        self.records += 1

    def _write(self, sim):
        t0 = time.perf_counter()
        self.writer.write(sim.clock.t, sim.state.snapshot())
        self.seconds += time.perf_counter() - t0

    def finalize(self, sim):
        if self.writer.last_time is None or self.writer.last_time < sim.clock.t:
            self._write(sim)

    def carried(self, sim):
        return {"next": self.schedule.next, "records": self.records, "seconds": self.seconds}

    def carry(self, values):
        self.schedule.next = values["next"]
        self.records, self.seconds = values["records"], values["seconds"]


class SurfaceRecorder(Callback):
    """The pressure along a body's surface in ``surface.nc``, at the first step at or after
    every ``interval`` of physical time (the steps are not shortened for it): the scene's
    stations, read like gauges (``core.probe``; a dry station reads 0). ``seconds``: the wall
    time spent reading and writing them (``time_surface_s``)."""

    output = True

    def __init__(self, writer, scene, stations, interval, surface_level):
        self.writer = writer
        self.scene = scene
        self.s, self.side = stations
        self.schedule = TimeInterval(interval, land=False)
        self.surface_level = surface_level  # y of the calm surface, m
        self.records = 0
        self.seconds = 0.0

    def read(self, state):
        x, y, _, _, ax, ay = self.scene.side_points(self.s, self.side, state.body)
        p = state.probe(x, y, ax, ay)
        return {"p": np.where(np.isnan(p), 0.0, p), "x": x, "y": y,
                "z": y - self.surface_level}

    def warm_up(self, sim):
        self.read(sim.state)

    def __call__(self, sim):
        t0 = time.perf_counter()
        self.writer.write(sim.clock.t, self.read(sim.state))
        self.records += 1
        self.seconds += time.perf_counter() - t0

    def carried(self, sim):
        return {"next": self.schedule.next, "records": self.records, "seconds": self.seconds}

    def carry(self, values):
        self.schedule.next, self.records = values["next"], values["records"]
        self.seconds = values.get("seconds", 0.0)  # checkpoints before 2026-12-15 lack it


def compressibility_error(series, rho0):
    """``error_density_max``: the largest |rho - rho0| / rho0 of the fluid over the run, from
    the series' density extremes (the compressibility error of weakly-compressible SPH; it
    includes the hydrostatic compression rho0 g H / c0^2)."""
    lo, hi = np.nanmin(series["rho_min"]), np.nanmax(series["rho_max"])
    return {"error_density_max": float(max(hi - rho0, rho0 - lo) / rho0)}


class RunRecord(Callback):
    """Runs last, at the end only: the final attributes of both files (the provenance
    ``attrs``, then status, steps, timings, throughput, the guard's settings and p_max and,
    for a completed run, the compressibility error and the scene's scores), then closes the
    files. ``compile_time`` is the compilation before the run (s); the simulation's warm-up
    is added to it.

    A run resumed from checkpoints is made of segments: ``segments`` (JSON) lists each one's
    steps, times, status (``killed`` for one that died after its last checkpoint), threads,
    loop time, host and version; ``wall_time_s`` is the sum of the segments' loop times."""

    schedule = None  # finalize only

    def __init__(self, attrs, files, series, snapshots, guard, scene, guard_settings,
                 compile_time, checkpoint=None, surface=None, surface_recorder=None):
        self.attrs = attrs
        self.files = files
        self.series = series
        self.snapshots = snapshots
        self.guard = guard
        self.scene = scene
        self.guard_settings = guard_settings
        self.compile_time = compile_time
        self.checkpoint = checkpoint
        self.surface = surface  # the SurfaceWriter of a scene with a body
        self.surface_recorder = surface_recorder  # and its SurfaceRecorder
        self.final = dict(attrs)
        self.previous = []  # the segments before this one
        self.previous_loop = 0.0
        self.start = (0, 0.0)  # step and time where this segment starts
        self.started_at = time.strftime("%Y-%m-%dT%H:%M:%S%z")

    def _segment(self, sim, status):
        return {"start_step": self.start[0], "end_step": sim.clock.step,
                "t_start": self.start[1], "t_end": sim.clock.t, "status": status,
                "threads": self.attrs.get("threads"), "loop_time_s": sim.loop_time_so_far(),
                "started": self.started_at, "host": self.attrs.get("hostname"),
                "sphflow_version": self.attrs.get("sphflow_version"),
                "git_commit": self.attrs.get("git_commit")}

    def carried(self, sim):
        status = sim.status if sim.stopping or sim.status == "completed" else "running"
        return {"segments": [*self.previous, self._segment(sim, status)],
                "loop_time": self.previous_loop + sim.loop_time_so_far(),
                "from": [sim.clock.step, sim.clock.t]}

    def carry(self, values):
        self.previous = [dict(seg) for seg in values["segments"]]
        if self.previous and self.previous[-1]["status"] == "running":
            self.previous[-1]["status"] = "killed"  # it died after that checkpoint
        self.previous_loop = values["loop_time"]
        self.start = tuple(values["from"])  # the checkpoint's step and time

    def finalize(self, sim):
        import numba

        st, state = sim.stepper, sim.state
        final = dict(self.attrs)
        if sim.status == "completed":
            try:
                series = self.series.columns()
                final.update(compressibility_error(series, st.params.rho0))
                surface = self.surface.columns() if self.surface is not None else None
                final.update(self.scene.score(series, state, surface))
            except OSError as err:  # no room to read the series back: not completed
                sim.fail(err, f"cannot write the output: {err.strerror or err}")
            except Exception as err:  # noqa: BLE001 - a failed score must not lose the files
                log.error("could not score the run: %s", err)
        loop = self.previous_loop + sim.loop_time
        segments = [*self.previous, {**self._segment(sim, sim.status),
                                     "loop_time_s": sim.loop_time}]
        final.update({
            "status": sim.status,
            "status_message": sim.message,
            "steps": state.step,
            "t_final": state.t,
            "force_evaluations": st.evaluations,
            "wall_time_s": loop,
            "compile_time_s": self.compile_time + sim.warm_up_time,
            "particle_steps_per_s": st.n * state.step / loop,
            "particle_evaluations_per_s": st.n * st.evaluations / loop,
            "numba_threading_layer": numba.threading_layer(),
            **{f"time_{k}_s": v for k, v in st.timers.items()},
            "time_output_s": self.snapshots.seconds,
            **({"time_surface_s": self.surface_recorder.seconds}
               if self.surface_recorder is not None else {}),
            "segments": json.dumps(segments),
            **({"time_checkpoint_s": self.checkpoint.seconds,
                "checkpoints_written": self.checkpoint.written} if self.checkpoint else {}),
            "p_max": self.guard.p_max,
            **{f"guard_{k}": v for k, v in self.guard_settings.items()},
        })
        self.final = final
        errors = []
        for writer in self.files:
            try:
                writer.set_attrs(final)
                writer.close()
            except OSError as err:
                log.error("could not close %s: %s", writer.path.name, err.strerror or err)
                errors.append(err)
        if errors:
            raise errors[0]
