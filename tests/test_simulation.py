"""The time loop: schedules, the order of callbacks, steps that land on physical times, stops,
signals and errors, and finalize hooks that run whatever ended the loop."""

import time

import pytest

from sphflow.simulation import (Callback, Clock, Interrupted, IterationInterval, Simulation,
                                TimeInterval, WallTimeInterval)
from tests.helpers import DX, cloud


class Log(Callback):
    """Appends (name, step, t) to a shared list when due, and ("finalize", name) at the end."""

    def __init__(self, name, events, schedule=None, on_call=None):
        self.name = name
        self.events = events
        self.schedule = schedule or IterationInterval(1)
        self.on_call = on_call
        self.warmed = 0

    def warm_up(self, sim):
        self.warmed += 1
        assert sim.clock.step == 0 and sim.started is None  # before the clock starts

    def __call__(self, sim):
        self.events.append((self.name, sim.clock.step, sim.clock.t))
        if self.on_call:
            self.on_call(sim)

    def finalize(self, sim):
        self.events.append(("finalize", self.name))


def _sim(t_end, *callbacks):
    return Simulation(cloud(n_side=8), t_end, DX, callbacks)


def test_iteration_interval_is_due_every_n_steps_from_step_0():
    clock, every3 = Clock(1.0), IterationInterval(3)
    due = []
    for step in range(8):
        clock.step = step
        due.append(every3.due(clock))
    assert due == [True, False, False, True, False, False, True, False]
    with pytest.raises(ValueError):
        IterationInterval(0)


def test_time_interval_is_due_at_the_start_and_every_interval():
    clock, every = Clock(1.0), TimeInterval(0.25)
    every.start(clock)
    assert every.due(clock) and every.next_time() == 0.25
    clock.t = 0.2
    assert not every.due(clock)
    clock.t = 0.25 - 1e-12  # within the clock's tolerance of the time
    assert every.due(clock) and every.next_time() == 0.5


def test_wall_time_interval_waits_for_its_seconds(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(time, "perf_counter", lambda: now[0])
    clock, every = Clock(1.0), WallTimeInterval(5.0)
    every.start(clock)
    assert not every.due(clock)  # not at the start
    now[0] = 104.9
    assert not every.due(clock)
    now[0] = 105.0
    assert every.due(clock) and not every.due(clock)  # and then again 5 s later


def test_callbacks_run_in_order_at_the_start_and_after_every_step():
    events = []
    a, b = Log("a", events), Log("b", events, IterationInterval(2))
    sim = _sim(1e-3, a, b)
    assert sim.run() == "completed"
    steps = sim.clock.step
    assert steps > 3 and a.warmed == b.warmed == 1
    calls = [e for e in events if e[0] != "finalize"]
    assert calls[:3] == [("a", 0, 0.0), ("b", 0, 0.0), ("a", 1, calls[2][2])]
    assert [e[1] for e in calls if e[0] == "b"] == list(range(0, steps + 1, 2))
    assert events[-2:] == [("finalize", "a"), ("finalize", "b")]
    assert sim.clock.t == 1e-3  # the last step lands on t_end exactly


def test_steps_land_exactly_on_every_physical_time_of_a_schedule():
    events = []
    every = TimeInterval(5e-4)  # about three steps
    sim = _sim(2e-3, Log("snap", events, every))
    sim.run()
    times = [e[2] for e in events if e[0] == "snap"]
    want = [0.0]
    while len(want) < 5:
        want.append(want[-1] + 5e-4)  # the schedule's own sum, as the loop lands on it
    assert times[:4] == want[:4] and abs(times[4] - 2e-3) < 1e-18
    assert len(times) == 5 and sim.clock.step >= 10  # steps between, the last shortened


def test_a_stop_ends_the_run_after_that_callback():
    events = []

    def stop_at_3(sim):
        if sim.clock.step == 3:
            sim.stop("unstable", "at step 3")

    sim = _sim(1.0, Log("guard", events, on_call=stop_at_3), Log("writer", events))
    assert sim.run() == "unstable" and sim.message == "at step 3"
    assert sim.clock.step == 3
    assert ("guard", 3, sim.clock.t) in events and ("writer", 3, sim.clock.t) not in events
    assert events[-2:] == [("finalize", "guard"), ("finalize", "writer")]


@pytest.mark.parametrize("raised, status, reraised", [
    (RuntimeError("broken"), "failed", RuntimeError),
    (OSError(28, "No space left on device"), "failed", OSError),
    (Interrupted("SIGTERM"), "interrupted", None)])
def test_errors_and_signals_finalize_every_callback_then_reraise(raised, status, reraised):
    events = []

    def boom(sim):
        if sim.clock.step == 2:
            raise raised

    sim = _sim(1.0, Log("a", events, on_call=boom), Log("b", events))
    if reraised:
        with pytest.raises(reraised):
            sim.run()
    else:
        sim.run()
    assert sim.status == status and sim.clock.step == 2
    assert events[-2:] == [("finalize", "a"), ("finalize", "b")]
    if status == "interrupted":
        assert "stopped by SIGTERM at step 2" in sim.message
    elif isinstance(raised, OSError):
        assert sim.message.startswith("cannot write the output: No space left on device")


def test_a_finalize_that_cannot_write_fails_the_run_but_the_others_still_finalize():
    events = []

    class NoRoom(Log):
        def finalize(self, sim):
            raise OSError(28, "No space left on device")

    sim = _sim(5e-5, NoRoom("full", events), Log("closer", events))
    with pytest.raises(OSError):
        sim.run()
    assert sim.status == "failed" and ("finalize", "closer") in events


def test_output_callbacks_are_kept_out_of_the_loop_time():
    class Slow(Callback):
        output = True
        schedule = IterationInterval(1)

        def __call__(self, sim):
            time.sleep(0.01)

    sim = _sim(5e-5, Slow())
    t0 = time.perf_counter()
    sim.run()
    total = time.perf_counter() - t0
    assert sim.output_time >= 0.01 * (sim.clock.step + 1)
    assert sim.loop_time < total - sim.output_time + 1e-3


def test_a_signal_stops_the_loop_at_the_end_of_the_step():
    import signal

    events = []

    def term(sim):
        if sim.clock.step == 3:  # SIGTERM as the OS delivers it, to the handler the loop
            # installed (a real signal would end pytest itself if that handler were missing)
            signal.getsignal(signal.SIGTERM)(signal.SIGTERM, None)

    sim = _sim(1.0, Log("a", events, on_call=term), Log("b", events))
    assert sim.run() == "interrupted"
    assert sim.clock.step == 3 and not sim.in_step  # a whole step: it can be checkpointed
    assert ("b", 3, sim.clock.t) in events  # the step's callbacks all ran
    assert sim.message.startswith("stopped by SIGTERM at step 3")
