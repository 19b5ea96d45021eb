"""The output callbacks of the time loop: the series recorder, the snapshot writer and the run
record that writes the final attributes (status, timings, scores) and closes the files.

They only record: the values come from the state, the observers and the guard; the files and
their variables are defined in ``store``.
"""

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
    their order, then the observers' own."""
    out = dict(SERIES_VARS)
    for obs in observers:
        out.update(obs.variables)
    return out


class SeriesRecorder(Callback):
    """One row of ``series.nc`` every ``stride`` steps: t, step, dt of the step and every
    observer's values; at the end, the last state if it was not recorded."""

    def __init__(self, writer, observers, stride):
        self.writer = writer
        self.observers = list(observers)
        self.schedule = IterationInterval(stride)
        self.last_step = None

    def warm_up(self, sim):
        for obs in self.observers:
            obs(sim.state)

    def __call__(self, sim):
        state = sim.state
        row = {"t": state.t, "step": state.step, "dt": state.dt}
        for obs in self.observers:
            row.update(obs(state))
        self.writer.append(row)
        self.last_step = state.step

    def finalize(self, sim):
        if self.last_step != sim.clock.step:
            self(sim)
        self.writer.flush()

    def columns(self):
        """Every row so far, as numpy arrays by variable."""
        return self.writer.columns()


class SnapshotWriter(Callback):
    """A particle snapshot in ``particles.nc`` at t = 0, every ``interval`` seconds of physical
    time (the steps land on those times) and at the end."""

    output = True

    def __init__(self, writer, interval):
        self.writer = writer
        self.schedule = TimeInterval(interval)
        self.seconds = 0.0  # wall time spent writing

    def __call__(self, sim):
        t0 = time.perf_counter()
        self.writer.write(sim.clock.t, sim.state.snapshot())
        self.seconds += time.perf_counter() - t0

    def finalize(self, sim):
        if self.writer.last_time is None or self.writer.last_time < sim.clock.t:
            self(sim)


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
    is added to it."""

    schedule = None  # finalize only

    def __init__(self, attrs, files, series, snapshots, guard, scene, guard_settings,
                 compile_time):
        self.attrs = attrs
        self.files = files
        self.series = series
        self.snapshots = snapshots
        self.guard = guard
        self.scene = scene
        self.guard_settings = guard_settings
        self.compile_time = compile_time
        self.final = dict(attrs)

    def finalize(self, sim):
        import numba

        st, state = sim.stepper, sim.state
        final = dict(self.attrs)
        if sim.status == "completed":
            try:
                series = self.series.columns()
                final.update(compressibility_error(series, st.params.rho0))
                final.update(self.scene.score(series, state))
            except OSError as err:  # no room to read the series back: not completed
                sim.fail(err, f"cannot write the output: {err.strerror or err}")
            except Exception as err:  # noqa: BLE001 - a failed score must not lose the files
                log.error("could not score the run: %s", err)
        loop = sim.loop_time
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
