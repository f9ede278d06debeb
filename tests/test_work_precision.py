"""Work-precision study (vibrolib/work_precision.py): rows, CSV, plot, errors."""

from __future__ import annotations

import argparse
import csv
import math

import pytest

import vibrolib as vl
from vibrolib import work_precision as wp

SCENE = {"excitation": "impulse", "f": 15.0, "D": 1.4e5}


@pytest.mark.slow
def test_rows_csv_and_plot(tmp_path):
    """IDA's error falls with rtol; the exact solver agrees with IDA at rtol 1e-10
    (the "tight" reference) to IDA's own accuracy, 1e-8 relative."""
    rows = wp.run_work_precision("penetration", SCENE, rtols=[1e-5, 1e-8],
                                 solvers=["ida", "exact"], reference="tight",
                                 out_dir=str(tmp_path), t_end=0.08, repeat=1, points=201,
                                 verbose=False)
    assert [(r["solver"], r["rtol"]) for r in rows] == [
        ("ida", 1e-5), ("ida", 1e-8), ("exact", 1e-5), ("exact", 1e-8)]
    ida5, ida9, ex5, ex9 = rows
    assert ida9["err_x3"] < ida5["err_x3"] / 30
    assert ida9["err_events_s"] < 1e-8
    for r in (ex5, ex9):
        assert r["err_x3"] < 1e-8 and r["err_x4"] < 1e-8 and r["err_events_s"] < 1e-9
        assert r["events"] == ida9["events"] >= 4
    with open(tmp_path / "work_precision.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 4 and set(table[0]) == set(wp.COLUMNS)
    assert math.isclose(float(table[1]["err_x3"]), ida9["err_x3"])
    assert (tmp_path / "work_precision.png").stat().st_size > 1000


def test_bad_arguments():
    with pytest.raises(vl.ParameterError, match="unknown solver.*valid solvers: .*exact"):
        wp.run_work_precision("penetration", SCENE, rtols=[1e-6], solvers=["rk4"])
    with pytest.raises(vl.ParameterError, match="rtols"):
        wp.run_work_precision("penetration", SCENE, rtols=[1.0], solvers=["ida"])
    with pytest.raises(vl.ParameterError, match="unknown scene"):
        wp.run_work_precision("drill", {}, rtols=[1e-6], solvers=["ida"])


def test_subcommand(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    wp.add_parser(parser.add_subparsers())
    args = parser.parse_args(["work-precision", "penetration", "--set", "excitation=impulse",
                              "--set", "f=15", "--rtols", "1e-6", "--solvers", "exact",
                              "--t-end", "0.1", "--repeat", "1", "--out", str(tmp_path)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:3] == ["solver", "rtol", "cpu"]
    assert "exact" in out and "work_precision.csv" in out
