"""Parameter studies (vibrolib.sweep, ``vibrolib sweep``) and the scene protocol.

The rows of a sweep must equal separate ``vibrolib simulate`` runs exactly
(the same model, the same run-time values, floats written with repr); an
interrupted sweep keeps its finished rows and a second run computes only the
others; a scene written as one class (an oscillator checked against its
closed form) is listed, simulated and swept with no edit elsewhere; a Dask
cluster of two workers gives the serial rows.
"""

import csv
import io
import json
import math

import numpy as np
import pandas as pd
import pytest

import vibrolib as vl
import vibrolib.cli as cli
from vibrolib import sweep as sweep_fn
from vibrolib.scenes import Scene, parameter_values, registry

SW = __import__("vibrolib.sweep", fromlist=["run_case"])     # the module (vl.sweep is the function)

COMPARED = ["rop", "p_over_d", "slip_episodes", "peak_medium_force", "x3", "v3", "x4",
            "events", "steps", "residual_evals", "jacobian_evals", "t_reached"]


# ----------------------------------------------------------------------------- a new scene
class Oscillator(Scene):
    """A mass on a spring, started with a velocity: x = v0 / w sin(w t), w = sqrt(k / m)."""

    scene = "oscillator"
    summary = "a mass on a spring, started with a velocity (a test scene)"
    METRICS = ("amplitude", "period")
    m = vl.Parameter(2.0, "kg", "mass", min=1e-3, max=1e3)
    k = vl.Parameter(800.0, "N/m", "stiffness", min=1.0, max=1e9)
    v0 = vl.Parameter(0.5, "m/s", "initial velocity", min=-10.0, max=10.0)

    def build(self):
        mass, spring, wall = vl.Mass("mass", m=self.m), vl.Spring("spring", k=self.k), \
            vl.Fixed("wall")
        return [mass, spring, wall], [vl.connect(mass.flange_a, spring.flange_a),
                                      vl.connect(spring.flange_b, wall.flange)], {}

    def initial_values(self, params=None):
        value = parameter_values(self, params)
        return {"mass.s": 0.0, "mass.v": value("v0")}

    def default_t_end(self, value):
        return 4 * 2 * math.pi * math.sqrt(value("m") / value("k"))

    def highest_frequency(self, value, t_end):
        return math.sqrt(value("k") / value("m")) / (2 * math.pi)

    def output_times(self, value, t_end):
        return np.linspace(0.0, t_end, 4001)

    @classmethod
    def output_variables(cls):
        return ["mass.s", "mass.v"]

    @classmethod
    def final_variables(cls):
        return {"x": "mass.s", "v": "mass.v"}

    def mean_force(self, value, result=None, window=None):
        return 0.0

    def metrics(self, result, window, value):
        from vibrolib.scenes import metrics as m
        t, s = result.t, result["mass.s"]
        i = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
        rising = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])    # upward zeros
        return {"amplitude": m.peak(result, "mass.s", window),
                "period": float(np.mean(np.diff(rising))) if rising.size > 1 else None}


def test_a_new_scene_is_listed_simulated_and_swept(capfd):
    assert "oscillator" in registry()
    assert cli.main(["scenes"]) == 0
    out = capfd.readouterr()[0]
    assert "oscillator: a mass on a spring" in out
    assert "k      =        800 [N/m]  stiffness" in out
    code = cli.main(["simulate", "oscillator", "--set", "k=200", "--json", "--quiet"])
    report = json.loads(capfd.readouterr()[0])
    w = math.sqrt(200 / 2.0)
    assert code == 0 and report["params"] == {"m": 2.0, "k": 200.0, "v0": 0.5}
    assert report["metrics"]["amplitude"] == pytest.approx(0.5 / w, rel=1e-5)
    rows = sweep_fn(Oscillator, {"k": [200.0, 800.0, 3200.0]}, workers=1)
    assert list(rows["status"]) == ["ok"] * 3
    for _, row in rows.iterrows():
        w = math.sqrt(row["k"] / row["m"])
        assert row["amplitude"] == pytest.approx(row["v0"] / w, rel=1e-5)   # 4001 samples
        assert row["period"] == pytest.approx(2 * math.pi / w, rel=1e-6)
        assert row["x"] == pytest.approx(row["v0"] / w * math.sin(w * row["t_end"]), abs=1e-7)
    assert rows.loc[0, "amplitude"] == report["metrics"]["amplitude"]    # the same run


# ----------------------------------------------------------------------------- the acceptance
def simulate_json(capfd, *argv):
    code = cli.main(["simulate", *argv, "--json", "--quiet"])
    assert code == 0
    return json.loads(capfd.readouterr()[0])


@pytest.mark.slow
def test_sweep_rows_equal_separate_simulate_runs(capfd, tmp_path):
    out = tmp_path / "r.csv"
    grid = ["--grid", "k3=1e6,2e6,5e6", "--grid", "I=200,400,600"]
    code = cli.main(["sweep", "penetration", *grid, "--set", "f=15", "--t-end", "0.2",
                     "--workers", "2", "--out", str(out), "--quiet"])
    assert code == 0
    capfd.readouterr()
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 9
    expected = [(k3, I) for k3 in (1e6, 2e6, 5e6) for I in (200.0, 400.0, 600.0)]
    # the file holds the rows in the order they finished (two workers)
    by_case = {(float(r["k3"]), float(r["I"])): r for r in rows}
    assert sorted(by_case) == expected
    slipped = 0
    for k3, I in expected:
        row = by_case[(k3, I)]
        rep = simulate_json(capfd, "penetration", "--set", f"k3={k3:g}", "--set", f"I={I:g}",
                            "--set", "f=15", "--t-end", "0.2")
        for name, value in rep["params"].items():
            assert row[name] == (value if isinstance(value, str) else repr(value)), name
        flat = {**rep["metrics"], **rep["final"], **rep["stats"], "events": rep["events"],
                "t_reached": rep["t_reached"]}
        for name in COMPARED:
            assert float(row[name]) == flat[name], (k3, I, name)
        assert row["status"] == "ok" and row["error"] == ""
        slipped += flat["slip_episodes"] > 0
    assert 0 < slipped < 9          # the grid spans the onset of penetration


# ----------------------------------------------------------------------------- resuming
CASES = {"k3": [1e6, 5e6], "I": [300.0, 600.0]}
FAST = dict(fixed={"f": 20}, t_end=0.12, workers=1)


def test_an_interrupted_sweep_resumed_computes_only_the_missing_rows(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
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
    with open(out) as fh:
        assert len(fh.read().splitlines()) == 1 + 2
    with open(out, "a") as fh:
        fh.write("impulse,10.0,5000000.0,1000")      # a process killed while writing
    calls.clear()
    stop = False
    rows = sweep_fn("penetration", CASES, out=out, **FAST)
    assert calls == [(5e6, 300.0), (5e6, 600.0)]      # only the missing cases
    assert len(rows) == 4 and list(rows["status"]) == ["ok"] * 4
    calls.clear()
    again = sweep_fn("penetration", CASES, out=out, **FAST)
    assert calls == []                                # nothing left to compute
    pd.testing.assert_frame_equal(again, rows)
    # the resumed rows equal an uninterrupted sweep's (bar the wall time)
    fresh = sweep_fn("penetration", CASES, **FAST)
    cols = [c for c in rows.columns if c != "runtime_s"]
    pd.testing.assert_frame_equal(fresh[cols], rows[cols], check_dtype=False)


def test_other_settings_are_other_cases(tmp_path):
    out = tmp_path / "r.csv"
    one = sweep_fn("penetration", {"I": [300.0]}, out=out, **FAST)
    two = sweep_fn("penetration", {"I": [300.0]}, out=out, **{**FAST, "t_end": 0.1})
    assert one.loc[0, "case_id"] != two.loc[0, "case_id"] and two.loc[0, "t_end"] == 0.1
    with open(out) as fh:
        assert len(fh.read().splitlines()) == 1 + 2


# ----------------------------------------------------------------------------- failures
def test_a_failing_case_keeps_its_row_and_the_sweep_goes_on():
    table = [{"excitation": "pulse", "f": 20},
             {"excitation": "pulse", "f": 600},            # tau = 2 ms > T = 1.7 ms
             {"excitation": "pulse", "f": 20, "t_end": 1.0}]
    rows = sweep_fn("penetration", table, t_end=0.06, max_steps=1500, workers=1)
    assert list(rows["status"]) == ["ok", "failed", "failed"]
    assert "tau = 0.002 s must be shorter than the period" in rows.loc[1, "error"]
    assert "step budget of 1500 steps used up" in rows.loc[2, "error"]
    assert rows.loc[2, "steps"] == 1500 and 0 < rows.loc[2, "t_reached"] < 1.0
    assert rows.loc[2, "rop"] is None or math.isnan(rows.loc[2, "rop"])   # window not reached
    assert rows.loc[2, "x4"] is not None                                 # the partial state
    assert rows.loc[0, "t_reached"] == 0.06 and rows.loc[0, "error"] is None


@pytest.mark.parametrize("argv, message", [
    (["--grid", "k9=1,2"], r"case 1 \(k9=1\): unknown parameter 'k9' for penetration"),
    (["--grid", "k3=1e6,-1"], r"case 2 \(k3=-1\): invalid value for parameter k3 = -1 is "
                              r"out of range"),
    (["--grid", "k3="], r"--grid 'k3=': expected NAME=V1,V2"),
    (["--grid", "I=1", "--set", "I=2"], r"parameter I is both fixed and varied"),
    (["--workers", "0"], r"invalid value for --workers: 0; valid: >= 1"),
    (["--table", "/nonexistent.csv"], r"table '/nonexistent.csv': no such file"),
])
def test_sweep_usage_errors(capsys, argv, message):
    import re
    code = cli.main(["sweep", "penetration", *argv])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and re.search(message, err), err


def test_a_table_file_and_stdout(capfd, tmp_path):
    table = tmp_path / "cases.csv"
    table.write_text("k3,I\n1e6,300\n5e6,\n")           # an empty cell: the default I
    code = cli.main(["sweep", "penetration", "--table", str(table), "--set", "f=20",
                     "--t-end", "0.1", "--workers", "1", "--quiet"])
    out, err = capfd.readouterr()
    rows = pd.read_csv(io.StringIO(out))
    assert code == 0 and err == ""
    assert list(rows["k3"]) == [1e6, 5e6] and list(rows["I"]) == [300.0, 600.0]


# ----------------------------------------------------------------------------- plotting
def test_plot_one_curve_per_value():
    import matplotlib
    matplotlib.use("Agg")
    rows = pd.DataFrame({"k3": [1e6, 1e6, 5e6, 5e6], "p_over_d": [0.2, 0.1, 0.1, 0.2],
                         "rop": [1.0, 0.5, 0.7, 2.0]})
    ax = vl.sweep_plot(rows, "p_over_d", "rop", by="k3")
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["k3 = 1e+06", "k3 = 5e+06"]
    assert list(lines[0].get_xdata()) == [0.1, 0.2] and list(lines[0].get_ydata()) == [0.5, 1.0]
    assert list(lines[1].get_ydata()) == [0.7, 2.0]


# ----------------------------------------------------------------------------- dask
@pytest.mark.slow
def test_a_two_worker_dask_cluster_gives_the_serial_rows():
    distributed = pytest.importorskip("distributed")
    grid = {"k3": [1e6, 5e6], "I": [300.0, 600.0]}
    serial = sweep_fn("penetration", grid, **FAST)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        rows = sweep_fn("penetration", grid, fixed=FAST["fixed"], t_end=FAST["t_end"],
                        executor=client)
        address = cluster.scheduler_address
        by_address = sweep_fn("penetration", grid, fixed=FAST["fixed"], t_end=FAST["t_end"],
                              executor=address)
    cols = [c for c in serial.columns if c != "runtime_s"]
    pd.testing.assert_frame_equal(rows[cols], serial[cols])
    pd.testing.assert_frame_equal(by_address[cols], serial[cols])


# ----------------------------------------------------------------------------- a dying worker
class Fragile(Oscillator):
    """The oscillator, whose worker process dies the first time it runs k = 500 N/m."""

    scene = "fragile"
    summary = "an oscillator that kills its worker once (a test scene)"

    def initial_values(self, params=None):
        import os
        flag = os.environ.get("VIBROLIB_TEST_FRAGILE")
        if flag and (params or {}).get("k") == 500.0 and not os.path.exists(flag):
            open(flag, "w").close()
            os._exit(3)                     # the worker process dies mid-case
        return super().initial_values(params)


@pytest.mark.slow
def test_a_case_whose_worker_died_is_run_again(tmp_path, monkeypatch):
    flag = tmp_path / "died"
    monkeypatch.setenv("VIBROLIB_TEST_FRAGILE", str(flag))
    rows = sweep_fn(Fragile, {"k": [200.0, 500.0, 800.0]}, workers=2)
    assert flag.exists()                                  # a worker did die
    assert list(rows["status"]) == ["ok"] * 3 and list(rows["k"]) == [200.0, 500.0, 800.0]
    for _, row in rows.iterrows():
        assert row["amplitude"] == pytest.approx(row["v0"] / math.sqrt(row["k"] / row["m"]),
                                                 rel=1e-5)


# ----------------------------------------------------------------------------- figures
def test_the_rop_figures_are_sweeps_over_d():
    from vibrolib.figures import FIGURES, QUICK, ROP_F0, ROP_FREQUENCIES
    studies = FIGURES[10].sweeps(QUICK)
    scene, cases = studies["rop zeta=0.5"]
    assert scene == "penetration" and len(cases) == 3 * QUICK.rop_points
    for case in cases:
        P = ROP_F0 * case["tau"] * case["f"]
        assert case["excitation"] == "pulse" and case["zeta"] == 0.5
        assert 0.02 * (1 - 1e-12) <= P / case["D"] <= 1.0 + 1e-12
        assert case["t_end"] == pytest.approx(QUICK.rop_blows / case["f"])
    _, peaks = studies["rop zeta=0.5 peak"]
    assert [p["f"] for p in peaks] == list(ROP_FREQUENCIES)
    assert all(p["window_start"] == 0 and p["window_end"] == p["t_end"] for p in peaks)
    scene, cases = FIGURES[13].sweeps(QUICK)["se13"]
    assert scene == "self-excited" and all(c["f"] == 15.0 for c in cases)


def test_figure_13_runs_each_distinct_case_once():
    """At k3 = 3 MN/m the 'same dashpot' family is the 'same zeta' family (zeta = 0.5,
    the default) and lam = 1 is the default case at D = 40 N: 55 runs for 63 points;
    every point reads a run whose parameters, defaults filled in, equal its own."""
    import math
    from vibrolib.figures import FULL, QUICK, _se13_cases, _se13_runs
    from vibrolib.scenes import CoupledSelfExcited
    declared = CoupledSelfExcited.declared_parameters()

    def full(case):
        return {**{n: declared[n].default for n in ("k3", "D", "zeta", "lam")}, **case}

    for settings, distinct in ((FULL, 55), (QUICK, 17)):
        cases, row_of = _se13_runs(settings)
        tagged = _se13_cases(settings)
        assert len(cases) == distinct and len(row_of) == len(tagged)
        for tag, case in tagged:
            got, want = full(cases[row_of[tag]]), full(case)
            assert got.keys() == want.keys()
            assert all(math.isclose(got[k], want[k], rel_tol=1e-12) if isinstance(want[k], float)
                       else got[k] == want[k] for k in want)


@pytest.mark.slow
def test_figure_10_through_the_sweep(tmp_path):
    from vibrolib.figures import FIGURES, QUICK, render_all
    from vibrolib.sweep import sweep
    written = render_all(str(tmp_path), quick=True, only="10", jobs=2, quiet=True)
    assert written == [str(tmp_path / "fig10.png")] and (tmp_path / "fig10.png").stat().st_size \
        > 10000
    scene, cases = FIGURES[10].sweeps(QUICK)["rop zeta=0.5"]
    rows = sweep(scene, cases[:QUICK.rop_points], rtol=1e-8, atol=1e-10, workers=1)
    rop = list(rows["rop"])
    assert rop == sorted(rop) and rop[-1] > 0.05     # A2: ROP rises with P/D (10 blows/s)


# ----------------------------------------------------------------------------- Ctrl-C, for real
@pytest.mark.slow
def test_ctrl_c_on_the_command_line_then_the_same_command_again(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = tmp_path / "r.csv"
    cmd = [sys.executable, "-m", "vibrolib", "sweep", "penetration", "--grid",
           "k3=1e6,2e6,3e6,4e6,5e6,6e6", "--set", "f=20", "--t-end", "0.1", "--workers", "1",
           "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    deadline = time.monotonic() + 600                   # a safety net only
    while proc.poll() is None and time.monotonic() < deadline:
        if out.exists() and len(out.read_text().splitlines()) >= 3:   # header + 2 rows
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    first = out.read_text().splitlines()
    done = len(first) - 1
    assert proc.returncode == 130, err
    assert 2 <= done < 6 and "Traceback" not in err
    assert f"sweep interrupted: {done} of 6 cases finished, written to {out}; run the same " \
           "command again to compute the rest" in err
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert again.returncode == 0, again.stderr
    lines = out.read_text().splitlines()
    assert lines[:len(first)] == first and len(lines) == 1 + 6      # only the missing rows
    rows = list(csv.DictReader(io.StringIO("\n".join(lines))))
    assert sorted(float(r["k3"]) for r in rows) == [1e6, 2e6, 3e6, 4e6, 5e6, 6e6]
    assert len({r["case_id"] for r in rows}) == 6
