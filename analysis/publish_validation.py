"""Publish one ``sphflow-validate --tier full`` run: its table and figures become the docs'
validation page (``docs/validation/``) and the README's validation table (between the
``<!-- validation:begin -->`` and ``<!-- validation:end -->`` lines), both stating the run's
date and commit.

    sphflow-validate --tier full --out runs/validation-full
    python analysis/publish_validation.py runs/validation-full
"""

import json
import shutil
import sys
from pathlib import Path

from sphflow.validation.__main__ import shown, shown_tolerance

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- validation:begin -->", "<!-- validation:end -->"


def _short(score):
    return score.removeprefix("error_")


def readme_table(meta, rows):
    """One line per case: the case, the reference, its scores (a failed one marked), particles,
    loop time, the command."""
    commit = (meta["commit"] or "unknown")[:10]
    lines = [f"From `sphflow-validate --tier full` on {meta['date']} (commit {commit}, "
             f"{meta['cores']} cores, {meta['seconds'] / 60:.0f} min in all): "
             f"{meta['passed']} of {len(rows)} scores within their tolerance.", "",
             "| case | reference | error (tolerance) | particles | loop | command |",
             "| --- | --- | --- | --- | --- | --- |"]
    for case in dict.fromkeys(r["case"] for r in rows):
        mine = [r for r in rows if r["case"] == case]
        first = mine[0]
        scores = "; ".join(f"{_short(r['score'])} {shown(r, 1)} ({shown_tolerance(r)})"
                           + ("" if r["result"] == "pass" else " **fail**") for r in mine)
        loop = "" if first["loop_s"] is None else f"{first['loop_s']:.1f} s"
        parts = "" if first["particles"] is None else f"{first['particles']:,}"
        commands = first["command"].split(" ; ")
        words = commands[0].split()
        others = [" ".join(w for w in c.split() if w not in words) for c in commands[1:]]
        also = f" (and {', '.join(others)})" if others else ""
        lines.append(f"| {first['title']} | {first['reference']} | {scores} | {parts} | {loop} "
                     f"| `{commands[0]}`{also} |")
    return "\n".join(lines)


def publish(run_dir):
    run_dir = Path(run_dir)
    data = json.loads((run_dir / "validation.json").read_text())
    meta, rows = data["meta"], data["rows"]
    if meta["tier"] != "full":
        raise SystemExit(f"{run_dir} is a {meta['tier']} run: publish a full one")
    out = ROOT / "docs" / "validation"
    out.mkdir(parents=True, exist_ok=True)
    for png in run_dir.glob("*.png"):
        shutil.copy(png, out / png.name)
    table = (run_dir / "validation.md").read_text().split("\n", 2)[2]
    intro = (ROOT / "docs" / "validation" / "intro.md.in").read_text()
    (out / "index.md").write_text(f"# Validation\n\n{intro}\n{table}")
    readme = ROOT / "README.md"
    text = readme.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(f"{head}{BEGIN}\n{readme_table(meta, rows)}\n{END}{tail}")
    print(f"wrote {out / 'index.md'} and the README's table ({meta['date']}, "
          f"{(meta['commit'] or '')[:10]})")


if __name__ == "__main__":
    publish(sys.argv[1])
