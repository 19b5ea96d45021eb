"""``sphflow-analyze KIND DIR [DIR ...]``: figures and tables from run or sweep directories,
written into the first one.

  speedup    speedup.png, speedup.csv, speedup.md      (threads x size sweeps)
  velocity   velocity.png                              (wedge runs; one panel per deadrise)
  particles  particles.png  [--time 0.03]              (one run or the first job)
  error      error_vs_time.png, error_vs_time.csv  [--error error_velocity_rms]
                                                       [--peer CSV: another code's points]
  front      front.png                                 (dam-break runs)
  report     runs.csv, runs.md                         (every job: keys, status, errors, timings)
  stability  stability.png, stability.csv             (deadrise x v0 x CFL sweeps)
  vtk        <run>/vtk/particles_NNNN.vtu + particles.pvd for ParaView (every completed run)
  spacing    spacing.png, spacing.csv, spacing.md      (clumping: nearest-neighbour distances)
  bench      bench_speedup.png, .csv, .md              (every sphflow-bench CSV in DIR)
  pressure   pressure.png, pressure.csv  [--time 0.03] (wedges: Cp against z/(Vt), jets;
                                                        gauges and their noise)
             + pressure_ensemble.png, .csv             (forced entries differing only in
                                                        scene.drop_height: the scores' spread)
  movie      <run>/movie.gif  [--format gif|mp4 --fps 10 --whole]  (every completed run:
                                                        particles coloured by pressure, zoomed
                                                        on the body; --whole: the whole tank)
Every kind but bench also writes runs.csv and lists the jobs that did not complete.
"""

import argparse
import sys
from pathlib import Path

from .. import theory
from .figures import (bench_speedup, bench_speedup_figure, error_vs_time, front_figure,
                      particles_figure, spacing_figure, speedup, speedup_figure,
                      stability_figure, velocity_figure)
from .spacing import spacing_history
from .sweep import failed_jobs, open_sweep

KINDS = ("speedup", "velocity", "particles", "error", "front", "report", "stability", "vtk",
         "spacing", "bench", "pressure", "movie")


def _cell(v):
    if isinstance(v, float):
        if v != v:
            return ""
        return str(int(v)) if v.is_integer() and abs(v) < 1e15 else f"{v:.4g}"
    return "" if v is None else str(v)


def _markdown(df):
    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + " --- |" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(_cell(v) for v in r.values) + " |")
    return "\n".join(lines) + "\n"


def analyze(kind, directories, time=0.03, error="error_velocity_rms", fmt="gif", fps=10,
            peer=None, whole=False):
    """Make the ``kind`` outputs for the runs in ``directories`` (runs or sweeps) into the
    first directory; returns (paths written, table of the jobs that did not complete).
    ``peer`` (error): a table of another code's points drawn beside sphflow's
    (``figures.error_vs_time``)."""
    import pandas as pd

    dirs = [Path(d) for d in ([directories] if isinstance(directories, (str, Path))
                              else directories)]
    d = dirs[0]
    table = pd.concat([open_sweep(x) for x in dirs], ignore_index=True)
    written = []
    summary = table.drop(columns=["path"])
    summary.to_csv(d / "runs.csv", index=False)
    written.append(d / "runs.csv")
    done = [Path(p) for p, s in zip(table["path"], table.get("status", [])) if s == "completed"]
    if kind == "report":
        (d / "runs.md").write_text(_markdown(summary))
        written.append(d / "runs.md")
    elif kind == "speedup":
        sp = speedup(table)
        sp.to_csv(d / "speedup.csv", index=False)
        (d / "speedup.md").write_text(_markdown(sp))
        speedup_figure(table, d / "speedup.png")
        written += [d / "speedup.csv", d / "speedup.md", d / "speedup.png"]
    elif kind == "velocity":
        velocity_figure(done, d / "velocity.png")
        written.append(d / "velocity.png")
    elif kind == "particles":
        particles_figure(done[0], time, d / "particles.png")
        written.append(d / "particles.png")
    elif kind == "error":
        _, order = error_vs_time(table, error, out=d / "error_vs_time.png", peer=peer)
        cols = [c for c in ("job", "scene", "n_particles", "n_fluid", "dx", "steps",
                            "wall_time_s", error) if c in table]
        if isinstance(order, dict):  # several scenes: each row gets its scene's order
            order = table["scene"].map(order)
        if error in table:  # and only the rows with the error have one
            order = pd.Series(order, index=table.index).where(table[error].notna())
        table[cols].assign(order=order).to_csv(d / "error_vs_time.csv", index=False)
        written += [d / "error_vs_time.png", d / "error_vs_time.csv"]
    elif kind == "stability":
        stability_figure(table, d / "stability.png")
        cols = [c for c in ("job", "deadrise", "v0", "cfl", "c0", "n_particles", "status",
                            "status_message", "t_final", "p_max") if c in table]
        st = table[cols].copy()
        if {"v0", "deadrise"} <= set(st):
            st["p_wagner"] = [theory.wagner_peak_pressure(v, b)
                              for v, b in zip(st["v0"], st["deadrise"])]
        st.to_csv(d / "stability.csv", index=False)
        written += [d / "stability.png", d / "stability.csv"]
    elif kind == "vtk":
        from .vtk import export_vtk

        written += [export_vtk(p) for p in done]
    elif kind == "spacing":
        written += _spacing(table, d)
    elif kind == "front":
        front_figure(done, d / "front.png")
        written.append(d / "front.png")
    elif kind == "pressure":
        import pandas as pd

        from .pressure import pressure_ensembles, pressure_figure

        computed = {}  # each wedge's scores and profiles, read once for both
        rows = pressure_figure(done, d / "pressure.png", jet_time=time, computed=computed)
        pd.DataFrame(rows).to_csv(d / "pressure.csv", index=False)
        written += [d / "pressure.png", d / "pressure.csv"]
        ensembles = pressure_ensembles(done, d / "pressure_ensemble.png", computed)
        if ensembles:
            pd.DataFrame(ensembles).to_csv(d / "pressure_ensemble.csv", index=False)
            written += [d / "pressure_ensemble.png", d / "pressure_ensemble.csv"]
    elif kind == "movie":
        from .movie import write_movie

        written += [write_movie(p, fmt, fps, whole=whole) for p in done]
    return written, failed_jobs(table)


def bench_tables(directories):
    """Every ``sphflow-bench`` CSV (a file with its timing columns) in ``directories``, as one
    table."""
    import pandas as pd

    need = {"scene", "compile_s", "n_particles", "parallel", "threads", "ms_per_eval",
            "ms_per_step", "ms_per_eval_min", "ms_per_step_min"}  # not bench_speedup.csv
    tables = []
    for d in directories:
        for path in sorted(Path(d).glob("*.csv")):
            with path.open() as fh:
                header = set(fh.readline().strip().split(","))
            if need <= header:
                tables.append(pd.read_csv(path))
    return pd.concat(tables, ignore_index=True) if tables else None


def analyze_bench(directories):
    """bench_speedup.{csv,md,png} from the benchmark tables in ``directories``, into the first;
    None if there are none."""
    table = bench_tables(directories)
    if table is None:
        return None
    d = Path(directories[0])
    sp = bench_speedup(table)
    sp.to_csv(d / "bench_speedup.csv", index=False)
    (d / "bench_speedup.md").write_text(_markdown(sp))
    bench_speedup_figure(table, d / "bench_speedup.png")
    return [d / "bench_speedup.csv", d / "bench_speedup.md", d / "bench_speedup.png"]


def _spacing(table, d):
    """Spacing history of every completed job (spacing.csv), its figure and the last snapshot
    of each job beside its status and errors (spacing.md)."""
    import pandas as pd

    keys = [c for c in table.columns if "." in c and not c.startswith("output.")]  # swept
    histories, rows = {}, []
    for _, r in table[table["status"] == "completed"].iterrows():
        h = spacing_history(r["path"])
        label = ", ".join(f"{k.split('.')[-1]}={r[k]}" for k in keys) or str(r["job"])
        if label in histories:  # runs from several directories with the same keys
            label = f"{r['job']}: {label}"
        histories[label] = h
        rows.append(h.assign(job=r["job"], **{k: r[k] for k in keys}))
    hist = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()
    hist.to_csv(d / "spacing.csv", index=False)
    spacing_figure(histories, d / "spacing.png")
    errors = [c for c in table.columns if c.startswith("error_")]
    last = table[["job", *keys, "status", *errors]].copy()
    if len(hist):
        final = hist.groupby("job").last()[["min_spacing", "clumped_fraction",
                                            "negative_p_fraction"]]
        last = last.merge(final, left_on="job", right_index=True, how="left")
    (d / "spacing.md").write_text(_markdown(last))
    return [d / "spacing.csv", d / "spacing.png", d / "spacing.md"]


def _read_peer(path, error):
    """The peer CSV as a table, or a one-line reason it cannot be used."""
    import pandas as pd

    from .figures import PEER_COLUMNS

    try:
        peer = pd.read_csv(path)
    except (OSError, ValueError) as err:
        return f"cannot be read ({err})"
    missing = [c for c in (*PEER_COLUMNS, error) if c not in peer]
    if missing:
        return (f"has no column {', '.join(missing)} (it needs {', '.join(PEER_COLUMNS)} and "
                f"the --error column {error})")
    return peer


def main(argv=None):
    ap = argparse.ArgumentParser(prog="sphflow-analyze", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("kind", choices=KINDS)
    ap.add_argument("directories", nargs="+", metavar="DIR")
    ap.add_argument("--time", type=float, default=0.03,
                    help="particles: snapshot time; pressure: the jets' time, s")
    ap.add_argument("--error", default="error_velocity_rms", help="error: which error_* attribute")
    ap.add_argument("--peer", metavar="CSV", help="error: another code's points (columns code, "
                    "wall_time_s and the --error column; n_particles labels them)")
    ap.add_argument("--format", default="gif", choices=("gif", "mp4"), help="movie: file type")
    ap.add_argument("--fps", type=int, default=10, help="movie: frames (snapshots) per second")
    ap.add_argument("--whole", action="store_true", help="movie: the whole tank (default: "
                    "zoomed on the body, for a run with one)")
    args = ap.parse_args(argv)
    for d in args.directories:
        if not Path(d).is_dir():
            print(f"sphflow-analyze: error: DIR={d!r} is not a directory (give run or sweep "
                  f"directories)", file=sys.stderr)
            return 2
    if args.kind == "bench":
        written = analyze_bench(args.directories)
        if written is None:
            print(f"sphflow-analyze: error: DIR={args.directories[0]!r} holds no sphflow-bench "
                  f"CSV (write one with sphflow-bench --csv DIR/NAME.csv)", file=sys.stderr)
            return 2
        for path in written:
            print(f"wrote {path}")
        return 0
    peer = None
    if args.peer is not None:
        peer = _read_peer(args.peer, args.error)
        if isinstance(peer, str):
            print(f"sphflow-analyze: error: --peer={args.peer!r}: {peer}", file=sys.stderr)
            return 2
    try:
        written, failed = analyze(args.kind, args.directories, args.time, args.error,
                                  args.format, args.fps, peer, args.whole)
    except RuntimeError as err:  # a missing writer (mp4 without ffmpeg)
        print(f"sphflow-analyze: error: --format={args.format}: {err}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    for _, row in failed.iterrows():
        print(f"job {row['job']} did not complete: {row.get('status')}: "
              f"{row.get('status_message')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
