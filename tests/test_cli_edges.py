"""The command line at its edges: bad output paths, closed pipes, signals, absurd values.

Each edge ends with one clean message (exit 2 for a usage error, naming the
option or parameter and what is valid) or a correct run.  The in-process
tests call ``vibrolib.cli.main``; the closed pipe and the signals need a real
child process.  Signals are sent after the child has shown something (its
progress bar on a pseudo-terminal, or a line printed from inside its import
phase), never after a guessed delay; the subprocess timeouts are only a
safety net.
"""

import csv
import json
import os
import pty
import select
import signal
import subprocess
import sys
import threading

import pytest

import vibrolib.cli as cli
from vibrolib.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")}


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def no_run(monkeypatch):
    """Fail if a simulation starts: the checks must come before the run."""
    import vibrolib

    def forbidden(*a, **k):
        raise AssertionError("a simulation was started")
    monkeypatch.setattr(vibrolib, "simulate", forbidden)


# ----------------------------------------------------------------------------- output paths
def test_out_to_a_directory_is_refused_before_the_run(capsys, tmp_path, no_run):
    code, out, err = run_cli(capsys, "simulate", "penetration", "--out", str(tmp_path))
    assert code == 2 and out == ""
    assert f"--out '{tmp_path}' is a directory; give a file name, e.g. " \
           f"'{tmp_path / 'run.csv'}'" in err
    assert "Traceback" not in err


def test_out_into_a_missing_folder_is_refused_before_the_run(capsys, tmp_path, no_run):
    target = tmp_path / "missing" / "run.csv"
    code, out, err = run_cli(capsys, "simulate", "penetration", "--out", str(target))
    assert code == 2 and out == ""
    assert f"the folder '{tmp_path / 'missing'}' does not exist" in err
    assert not (tmp_path / "missing").exists()


def test_figures_out_to_an_existing_file(capsys, tmp_path):
    path = tmp_path / "fig.png"
    path.write_text("not a directory")
    code, out, err = run_cli(capsys, "figures", "--quick", "--only", "8", "--out", str(path))
    assert code == 2 and out == ""
    assert f"--out '{path}' is a file, not a directory" in err
    assert path.read_text() == "not a directory"


# ----------------------------------------------------------------------------- values
@pytest.mark.parametrize("argv, message", [
    (["self-excited", "--set", "f=1e300"],
     r"invalid value for parameter f: 1e300 is out of range; valid: 0\.1 \.\. 1000 \[Hz\]"),
    (["penetration", "--set", "k3=1e300"],
     r"parameter k3 = 1e\+300 is out of range; valid: > 0 and <= 1e\+12 \[N/m\]"),
    (["penetration", "--set", "m1=1e-300"],
     r"parameter m1 = 1e-300 is out of range; valid: >= 1e-06 and <= 1e\+06 \[kg\]"),
    (["self-excited", "--set", "k_c=1e300"],
     r"parameter k_c = 1e\+300 is out of range; valid: > 0 and <= 1e\+12 \[N/m\]"),
])
def test_absurd_values_are_named_with_their_range(capsys, no_run, argv, message):
    import re
    code, out, err = run_cli(capsys, "simulate", *argv)
    assert code == 2 and out == ""
    assert re.search(message, err), err
    assert "Traceback" not in err and "Overflow" not in err


def test_a_huge_sweep_grid_is_refused_before_allocating(capsys, no_run):
    code, out, err = run_cli(capsys, "simulate", "penetration", "--set", "excitation=sweep",
                             "--t-end", "1e5")
    assert code == 2 and out == ""
    # 20 Hz + 1 Hz/s over 1e5 s: 20 * 1e5 + 1e10 / 2 = 5.0002e9 cycles, 16 samples each
    assert "t_end = 100000 s would store 8e+10 output samples" in err
    assert "valid t_end <= 687.4 s" in err


def test_the_sweep_limit_is_the_largest_valid_horizon():
    from vibrolib.scenes.penetration import MAX_SAMPLES, SweepPenetration
    import vibrolib as vl
    system = SweepPenetration("penetration")
    value = system.value
    f0, rate, room = 20.0, 1.0, MAX_SAMPLES / 16
    longest = (-f0 + (f0 ** 2 + 2 * rate * room) ** 0.5) / rate     # f0 t + rate t^2/2 = room
    times = system.output_times(value, longest * (1 - 1e-9))
    assert MAX_SAMPLES - 16 <= times.size <= MAX_SAMPLES + 1
    with pytest.raises(vl.ParameterError, match=r"valid t_end <= 687\.4 s"):
        system.output_times(value, longest * 1.001)


def test_vibrolib_debug_0_is_off_and_1_is_on(capsys, monkeypatch):
    for off in ("0", "", "no", "false"):
        monkeypatch.setenv("VIBROLIB_DEBUG", off)
        code, _, err = run_cli(capsys, "simulate", "penetration", "--set", "foo=1")
        assert code == 2 and "unknown parameter 'foo'" in err and "Traceback" not in err
    for on in ("1", "true", "YES"):
        monkeypatch.setenv("VIBROLIB_DEBUG", on)
        with pytest.raises(cli.UsageError, match="unknown parameter 'foo'"):
            main(["simulate", "penetration", "--set", "foo=1"])


def test_partial_json_says_how_far_the_run_got(capfd, tmp_path):
    path = tmp_path / "partial.csv"
    code = main(["simulate", "penetration", "--max-steps", "200", "--json", "--quiet",
                 "--out", str(path)])
    out, _ = capfd.readouterr()
    report = json.loads(out)
    assert code == 1 and "step budget of 200 steps used up" in report["error"]
    with open(path) as fh:
        last = list(csv.reader(fh))[-1]
    assert report["t_reached"] == float(last[0]) and 0 < report["t_reached"] < report["t_end"]


def test_a_complete_run_reached_its_end(capfd):
    code = main(["simulate", "penetration", "--set", "excitation=sine", "--t-end", "0.05",
                 "--json", "--quiet"])
    report = json.loads(capfd.readouterr()[0])
    assert code == 0 and "error" not in report and report["t_reached"] == 0.05


# ----------------------------------------------------------------------------- pipes
ARGS = ["simulate", "penetration", "--set", "excitation=sine", "--t-end", "0.05", "--json"]


def test_a_closed_pipe_gives_no_traceback():
    proc = subprocess.Popen([sys.executable, "-m", "vibrolib", *ARGS], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=ENV)
    proc.stdout.close()                   # the reader is gone before anything is written
    err = proc.stderr.read().decode()
    proc.wait(timeout=300)
    assert proc.returncode == cli.EXIT_PIPE, err
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception ignored" not in err


def test_json_into_head():
    cmd = " ".join([f"'{sys.executable}'", "-m", "vibrolib", *ARGS]) + " | head -c 5"
    proc = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=ENV,
                          timeout=300)
    assert proc.stdout == '{"sce'
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr


# ----------------------------------------------------------------------------- signals
def test_ctrl_c_while_importing_is_clean(capsys, monkeypatch):
    """A Ctrl-C during the import phase is recorded and ends the command after it."""
    loaded = []

    def slow_import():
        os.kill(os.getpid(), signal.SIGINT)    # the user presses Ctrl-C now
        loaded.append(True)                    # and the import goes on undisturbed
    monkeypatch.setattr(cli, "_import_numerics", slow_import)
    code, out, err = run_cli(capsys, "simulate", "penetration", "--t-end", "0.01")
    assert loaded and code == 130 and out == ""
    assert err == "vibrolib: interrupted\n"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # restored


CHILD_IMPORT = """
import sys, vibrolib.cli as cli
real = cli._import_numerics
def announced():
    print("importing", flush=True)       # the handlers are in place from here on
    real()
cli._import_numerics = announced
sys.exit(cli.main(sys.argv[1:]))
"""


def test_ctrl_c_while_importing_in_a_child():
    proc = subprocess.Popen([sys.executable, "-c", CHILD_IMPORT, "simulate", "penetration",
                             "--set", "excitation=sweep", "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)
    assert proc.stdout.readline() == "importing\n"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "vibrolib: interrupted" in err
    assert out == "" or json.loads(out)["error"].startswith("interrupted")


def _run_until_the_bar_shows(tmp_path, signals):
    """``simulate --json --out`` of a long sweep, stderr on a pseudo-terminal (so that the
    progress bar shows); ``signals`` are sent once the bar has appeared."""
    master, slave = pty.openpty()
    csv_path = tmp_path / "f.csv"
    proc = subprocess.Popen([sys.executable, "-m", "vibrolib", "simulate", "penetration",
                             "--set", "excitation=sweep", "--json", "--out", str(csv_path)],
                            stdout=subprocess.PIPE, stderr=slave, text=True, env=ENV)
    os.close(slave)
    seen, shown = [], threading.Event()

    def read_tty():
        while True:
            ready, _, _ = select.select([master], [], [], 1.0)
            if not ready:
                if proc.poll() is not None:
                    break
                continue
            try:
                chunk = os.read(master, 4096).decode(errors="replace")
            except OSError:               # the child closed its end
                break
            if not chunk:
                break
            seen.append(chunk)
            if "t = " in chunk:          # the bar's "t = ... / ... s"
                shown.set()
    reader = threading.Thread(target=read_tty, daemon=True)
    reader.start()
    assert shown.wait(timeout=300), "".join(seen)
    for sig in signals:
        proc.send_signal(sig)
    out, _ = proc.communicate(timeout=300)
    reader.join(timeout=30)
    os.close(master)
    return proc.returncode, out, "".join(seen), csv_path


@pytest.mark.slow
@pytest.mark.parametrize("signals, status", [
    ([signal.SIGTERM], 143),
    ([signal.SIGINT, signal.SIGINT], 130),
])
def test_a_signal_during_the_run_keeps_the_partial_output(tmp_path, signals, status):
    code, out, tty, csv_path = _run_until_the_bar_shows(tmp_path, signals)
    assert code == status, tty
    report = json.loads(out)
    assert report["error"] == "interrupted by the user (Ctrl-C)"
    assert 0 < report["t_reached"] < report["t_end"]
    assert "Traceback" not in tty
    assert f"vibrolib: interrupted at t = {report['t_reached']:.6g} s; partial output " \
           f"written to {csv_path}" in tty
    with open(csv_path) as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["t", "bit.s"] and float(rows[-1][0]) == report["t_reached"]
