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
