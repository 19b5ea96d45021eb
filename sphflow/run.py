"""The time loop: builds the scene and the compiled stepper, controls dt, runs the stability
guard, the recorders and the progress report, and leaves a status in both NetCDF files.

The loop never computes physics itself and never reads a config object: it takes a validated
``RunSpec`` (plain values) and an output directory.
"""

import logging
import platform
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .config import RunSpec, available_cores
from .guard import Guard
from .scenes.base import wall_layers

log = logging.getLogger("sphflow")

GRAVITY = 9.81
EXIT_UNSTABLE = 3
EXIT_INTERRUPTED = 130


class Unstable(Exception):
    """A guard breach outside the step loop (e.g. in the initial state)."""


class Interrupted(Exception):
    """Raised by the SIGINT/SIGTERM handler to stop the loop cleanly."""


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


class Progress:
    """A tqdm bar on a terminal; otherwise (CI, pipes) a log line every ``every`` seconds."""

    def __init__(self, mode, t_end, every=5.0):
        if mode == "auto":
            mode = "bar" if sys.stderr.isatty() else "log"
        self.mode = mode
        self.t_end = t_end
        self.every = every
        self.start = time.perf_counter()
        self.last = self.start
        self.bar = None
        if mode == "bar":
            from tqdm import tqdm
            self.bar = tqdm(total=t_end, unit="s", unit_scale=False, dynamic_ncols=True,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} s "
                                       "[{elapsed}<{remaining}{postfix}]")

    def update(self, t, steps):
        now = time.perf_counter()
        if self.bar is not None:
            if now - self.last > 0.2:
                self.bar.n = min(t, self.t_end)
                self.bar.set_postfix_str(f"{steps / (now - self.start):.0f} steps/s",
                                         refresh=False)
                self.bar.refresh()
                self.last = now
        elif self.mode == "log" and now - self.last > self.every:
            rate = t / (now - self.start)
            eta = (self.t_end - t) / rate if rate > 0 else float("inf")
            log.info("t = %.5g / %.5g s, step %d, %.0f steps/s, ETA %.0f s", t, self.t_end,
                     steps, steps / (now - self.start), eta)
            self.last = now

    def close(self, t, steps):
        if self.bar is not None:
            self.bar.n = min(t, self.t_end)
            self.bar.refresh()
            self.bar.close()


def plan(spec: RunSpec):
    """Scene, particle spacing, wall layers and numerical parameters of a run (no particles,
    no compilation): enough to check a run before anything is laid out or written."""
    from .core.kernels import KERNELS
    from .core.step import Params
    from .scenes import make_scene

    scene = make_scene(spec.scene, **spec.scene_params)
    layers = wall_layers(spec.h_dx)
    try:
        dx = scene.spacing(spec.n_target, layers)
    except ValueError as err:
        from .config import ConfigError
        raise ConfigError("size", spec.size, f"a count this scene can lay out ({err})") from None
    g = GRAVITY if spec.gravity else 0.0
    c0 = spec.c0 if spec.c0 is not None else spec.c0_factor * scene.v_ref()
    params = Params(h=spec.h_dx * dx, c0=float(c0), rho0=spec.rho0, alpha=spec.alpha,
                    delta=spec.delta, kernel=KERNELS[spec.kernel], gx=0.0, gy=-g,
                    cfl=spec.cfl, parallel=spec.parallel, strip_factor=spec.strip_factor,
                    block_width=spec.block_width, tensile=spec.tensile, dx=dx)
    return scene, dx, layers, params


def build(spec: RunSpec):
    """Scene, particles and numerical parameters of a run (no compilation)."""
    scene, dx, layers, params = plan(spec)
    particles = scene.particles(dx, layers, spec.rho0, params.b, spec.gravity)
    return scene, particles, params


def check_times(spec, scene, params):
    """End time and snapshot interval must each span at least one time step (the first step's
    acoustic limit). Raises ConfigError before anything is compiled or written."""
    from .config import ConfigError

    dt0 = params.cfl * params.h / (params.c0 + scene.v_ref())
    t_end = spec.t_end if spec.t_end is not None else scene.default_t_end
    out_dt = spec.output_dt if spec.output_dt is not None else scene.default_output_dt
    if t_end < dt0:
        raise ConfigError("t_end", t_end, f"at least one time step ({dt0:.3g} s here)")
    if out_dt < dt0:
        raise ConfigError("output.dt", out_dt, f"at least one time step ({dt0:.3g} s here)")
    return t_end, out_dt


def compressibility_error(series, rho0):
    """``error_density_max``: the largest |rho - rho0| / rho0 of the fluid over the run, from
    the series' density extremes (the compressibility error of weakly-compressible SPH; it
    includes the hydrostatic compression rho0 g H / c0^2)."""
    lo, hi = np.nanmin(series["rho_min"]), np.nanmax(series["rho_max"])
    return {"error_density_max": float(max(hi - rho0, rho0 - lo) / rho0)}


def compile_core(params, with_body=False):
    """Compile (or load from Numba's cache) every function the loop calls, on a tiny dummy
    tank with the same types and literals (and a one-particle body if the scene has one);
    returns the seconds it took."""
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
                 (-4 * dx, -4 * dx, 8 * dx, 8 * dx), params, body=body)
    st.prepare()
    st.step(st.next_dt())
    st.cell_start_old[:] = st.cell_start
    st.sort_by_bands(2)  # the sort the loop uses from 2 threads
    st.totals()
    st.snapshot()
    return time.perf_counter() - t0


def make_stepper(scene, parts, params):
    """Compile (or load) the core for this scene and build its stepper, with the scene's rigid
    body if it has one; returns (stepper, seconds the compilation took)."""
    from .core.step import Stepper

    has_body = hasattr(scene, "make_body")
    compile_s = compile_core(params, with_body=has_body)
    body = scene.make_body(-params.gy) if has_body else None
    stepper = Stepper(parts.x, parts.y, parts.u, parts.v, parts.rho, parts.m, parts.kind,
                      parts.box, params, body=body)
    return stepper, compile_s


def _install_signal_handlers():
    def handler(signum, frame):
        raise Interrupted(signal.Signals(signum).name)

    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            previous[sig] = signal.signal(sig, handler)
        except ValueError:  # not the main thread
            pass
    return previous


def run(spec: RunSpec, out_dir) -> Outcome:
    """Run one simulation into ``out_dir`` (particles.nc, series.nc) and return its outcome."""
    import numba

    from .store import ParticleWriter, SeriesWriter

    out_dir = Path(out_dir)
    cores = available_cores()
    if spec.threads > cores:
        log.warning("threads=%d is more than the %d cores of this machine: threads will share "
                    "cores (timings then measure oversubscription)", spec.threads, cores)
    if spec.threads > numba.config.NUMBA_NUM_THREADS:
        raise RuntimeError(
            f"threads={spec.threads} exceeds Numba's thread pool of "
            f"{numba.config.NUMBA_NUM_THREADS}; start sphflow with NUMBA_NUM_THREADS >= "
            f"{spec.threads}")
    numba.set_num_threads(spec.threads)

    scene, parts, params = build(spec)
    t_end, out_dt = check_times(spec, scene, params)
    g = -params.gy
    dx = parts.dx
    log.info("scene %s: %d particles (%d fluid), dx = %.4g m, h = %.4g m, c0 = %.4g m/s, "
             "t_end = %.4g s, %d threads", spec.scene, parts.n, parts.n_fluid, dx, params.h,
             params.c0, t_end, spec.threads)

    stepper, compile_s = make_stepper(scene, parts, params)
    log.info("compiled (or loaded from cache) in %.2f s", compile_s)

    attrs = {
        "title": f"sphflow {spec.scene} run",
        "Conventions": "CF-1.8",
        "sphflow_version": __version__,
        "git_commit": git_commit(),
        "numba_version": numba.__version__,
        "python_version": platform.python_version(),
        "hostname": platform.node(),
        "scene": spec.scene,
        "threads": spec.threads,
        "size": spec.size,
        "n_particles": parts.n,
        "n_fluid": parts.n_fluid,
        "dx": dx,
        "h": params.h,
        "c0": params.c0,
        "rho0": params.rho0,
        "gravity": g,
        "kernel": spec.kernel,
        "alpha": params.alpha,
        "delta": params.delta,
        "tensile": params.tensile,
        "cfl": params.cfl,
        "parallel": params.parallel,
        "strip_factor": params.strip_factor,
        "block_width": params.block_width,
        "t_end": t_end,
        "output_dt": out_dt,
        "status": "running",
        "config": spec.config_yaml,
        **{k: float(v) for k, v in parts.info.items()},
    }
    guard = Guard(stepper, scene, parts, params, spec.guard, g, wall_layers(spec.h_dx))
    series_meta = dict(getattr(scene, "series_meta", {}))
    pw = ParticleWriter(out_dir / "particles.nc", stepper.kind(), attrs)
    sw = SeriesWriter(out_dir / "series.nc", series_meta, attrs)
    t_output = 0.0

    def sample(t, step, dt):
        tot = stepper.totals()
        totals = dict(zip(("kinetic_energy", "potential_energy", "mass", "rho_min", "rho_max",
                           "x_max", "y_max", "internal_energy"), tot))
        row = {"t": t, "step": step, "dt": dt, "max_speed": stepper.limits[0],
               "p_max": guard.p_max_step, **totals}
        row.update(scene.observe(stepper, totals, dx, params.rho0, g))
        sw.append(row)
        return totals

    def snapshot(t):
        nonlocal t_output
        t0 = time.perf_counter()
        pw.write(t, stepper.snapshot())
        t_output += time.perf_counter() - t0

    status, message = "completed", ""
    late_error = None
    t = 0.0
    steps = 0
    previous = _install_signal_handlers()
    progress = Progress(spec.progress, t_end)
    wall0 = time.perf_counter()
    try:
        stepper.prepare()
        breach = guard.check(0, 0.0)
        guard.check_energy(sample(0.0, 0, 0.0), 0, 0.0)
        if breach:
            raise Unstable(breach)
        snapshot(0.0)
        next_out = out_dt
        eps = 1e-9 * t_end
        while t < t_end - eps:
            dt = stepper.next_dt()
            breach = guard.check_dt(dt, steps, t)
            if breach:
                status, message = "unstable", breach
                break
            target = min(next_out, t_end)
            if t + dt > target - eps:
                dt = target - t
            stepper.step(dt)
            t = target if abs(t + dt - target) <= eps else t + dt
            steps += 1
            breach = guard.check(steps, t)
            if steps % spec.series_stride == 0:
                totals = sample(t, steps, dt)
                breach = breach or guard.check_energy(totals, steps, t)
            if breach:
                status, message = "unstable", breach
                break
            if t >= next_out - eps:
                snapshot(t)
                next_out += out_dt
            progress.update(t, steps)
    except Unstable as err:
        status, message = "unstable", str(err)
    except (Interrupted, KeyboardInterrupt) as err:
        status = "interrupted"
        message = f"stopped by {err or 'SIGINT'} at step {steps}, t = {t:.6g} s"
    except OSError as err:  # the output (e.g. a full disk): recorded where it fits, re-raised
        status = "failed"
        message = (f"cannot write the output: {err.strerror or err} (at step {steps}, "
                   f"t = {t:.6g} s)")
        raise
    except Exception as err:  # noqa: BLE001 - recorded in the files, then re-raised
        status = "failed"
        message = f"{type(err).__name__}: {err}"
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        wall = time.perf_counter() - wall0
        progress.close(t, steps)
        final = dict(attrs)
        try:
            if pw.last_time is None or pw.last_time < t:
                snapshot(t)
            if steps % spec.series_stride != 0:
                sample(t, steps, 0.0)
            series = sw.columns()
            if status == "completed":
                final.update(compressibility_error(series, params.rho0))
                final.update(scene.score(series, stepper.snapshot(), stepper.kind(), dx,
                                         params.rho0, g))
        except OSError as err:  # no room for the last snapshot or samples: not completed
            if status != "failed":
                status = "failed"
                message = f"cannot write the output: {err.strerror or err}"
                late_error = err
            log.error("could not finish the output: %s", err.strerror or err)
        except Exception as err:  # noqa: BLE001 - never lose the files over a late error
            log.error("could not finish the output: %s", err)
        loop = max(wall - t_output, 1e-12)
        final.update({
            "status": status,
            "status_message": message,
            "steps": steps,
            "t_final": t,
            "force_evaluations": stepper.evaluations,
            "wall_time_s": loop,
            "compile_time_s": compile_s,
            "particle_steps_per_s": parts.n * steps / loop,
            "particle_evaluations_per_s": parts.n * stepper.evaluations / loop,
            "numba_threading_layer": numba.threading_layer(),
            **{f"time_{k}_s": v for k, v in stepper.timers.items()},
            "time_output_s": t_output,
            "p_max": guard.p_max,
            **{f"guard_{k}": v for k, v in spec.guard.items()},
        })
        for writer in (pw, sw):
            try:
                writer.set_attrs(final)
                writer.close()
            except OSError as err:
                log.error("could not close %s: %s", writer.path.name, err.strerror or err)
                late_error = late_error or err
    if late_error is not None:
        raise late_error
    if status == "completed":
        log.info("completed %d steps to t = %.5g s in %.2f s (%.3g particle-steps/s)", steps,
                 t, loop, parts.n * steps / loop)
        for k, v in final.items():
            if k.startswith("error_"):
                log.info("%s = %.4g", k, v)
    else:
        log.error("%s: %s", status, message)
    return Outcome(status, message, steps, t, out_dir)
