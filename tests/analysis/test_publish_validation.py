"""analysis/publish_validation.py: the README's table has a line per case, its scores with
their tolerances, a failed score marked, and the run's date and commit."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("publish_validation",
                                              ROOT / "analysis" / "publish_validation.py")
publish = importlib.util.module_from_spec(spec)
spec.loader.exec_module(publish)


def _row(case, score, value, tolerance, result, command="sphflow scene=wedge"):
    return {"case": case, "title": case.title(), "reference": "ref", "score": score,
            "value": value, "tolerance": tolerance, "result": result, "particles": 10055,
            "loop_s": 1.25, "command": command}


def test_the_readme_table_has_a_line_per_case_and_marks_a_failed_score():
    meta = {"date": "2026-12-21 16:15", "commit": "cbaf1d8a0e123", "cores": 2,
            "seconds": 1726.0, "passed": 2}
    rows = [_row("peak", "error_cp_max", 0.104, 0.15, "pass"),
            _row("peak", "error_eta_max", 0.248, 0.15, "fail"),
            _row("threads", "values_differing", 0.0, 0.0, "pass",
                 "sphflow size=tiny threads=1 ; sphflow size=tiny threads=2")]
    text = publish.readme_table(meta, rows)
    lines = text.splitlines()
    assert "2026-12-21 16:15 (commit cbaf1d8a0e," in lines[0] and "2 of 3 scores" in lines[0]
    peak = next(line for line in lines if line.startswith("| Peak |"))
    assert "cp_max 10.4% (15%); eta_max 24.8% (15%) **fail**" in peak
    assert "| 10,055 | 1.2 s |" in peak or "| 10,055 | 1.3 s |" in peak
    threads = next(line for line in lines if line.startswith("| Threads |"))
    assert "values_differing 0 (0)" in threads and "(and threads=2)" in threads
    assert len([line for line in lines if line.startswith("| ") and "---" not in line]) == 3
