"""sphflow-validate: bad input is one line and exit 2; a case runs its commands, scores them
against its tolerance and writes validation.md, validation.json and its figure; the bitwise
score counts the stored values that differ."""

import json
import shutil

import netCDF4
import pytest

from sphflow.validation import load_cases
from sphflow.validation.__main__ import main, validate, values_differing
from tests.helpers import completed_run


@pytest.mark.parametrize("argv, named", [
    (["no_such_case"], "case 'no_such_case' is not known; CASE must be one of"),
    (["--tier", "medium"], "--tier='medium' is not allowed; --tier must be one of quick, full"),
])
def test_bad_input_is_one_line_and_exit_2(argv, named, capsys):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert named in err and len(err.splitlines()) == 1


def test_an_output_directory_with_files_is_refused_and_kept(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep me")
    with pytest.raises(SystemExit) as stop:
        main(["hydrostatic", "--out", str(tmp_path)])
    assert stop.value.code == 2
    assert "--out must be a new or empty directory" in capsys.readouterr().err
    assert (tmp_path / "mine.txt").read_text() == "keep me"


def test_list_prints_each_cases_commands(capsys):
    assert main(["--list", "--tier", "full", "thread_determinism"]) == 0
    out = capsys.readouterr().out
    assert "threads=1" in out and "threads=3" in out


def test_values_differing_counts_each_changed_value(tmp_path):
    (tmp_path / "run").mkdir()
    run = completed_run(tmp_path / "run", "scene=hydrostatic", "size=tiny", "t_end=0.01")
    first, other = tmp_path / "a", tmp_path / "b"
    for copy in (first, other):  # two copies of one run
        shutil.copytree(run, copy, copy_function=shutil.copyfile)
    assert values_differing(first, other) == 0
    with netCDF4.Dataset(other / "particles.nc", "a") as d:
        d["p"][-1, 3] = d["p"][-1, 3] + 1.0
        d["p"][-1, 4] = d["p"][-1, 4] + 1.0
    assert values_differing(first, other) == 2


@pytest.mark.slow
def test_a_case_runs_scores_and_writes_its_table_and_figure(tmp_path):
    rows, meta = validate(["hydrostatic"], "quick", tmp_path, echo=lambda *_: None)
    case = load_cases()["hydrostatic"]
    (row,) = rows
    assert row["score"] == "error_pressure_rms" and 0 < row["value"] < 0.03
    assert row["result"] == "pass" and meta["passed"] == 1
    assert row["particles"] > 1000 and row["loop_s"] > 0
    assert row["command"] == case.commands("quick")[0]
    md = (tmp_path / "validation.md").read_text()
    assert "| hydrostatic |" in md and "| pass |" in md
    assert json.loads((tmp_path / "validation.json").read_text())["rows"][0]["value"] == \
        row["value"]
    assert (tmp_path / "hydrostatic.png").stat().st_size > 10_000
