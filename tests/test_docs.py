"""The README and the tutorials run as written: every command of their ``sh`` blocks (and the
``python`` blocks of the tutorials and how-to guides), in order, each document in a fresh
directory, at ``size=tiny``. Commands shown in ``bash`` blocks are not run here (the install
commands, a cluster, an hour-long sweep), nor are the commands tested elsewhere
(``sphflow-validate``: CI runs its quick tier; ``sphflow-bench``: tests/test_bench.py)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = ["README.md", "docs/getting-started.md",
             *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs/tutorials").glob("*.md")),
             *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs/how-to").glob("*.md"))]
ELSEWHERE = ("sphflow-validate", "sphflow-bench")
BLOCK = re.compile(r"^```(sh|python)\n(.*?)^```", re.S | re.M)


def blocks(text):
    """[(language, code)] of the fenced sh and python blocks of a Markdown text."""
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(text)]


def command_env():
    """The environment the documents' commands run in: this Python's scripts first on PATH."""
    bin_dir = Path(sys.executable).parent
    return {**os.environ, "PATH": f"{bin_dir}:{os.environ.get('PATH', '')}"}


def tiny(command):
    """A ``sphflow`` run at size=tiny (a resumed run keeps its size); other commands as they
    are. The comment after the command is dropped."""
    command = re.sub(r"\s+#.*$", "", command)
    words = command.split()
    if not words or words[0] != "sphflow" or any(w.startswith("resume=") for w in words):
        return command
    if any(w.startswith("size=") for w in words):
        return " ".join("size=tiny" if w.startswith("size=") else w for w in words)
    return command + " size=tiny"


def steps(path):
    """The commands and scripts a document gives, in order, as they are to be run here."""
    out = []
    for language, code in blocks((ROOT / path).read_text()):
        if language == "python":
            out.append(("python", code))
            continue
        for line in code.splitlines():
            if not line.strip() or line.split()[0] in ELSEWHERE:
                continue
            out.append(("sh", tiny(line)))
    return out


def test_a_tiny_command_replaces_the_size_and_keeps_a_resumed_runs():
    assert tiny("sphflow -m threads=1,2 size=small,51800 x=1  # a sweep") == \
        "sphflow -m threads=1,2 size=tiny x=1"
    assert tiny("sphflow scene=dam_break") == "sphflow scene=dam_break size=tiny"
    assert tiny("sphflow resume=runs/a t_end=0.06") == "sphflow resume=runs/a t_end=0.06"
    assert tiny("sphflow-analyze movie runs/a") == "sphflow-analyze movie runs/a"


def test_every_document_has_commands_to_run():
    for path in DOCUMENTS:
        if "how-to" not in path:
            assert steps(path), f"{path} has no sh block to run"


@pytest.mark.slow
@pytest.mark.parametrize("path", DOCUMENTS)
def test_the_commands_of_a_document_run_as_written(path, tmp_path):
    env = command_env()
    for language, code in steps(path):
        if language == "python":
            cmd = [sys.executable, "-c", code]
        else:
            cmd = ["bash", "-c", code]
        done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True,
                              env=env, timeout=600)
        assert done.returncode == 0, (f"{path}: {code}\nexit {done.returncode}\n"
                                      f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
