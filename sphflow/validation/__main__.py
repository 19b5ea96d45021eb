"""``sphflow-validate [CASE ...] [--tier quick|full] [--out DIR]``: run the validation cases
and write ``validation.md`` (case, reference, score, tolerance, pass or fail, particles, loop
time, commit, and each case's command), ``validation.json`` (the same, for the docs and
scripts) and one figure per case, ``<case>.png``, into a run directory
(``runs/validation/<date>/<time>/`` unless ``--out`` is given). Each case's runs are its
``sphflow`` commands, run one after another in their own processes into ``<DIR>/<case>/``.

Exit status: 0 every score passed, 1 a score failed (or a run did), 2 bad input.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import numpy as np

from ..config import available_cores
from . import TIERS, Case, load_cases


def run_dirs(case: Case, tier, out):
    """The directories of the case's runs of ``tier`` under ``out``."""
    runs = case.runs[tier]
    return [out / case.name / (f"run{k}" if len(runs) > 1 else "run") for k in range(len(runs))]


def run_case(case, tier, out, echo=print):
    """Run the case's ``sphflow`` commands into ``out/<case>/``; each one's log goes to its
    ``sphflow.out``. Returns [(run directory, exit status, seconds)]."""
    done = []
    for overrides, run_dir in zip(case.runs[tier], run_dirs(case, tier, out)):
        run_dir.parent.mkdir(parents=True, exist_ok=True)
        cmd = [sys.executable, "-m", "sphflow", *overrides, f"hydra.run.dir={run_dir}",
               "output.progress=log"]
        echo(f"  sphflow {' '.join(overrides)}")
        t0 = time.perf_counter()
        log = run_dir.parent / f"{run_dir.name}.out"
        with open(log, "w") as handle:
            rc = subprocess.run(cmd, stdout=handle, stderr=subprocess.STDOUT).returncode
        done.append((run_dir, rc, time.perf_counter() - t0))
        if rc != 0:
            tail = log.read_text().strip().splitlines()[-1:] or ["(no output)"]
            echo(f"    exit status {rc}: {tail[0]}")
    return done


def _attrs(run_dir):
    from ..store import open_series

    try:
        with open_series(run_dir) as s:
            return dict(s.attrs)
    except (OSError, ValueError):
        return {}


def values_differing(first, other):
    """How many stored values of ``other``'s particles.nc and series.nc differ from
    ``first``'s (bit for bit, NaN equal to NaN); a variable missing from either, or of another
    shape, counts all its values (the timers are attributes, not variables)."""
    import netCDF4

    count = 0
    for name in ("particles.nc", "series.nc"):
        with netCDF4.Dataset(first / name) as a, netCDF4.Dataset(other / name) as b:
            for var in sorted(set(a.variables) | set(b.variables)):
                if var not in a.variables or var not in b.variables:
                    count += (a.variables.get(var) or b.variables[var]).size
                    continue
                x, y = np.asarray(a[var][:]), np.asarray(b[var][:])
                if x.shape != y.shape:
                    count += max(x.size, y.size)
                elif x.dtype.kind == "f":
                    count += int(np.sum(~((x == y) | (np.isnan(x) & np.isnan(y)))))
                else:
                    count += int(np.sum(x != y))
    return count


def score_case(case, tier, done):
    """One row per score: its value, tolerance and verdict, with the first run's particles,
    loop time and commit."""
    first = done[0][0]
    attrs = _attrs(first)
    failed = [f"{d.name}: exit status {rc}" for d, rc, _ in done if rc != 0]
    rows = []
    for score, spec in case.scores.items():
        if case.scoring == "bitwise":
            value = None if failed else float(max(values_differing(first, d)
                                                  for d, _, _ in done[1:]))
        else:
            value = attrs.get(score)
            value = None if value is None else float(value)
        rows.append({
            "case": case.name, "title": case.title, "reference": case.reference,
            "data": case.data, "score": score, "what": spec["what"], "value": value,
            "tolerance": case.tolerance(score, tier),
            "result": case.verdict(score, value, tier),
            "particles": None if "n_particles" not in attrs else int(attrs["n_particles"]),
            "loop_s": float(attrs["wall_time_s"]) if "wall_time_s" in attrs else None,
            "threads": None if "threads" not in attrs else int(attrs["threads"]),
            "commit": attrs.get("git_commit"),
            "command": case.commands(tier)[0] if len(done) == 1 else
            " ; ".join(case.commands(tier)), "runs": [str(d) for d, _, _ in done],
            "problems": failed})
    return rows


def shown(row, digits=2):
    """A row's value as the tables print it: an error in percent with ``digits`` decimals,
    another score as it is, "none" when the run gave none."""
    v = row["value"]
    if v is None:
        return "none"
    if row["score"].startswith("error_"):
        return f"{100 * v:.{digits}f}%"
    return f"{v:g}"


def shown_tolerance(row):
    t = row["tolerance"]
    return f"{100 * t:g}%" if row["score"].startswith("error_") else f"{t:g}"


def markdown(meta, rows):
    """validation.md: the table, the commands, the figures."""
    lines = [f"# sphflow validation, tier {meta['tier']}", "",
             f"{meta['date']}, commit {meta['commit'] or 'unknown'}, sphflow "
             f"{meta['version']}, {meta['cores']} cores ({meta['machine']}); "
             f"{meta['passed']} of {len(rows)} scores passed in {meta['seconds']:.0f} s.", "",
             "| case | reference | score | value | tolerance | result | particles | loop (s) "
             "| commit |", "|" + " --- |" * 9]
    for r in rows:
        loop = "" if r["loop_s"] is None else f"{r['loop_s']:.1f}"
        parts = "" if r["particles"] is None else f"{r['particles']:,}"
        lines.append(f"| {r['case']} | {r['reference']} | {r['score']} | {shown(r)} | "
                     f"{shown_tolerance(r)} | {r['result']} | {parts} | {loop} | "
                     f"{(r['commit'] or '')[:10]} |")
    lines += ["", "## Scores", ""]
    for r in rows:
        lines.append(f"- `{r['case']}` `{r['score']}`: {r['what']}.")
    lines += ["", "## Commands", ""]
    for case in dict.fromkeys(r["case"] for r in rows):
        r = next(x for x in rows if x["case"] == case)
        lines.append(f"- {case}: `{r['command']}`" +
                     (f" ({'; '.join(r['problems'])})" if r["problems"] else ""))
    lines += ["", "## Figures", ""]
    for case in dict.fromkeys(r["case"] for r in rows):
        lines += [f"![{case}]({case}.png)", ""]
    return "\n".join(lines) + "\n"


def _default_out():
    return Path("runs", "validation", datetime.now().strftime("%Y-%m-%d"),
                datetime.now().strftime("%H-%M-%S"))


def validate(names, tier, out, echo=print):
    """Run the cases ``names`` (all when empty) of ``tier`` into ``out``; returns (rows,
    meta)."""
    from .. import __version__
    from ..run import git_commit
    from .figures import draw

    cases = load_cases()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = []
    for name in names or list(cases):
        case = cases[name]
        echo(f"{name}: {case.title}")
        done = run_case(case, tier, out, echo)
        case_rows = score_case(case, tier, done)
        rows += case_rows
        for r in case_rows:
            echo(f"    {r['score']} = {shown(r)} (tolerance {shown_tolerance(r)}): {r['result']}")
        ok_runs = [d for d, rc, _ in done if rc == 0]
        if ok_runs:
            try:
                draw(case.figure, ok_runs, out / f"{name}.png")
            except Exception as err:  # a figure must not lose the table
                echo(f"    no figure: {type(err).__name__}: {err}")
    meta = {"tier": tier, "date": datetime.now().strftime("%Y-%m-%d %H:%M"),
            "commit": git_commit(), "version": __version__, "cores": available_cores(),
            "machine": platform.processor() or platform.machine(),
            "seconds": time.perf_counter() - t0,
            "passed": sum(r["result"] == "pass" for r in rows)}
    (out / "validation.md").write_text(markdown(meta, rows))
    (out / "validation.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1))
    return rows, meta


def main(argv=None):
    cases = load_cases()
    parser = argparse.ArgumentParser(
        prog="sphflow-validate", description="Run sphflow's validation cases and write "
        "validation.md, validation.json and one figure per case.")
    parser.add_argument("cases", nargs="*", metavar="CASE",
                        help="cases to run (default: all): " + ", ".join(cases))
    parser.add_argument("--tier", default="quick", help="quick (small sizes, a few minutes; "
                        "the default) or full (the README's sizes)")
    parser.add_argument("--out", type=Path, default=None,
                        help="the directory to write (default runs/validation/<date>/<time>/)")
    parser.add_argument("--list", action="store_true", help="list the cases and their "
                        "commands, and run nothing")
    args = parser.parse_args(argv)
    unknown = [c for c in args.cases if c not in cases]
    if unknown:
        parser.exit(2, f"sphflow-validate: error: case {unknown[0]!r} is not known; "
                    f"CASE must be one of {', '.join(cases)}\n")
    if args.tier not in TIERS:
        parser.exit(2, f"sphflow-validate: error: --tier={args.tier!r} is not allowed; "
                    f"--tier must be one of {', '.join(TIERS)}\n")
    if args.list:
        for name in args.cases or cases:
            print(f"{name}: {cases[name].title} ({cases[name].reference})")
            for cmd in cases[name].commands(args.tier):
                print(f"  {cmd}")
        return 0
    out = args.out or _default_out()
    if out.exists() and any(out.iterdir()):
        parser.exit(2, f"sphflow-validate: error: --out={str(out)!r} is not allowed; "
                    "--out must be a new or empty directory\n")
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    rows, meta = validate(args.cases, args.tier, out)
    print(f"{meta['passed']} of {len(rows)} scores passed in {meta['seconds']:.0f} s: "
          f"{out / 'validation.md'}")
    return 0 if meta["passed"] == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
