"""nnrobot.sweep against `sim sweep`: the returned columns are those of the
CLI's cases.csv, name for name and value for value, with and without an
output folder (whose cases.csv is the CLI's, byte for byte); the column
types (int64 case, uint64 seed, str controller/status/reason, a varied
number float64 or int64, a varied choice of strings str, metrics float64);
shards split the cases and together make the whole study; the thread count
changes nothing; Ctrl-C stops a study and raises KeyboardInterrupt, its
folder then holding the finished rows."""

import csv
import json
import signal
import threading

import numpy as np
import pytest

import nnrobot
from conftest import run_sim

STUDY = """\
name = "mini"
description = "a small study for the Python tests"
base = "paper"
cases = 4
seed = 7
controllers = ["nn", "pd"]

[set]
"sim.duration" = 0.5
"sim.window" = 0.2

[[vary]]
path = "robot.m_r"
dist = "uniform"
lo = 0.9
hi = 1.1

[[vary]]
path = "sim.integrator"
dist = "choice"
values = ["rk4", "euler"]

[[vary]]
path = "sim.substeps"
dist = "choice"
values = [1, 2]
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    f = tmp_path_factory.mktemp("study") / "mini.toml"
    f.write_text(STUDY)
    return f


@pytest.fixture(scope="module")
def cli(study, sim_binary):
    d = study.parent / "cli"
    run_sim(sim_binary, "sweep", str(study), "--out", str(d), "-q", "--progress", "never", cwd=study.parent)
    with open(d / "cases.csv", newline="") as f:
        rows = list(csv.reader(f))
    return d, rows[0], rows[1:]


@pytest.fixture(scope="module")
def columns(study):
    return nnrobot.sweep(study)


def as_cells(name, values):
    """The CSV cells of a returned column."""
    out = []
    for v in values.tolist():
        if isinstance(v, float):
            out.append("" if np.isnan(v) else repr(v))
        else:
            out.append(str(v))
    return out


def test_columns_are_the_cli_cases_csv(cli, columns):
    _, header, rows = cli
    assert list(columns) == header
    for i, name in enumerate(header):
        cells = [r[i] for r in rows]
        values = columns[name]
        assert len(values) == len(rows) == 8
        if values.dtype == np.float64:
            expected = np.array([float(c) if c else np.nan for c in cells])
            assert np.array_equal(values, expected, equal_nan=True), name
        else:
            assert as_cells(name, values) == cells, name


def test_column_types(columns):
    assert columns["case"].dtype == np.int64
    assert columns["seed"].dtype == np.uint64
    for name in ("controller", "status", "reason", "sim.integrator"):
        assert columns[name].dtype.kind == "U", name
    assert columns["robot.m_r"].dtype == np.float64
    assert columns["sim.substeps"].dtype == np.int64
    assert columns["rms_gamma"].dtype == np.float64
    assert list(columns["case"]) == [0, 0, 1, 1, 2, 2, 3, 3]
    assert list(columns["controller"]) == ["nn", "pd"] * 4
    assert set(columns["status"]) == {"completed"}
    assert np.isfinite(columns["rms"]).all()


def test_out_writes_the_cli_files(cli, study, columns, tmp_path):
    cli_dir, _, _ = cli
    d = tmp_path / "mini"
    written = nnrobot.sweep(study, out=d, jobs=1)
    assert (d / "cases.csv").read_bytes() == (cli_dir / "cases.csv").read_bytes()
    for name in ("summary.json", "summary.md", "index.html", "journal.jsonl"):
        assert (d / name).is_file(), name
    assert list(written) == list(columns)
    for name in columns:
        assert np.array_equal(written[name], columns[name], equal_nan=columns[name].dtype.kind == "f")


def test_shards_make_the_whole_study(study, columns):
    even = nnrobot.sweep(study, shard="0/2")
    odd = nnrobot.sweep(study, shard=(1, 2))
    assert list(even["case"]) == [0, 0, 2, 2] and list(odd["case"]) == [1, 1, 3, 3]
    for name in columns:
        merged = np.concatenate([even[name], odd[name]])
        order = np.argsort(np.concatenate([even["case"], odd["case"]]), kind="stable")
        assert np.array_equal(merged[order], columns[name], equal_nan=columns[name].dtype.kind == "f"), name


def test_cases_limits_the_study(study, columns):
    first = nnrobot.sweep(study, cases=2)
    assert list(first["case"]) == [0, 0, 1, 1]
    assert np.array_equal(first["rms"], columns["rms"][:4])


def test_ctrl_c_stops_a_sweep(repo_root, tmp_path):
    study = repo_root / "crates" / "sim" / "scenarios" / "paper-sweep.toml"
    main = threading.main_thread().ident
    timer = threading.Timer(0.2, lambda: signal.pthread_kill(main, signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # 80 runs of 20 s: seconds of work, stopped after 0.2 s.
        nnrobot.sweep(study, cases=16, out=tmp_path / "s")
    timer.join()
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert summary["status"] == "partial"
    assert summary["rows_done"] < summary["rows_expected"] == 80
