"""Sweep results as Parquet (``--out r.parquet``): the CSV's rows, resumable, pyarrow checked.

The Parquet file must hold the same rows as the CSV file of the same sweep,
value for value and with the types a computed row has; an interrupted sweep
keeps its finished rows (in the Parquet file after Ctrl-C, in the journal
after a killed process) and a second run computes only the others; without
pyarrow the sweep stops before its first run and says what to install.
"""

import os
import shutil
import sys

import numpy as np
import pandas as pd
import pytest

import vibrolib.cli as cli
from vibrolib import sweep as sweep_fn
from vibrolib.errors import ParameterError

pytest.importorskip("pyarrow")      # in the test extra; absent only without it

SW = __import__("vibrolib.sweep", fromlist=["run_case"])  # the module (vl.sweep: the function)

CASES = {"k3": [1e6, 5e6], "I": [300.0, 600.0]}
FAST = dict(fixed={"f": 20}, t_end=0.12, workers=1)
GRID = ["--grid", "k3=1e6,5e6", "--grid", "I=300,600", "--set", "f=20", "--t-end", "0.12",
        "--workers", "1", "--quiet"]


def assert_same_rows(a, b, skip=("runtime_s",)):
    """Equal rows, column by column: numbers exactly (NaN for NaN), the same kind of
    number (int, float), text equal with a missing cell for a missing cell."""
    assert list(a.columns) == list(b.columns)
    a, b = a.sort_values("case_id", ignore_index=True), b.sort_values("case_id",
                                                                       ignore_index=True)
    for name in a.columns:
        if name in skip:
            continue
        x, y = a[name], b[name]
        if x.isna().all() and y.isna().all():
            continue                    # an empty column: CSV cannot tell its type
        assert x.dtype.kind == y.dtype.kind, (name, x.dtype, y.dtype)
        if x.dtype.kind in "iuf":
            assert np.array_equal(x.to_numpy(), y.to_numpy(), equal_nan=True), name
        else:
            assert list(x.where(x.notna(), None)) == list(y.where(y.notna(), None)), name


def test_parquet_holds_the_rows_of_the_csv(capfd, tmp_path):
    csv_out, pq_out = tmp_path / "r.csv", tmp_path / "r.parquet"
    assert cli.main(["sweep", "penetration", *GRID, "--out", str(csv_out)]) == 0
    assert cli.main(["sweep", "penetration", *GRID, "--out", str(pq_out)]) == 0
    capfd.readouterr()
    with open(pq_out, "rb") as fh:
        assert fh.read(4) == b"PAR1"                    # a Parquet file, not CSV renamed
    assert not os.path.exists(str(pq_out) + ".journal.csv")
    parquet = pd.read_parquet(pq_out)
    csv = pd.read_csv(csv_out, float_precision="round_trip")
    assert len(parquet) == 4 and set(parquet["status"]) == {"ok"}
    assert parquet["events"].dtype.kind == "i" and parquet["rop"].dtype.kind == "f"
    assert_same_rows(parquet, csv)
    # the Python call gives the file's rows with the file's types
    rows = sweep_fn("penetration", CASES, **FAST)
    pd.testing.assert_frame_equal(rows.drop(columns="runtime_s"),
                                  parquet.drop(columns="runtime_s"))


def test_an_interrupted_parquet_sweep_resumed_computes_only_the_missing_rows(tmp_path,
                                                                              monkeypatch):
    out = tmp_path / "r.parquet"
    journal = tmp_path / "r.parquet.journal.csv"
    calls, real = [], SW.run_case

    def counted(task):
        calls.append((task["params"]["k3"], task["params"]["I"]))
        if len(calls) == 3 and stop:
            raise KeyboardInterrupt            # Ctrl-C during the third case
        return real(task)
    monkeypatch.setattr(SW, "run_case", counted)
    stop = True
    with pytest.raises(SW.SweepInterrupted) as info:
        sweep_fn("penetration", CASES, out=out, **FAST)
    assert len(info.value.rows) == 2 and info.value.remaining == 2
    # after Ctrl-C the finished rows are in the Parquet file, the journal is gone
    assert len(pd.read_parquet(out)) == 2 and not journal.exists()
    # a process killed after the third case: its row only in the journal, half a line after it
    stop = False
    one = tmp_path / "one.csv"
    sweep_fn("penetration", {"k3": [5e6], "I": [300.0]}, out=one, **FAST)
    shutil.copy(one, journal)
    with open(journal, "a") as fh:
        fh.write("impulse,20.0,5000000.0,60")
    calls.clear()
    rows = sweep_fn("penetration", CASES, out=out, **FAST)
    assert calls == [(5e6, 600.0)]                    # only the case in neither file
    assert len(rows) == 4 and list(rows["status"]) == ["ok"] * 4
    assert not journal.exists()
    on_disk = pd.read_parquet(out)
    assert len(on_disk) == 4 and on_disk["case_id"].is_unique
    calls.clear()
    again = sweep_fn("penetration", CASES, out=out, **FAST)
    assert calls == []                                # nothing left to compute
    pd.testing.assert_frame_equal(again, rows)
    # the resumed rows equal an uninterrupted sweep's, types too (bar the wall time)
    fresh = sweep_fn("penetration", CASES, **FAST)
    pd.testing.assert_frame_equal(fresh.drop(columns="runtime_s"),
                                  rows.drop(columns="runtime_s"))


def test_without_pyarrow_the_sweep_stops_before_any_run(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)    # import pyarrow raises ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    calls = []
    monkeypatch.setattr(SW, "run_case", lambda task: calls.append(task))
    out = tmp_path / "r.parquet"
    with pytest.raises(ParameterError, match=r"writing Parquet needs pyarrow, which is not "
                       r"installed; pip install pyarrow .*or give a \.csv file"):
        sweep_fn("penetration", CASES, out=out, **FAST)
    code = cli.main(["sweep", "penetration", *GRID, "--out", str(out)])
    stdout, err = capsys.readouterr()
    assert code == 2 and stdout == "" and "pip install pyarrow" in err and ".csv" in err
    assert calls == [] and not out.exists()
    assert not os.path.exists(str(out) + ".journal.csv")


def test_a_parquet_file_of_another_sweep_is_refused(tmp_path):
    out = tmp_path / "r.parquet"
    pd.DataFrame({"a": [1.0], "case_id": ["x"]}).to_parquet(out)
    with pytest.raises(ParameterError, match=r"holds other columns .*give another --out"):
        sweep_fn("penetration", CASES, out=out, **FAST)
    out.write_text("k3,I\n1,2\n")
    with pytest.raises(ParameterError, match=r"is not a readable Parquet file"):
        sweep_fn("penetration", CASES, out=out, **FAST)


@pytest.mark.slow
def test_a_killed_parquet_sweep_then_the_same_command_again(tmp_path):
    import signal
    import subprocess
    import time
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = tmp_path / "r.parquet"
    journal = tmp_path / "r.parquet.journal.csv"
    # 30 cases: after the second row the other 28 take seconds, so the kill lands
    # mid-sweep even when this process is descheduled for a while on a loaded machine
    k3 = [1e6 + 1e5 * i for i in range(30)]
    cmd = [sys.executable, "-m", "vibrolib", "sweep", "penetration", "--grid",
           "k3=" + ",".join(f"{v:g}" for v in k3), "--set", "f=20", "--t-end", "0.1",
           "--workers", "1", "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    deadline = time.monotonic() + 600                   # a safety net only
    while proc.poll() is None and time.monotonic() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:   # header + 2 rows
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)                    # no chance to write the Parquet file
    proc.communicate(timeout=600)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()
    first = pd.read_csv(journal, float_precision="round_trip")
    first = first[first["status"].notna()]              # not a half-written last line
    assert 2 <= len(first) < len(k3)
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert again.returncode == 0, again.stderr
    assert not journal.exists()
    rows = pd.read_parquet(out)
    assert sorted(rows["k3"]) == pytest.approx(k3, rel=1e-12) and len(rows) == len(k3)
    assert rows["case_id"].is_unique
    # the journal's rows were kept, not computed again: the same wall times to the bit
    kept = rows.set_index("case_id").loc[first["case_id"], "runtime_s"]
    assert list(kept) == list(first["runtime_s"])
