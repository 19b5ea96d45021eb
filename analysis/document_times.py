"""Seconds per command of the documents' commands, as ``tests/test_docs.py`` runs them.

Each document's commands run in order in a fresh temporary folder (``sphflow`` runs at
``size=tiny``, as in the test), one compile process per run as in the suite; the tool prints
each command's wall seconds and exit status, then the total.

    python analysis/document_times.py [DOCUMENT ...]     # default: every document of the test

Two of them at once show what runs sharing the cores cost each other (docs/performance.md,
"Several runs on the same cores"):

    python analysis/document_times.py README.md > a.txt &
    python analysis/document_times.py docs/tutorials/wedge.md > b.txt; wait
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.test_docs import DOCUMENTS, command_env, steps  # noqa: E402


def main(documents):
    env = {**command_env(),
           "SPHFLOW_COMPILE_PROCESSES": os.environ.get("SPHFLOW_COMPILE_PROCESSES", "1")}
    total = 0.0
    for document in documents:
        folder = tempfile.mkdtemp(prefix="sphflow-doc-")
        for language, code in steps(document):
            cmd = [sys.executable, "-c", code] if language == "python" else ["bash", "-c", code]
            t0 = time.perf_counter()
            done = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, env=env)
            seconds = time.perf_counter() - t0
            total += seconds
            print(f"{seconds:7.2f} s  exit {done.returncode}  {document}: "
                  f"{code.splitlines()[0][:90]}", flush=True)
    print(f"total {total:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:] or DOCUMENTS)
