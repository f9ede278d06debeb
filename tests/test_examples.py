"""Every script in examples/ runs to completion headless; the custom component of
examples/custom_component.py is small and physically right.

The examples are found by glob, so examples added later are run too.  The
CubicSpring (f = k s + k3 s^3) on a mass is a Duffing oscillator whose exact
solution is a Jacobi elliptic function: x = A cn(omega t - K | kappa) after a
blow v0 at rest, x = A cn(omega t | kappa) when released from x = A, with
omega^2 = (k + k3 A^2)/m and kappa = k3 A^2 / (2 (k + k3 A^2)).  Tolerances:
RTOL = 1e-12, whole trajectories within 1e-9 of A (see test_oscillators.py).
"""

import importlib.util
import inspect
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipj, ellipk

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
TIMEOUT = 120  # s per example

RTOL = 1e-12
TOL = 1e-9
M, K, K3 = 1.0, 1000.0, 1e7


def load_example(name):
    """Import examples/<name>.py as a module (its __main__ block does not run)."""
    spec = importlib.util.spec_from_file_location(f"example_{name}", ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # lets inspect find the source of its classes
    spec.loader.exec_module(module)
    return module


def run_example(path, *args, cwd=ROOT):
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}   # headless
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return subprocess.run([sys.executable, str(path), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)


# ----------------------------------------------------------------------------- exact
def duffing_constants(amp):
    omega = np.sqrt((K + K3 * amp ** 2) / M)
    kappa = K3 * amp ** 2 / (2 * (K + K3 * amp ** 2))
    return omega, kappa


def amplitude_after_blow(v0):
    """A from the energy: m v0^2 / 2 = k A^2 / 2 + k3 A^4 / 4."""
    return np.sqrt((-K / 2 + np.sqrt(K ** 2 / 4 + K3 * M * v0 ** 2 / 2)) / (K3 / 2))


def exact_after_blow(t, v0):
    """x = A cn(omega t - K(kappa) | kappa): zero at t = 0, rising at v0."""
    amp = amplitude_after_blow(v0)
    omega, kappa = duffing_constants(amp)
    return amp * ellipj(omega * t - ellipk(kappa), kappa)[1], amp


def exact_released(t, amp):
    """x = A cn(omega t | kappa): released from rest at A."""
    omega, kappa = duffing_constants(amp)
    return amp * ellipj(omega * t, kappa)[1]


# ----------------------------------------------------------------------------- tests
def test_examples_exist():
    """The extension example is there (and the glob finds it)."""
    assert ROOT / "examples" / "custom_component.py" in EXAMPLES


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path):
    """Each example exits with status 0 without a display and within the timeout."""
    proc = run_example(path)
    assert proc.returncode == 0, f"{path.name} failed:\n{proc.stdout}\n{proc.stderr}"


def test_custom_component_saves_plot_only_when_asked(tmp_path):
    """Without --out the example writes nothing; with --out it writes a PNG there."""
    script = ROOT / "examples" / "custom_component.py"
    proc = run_example(script, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert list(tmp_path.iterdir()) == []
    out = tmp_path / "duffing.png"
    proc = run_example(script, "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "period" in proc.stdout and "energy drift" in proc.stdout


def test_custom_component_is_at_most_20_lines():
    """The class and the simulation core of the example fit in 20 non-blank lines."""
    ex = load_example("custom_component")
    source = inspect.getsource(ex.CubicSpring) + inspect.getsource(ex.duffing)
    lines = [ln for ln in source.splitlines() if ln.strip()]
    assert len(lines) <= 20, f"{len(lines)} lines"


def test_cubic_spring_after_blow_matches_jacobi_cn():
    """Struck at rest to v0: the whole trajectory is A cn(omega t - K | kappa), with
    A from the energy; the period 4 K / omega is 25 % shorter than the linear one."""
    ex = load_example("custom_component")
    v0 = 0.4
    res = ex.duffing(M, K, K3, {"bit.v": v0}, t_end=0.45, rtol=RTOL)
    x, amp = exact_after_blow(res.t, v0)
    assert np.abs(x).max() == pytest.approx(amp, rel=1e-6)     # the run covers the peaks
    np.testing.assert_allclose(res["bit.s"], x, rtol=0, atol=TOL * amp)
    np.testing.assert_allclose(res["spring.f"], K * x + K3 * x ** 3, rtol=0,
                               atol=TOL * (K * amp + K3 * amp ** 3))


def test_cubic_spring_reduces_to_linear_spring():
    """k3 = 0: the CubicSpring is a linear spring, x = v0/w sin(w t)."""
    ex = load_example("custom_component")
    v0, w = 0.4, np.sqrt(K / M)
    res = ex.duffing(M, K, 0.0, {"bit.v": v0}, t_end=3 * 2 * np.pi / w, rtol=RTOL)
    np.testing.assert_allclose(res["bit.s"], v0 / w * np.sin(w * res.t), rtol=0,
                               atol=TOL * v0 / w)


def test_cubic_spring_released_from_displacement():
    """Released at rest from A = 10 mm (init={"bit.s": A}): x = A cn(omega t | kappa).
    The initial values must be found for a nonlinear spring too."""
    ex = load_example("custom_component")
    amp = 0.01
    res = ex.duffing(M, K, K3, {"bit.s": amp}, t_end=0.45, rtol=RTOL)
    np.testing.assert_allclose(res["bit.s"], exact_released(res.t, amp), rtol=0,
                               atol=TOL * amp)
