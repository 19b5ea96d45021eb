import csv

import pytest

from sphflow.bench import COLUMNS, COUNT_COLUMNS, bench, main


def test_bench_prints_and_writes_a_row_per_size_strategy_and_thread_count(tmp_path, capsys):
    import numba

    numba.set_num_threads(1)
    out = tmp_path / "bench.csv"
    try:
        assert main(["--scene", "hydrostatic", "--sizes", "tiny", "--threads", "1,2",
                     "--steps", "1", "--warmup", "0", "--repeats", "2", "--csv", str(out)]) == 0
        assert numba.get_num_threads() == 1  # left as the bench found it
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    rows = list(csv.DictReader(out.open()))
    assert [(r["parallel"], r["threads"]) for r in rows] == [
        ("gather", "1"), ("gather", "2"), ("strips", "1"), ("strips", "2")]
    assert set(rows[0]) == set(COLUMNS)
    for r in rows:
        assert float(r["ms_per_eval"]) > 0 and float(r["ms_per_step"]) > float(r["ms_rates"])
        assert 10 < float(r["mean_neighbours"]) < 30
        assert float(r["mfluid_steps_per_s"]) < float(r["mparticle_steps_per_s"])
    printed = capsys.readouterr().out
    assert "speedup tiny strips x2" in printed


def test_bench_count_times_nothing_and_bounds_the_pair_loop(tmp_path, capsys, monkeypatch):
    import sphflow.bench as bench_module

    monkeypatch.setattr(bench_module.Case, "time", None)  # any timing would fail
    out = tmp_path / "count.csv"
    assert main(["--scene", "wedge", "--sizes", "tiny", "--parallel", "gather,strips,blocks",
                 "--threads", "1,4,64", "--count", "--warmup", "0", "--csv", str(out),
                 "--set", "solver.block_width=2"]) == 0
    rows = list(csv.DictReader(out.open()))
    assert set(rows[0]) == set(COUNT_COLUMNS)
    bound = {(r["parallel"], int(r["threads"])): float(r["pair_loop_bound"]) for r in rows}
    for par in ("gather", "strips", "blocks"):
        assert bound[par, 1] == 1.0
        assert 1.0 < bound[par, 4] <= 4.0 and bound[par, 4] <= bound[par, 64] <= 64.0
    # the tiny wedge has 10 strips, 5 per colour: strips can never use more than 5 threads;
    # blocks of 2 columns cut each strip in 13
    assert bound["strips", 64] <= 5.0 < bound["blocks", 64]
    assert "speedup" not in capsys.readouterr().out


def test_bench_times_a_wedge_scene_with_its_body():
    (row,) = bench("wedge", ["tiny"], [1], ["strips"], steps=1, warmup=0, repeats=1)
    assert row["ms_body"] > 0
    assert row["n_particles"] > row["n_fluid"]


def test_bench_times_and_writes_the_shifting_phase(tmp_path):
    out = tmp_path / "shift.csv"
    assert main(["--scene", "hydrostatic", "--sizes", "tiny", "--threads", "1", "--parallel",
                 "strips", "--steps", "1", "--warmup", "0", "--repeats", "1", "--csv", str(out),
                 "--set", "solver.shifting=1"]) == 0
    (row,) = csv.DictReader(out.open())
    assert float(row["ms_shifting"]) > 0 and row["ms_body"] == ""


@pytest.mark.parametrize("argv, key", [
    (["--parallel", "foo"], "solver.parallel"),
    (["--scene", "nope"], "scene"),
    (["--sizes", "huge"], "size"),
    (["--threads", "0,2"], "--threads"),
    (["--steps", "0"], "--steps"),
    (["--set", "solver.nope=1"], "solver.nope"),
])
def test_bad_bench_options_get_one_line_before_anything_runs(argv, key, capsys, monkeypatch):
    import sphflow.bench as bench_module

    def refuse(*args, **kwargs):
        raise AssertionError("nothing may be built for a bad command line")

    monkeypatch.setattr(bench_module, "Case", refuse)
    assert main(["--sizes", "tiny", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err and err.startswith("sphflow-bench: ")


def test_bench_csv_goes_into_a_new_folder(tmp_path):
    out = tmp_path / "new" / "bench.csv"
    assert main(["--scene", "hydrostatic", "--sizes", "tiny", "--threads", "1", "--parallel",
                 "strips", "--steps", "1", "--warmup", "0", "--repeats", "1",
                 "--csv", str(out)]) == 0
    assert len(list(csv.DictReader(out.open()))) == 1


def test_bench_sizes_numbas_thread_pool_before_anything_imports_numba(tmp_path):
    import os
    import subprocess
    import sys

    threads = (os.cpu_count() or 1) + 1  # more than Numba's default pool
    program = ("import sys; from sphflow.bench import main; "
               f"sys.exit(main(['--scene', 'hydrostatic', '--sizes', 'tiny', '--threads', "
               f"'1,{threads}', '--parallel', 'strips', '--steps', '1', '--warmup', '0', "
               f"'--repeats', '1', '--csv', {str(tmp_path / 'b.csv')!r}]))")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_NUM_THREADS"}
    done = subprocess.run([sys.executable, "-c", program], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = list(csv.DictReader((tmp_path / "b.csv").open()))
    assert [r["threads"] for r in rows] == ["1", str(threads)]


def test_bench_csv_replaces_an_existing_file_and_refuses_a_folder(tmp_path, capsys):
    out = tmp_path / "bench.csv"
    out.write_text("an older table\n")
    argv = ["--scene", "hydrostatic", "--sizes", "tiny", "--threads", "1", "--parallel",
            "strips", "--steps", "1", "--warmup", "0", "--repeats", "1"]
    assert main([*argv, "--csv", str(out)]) == 0
    assert len(list(csv.DictReader(out.open()))) == 1
    capsys.readouterr()
    assert main([*argv, "--csv", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--csv" in err and "is a folder" in err
