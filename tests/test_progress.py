"""Progress: log lines with the rate and the ETA, or a bar, on a wall-clock schedule."""

import logging

from sphflow.progress import Progress
from sphflow.simulation import Simulation
from tests.helpers import DX, cloud


def _run(progress, t_end=2e-3):
    sim = Simulation(cloud(n_side=8), t_end, DX, [progress])
    sim.run()
    return sim


def test_log_mode_reports_time_steps_and_eta(caplog):
    progress = Progress("log", 2e-3, log_every=1e-9)  # due after every step
    with caplog.at_level(logging.INFO, logger="sphflow"):
        sim = _run(progress)
    lines = [r.getMessage() for r in caplog.records if "ETA" in r.getMessage()]
    assert len(lines) >= sim.clock.step  # due after every step
    assert lines[-1].startswith("t = 0.002 / 0.002 s") and "ETA 0 s" in lines[-1]


def test_bar_mode_draws_and_closes_a_bar(capsys):
    progress = Progress("bar", 2e-3)
    _run(progress)
    assert progress.bar.n == 2e-3  # the bar ends at the end time, and is closed
    assert "t=0.002/0.002 s" in capsys.readouterr().err


def test_auto_mode_logs_when_not_on_a_terminal():
    assert Progress("auto", 1.0).mode == "log"  # pytest captures stderr: not a terminal
