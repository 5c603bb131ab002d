"""nnrobot.run against the `sim` tool: the full 60 s paper run's metrics
equal the CLI's summary.json (wall time aside), with and without an output
folder; with `out` the files are the CLI's, byte for byte, and the arrays
are the rows of timeseries.csv, value for value; to_pandas and plot; the
statuses diverged and interrupted (Ctrl-C); the GIL is released during a
run, and a short run returns as soon as it ends.
"""

import csv
import json
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

import nnrobot
from conftest import run_sim

# The files both runs write with the same bytes (summary.json holds the wall
# time, index.html shows it).
SAME_BYTES = [
    "timeseries.csv",
    "scenario.toml",
    "fig3_positions.svg",
    "fig4_errors.svg",
    "fig5_path.svg",
    "fig6_joints.svg",
    "fig7_torques.svg",
    "adaptation.svg",
]


def without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


@pytest.fixture(scope="module")
def cli_paper(sim_binary, tmp_path_factory):
    """`sim run paper` into a folder: (folder, its summary.json)."""
    d = tmp_path_factory.mktemp("cli") / "paper"
    run_sim(sim_binary, "run", "paper", "--out", str(d), "-q", "--progress", "never", cwd=d.parent)
    return d, json.loads((d / "summary.json").read_text())


@pytest.fixture(scope="module")
def py_paper():
    return nnrobot.run("paper")


@pytest.fixture(scope="module")
def py_paper_out(tmp_path_factory):
    d = tmp_path_factory.mktemp("py") / "paper"
    return nnrobot.run("paper", out=d), d


def test_metrics_equal_the_cli_summary(cli_paper, py_paper):
    _, cli = cli_paper
    r = py_paper
    assert r.status == "completed" == cli["status"]
    # Without `out` nothing was written: `files` is empty.
    assert r.metrics["files"] == []
    assert without(r.metrics, "wall_time_s", "files") == without(cli, "wall_time_s", "files")
    assert r.metrics["metrics"]["n_samples"] == 600_000
    assert r.metrics["timeseries_rows"] == len(r) == 6001


def test_out_writes_the_cli_files(cli_paper, py_paper_out):
    cli_dir, cli = cli_paper
    r, d = py_paper_out
    assert r.out == d
    assert without(r.metrics, "wall_time_s") == without(cli, "wall_time_s")
    assert r.metrics == json.loads((d / "summary.json").read_text())
    for name in SAME_BYTES:
        assert (d / name).read_bytes() == (cli_dir / name).read_bytes(), name
    assert (d / "index.html").is_file()


@pytest.mark.parametrize("which", ["no_out", "out"])
def test_arrays_are_the_rows_of_timeseries_csv(cli_paper, py_paper, py_paper_out, which):
    cli_dir, _ = cli_paper
    r = py_paper if which == "no_out" else py_paper_out[0]
    header, rows = read_csv(cli_dir / "timeseries.csv")
    cols = r.columns()
    assert list(cols) == header
    for i, name in enumerate(header):
        # Bit for bit: the CSV holds shortest round-trip numbers.
        assert np.array_equal(cols[name], rows[:, i]), name
    n = len(rows)
    assert r.t.shape == (n,)
    for a in (r.q, r.qd, r.q_d, r.qd_d, r.u):
        assert a.shape == (n, 3) and a.dtype == np.float64
    assert r.p.shape == r.p_d.shape == (n, 3)
    assert r.eps_hat.shape == r.weight_norm.shape == (n, 2)
    assert r.joint_names == ["gamma", "psi", "z"]
    assert r.axis_names == ["x", "y", "z"]
    assert r.controller_names == ["nn1", "nn2"]
    # Every 100th sample and the last.
    assert np.array_equal(r.t[:3], [0.0, 0.01, 0.02]) and r.t[-1] == 599_999 * 1e-4


def test_to_pandas_is_the_csv(py_paper_out):
    pd = pytest.importorskip("pandas")
    r, d = py_paper_out
    df = r.to_pandas()
    header, rows = read_csv(d / "timeseries.csv")
    csv_df = pd.DataFrame(rows, columns=header)
    pd.testing.assert_frame_equal(df, csv_df, check_exact=True)


def test_to_pandas_and_plot_without_the_packages(py_paper, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match="needs pandas.*pip install pandas"):
        py_paper.to_pandas()
    with pytest.raises(ImportError, match="needs matplotlib.*pip install matplotlib"):
        py_paper.plot()


def test_plot_returns_the_figure(py_paper):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = py_paper.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    assert len(fig.axes) == 4
    plt.close(fig)


def test_a_scenario_object_and_a_file_run_the_same(py_paper, tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text(nnrobot.show("paper"))
    from_file = nnrobot.run(f, duration=1.0)
    from_object = nnrobot.run(nnrobot.Scenario("paper"), duration=1.0)
    by_name = nnrobot.run("paper", duration=1.0)
    assert from_file.name == "paper"  # the resolved TOML names it
    assert from_file.metrics["metrics"] == by_name.metrics["metrics"] == from_object.metrics["metrics"]
    assert np.array_equal(from_file.q, by_name.q)


def test_a_model_based_controller_has_no_adaptive_columns():
    r = nnrobot.run("two-link-demo", controller="ct", duration=0.5)
    assert r.status == "completed"
    assert r.controller_names == []
    assert r.eps_hat.shape == (len(r), 0) and r.q.shape == (len(r), 2)
    assert r.metrics["metrics"]["eps_hat_final"] == []


def test_divergence_is_a_status():
    r = nnrobot.run("paper-1khz-unstable")
    assert r.status == "diverged" == r.metrics["status"]
    d = r.metrics["diverged"]
    assert d["k"] > 0 and d["reason"]
    assert len(r) == r.metrics["timeseries_rows"] > 0
    assert np.isfinite(r.u).all() and r.t[-1] < d["t"]


def test_ctrl_c_interrupts_the_run():
    # 600 s of the paper run take seconds; SIGINT comes after 0.1 s.
    main = threading.main_thread().ident
    timer = threading.Timer(0.1, lambda: signal.pthread_kill(main, signal.SIGINT))
    timer.start()
    started = time.perf_counter()
    r = nnrobot.run("paper", duration=600.0)
    elapsed = time.perf_counter() - started
    timer.join()
    assert r.status == "interrupted" == r.metrics["status"], f"{elapsed:.2f} s"
    k = r.metrics["interrupted"]["k"]
    assert 0 < k < 6_000_000
    assert r.metrics["metrics"]["samples"] == k
    assert len(r) == r.metrics["timeseries_rows"] and r.t[-1] < k * 1e-4


def test_the_gil_is_released_during_a_run():
    ticks = 0
    result = {}
    t = threading.Thread(target=lambda: result.update(r=nnrobot.run("paper", duration=20.0)))
    t.start()
    while t.is_alive():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert result["r"].status == "completed"
    # Holding the GIL for the whole run would have allowed no tick at all.
    assert ticks > 5


def test_a_short_run_returns_at_once():
    # 100 samples: the fixed costs (load, validate, build, the arrays) alone.
    best = min(_timed(lambda: nnrobot.run("paper", duration=0.01)) for _ in range(5))
    assert best < 0.04, f"{best * 1e3:.1f} ms for 100 samples"


@pytest.mark.skipif(os.environ.get("NNROBOT_TIMING") != "1", reason="timing: NNROBOT_TIMING=1")
def test_run_time_against_the_cli(cli_paper):
    """Best of 5: run("paper") end to end against the CLI's loop time."""
    best = min(_timed(lambda: nnrobot.run("paper")) for _ in range(5))
    cli = cli_paper[1]["wall_time_s"]
    print(f"\nrun('paper') {best:.4f} s, CLI wall_time_s {cli:.4f} s: {best / cli:.2f}x")


def _timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t
