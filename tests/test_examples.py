"""Every script in examples/ runs to completion headless and prints what its
docstring's "What to expect" promises: the printed numbers are compared with
closed forms or with the independent references of tests/references/ (no
vibrolib inside), computed here.  The custom component of
examples/custom_component.py is small and physically right.

The examples are found by glob, so examples added later are run too.  Running
them (subprocesses, 5-60 s each) is marked slow; the checks of the custom
component import its functions and are not.  The
CubicSpring (f = k s + k3 s^3) on a mass is a Duffing oscillator whose exact
solution is a Jacobi elliptic function: x = A cn(omega t - K | kappa) after a
blow v0 at rest, x = A cn(omega t | kappa) when released from x = A, with
omega^2 = (k + k3 A^2)/m and kappa = k3 A^2 / (2 (k + k3 A^2)).  Tolerances:
RTOL = 1e-12, whole trajectories within 1e-9 of A (see test_oscillators.py).
"""

import functools
import importlib.util
import inspect
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipj, ellipk

from networks import c3
from references.scene_a import SceneA, SceneAExact, single_impulse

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


@functools.lru_cache(maxsize=None)
def output(name):
    """The printed output of examples/<name>.py, run once per session."""
    proc = run_example(ROOT / "examples" / f"{name}.py")
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def numbers(text, label):
    """The numbers on the first printed line that contains ``label``, after it."""
    line = next(ln for ln in text.splitlines() if label in ln)
    # a number is not part of a name (x4, k3, psi3)
    return [float(x) for x in re.findall(r"(?<![A-Za-z_\d.])[-+]?\d+\.?\d*(?:e[-+]?\d+)?",
                                          line.split(label, 1)[1])]


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path):
    """Each example exits with status 0 without a display and within the timeout, and
    its docstring says what to expect, with numbers."""
    output(path.stem)
    doc = path.read_text().split('"""')[1]
    assert "What to expect" in doc and re.search(r"\d\.\d", doc), path.name


# ----------------------------------------------------------------------------- the promises
SCENE_A = dict(m1=10.0, k3=5e6, D=1e5, zeta=0.5)


@pytest.mark.slow
def test_impulse_train_promises():
    """examples/impulse_train.py: nine blows of 600 N s every 10 ms on scene A, against
    the closed form of one blow and SceneAExact (the event-driven closed form)."""
    text = output("impulse_train")
    m1, k3, d = SCENE_A["m1"], SCENE_A["k3"], SCENE_A["D"]
    t1, t2, dx, _ = single_impulse(m1, k3, d, c3(0.5, k3, m1), 600.0)
    start, stop = numbers(text, "first blow: slip")[:2]
    assert (start, stop) == pytest.approx((t1 * 1e3, t2 * 1e3), abs=2e-6)      # printed ms
    assert numbers(text, "first step")[0] == pytest.approx(dx * 1e3, abs=2e-6)
    t_end = 0.1 - 1e-4
    blows = [(0.01 * n, 600.0) for n in range(1, 10)]
    ref = SceneAExact(m1, k3, d, c3(0.5, k3, m1)).run(t_end, impulses=blows)
    x4 = ref.evaluate(np.r_[np.arange(2, 10) * 0.01, t_end], left=np.ones(9, bool))[2]
    steps = np.diff(np.r_[0.0, x4]) * 1e3
    printed = numbers(text, "steps [mm]:")
    np.testing.assert_allclose(printed, steps, rtol=0, atol=1.5e-3)
    assert numbers(text, "slip episodes for")[0] == ref.times("yield").size == 9
    assert numbers(text, "peak contact force")[0] == pytest.approx(d / 1e3, abs=0.05)
    half = t_end / 2
    rop = (ref.final["x4"] - ref.evaluate([half])[2][0]) / half
    assert numbers(text, "ROP over the second half")[0] == pytest.approx(rop, abs=2e-3)
    soft = SceneAExact(m1, 1e6, d, c3(0.5, 1e6, m1)).run(t_end, impulses=blows)
    advance, slips = numbers(text, "plug advance")[:2]
    assert advance == pytest.approx(soft.final["x4"] * 1e3, abs=1.5e-3)
    assert slips == soft.times("yield").size


def stick_slip_period(m, k, v, fs, fk):
    """Coulomb stick-slip driven through a spring: the closed form of the docstring,
    T = 2 (Fs - Fk) / (k V) + (pi + 2 atan(beta)) / omega, checked here by the motion
    itself: sliding, y = x - V t + Fk / k obeys y'' = -omega^2 y from y = -(Fs - Fk)/k,
    y' = -V until x' = y' + V = 0 again; then it sticks until the spring is back at Fs."""
    w = math.sqrt(k / m)
    y0, dy0 = -(fs - fk) / k, -v
    dy = lambda s: dy0 * math.cos(w * s) - y0 * w * math.sin(w * s)      # noqa: E731
    s_stop = brentq(lambda s: dy(s) + v, 1e-9, 2 * math.pi / w - 1e-9)
    y_stop = y0 * math.cos(w * s_stop) + dy0 / w * math.sin(w * s_stop)
    force_at_stop = fk - k * y_stop                   # k (V t - x) when it sticks
    return s_stop + (fs - force_at_stop) / (k * v)


@pytest.mark.slow
def test_stick_slip_promises():
    text = output("stick_slip")
    m, k, v, fs, fk = 1.0, 100.0, 0.1, 5.0, 3.0
    assert numbers(text, "breakaway at")[0] == pytest.approx(fs / (k * v), abs=2e-9)
    period = stick_slip_period(m, k, v, fs, fk)
    w, beta = math.sqrt(k / m), v * k / (math.sqrt(k / m) * (fs - fk))
    assert period == pytest.approx(2 * (fs - fk) / (k * v) + (math.pi + 2 * math.atan(beta)) / w,
                                   rel=1e-12)
    periods = numbers(text, "periods")[:-1]            # the last number is the example's exact
    assert len(periods) >= 2
    np.testing.assert_allclose(periods, period, rtol=0, atol=2e-9)
    assert abs(numbers(text, "smallest block velocity")[0]) < 1e-9


@pytest.mark.slow
def test_contact_rebound_promises():
    """Linear Kelvin-Voigt contact: contact time pi / omega_d and restitution
    exp(-zeta pi / sqrt(1 - zeta^2)), closed forms; the other laws do not pull."""
    text = output("contact_rebound")
    w = math.sqrt(1e6 / 1.0)
    rows = [numbers(text, f" {z:4.1f}  ")[:4] for z in (0.0, 0.1, 0.3, 0.6)]
    for z, (t_c, _, e, _) in zip((0.0, 0.1, 0.3, 0.6), rows):
        wd = w * math.sqrt(1 - z * z)
        assert t_c == pytest.approx(math.pi / wd * 1e3, abs=1e-8)
        assert e == pytest.approx(math.exp(-z * math.pi / math.sqrt(1 - z * z)), abs=1e-8)
    laws = {law: numbers(text, f"  {law:9s}: exit speed") for law in ("linear", "max",
                                                                       "elastogap")}
    assert laws["linear"][2] < 0                              # the linear law pulls
    assert laws["max"][2] >= -1e-9 and laws["elastogap"][2] >= -1e-9
    assert laws["linear"][0] < laws["max"][0] < laws["elastogap"][0]


@pytest.mark.slow
def test_lever_two_axes_promises():
    """Period of the equivalent mass m_a + lam^2 m_b on k; z = lam x; force ratio 1/lam."""
    text = output("lever_two_axes")
    expected = 2 * math.pi * math.sqrt((1.0 + 2.0 ** 2 * 0.25) / 400.0)
    assert numbers(text, "period")[0] == pytest.approx(expected, abs=2e-6)
    assert numbers(text, "max |z - lam x| =")[0] < 1e-9
    assert numbers(text, "lever's input:")[0] == pytest.approx(0.5, abs=1e-6)
    assert numbers(text, "energy drift over 2 s:")[0] < 1e-8


@pytest.mark.slow
def test_prandtl_plug_ramp_promises():
    """Bit on a PrandtlPlug pushed by R t: yield where k x(t) = D on x = (R/k)(t -
    sin(w t)/w); after it, x4 = x - D/k with m x'' = R t - D (a cubic)."""
    text = output("prandtl_plug_ramp")
    m, k, d, r = 1.0, 1e4, 100.0, 100.0
    w = math.sqrt(k / m)
    t_star = brentq(lambda t: r * (t - math.sin(w * t) / w) - d, 0.9, 1.1, xtol=1e-15)
    x_star = r / k * (t_star - math.sin(w * t_star) / w)
    v_star = r / k * (1 - math.cos(w * t_star))
    assert numbers(text, "yield at t =")[0] == pytest.approx(t_star, abs=2e-9)
    assert numbers(text, "spring force at yield")[0] == pytest.approx(d, abs=2e-6)
    assert numbers(text, "largest plug motion before it")[0] < 1e-12
    for s in (0.05, 0.1):
        x4 = (x_star + v_star * s + (r * t_star - d) * s ** 2 / (2 * m) + r * s ** 3 / (6 * m)
              - d / k)
        printed = numbers(text, f"plug displacement at t* + {s:g} s:")[0]
        assert printed == pytest.approx(x4 * 1e3, abs=2e-6)           # printed mm


@pytest.mark.slow
def test_prandtl_with_dashpot_promises():
    """ViscoPrandtl = PrandtlPlug + parallel dashpot = scene A: nine blows against
    SceneAExact, and the run-time parameter sweep k = 1, 2, 5 MN/m."""
    text = output("prandtl_with_dashpot")
    t_end = 0.1 - 1e-4
    blows = [(0.01 * n, 600.0) for n in range(1, 10)]

    def advance(k):
        ref = SceneAExact(10.0, k, 1e5, c3(0.5, k, 10.0)).run(t_end, impulses=blows)
        return ref.final["x4"] * 1e3, ref.times("yield").size

    composite, parts = numbers(text, "plug advance with ViscoPrandtl")[:2]
    assert composite == pytest.approx(advance(5e6)[0], abs=2e-6)
    assert parts == pytest.approx(composite, abs=2e-6)
    for k in (1e6, 2e6, 5e6):
        mm, slips = numbers(text, f"k = {k / 1e6:g} MN/m: plug advance")[:2]
        assert (mm, slips) == pytest.approx(advance(k), abs=1.5e-3)


@pytest.mark.slow
def test_pulse_train_promises():
    """Nine 2 ms pulses of 250 kN every 20 ms on scene A under W = 20 kN, against
    SceneAExact with the pulse edges; the energy balance closes."""
    text = output("pulse_train")
    m1, k3, d, w = 10.0, 5e6, 1e5, 2e4
    f0, tau, period, t_end = 2.5e5, 0.002, 0.02, 0.2 - 1e-4
    edges = []
    for n in range(1, 10):
        edges += [(n * period, f0), (n * period + tau, 0.0)]
    ref = SceneAExact(m1, k3, d, c3(0.5, k3, m1), W=w).run(t_end, x0=w / k3,
                                                           force_edges=edges)
    x4 = ref.evaluate(np.arange(2, 11) * period, left=np.ones(9, bool))[2]
    x4[-1] = ref.final["x4"]
    steps = np.diff(np.r_[ref.evaluate([period])[2][0], x4]) * 1e3
    np.testing.assert_allclose(numbers(text, "plug steps [mm]:"), steps, rtol=0, atol=1.5e-3)
    assert int(re.search(r"(\d+) slips; plug steps", text).group(1)) == \
        ref.times("yield").size == 9
    assert numbers(text, "separations:")[0] == ref.times("separate").size == 0
    energy = numbers(text, "energy: input")
    work, dissipated, plastic, change, residual = energy[:5]
    assert plastic == pytest.approx(d * ref.final["x4"], rel=1e-6)
    assert abs(residual) < 1e-5


@pytest.mark.slow
def test_sine_on_thrust_promises():
    """A sine of 500 N at 15 Hz on a thrust of 1500 N: nothing moves without it (the
    medium force stays at W < D); with it, against the ODE reference SceneA."""
    text = output("sine_on_thrust")
    without = numbers(text, "without vibration:")
    assert without[:3] == [0, 0.0, 0.0] and without[3] == pytest.approx(1500.0, abs=0.1)
    m1, k3, d, zeta, w, f0, f = 10.0, 0.9e6, 1800.0, 0.5, 1500.0, 500.0, 15.0
    t_end = 20 / f
    ref = SceneA(m1, k3, d, zeta, W=w,
                 force=lambda t: f0 * math.sin(2 * math.pi * f * t)).run(t_end)
    slips, x4 = numbers(text, "with vibration:")[:2]
    assert slips == len([t for t, n in ref.events if n == "yield"])
    assert x4 == pytest.approx(ref.final[2] * 1e3, abs=2e-4)


@pytest.mark.slow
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


@pytest.mark.slow
def test_bingham_medium_promises():
    """Plug || dashpot under 250 kN pulses: m v' = F0 - D - c v during the pulse, then
    m v' = -D - c v until v = 0 (integrated here by scipy, not the example's formula);
    below D nothing moves."""
    from scipy.integrate import solve_ivp
    text = output("bingham_medium")
    m, d, c, f0, tau = 10.0, 1e5, 2e4, 2.5e5, 0.002
    push = solve_ivp(lambda t, y: [y[1], (f0 - d - c * y[1]) / m], (0, tau), [0.0, 0.0],
                     method="DOP853", rtol=1e-13, atol=1e-16)
    stop = lambda t, y: y[1]                                    # noqa: E731
    stop.terminal = True
    coast = solve_ivp(lambda t, y: [y[1], (-d - c * y[1]) / m], (0, 1.0), push.y[:, -1],
                      method="DOP853", rtol=1e-13, atol=1e-16, events=stop)
    step, delay = coast.y_events[0][0][0], coast.t_events[0][0]
    np.testing.assert_allclose(numbers(text, "advance per pulse [mm]:")[:4], step * 1e3,
                               rtol=0, atol=2e-6)
    np.testing.assert_allclose(numbers(text, "arrest - falling edge [ms]:")[:4], delay * 1e3,
                               rtol=0, atol=2e-6)
    assert numbers(text, "yield - rising edge [s]:")[:4] == [0.0] * 4
    below = numbers(text, "kN < D: largest |x| =")
    assert below[0] == 0.0 and below[1] == 0


@pytest.mark.slow
def test_custom_component_promises():
    """The printed swing and period of the Duffing oscillator are the exact ones
    (amplitude from the energy, period 4 K(kappa) / omega)."""
    text = output("custom_component")
    v0 = float(re.search(r"struck to ([\d.]+) m/s", text).group(1))
    amp = amplitude_after_blow(v0)
    omega, kappa = duffing_constants(amp)
    lo, hi = numbers(text, "motion between")[:2]
    assert (lo, hi) == pytest.approx((-amp * 1e3, amp * 1e3), abs=1e-4)
    assert numbers(text, "period")[0] == pytest.approx(4 * ellipk(kappa) / omega, abs=2e-6)
    assert numbers(text, "energy drift")[0] < 1e-8


@pytest.mark.slow
def test_swept_sine_promises():
    """Scene A under a sweep 10 -> 110 Hz (W = 30 kN, F0 = 20 kN, D = 60 kN, zeta =
    0.2, k3 = 1 MN/m): the slips, their frequency range and the plug advance are the
    ODE reference's; nothing slips below 30 Hz."""
    text = output("swept_sine")
    m1, k3, zeta, d, w, f0, f_start, rate, t_end = (10.0, 1e6, 0.2, 6e4, 3e4, 2e4, 10.0,
                                                    50.0, 2.0)
    force = lambda t: f0 * math.sin(2 * math.pi * (f_start * t + rate * t * t / 2))  # noqa
    ref = SceneA(m1, k3, d, zeta, W=w, force=force).run(t_end)
    slip_f = [f_start + rate * t for t, n in ref.events if n == "yield"]
    count = int(re.search(r"(\d+) slips between", text).group(1))
    lo, hi, advance = numbers(text, "slips between")[:3]
    assert count == len(slip_f)
    assert (lo, hi) == pytest.approx((min(slip_f), max(slip_f)), abs=0.051)
    assert lo > 30.0
    assert advance == pytest.approx(ref.final[2] * 1e3, abs=0.006)
