"""The time loop: a ``Simulation`` owns the stepper and the clock and runs an ordered list of
callbacks, each on its own schedule (after Oceananigans' ``Simulation`` and ``Callback``).

One time step:
  1. dt = the stepper's CFL and force limit, shortened so that the step lands exactly on the
     next time of any ``TimeInterval`` schedule (or on t_end);
  2. the stepper advances (two force evaluations) and the clock moves on;
  3. every callback whose schedule is due runs, in list order; one may stop the run.
The callbacks also run once at t = 0, after the first evaluation. The order is part of the
contract: the guard comes first, so it sees a step before anything records it. After the loop,
whatever ended it (the end time, a stop, a signal, an error), every callback's ``finalize`` runs
in order: writers write the last state and the last of them closes the files.

The loop holds no physics and no output: a new output is a new callback. Callbacks call only
compiled kernels that are compiled before the clock starts (``Callback.warm_up``), so the loop's
wall time holds no compilation.
"""

import logging
import signal
import time

from .state import State

log = logging.getLogger("sphflow")


class Interrupted(Exception):
    """Raised by a second SIGINT/SIGTERM (the first one stops the loop at the end of the
    step, so that the state is a whole step)."""


class Clock:
    """Physical time ``t`` (s), the number of steps taken, ``dt`` of the last step, and the
    tolerance ``eps`` within which two times are the same."""

    def __init__(self, t_end):
        self.t = 0.0
        self.step = 0
        self.dt = 0.0
        self.eps = 1e-9 * t_end


# -- schedules ------------------------------------------------------------------------------
class IterationInterval:
    """Due at every ``n``-th step, step 0 included."""

    def __init__(self, n=1):
        if int(n) != n or n < 1:
            raise ValueError(f"IterationInterval needs a whole number of steps >= 1 (got {n})")
        self.n = int(n)

    def start(self, clock):
        pass

    def due(self, clock):
        return clock.step % self.n == 0


class TimeInterval:
    """Due at t = 0 and then every ``interval`` seconds of physical time; the simulation
    shortens the step that would pass the next time (``next_time``) so that it lands on it.
    With ``land=False`` the steps are left alone: due at the first step at or after each
    time (for frequent outputs, which must not change the time steps)."""

    def __init__(self, interval, land=True):
        if not interval > 0.0:
            raise ValueError(f"TimeInterval needs a positive interval (got {interval})")
        self.interval = float(interval)
        self.land = land
        self.next = 0.0

    def start(self, clock):
        self.next = clock.t

    def next_time(self):
        return self.next if self.land else None

    def due(self, clock):
        if clock.t >= self.next - clock.eps:
            self.next += self.interval
            while not self.land and self.next <= clock.t:  # a long step past several times
                self.next += self.interval
            return True
        return False


class WallTimeInterval:
    """Due every ``seconds`` of wall-clock time (not at the start)."""

    def __init__(self, seconds):
        if not seconds > 0.0:
            raise ValueError(f"WallTimeInterval needs a positive interval (got {seconds})")
        self.seconds = float(seconds)
        self.last = None

    def start(self, clock):
        self.last = time.perf_counter()

    def due(self, clock):
        now = time.perf_counter()
        if now - self.last >= self.seconds:
            self.last = now
            return True
        return False


# -- callbacks ------------------------------------------------------------------------------
class Callback:
    """Something the loop runs on a schedule. Subclasses override what they need:
    ``warm_up`` (call, once, every compiled kernel ``__call__`` will call, with no effect: it
    runs before the clock starts), ``__call__`` (when due) and ``finalize`` (once, after the
    loop, whatever ended it). A ``schedule`` of None: finalize only. ``output = True`` marks a
    callback whose time is output, not simulation (the snapshot writer): its time is kept out
    of ``Simulation.loop_time``."""

    schedule = IterationInterval(1)
    output = False

    def warm_up(self, sim):
        pass

    def __call__(self, sim):
        pass

    def finalize(self, sim):
        pass

    def carried(self, sim):
        """The values this callback carries from step to step (JSON-able), for a checkpoint."""
        return {}

    def carry(self, values):
        """Take back the values of ``carried`` when a run is resumed."""

    def before_last_step(self, sim):
        """Called just before the step that lands on the end time (the checkpoint keeps the
        state from which a longer run would go on)."""


class Simulation:
    """Advance ``stepper`` (particles of spacing ``dx``) from t = 0 to ``t_end``, running
    ``callbacks`` (in order) on their schedules. Callbacks read ``state`` (a ``state.State``,
    read-only) and ``clock``.

    After ``run``: ``status`` (completed, unstable, interrupted or failed), ``message``,
    ``loop_time`` (s of wall time in the loop, output callbacks excluded), ``output_time``,
    ``warm_up_time`` and ``started`` (``time.perf_counter()`` when the loop began).
    ``stop(status, message)`` ends the run after the current callback. A run resumed from a
    checkpoint (``checkpoint.restore`` sets ``resumed``) skips the first evaluation and the
    callbacks at its start, which the stopped run made, and gives each callback its carried
    values back."""

    def __init__(self, stepper, t_end, dx, callbacks=()):
        self.stepper = stepper
        self.t_end = float(t_end)
        self.clock = Clock(self.t_end)
        self.state = State(stepper, self.clock, dx)
        self.callbacks = list(callbacks)
        self.status = "running"
        self.message = ""
        self.stopping = False
        self.loop_time = 0.0
        self.output_time = 0.0
        self.warm_up_time = 0.0
        self.started = None
        self.errors = []  # exceptions to re-raise once the files are closed
        self.signal = None  # the name of a signal received, until the loop stops for it
        self.in_step = False  # the stepper is inside a step (its state is not a whole step)
        self.resumed = None  # the checkpoint.Saved state this run continues from

    def stop(self, status, message):
        """End the run after the current callback with ``status`` and ``message``."""
        if not self.stopping:
            self.status, self.message, self.stopping = status, message, True

    def fail(self, err, message):
        """Record an error (re-raised by ``run`` once every callback is finalized)."""
        if self.status != "failed":
            self.status, self.message = "failed", message
        self.stopping = True
        self.errors.append(err)

    # -- the loop ---------------------------------------------------------------------------
    def run(self):
        """Run to t_end (or to a stop); returns the status. Errors are recorded in the
        status, every callback is finalized, then the first error is re-raised."""
        clock = self.clock
        previous = _install_signal_handlers(self)
        try:
            if self.resumed is None:
                self.stepper.prepare()
            t0 = time.perf_counter()
            for cb in self.callbacks:
                cb.warm_up(self)
            self.warm_up_time = time.perf_counter() - t0
            self.started = time.perf_counter()
            for cb in self.callbacks:
                if cb.schedule is not None:
                    cb.schedule.start(clock)
            if self.resumed is None:
                self._callbacks()
            else:
                carried = self.resumed.values["callbacks"]
                for cb in self.callbacks:
                    cb.carry(carried.get(type(cb).__name__, {}))
            while not self.stopping and clock.t < self.t_end - clock.eps:
                if self.signal:
                    raise Interrupted(self.signal)
                self._time_step()
                self._callbacks()
            if not self.stopping:
                self.status = "completed"
        except (Interrupted, KeyboardInterrupt) as err:
            self.stop("interrupted", f"stopped by {err or 'SIGINT'} at step {clock.step}, "
                                     f"t = {clock.t:.6g} s")
        except OSError as err:  # the output (e.g. a full disk): recorded where it fits
            self.fail(err, f"cannot write the output: {err.strerror or err} (at step "
                           f"{clock.step}, t = {clock.t:.6g} s)")
        except Exception as err:  # noqa: BLE001 - recorded in the files, then re-raised
            self.fail(err, f"{type(err).__name__}: {err}")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            if self.started is not None:
                self.loop_time = max(self.loop_time_so_far(), 1e-12)
            self._finalize()
        if self.errors:
            raise self.errors[0]
        return self.status

    def loop_time_so_far(self):
        """Wall time of the loop until now, output callbacks excluded (s)."""
        if self.started is None:
            return 0.0
        return max(time.perf_counter() - self.started - self.output_time, 0.0)

    def _time_step(self):
        clock = self.clock
        dt = self.stepper.next_dt()
        target = self.t_end
        for cb in self.callbacks:
            next_time = getattr(cb.schedule, "next_time", None)  # TimeInterval
            if next_time is not None and next_time() is not None:
                target = min(target, next_time())
        if clock.t + dt > target - clock.eps:
            dt = target - clock.t
        if clock.t + dt >= self.t_end - clock.eps:
            for cb in self.callbacks:
                cb.before_last_step(self)
        self.in_step = True
        self.stepper.step(dt)
        t = clock.t + dt
        clock.t = target if abs(t - target) <= clock.eps else t
        clock.step += 1
        clock.dt = dt
        self.in_step = False

    def _callbacks(self):
        for cb in self.callbacks:
            if cb.schedule is not None and cb.schedule.due(self.clock):
                if cb.output:
                    t0 = time.perf_counter()
                    cb(self)
                    self.output_time += time.perf_counter() - t0
                else:
                    cb(self)
                if self.stopping:
                    return

    def _finalize(self):
        """Every callback's ``finalize``, in order, whatever happens to the others: an
        OSError (no room for the last write) fails the run, anything else is logged."""
        for cb in self.callbacks:
            try:
                cb.finalize(self)
            except OSError as err:
                log.error("could not finish the output: %s", err.strerror or err)
                self.fail(err, f"cannot write the output: {err.strerror or err}")
            except Exception as err:  # noqa: BLE001 - never lose the files over a late error
                log.error("could not finish the output: %s", err)


def _install_signal_handlers(sim):
    """SIGINT and SIGTERM stop the loop at the end of the current step; a second one stops it
    at once."""
    def handler(signum, frame):
        name = signal.Signals(signum).name
        if sim.signal is not None:
            raise Interrupted(name)
        sim.signal = name

    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            previous[sig] = signal.signal(sig, handler)
        except ValueError:  # not the main thread
            pass
    return previous
