"""Read runs and sweeps (NetCDF only; nothing here runs the solver) and reduce them to tables
and figures: speedup, velocity histories, particle distributions, error against wall time and
the dam-break front, and the particle spacing (clumping under tension).

    from sphflow import analysis
    table = analysis.open_sweep("runs/multirun/2026-12-12/10-00-00")
    analysis.speedup(table)            # DataFrame: size, threads, wall time, speedup, efficiency
"""

from .sweep import open_run, open_sweep, failed_jobs  # noqa: F401
from .figures import (error_vs_time, front_figure, particles_figure, spacing_figure,  # noqa: F401
                      speedup, speedup_figure, stability_figure, velocity_figure)
from .spacing import spacing_history  # noqa: F401
