"""Open one run directory or a whole sweep (Hydra multirun folder) as tables."""

import json
from pathlib import Path

import pandas as pd
import yaml

from ..store import SERIES_FILE, open_particles, open_series, read_error

SUMMARY_ATTRS = ("scene", "status", "status_message", "n_particles", "n_fluid", "threads",
                 "size", "dx", "h", "c0", "cfl", "kernel", "delta", "tensile", "alpha",
                 "parallel", "deadrise", "v0", "steps", "wall_time_s", "compile_time_s",
                 "particle_steps_per_s", "particle_evaluations_per_s", "p_max", "t_final",
                 "t_end")


def open_run(run_dir, chunks=None):
    """(particles, series) Datasets of a run directory, opened lazily (``chunks`` as for
    ``xarray.open_dataset``; {} gives dask arrays where dask is installed)."""
    return open_particles(run_dir, chunks), open_series(run_dir, chunks)


def _overrides(job_dir):
    path = job_dir / ".hydra" / "overrides.yaml"
    if not path.is_file():
        return {}
    out = {}
    for item in yaml.safe_load(path.read_text()) or []:
        key, _, value = str(item).lstrip("+~").partition("=")
        if key.startswith("hydra"):
            continue
        out[key] = value
    return out


def _job_dirs(sweep_dir):
    sweep_dir = Path(sweep_dir)
    if (sweep_dir / SERIES_FILE).is_file() or (sweep_dir / ".hydra").is_dir():
        return [sweep_dir]
    return sorted((d for d in sweep_dir.iterdir() if d.is_dir() and (d / ".hydra").is_dir()),
                  key=lambda d: (len(d.name), d.name))


def open_sweep(sweep_dir):
    """One row per job of a sweep (or the one run of a run directory): the swept keys as they
    were typed, the run's status and attributes (errors, timings, sizes) and its ``segments``
    (the status of each segment of a run resumed from checkpoints, e.g. "killed, completed").
    Jobs that failed before writing files keep their status and message from ``error.txt``."""
    rows = []
    for job in _job_dirs(sweep_dir):
        row = {"job": job.name, "path": str(job), **_overrides(job)}
        if (job / SERIES_FILE).is_file():
            with open_series(job) as s:
                attrs = dict(s.attrs)
            row.update({k: attrs.get(k) for k in SUMMARY_ATTRS})
            row.update({k: v for k, v in attrs.items() if k.startswith("error_")})
            if "segments" in attrs:  # a run resumed from checkpoints: each segment's status
                row["segments"] = ", ".join(seg["status"]
                                            for seg in json.loads(attrs["segments"]))
        else:
            row["status"] = "failed"
        error = read_error(job)
        if error is not None:
            status, message = error
            row["status"] = status or row.get("status")
            row["status_message"] = message or row.get("status_message")
        rows.append(row)
    table = pd.DataFrame(rows)
    for col in table.columns:
        if table[col].dtype == object:
            converted = pd.to_numeric(table[col], errors="coerce")
            if converted.notna().sum() == table[col].notna().sum() and col not in ("job",):
                table[col] = converted
    return table


def failed_jobs(table):
    """The rows of jobs that did not complete, with their status and message."""
    if "status" not in table:
        return table.iloc[0:0]
    bad = table[table["status"] != "completed"]
    cols = [c for c in ("job", "status", "status_message", "path") if c in bad]
    return bad[cols]


def median_by(table, keys, value):
    """Median of ``value`` over repeats for every combination of ``keys``."""
    ok = table[table["status"] == "completed"]
    return ok.groupby(list(keys), as_index=False)[value].median()


__all__ = ["open_run", "open_sweep", "failed_jobs", "median_by"]
