"""One run: build the scene and the compiled stepper, assemble the time loop from callbacks,
simulate, report. The loop itself is ``simulation.Simulation``; what happens at each step is in
its callbacks (``guard``, ``recorders``, ``progress``).

The run never computes physics itself and never reads a config object: it takes a validated
``RunSpec`` (plain values) and an output directory.
"""

import logging
import platform
import subprocess
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .config import RunSpec, available_cores

log = logging.getLogger("sphflow")

EXIT_UNSTABLE = 3
EXIT_INTERRUPTED = 130


@dataclass
class Outcome:
    status: str
    message: str
    steps: int
    t: float
    out_dir: Path

    @property
    def exit_code(self):
        return {"completed": 0, "unstable": EXIT_UNSTABLE,
                "interrupted": EXIT_INTERRUPTED}.get(self.status, 1)


def git_commit():
    """The commit of the sphflow source tree, or None outside a git checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def build(plan):
    """The particles and the rigid body (or None) of a ``preflight.Plan``."""
    p = plan.params
    return plan.scene.build(plan.dx, plan.layers, p.rho0, p.b)


def compile_core(params, with_body=False, band_sort=True):
    """Compile (or load from Numba's cache) every function the stepper calls, on a tiny dummy
    tank with the same types and literals (and a one-particle body if the scene has one; the
    parallel sort by bands only with ``band_sort``); returns the seconds it took."""
    from .core.body import RigidBody
    from .core.fields import BODY, FLUID, WALL
    from .core.step import Stepper

    t0 = time.perf_counter()
    dx = params.h / 1.3
    xs, ys, ks = [], [], []
    for i in range(6):
        for j in range(-3, 4):
            xs.append((i + 0.5) * dx)
            ys.append((j + 0.5) * dx)
            ks.append(WALL if j < 0 else FLUID)
    body = None
    if with_body:
        xs.append(3 * dx)
        ys.append(5 * dx)
        ks.append(BODY)
        body = RigidBody(len(xs) - 1, np.zeros(1), np.zeros(1), 1.0, 1.0, 3 * dx, 5 * dx, 0.0,
                         0.0, "planar", -params.gy)
    x = np.array(xs)
    y = np.array(ys)
    kind = np.array(ks, dtype=np.int8)
    rho = np.full(x.size, params.rho0)
    z = np.zeros(x.size)
    st = Stepper(x, y, z, z.copy(), rho, rho * dx * dx, kind,
                 (-4 * dx, -4 * dx, 8 * dx, 8 * dx), params, body=body,
                 container=(0.0, 8 * dx, 0.0))
    st.prepare()
    st.step(st.next_dt())
    if band_sort:
        st.cell_start_old[:] = st.cell_start
        st.sort_by_bands(2)  # the sort the loop uses from 2 threads
    return time.perf_counter() - t0


def make_stepper(plan, parts, body):
    """Compile (or load) the core for this plan and build its stepper over the particles
    ``parts`` (with the rigid ``body``, or None); returns (stepper, seconds the compilation
    took). The parallel sort by bands is compiled only where the run's threads use it. What
    the cache lacks is compiled first on several cores at once (``precompile``)."""
    from .core.step import sorts_by_bands
    from .precompile import compile_missing_kernels

    band_sort = sorts_by_bands(plan.spec.threads, parts.n)
    t0 = time.perf_counter()
    compile_missing_kernels(plan.spec, plan.params, body is not None, band_sort)
    compile_core(plan.params, with_body=body is not None, band_sort=band_sort)
    compile_s = time.perf_counter() - t0
    return stepper_over(plan, parts, body), compile_s


def stepper_over(plan, parts, body):
    """The stepper of a plan over its particles ``parts`` and rigid ``body`` (or None), its
    kernels compiled (or loaded) at construction if they are not in memory yet."""
    from .core.step import Stepper

    return Stepper(parts.x, parts.y, parts.u, parts.v, parts.rho, parts.m, parts.kind,
                   parts.box, plan.params, body=body, container=parts.container)


@contextmanager
def threads_in_use(threads):
    """``use_threads(threads)`` inside the block, and the thread count of before after it."""
    import numba

    before = numba.get_num_threads()
    use_threads(threads)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def use_threads(threads):
    """Run Numba's parallel loops on ``threads`` threads (warning when that is more than the
    cores; an error when Numba's pool, fixed at its import, is smaller)."""
    import numba

    cores = available_cores()
    if threads > cores:
        log.warning("threads=%d is more than the %d cores of this machine: threads will share "
                    "cores (timings then measure oversubscription)", threads, cores)
    if threads > numba.config.NUMBA_NUM_THREADS:
        raise RuntimeError(
            f"threads={threads} exceeds Numba's thread pool of {numba.config.NUMBA_NUM_THREADS};"
            f" start sphflow with NUMBA_NUM_THREADS >= {threads}")
    numba.set_num_threads(threads)


def provenance(spec, plan, parts):
    """The global attributes both files get when they are created (status ``running``)."""
    import numba

    p = plan.params
    return {
        "title": f"sphflow {spec.scene} run", "Conventions": "CF-1.8",
        "sphflow_version": __version__, "git_commit": git_commit(),
        "numba_version": numba.__version__, "python_version": platform.python_version(),
        "hostname": platform.node(), "scene": spec.scene, "threads": spec.threads,
        "size": spec.size, "n_particles": parts.n, "n_fluid": parts.n_fluid, "dx": plan.dx,
        "h": p.h, "c0": p.c0, "rho0": p.rho0, "gravity": -p.gy, "kernel": spec.kernel,
        "alpha": p.alpha, "wall_alpha": p.wall_alpha, "wall_viscosity": p.wall_viscosity,
        "delta": p.delta, "tensile": p.tensile, "shifting": p.shifting,
        "shifting_speed": p.shifting_speed, "shifting_walls": p.shifting_walls, "cfl": p.cfl,
        "cfl_speed": p.cfl_speed,
        "parallel": p.parallel, "strip_factor": p.strip_factor, "block_width": p.block_width,
        "t_end": plan.t_end, "output_dt": plan.output_dt, "status": "running",
        "config": spec.config_yaml, **{k: float(v) for k, v in parts.info.items()},
    }


def simulation(spec, plan, stepper, parts, out_dir, attrs, compile_s, saved=None):
    """The time loop of a run, (simulation, its final record): the callbacks in their order
    (guard, energy guard, series, snapshots, checkpoints, progress, the final record) over the
    files in ``out_dir``; continuing those files from the checkpoint ``saved`` if given."""
    from .checkpoint import FILE, Checkpoint
    from .guard import EnergyGuard, Guard
    from .progress import Progress
    from .recorders import (FLUID_TOTALS, RunRecord, SeriesRecorder, SnapshotWriter,
                            SurfaceRecorder, series_variables)
    from .simulation import Simulation
    from .store import (PARTICLES_FILE, SERIES_FILE, SURFACE_FILE, ParticleWriter,
                        SeriesWriter, SurfaceWriter)

    scene = plan.scene
    guard = Guard(spec.guard, parts.container, plan.layers, plan.dx, scene.checks())
    observers = [FLUID_TOTALS, guard.pressure_observer(), *scene.observers()]
    coords = {}
    if plan.gauges is not None:
        observers.append(plan.gauges.observer())
        coords["gauge"] = plan.gauges.names
    carried = saved.values["callbacks"] if saved is not None else None
    particles_file = ParticleWriter(out_dir / PARTICLES_FILE, stepper.kind(), attrs,
                                    append=carried and carried["SnapshotWriter"]["records"],
                                    precision=spec.precision, compression=spec.compression)
    series_file = SeriesWriter(out_dir / SERIES_FILE, series_variables(observers), attrs,
                               append=carried and carried["SeriesRecorder"]["rows"],
                               coords=coords)
    series = SeriesRecorder(series_file, observers, spec.series_stride)
    snapshots = SnapshotWriter(particles_file, plan.output_dt)
    callbacks = [guard]
    if not scene.driven:
        callbacks.append(EnergyGuard(spec.guard["energy_growth"], spec.series_stride))
    callbacks += [series, snapshots]
    files = [particles_file, series_file]
    surface_file = surface_recorder = None
    if plan.surface_dt is not None:
        stations = scene.surface_stations(plan.dx)
        surface_file = SurfaceWriter(
            out_dir / SURFACE_FILE, *stations,
            {**attrs, **scene.surface_attrs(), "surface_dt": plan.surface_dt},
            append=carried and carried["SurfaceRecorder"]["records"])
        files.append(surface_file)
        surface_recorder = SurfaceRecorder(surface_file, scene, stations, plan.surface_dt,
                                           scene.surface(plan.dx))
        callbacks.append(surface_recorder)
    checkpoint = None
    if spec.checkpoint_minutes > 0:
        checkpoint = Checkpoint(out_dir / FILE, spec.checkpoint_minutes, spec.config_yaml,
                                flush=[series_file] + ([surface_file] if surface_file else []))
        callbacks.append(checkpoint)
    if spec.progress != "off":
        callbacks.append(Progress(spec.progress, plan.t_end))
    record = RunRecord(attrs, files, series, snapshots, guard, scene, spec.guard, compile_s,
                       checkpoint, surface_file, surface_recorder)
    return Simulation(stepper, plan.t_end, plan.dx, [*callbacks, record]), record


def run(spec: RunSpec, out_dir, saved=None) -> Outcome:
    """Run one simulation into ``out_dir`` (particles.nc, series.nc, checkpoint.nc) and return
    its outcome; with ``saved`` (a ``checkpoint.Saved`` of this run), continue from it. Numba's
    thread count is the run's inside it and as before after it."""
    with threads_in_use(spec.threads):
        return _run(spec, Path(out_dir), saved)


def _run(spec, out_dir, saved):
    from .checkpoint import restore
    from .preflight import plan as plan_of

    plan = plan_of(spec)
    parts, body = build(plan)
    log.info("scene %s: %d particles (%d fluid), dx = %.4g m, h = %.4g m, c0 = %.4g m/s, "
             "t_end = %.4g s, %d threads", spec.scene, parts.n, parts.n_fluid, plan.dx,
             plan.params.h, plan.params.c0, plan.t_end, spec.threads)
    stepper, compile_s = make_stepper(plan, parts, body)
    parts.release_arrays()
    log.info("compiled (or loaded from cache) in %.2f s", compile_s)
    sim, record = simulation(spec, plan, stepper, parts, out_dir,
                             provenance(spec, plan, parts), compile_s, saved)
    if saved is not None:
        restore(sim, saved)
        log.info("resumed from the checkpoint at step %d, t = %.6g s", saved.step, saved.t)
    sim.run()
    steps, t = sim.clock.step, sim.clock.t
    if sim.status == "completed":
        log.info("completed %d steps to t = %.5g s in %.2f s (%.3g particle-steps/s)", steps,
                 t, sim.loop_time, parts.n * steps / sim.loop_time)
        for k, v in record.final.items():
            if k.startswith("error_"):
                log.info("%s = %.4g", k, v)
    else:
        log.error("%s: %s", sim.status, sim.message)
    return Outcome(sim.status, sim.message, steps, t, out_dir)
