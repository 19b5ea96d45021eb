import matplotlib.image as mpimg
import numpy as np
import pandas as pd

from sphflow.analysis import speedup, speedup_figure
from sphflow.analysis.__main__ import main as analyze_main


def _table():
    rows = []
    for n, t1 in ((10_000, 4.0), (51_800, 20.0)):
        for threads, eff in ((1, 1.0), (2, 0.95), (4, 0.8)):
            for rep in range(3):
                rows.append({"job": f"{n}-{threads}-{rep}", "n_particles": n,
                             "threads": threads, "status": "completed", "dx": 1.0,
                             "wall_time_s": t1 / (threads * eff) * (1 + 0.01 * rep)})
    rows.append({"job": "x", "n_particles": 10_000, "threads": 8, "status": "failed",
                 "wall_time_s": np.nan})
    return pd.DataFrame(rows)


def test_speedup_uses_the_median_of_repeats_and_skips_failures():
    sp = speedup(_table())
    row = sp[(sp.n_particles == 51_800) & (sp.threads == 4)].iloc[0]
    assert row["speedup"] == np.float64(20.0 * 1.01 / (20.0 / 3.2 * 1.01))
    assert abs(row["efficiency"] - 0.8) < 1e-12
    assert 8 not in set(sp.threads)


def test_speedup_figure_is_written(tmp_path):
    speedup_figure(_table(), tmp_path / "s.png", cores=2)
    img = mpimg.imread(tmp_path / "s.png")
    assert img.shape[0] > 200 and img.std() > 0.01


def test_analyze_refuses_a_missing_directory(tmp_path, capsys):
    assert analyze_main(["speedup", str(tmp_path / "nope")]) == 2
    assert "DIR=" in capsys.readouterr().err


def _bench_table():
    rows = []
    for n, par, t1 in ((10_029, "strips", 2.0), (10_029, "gather", 3.0), (51_807, "strips", 10.0)):
        for threads in (1, 2, 4, 8):
            eff = {1: 1.0, 2: 0.9, 4: 0.8, 8: 0.5}[threads]
            e = t1 / (threads * eff)
            rows.append({"scene": "dam_break", "compile_s": 0.2, "n_particles": n,
                         "parallel": par, "threads": threads,
                         "ms_per_eval": e, "ms_per_step": 2.1 * e, "ms_per_eval_min": 0.8 * e,
                         "ms_per_step_min": 1.6 * e, "cores": 16})
    return pd.DataFrame(rows)


def test_bench_speedup_is_each_case_against_its_own_one_thread_run():
    from sphflow.analysis.figures import bench_speedup

    sp = bench_speedup(_bench_table().sample(frac=1.0, random_state=3))  # any row order
    assert len(sp) == 12
    row = sp[(sp.n_particles == 10_029) & (sp.parallel == "gather") & (sp.threads == 4)].iloc[0]
    assert abs(row["speedup_eval"] - 3.2) < 1e-12 and abs(row["efficiency_eval"] - 0.8) < 1e-12
    assert abs(row["speedup_step_min"] - 3.2) < 1e-12
    assert set(sp[sp.threads == 1]["speedup_eval"]) == {1.0}


def test_analyze_bench_writes_the_curve_from_every_bench_csv(tmp_path, capsys):
    table = _bench_table()
    table[table.threads <= 2].to_csv(tmp_path / "a.csv", index=False)
    table[table.threads > 2].to_csv(tmp_path / "b.csv", index=False)
    (tmp_path / "other.csv").write_text("x,y\n1,2\n")  # not a bench table: ignored
    for _ in range(2):  # a second pass must not read the first one's bench_speedup.csv
        assert analyze_main(["bench", str(tmp_path)]) == 0
    sp = pd.read_csv(tmp_path / "bench_speedup.csv")
    assert len(sp) == 12 and sp["speedup_eval"].max() == 4.0
    assert "| 51807 | strips | 8 |" in (tmp_path / "bench_speedup.md").read_text()
    img = mpimg.imread(tmp_path / "bench_speedup.png")
    assert img.shape[0] > 200 and img.std() > 0.01


def test_analyze_bench_refuses_a_folder_without_bench_tables(tmp_path, capsys):
    assert analyze_main(["bench", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sphflow-bench" in err


def _error_table():
    return pd.DataFrame([{"job": str(k), "status": "completed", "n_particles": n, "dx": dx,
                          "wall_time_s": t, "error_front_rms": e}
                         for k, (n, dx, t, e) in enumerate(((1_000, 0.004, 1.0, 0.08),
                                                            (4_000, 0.002, 8.0, 0.04)))])


def test_error_figure_draws_the_peer_points_beside_sphflows():
    from sphflow.analysis.figures import error_vs_time

    peer = pd.DataFrame({"code": ["PySPH"] * 2, "n_particles": [1_200, 4_500],
                         "wall_time_s": [5.0, 40.0], "error_front_rms": [0.09, 0.05]})
    fig, order = error_vs_time(_error_table(), "error_front_rms", peer=peer)
    ax = fig.axes[0]
    assert [line.get_label() for line in ax.get_lines()] == ["sphflow", "PySPH"]
    assert list(ax.get_lines()[1].get_xdata()) == [5.0, 40.0]
    assert abs(order - 1.0) < 1e-12  # the order is sphflow's alone: halving dx halved the error


def test_error_figure_marks_the_peer_runs_that_did_not_complete():
    from sphflow.analysis.figures import error_vs_time

    peer = pd.DataFrame({"code": ["PySPH"] * 3, "n_particles": [1_200, 4_500, 4_500],
                         "status": ["completed", "failed (signal 11)", "failed (signal 11)"],
                         "wall_time_s": [5.0, 40.0, 41.0], "error_front_rms": [0.09, 0.05, 0.05]})
    ax = error_vs_time(_error_table(), "error_front_rms", peer=peer)[0].axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert list(lines["PySPH"].get_xdata()) == [5.0]
    crosses = [v for k, v in lines.items() if "did not complete" in k]
    assert len(crosses) == 1 and list(crosses[0].get_xdata()) == [40.0, 41.0]
    assert len(ax.texts) == 2 + 2  # sphflow's two sizes; the peer's two sizes, once each


def test_analyze_refuses_a_peer_csv_without_the_error_column(tmp_path, capsys):
    (tmp_path / "peer.csv").write_text("code,wall_time_s\nPySPH,3.0\n")
    assert analyze_main(["error", str(tmp_path), "--error", "error_front_rms",
                         "--peer", str(tmp_path / "peer.csv")]) == 2
    err = capsys.readouterr().err
    assert "--peer=" in err and "error_front_rms" in err and len(err.strip().splitlines()) == 1


def test_error_figure_fits_one_order_per_scene():
    from sphflow.analysis.figures import error_vs_time

    a = _error_table().assign(scene="wedge")
    b = _error_table().assign(scene="wedge_yettou", error_front_rms=[0.08, 0.02])
    fig, order = error_vs_time(pd.concat([a, b], ignore_index=True), "error_front_rms")
    assert abs(order["wedge"] - 1.0) < 1e-12 and abs(order["wedge_yettou"] - 2.0) < 1e-12
    assert len(fig.axes[0].get_lines()) == 2
