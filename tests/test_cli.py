"""The ``vibrolib`` command line: scenes, simulate (JSON, CSV, exit status), figures.

Most tests call ``vibrolib.cli.main(argv)`` in-process (fast); two run the
installed console script and ``python -m vibrolib`` as subprocesses.  The
JSON numbers are compared with the independent reference of
references/scene_a.py (rtol 1e-8 runs: positions within 1e-6 relative).
"""

import csv
import json
import os
import shutil
import subprocess
import sys

import pytest

from vibrolib.cli import ProgressBar, main

from references.scene_a import SceneA, impulse_train

KEYS = {"scene", "params", "t_end", "final", "metrics", "events", "stats"}


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capfd, *argv):
    """Like run_cli, but capturing the file descriptors (C libraries write there too)."""
    code = main(list(argv) + ["--json", "--quiet"])
    out, err = capfd.readouterr()
    return code, json.loads(out), err


# ----------------------------------------------------------------------------- scenes
def test_scenes_lists_every_parameter_with_default_and_unit(capsys):
    code, out, _ = run_cli(capsys, "scenes")
    assert code == 0
    assert "penetration:" in out and "self-excited:" in out
    for choice in ("excitation=impulse", "excitation=pulse", "excitation=sweep", "excitation=sine",
                   "variant=rigid", "variant=coupled"):
        assert choice in out
    for line in ("m1     =         10 [kg]", "k3     =      5e+06 [N/m]",
                 "tau    =      0.002 [s]", "rate   =          1 [Hz/s]",
                 "k1     =    4457.95 [N/m]", "g      =  0.0002125 [m]", "D      =         40 [N]"):
        assert line in out, line


# ----------------------------------------------------------------------------- simulate
def test_simulate_penetration_json_against_the_reference(capfd):
    code, report, _ = run_json(capfd, "simulate", "penetration", "--set", "excitation=impulse",
                               "--set", "I=600", "--set", "f=15")
    assert code == 0
    assert KEYS <= set(report) and report["scene"] == "penetration"
    assert report["params"] == {"excitation": "impulse", "m1": 10.0, "k3": 5e6, "D": 1e5,
                                "zeta": 0.5, "W": 0.0, "I": 600.0, "f": 15.0}
    assert report["t_end"] == pytest.approx(10 / 15)
    assert set(report["final"]) == {"x3", "v3", "x4"}
    assert {"rop", "p_over_d", "slip_episodes"} <= set(report["metrics"])
    assert set(report["stats"]) == {"steps", "residual_evals", "jacobian_evals", "runtime_s"}
    assert report["solver"] == {"name": "ida", "rtol": 1e-8, "atol": 1e-10}
    t_end = 10 / 15
    ref = SceneA(10.0, 5e6, 1e5, 0.5).run(t_end, impulses=impulse_train(600.0, 15.0, t_end),
                                          t_eval=[t_end / 2])
    x3, v3, x4 = ref.final
    assert report["final"]["x3"] == pytest.approx(x3, rel=1e-6)
    assert report["final"]["x4"] == pytest.approx(x4, rel=1e-6)
    assert abs(report["final"]["v3"] - v3) < 1e-6       # at rest: the blow at t_end not applied
    assert report["metrics"]["rop"] == pytest.approx((x4 - ref.samples[3][0]) / (t_end / 2),
                                                     rel=1e-6)
    assert report["metrics"]["p_over_d"] == pytest.approx(600 * 15 / 1e5)
    assert report["metrics"]["slip_episodes"] == 5       # blows at 5..9 T in the second half
    # blows, yields, arrests, separations, touches; the reference enters the contact at
    # the first blow inside its mode selection, vibrolib logs that touch
    assert report["events"] == len(ref.events) + 1



def test_simulate_self_excited_json(capfd):
    code, report, _ = run_json(capfd, "simulate", "self-excited", "--set", "variant=rigid",
                               "--set", "f=15", "--t-end", "1.5", "--window", "0.5:1.5")
    assert code == 0
    p = report["params"]
    assert p["variant"] == "rigid" and p["f"] == 15.0
    assert p["k1"] == pytest.approx(4457.95 * 2.25) and p["g"] == pytest.approx(0.2125e-3 / 2.25)
    assert set(report["final"]) == {"striker.s", "striker.v", "bit_x.s", "bit_x.v"}
    m = report["metrics"]
    assert m["window"] == [0.5, 1.5]
    assert m["impact_frequency"] == pytest.approx(15.0, rel=0.02)
    assert m["impacts"] == 15 and m["rop"] is None and m["min_medium_force"] is None
    assert 80 < m["peak_contact_force"] < 130 and m["mean_contact_force"] > 0
    code, coupled, _ = run_json(capfd, "simulate", "self-excited", "--t-end", "1")
    assert set(coupled["final"]) == {"x3", "v3", "x4", "striker.s", "striker.v", "bit_x.s",
                                     "bit_x.v"}
    assert coupled["params"]["variant"] == "coupled" and coupled["metrics"]["rop"] > 0
    assert coupled["metrics"]["min_medium_force"] > 10.0


def test_csv_output(capsys, tmp_path):
    path = tmp_path / "run.csv"
    code, out, _ = run_cli(capsys, "simulate", "penetration", "--set", "excitation=pulse",
                           "--t-end", "0.2", "--out", str(path), "--quiet")
    assert code == 0 and "metrics:" in out and "rtol = 1e-08" in out
    with open(path) as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "bit.s", "bit.v", "medium.plug.s", "medium.spring.F"]
    assert len(rows) > 100 and float(rows[-1][0]) == pytest.approx(0.2)


@pytest.mark.parametrize("argv, message", [
    (["--set", "foo=1"], r"unknown parameter 'foo' for penetration \(excitation=impulse\); "
                         r"valid parameters: excitation, m1, k3, D, zeta, W, I, f"),
    (["--set", "k3=-1"], r"parameter k3 = -1 is out of range; valid: > 0 and <= 1e\+12 \[N/m\]"),
    (["--set", "k3=abc"], r"invalid value for parameter k3: 'abc' is not a finite number"),
    (["--set", "excitation=hammer"], r"invalid value for parameter excitation: 'hammer'; "
                                     r"valid values: impulse, pulse, sweep, sine"),
    (["--set", "excitation=pulse", "--set", "tau=0.2"], r"parameter tau = 0.2 s must be "
                                                          r"shorter than the period"),
    (["--set", "k3"], r"expected NAME=VALUE"),
    (["--window", "2:1"], r"--window 2:1: need 0 <= T1 < T2 <= t_end"),
    (["--t-end", "-1"], r"invalid value for --t-end"),
    (["--solver", "euler"], r"unknown solver 'euler'; valid solvers: ida, exact"),
])
def test_usage_errors_exit_2_with_a_message(capsys, argv, message):
    import re
    code, out, err = run_cli(capsys, "simulate", "penetration", *argv)
    assert code == 2
    assert re.search(message, err), err
    assert "Traceback" not in err and out == ""


def test_unknown_scene_and_self_excited_names(capsys):
    code, _, err = run_cli(capsys, "simulate", "drill")
    assert code == 2 and "valid scenes: penetration, self-excited" in err
    code, _, err = run_cli(capsys, "simulate", "self-excited", "--set", "variant=rigid",
                           "--set", "k3=1e6")
    assert code == 2 and "unknown parameter 'k3'" in err and "valid parameters: variant, f, m1" \
        in err


def test_a_failed_run_writes_its_partial_output_and_exits_1(capfd, tmp_path):
    path = tmp_path / "partial.csv"
    code, report, err = run_json(capfd, "simulate", "self-excited", "--max-steps", "300",
                                 "--out", str(path))
    assert code == 1
    assert "step budget of 300 steps used up" in report["error"]
    assert "the simulation failed" in err and "partial output written" in err
    assert report["stats"]["steps"] == 300
    assert report["metrics"]["rop"] is None                 # the window was not reached
    with open(path) as fh:
        rows = list(csv.reader(fh))
    assert len(rows) > 100 and float(rows[-1][0]) < 0.2


def test_debug_shows_the_traceback():
    with pytest.raises(Exception, match="unknown parameter 'foo'"):
        main(["--debug", "simulate", "penetration", "--set", "foo=1"])


# ----------------------------------------------------------------------------- progress
class FakeStream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_progress_bar_only_on_a_terminal():
    quiet = FakeStream(tty=False)
    bar = ProgressBar("x", stream=quiet, delay=0.0, mininterval=0.0)
    bar.simulation(0.5, 1.0)
    bar.close()
    assert quiet.text == ""
    tty = FakeStream(tty=True)
    bar = ProgressBar("run", stream=tty, delay=0.0, mininterval=0.0)
    bar.simulation(0.5, 1.0)
    assert "run" in tty.text and " 50.0%" in tty.text and "t = 0.5 / 1 s" in tty.text
    bar.close()
    hidden = FakeStream(tty=True)
    ProgressBar("run", enabled=False, stream=hidden, delay=0.0).update(0.5)   # --quiet
    assert hidden.text == ""
    cases = FakeStream(tty=True)
    bar = ProgressBar("sweep", stream=cases, delay=0.0, mininterval=0.0, total=4, unit="case")
    bar.advance(1, "1 done, 0 failed, 2 running")
    assert "1/4" in cases.text and "1 done, 0 failed, 2 running" in cases.text
    bar.close()


# ----------------------------------------------------------------------------- figures
def test_figures_only_some(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "figures", "--quick", "--only", "8,9", "--out", str(tmp_path),
                           "--jobs", "1")
    assert code == 0
    assert sorted(os.listdir(tmp_path)) == ["fig08.png", "fig09.png"]
    assert os.path.getsize(tmp_path / "fig08.png") > 10000
    code, _, err = run_cli(capsys, "figures", "--only", "2", "--out", str(tmp_path))
    assert code == 2 and "no figure 2; valid: 3, 4, 5" in err


# ----------------------------------------------------------------------------- entry points
def test_console_script_and_python_m(tmp_path):
    script = shutil.which("vibrolib") or os.path.join(os.path.dirname(sys.executable), "vibrolib")
    for cmd in ([script], [sys.executable, "-m", "vibrolib"]):
        proc = subprocess.run(cmd + ["simulate", "penetration", "--set", "excitation=sine",
                                     "--t-end", "0.1", "--json"],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        report = json.loads(proc.stdout)                 # exactly one JSON object
        assert report["params"]["excitation"] == "sine" and report["t_end"] == 0.1
        proc = subprocess.run(cmd + ["simulate", "penetration", "--set", "zeta=-2"],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2 and "zeta = -2 is out of range" in proc.stderr
        assert "Traceback" not in proc.stderr
