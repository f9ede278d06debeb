"""examples/msl: the Modelica Translational examples rebuilt with vibrolib parts.  Each
test runs the example's main() in-process, checks the numbers its docstring promises
("What to expect"), and compares its trajectories on the Modelica experiment's output
grid (StopTime, Interval, written here independently of the example) with closed forms
at 1e-6 of each variable's largest value, the run at rtol 1e-10 (or, with no closed
form, with independent references: tests/references/msl_*.py).  The closed forms come
from the example's own closed-form functions or from here; none uses vibrolib."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.filterwarnings("error::vibrolib.DefaultParameterWarning")
MSL = Path(__file__).resolve().parents[1] / "examples" / "msl"


def example(name):
    spec = importlib.util.spec_from_file_location(f"msl_{name}", MSL / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def modelica_grid(stop, interval):
    """The output grid of a Modelica experiment(StopTime, Interval)."""
    return np.linspace(0.0, stop, int(round(stop / interval)) + 1)


def on_grid(res, name, grid):
    """``res[name]`` at the grid instants (at an event instant: the value after it);
    fails unless the result holds every instant of the grid."""
    idx = np.searchsorted(res.t, grid, side="right") - 1
    assert np.abs(res.t[idx] - grid).max() <= 1e-12 * max(1.0, grid[-1]), \
        "the result does not hold every output instant"
    return np.asarray(res[name])[idx]


def grid_errors(out, exact, stop, interval):
    """``{name: largest |x - exact| over Modelica's grid / largest |exact|}`` for the
    closed forms ``exact = {name: f(t)}``."""
    res, grid = out["result"], modelica_grid(stop, interval)
    errors = {}
    for name, fn in exact.items():
        want = np.broadcast_to(np.asarray(fn(grid), dtype=float), grid.shape)
        errors[name] = float(np.abs(on_grid(res, name, grid) - want).max()
                             / np.abs(want).max())
    return errors


def assert_grid(out, exact, stop, interval, rel=1e-6):
    errors = grid_errors(out, exact, stop, interval)
    print("relative errors on the grid:", {k: f"{e:.1e}" for k, e in errors.items()})
    bad = {k: e for k, e in errors.items() if not e < rel}
    assert not bad, f"relative errors above {rel:g} on the grid: {bad}"
    return errors


@pytest.mark.slow          # ~30 s: 34 events, a dozen mode combinations compiled
def test_preload():
    out = example("preload").main()
    exp = out["expected"]
    assert exp["preload"] == pytest.approx(29.4118, abs=1e-4)
    assert exp["peak_pos"] == pytest.approx(0.02105, abs=1e-12)
    assert out["preload"] == pytest.approx(exp["preload"], rel=1e-6)
    # the quasi-static lag (d / c_spring = 0.125 s) shifts the peaks by ~2.3e-7 m
    # the closed form is the statics; the damped spool under the slowly varying force
    # is off it by its dynamics: 5.2e-7 m at t = 25 s (and 75 s) in the run
    assert out["peak_pos"] == pytest.approx(exp["peak_pos"], abs=1e-6)
    assert out["peak_neg"] == pytest.approx(exp["peak_neg"], abs=1e-6)
    assert out["x_at_small_force"] == pytest.approx(0.01475, abs=1e-7)   # damper lag 3e-8
    res = out["result"]
    small = np.abs(150 * np.sin(2 * math.pi * 0.01 * res.t)) < 0.9 * exp["preload"]
    held = small & (res.t > 1.0)
    assert np.abs(res["spool.s"][held] - 0.01475).max() < 5e-5   # held by the preload
    # on the 0.1 s grid, away from the switches (1 s after entering a held phase, 4 s
    # after a lift-off: 32 of its 0.127 s time constants; 0.5 s before the statics'
    # switch): the periodic solution of each phase's linear network, closed form
    # (tests/references/msl_preload.py), on 866 of the 1001 samples.  Measured:
    # 2.1e-10 m (1e-8 of the spool's 21 mm); the spring force to 2.9e-6 N (of 150 N).
    from references import msl_preload as ref
    grid = modelica_grid(100.0, 0.1)
    names = ("springPlateA.s", "springPlateB.s", "spool.s")
    got = np.array([on_grid(res, n, grid) for n in names])
    spring = on_grid(res, "spring.f", grid)
    scale = np.abs(got[2]).max()
    compared = 0
    for t0, t1, closed in ref.phases(exp["preload"]):
        lo = 1.0 if t0 == 0 else t0 + (1.0 if closed == ref.ALL else 4.0)
        sel = (grid >= lo) & (grid <= t1 - 0.5)
        want = ref.periodic(closed, grid[sel])
        forces = ref.contact_forces(closed, grid[sel])
        assert min(f.min() for f in forces.values()) > 0       # the phase's contacts hold
        assert np.abs(got[:, sel] - want).max() < 1e-6 * scale, (t0, closed)
        spring_want = ref.C_S * (want[1] - want[0] - 0.027)
        assert np.abs(spring[sel] - spring_want).max() < 1e-6 * np.abs(spring).max()
        compared += int(sel.sum())
    assert compared == 866


def test_elasto_gap():
    out = example("elasto_gap").main()
    exp = out["expected"]
    assert out["mass1_error"] < 1e-8
    for key in ("release", "separate", "touch"):
        assert out[key] == pytest.approx(exp[key], abs=1e-8), key
    assert out["unclamp"] - out["touch"] == pytest.approx(exp["clamp"], abs=1e-8)
    res = out["result"]
    free = (res.t > exp["separate"] + 1e-3) & (res.t < exp["touch"] - 1e-3)
    np.testing.assert_allclose(res["mass2.v"][free], exp["v_release"], rtol=1e-8)
    np.testing.assert_allclose(res["elastoGap1.F"][free], 0.0, atol=1e-12)
    np.testing.assert_allclose(res["elastoGap2.F"][free], 0.0, atol=1e-12)
    # on the 10 ms grid: mass1 (closed form of the example), and mass2 through all its
    # contacts (tests/references/msl_elasto_gap.py: clamped, closed, released phases),
    # to 1e-6 of their scales (measured: 4.5e-10, 5.9e-10, v 7.0e-10)
    from references import msl_elasto_gap as ref
    mod = example("elasto_gap")
    phases, events = ref.mass2(mod.K, mod.D, mod.M, 5.0)
    grid = modelica_grid(5.0, 0.01)
    s2, v2 = ref.sample(phases, grid)
    assert_grid(out, {"mass1.s": mod.mass1_exact, "mass2.s": lambda t: s2,
                      "mass2.v": lambda t: v2}, 5.0, 0.01)
    got = [(e.t, e.guard) for e in res.events
           if e.component.startswith("elastoGap") and e.guard in ("release", "touch", "unclamp")]
    assert [g for _, g in got] == [n for _, n in events]
    np.testing.assert_allclose([t for t, _ in got], [t for t, _ in events], rtol=0, atol=1e-8)
    assert len(events) == 9                       # three contacts in 5 s


def test_oscillator():
    """Both oscillators (x = s + 0.5 from rest under sin(w t), w = 100.0001 rad/s near
    resonance) and their velocities against the closed form on the 1 ms grid."""
    mod = example("oscillator")
    out = mod.main()
    exact = {}
    for i, d in ((1, 0.0), (2, mod.D)):
        exact[f"mass{i}.s"] = lambda t, d=d: mod.exact(t, d) - 0.5
        exact[f"mass{i}.v"] = lambda t, d=d: mod.exact(t, d, derivative=True)
    assert_grid(out, exact, 1.0, 0.001)
    # the positions' scale is 0.5 m (the offset): the motion itself to 1e-6 as well
    res, grid = out["result"], modelica_grid(1.0, 0.001)
    for i, d in ((1, 0.0), (2, mod.D)):
        x = on_grid(res, f"mass{i}.s", grid) + 0.5
        want = mod.exact(grid, d)
        assert np.abs(x - want).max() < 1e-6 * np.abs(want).max()
    assert 4.5e-3 < out["amp1"] <= 5.0e-3 + 1e-9          # envelope t / (2 m w)
    assert out["amp2"] == pytest.approx(1e-3, rel=0.01)  # 1 / (d w), transient e^-4.5


def test_damper():
    """mass1 on a damper, mass2 and mass3 on a spring and a damper (over-damped), from
    s = 3 m at 10 m/s: positions and velocities on the 1 ms grid."""
    mod = example("damper")
    out = mod.main()
    x1 = lambda t: mod.exact(t)[0]                          # noqa: E731
    x2 = lambda t: mod.exact(t)[1]                          # noqa: E731
    v1 = lambda t: mod.exact(t, derivative=True)[0]         # noqa: E731
    v2 = lambda t: mod.exact(t, derivative=True)[1]         # noqa: E731
    assert_grid(out, {"mass1.s": lambda t: 3 + x1(t), "mass2.s": lambda t: 3 + x2(t),
                      "mass3.s": lambda t: 3 + x2(t), "mass1.v": v1, "mass2.v": v2,
                      "mass3.v": v2}, 1.0, 0.001)
    res, grid = out["result"], modelica_grid(1.0, 0.001)       # the motion alone
    for name, x in (("mass1.s", x1), ("mass2.s", x2)):
        assert np.abs(on_grid(res, name, grid) - 3 - x(grid)).max() \
            < 1e-6 * np.abs(x(grid)).max()
    assert out["final"]["mass1"] == pytest.approx(3.4, abs=1e-9)
    assert out["final"]["mass2"] == pytest.approx(3.385527, abs=1e-6)
    assert out["same23"] < 1e-9


def _rel_error(x, ref):
    """Largest |x - ref| over the grid relative to the reference's largest |value|."""
    return float(np.abs(np.asarray(x) - ref).max() / np.abs(ref).max())


@pytest.mark.slow          # ~15 s (5 s compiling 14 mode combinations): 5001 samples
def test_friction():
    """The three bodies of Modelica's Friction on its 1 ms grid against the stick/slip
    rules integrated independently (tests/references/msl_friction.py, DOP853 at rtol
    1e-13; their stuck phases end at the closed-form breakaway instants)."""
    from references import msl_friction as ref

    mod = example("friction")
    out = mod.main()
    grid, smp = out["grid"], out["sampled"]
    w = 2 * math.pi * mod.FREQ
    assert grid.size == 5001 and grid[-1] == 5.0

    def stribeck(F_prop, F_C, F_S, fexp):
        return lambda speed: F_prop * speed + F_C + F_S * math.exp(-fexp * speed)

    def sine(t, s):
        return mod.AMPLITUDE * math.sin(w * t)

    tab = mod.stribeck_table()
    slope = (tab[-1, 1] - tab[-2, 1]) / (tab[-1, 0] - tab[-2, 0])

    def table_law(speed):       # linear interpolation, the last two points extrapolated
        if speed > tab[-1, 0]:
            return tab[-1, 1] + slope * (speed - tab[-1, 0])
        return float(np.interp(speed, tab[:, 0], tab[:, 1]))

    def spring(t, s):
        return -mod.K_SPRING * (s + 0.25)          # stretched by s + 0.25 m

    f0_1, f0_2 = 1.001 * (mod.F_C + mod.F_S), 1.001 * (3.0 + 5.0)
    refs = {
        "stop1": ref.slide(1.0, sine, stribeck(1.0, 5.0, 10.0, 2.0), f0_1,
                           ref.sine_breakaway(mod.AMPLITUDE, w, f0_1), 0.0, 0.0, 5.0),
        "mass": ref.slide(1.0, sine, table_law, 15.0,
                          ref.sine_breakaway(mod.AMPLITUDE, w, 15.0), 0.0, 0.0, 5.0),
        "stop2": ref.slide(1.0, spring, stribeck(1.0, 3.0, 5.0, 2.0), f0_2,
                           ref.constant_breakaway(spring, f0_2), 0.0, -5.0, 5.0,
                           stops=(-0.4, 0.4)),
    }
    names = {"stop1": ("stop1.s", "stop1.v", "stop1.f"),
             "mass": ("mass.s", "mass.v", "supportFriction.f"),
             "stop2": ("stop2.s", "stop2.v", "stop2.f")}
    for body, r in refs.items():
        expected = r.sample(grid)
        for name, exp in zip(names[body], expected):
            # measured: s, v <= 5e-9, stop1.f and stop2.f <= 9e-8 of their scales;
            # supportFriction.f 6.6e-7 (1.1e-5 N at t = 2.308 s, v just past a table
            # corner: IDA's interpolant of the algebraic force across the kink,
            # vibrolib issue 8 item 1; the states there are off by 7e-9 m/s)
            assert _rel_error(smp[name], exp) < 1e-6, name
    # the switching instants: closed-form first breakaways (Modelica's 1.001 f0 for
    # stop1, SupportFriction's peak = 1 for mass) and every switch of the references
    assert out["breaks"]["stop1"][0] == pytest.approx(
        math.asin(1.001 * 15 / 25) / (math.pi / 2), abs=1e-9)
    assert out["breaks"]["supportFriction"][0] == pytest.approx(
        math.asin(15 / 25) / (math.pi / 2), abs=1e-9)
    assert out["breaks"]["stop1"][0] - out["breaks"]["supportFriction"][0] > 4e-4
    for comp, body in (("stop1", "stop1"), ("supportFriction", "mass")):
        want = refs[body].times("breakaway") + refs[body].times("breakaway_neg")
        np.testing.assert_allclose(out["breaks"][comp], sorted(want), rtol=0, atol=1e-8)
    got = out["stop2_events"]
    want = refs["stop2"].events
    assert [g for _, g in got] == [n for _, n in want]
    np.testing.assert_allclose([t for t, _ in got], [t for t, _ in want], rtol=0, atol=1e-8)
    assert got[0][1] == "hit_min"
    res = out["result"]
    at_stop = [e for e in res.events if e.component == "stop2" and e.guard == "hit_min"][0]
    assert at_stop.state_after["stop2.v"] == 0.0 and at_stop.state_before["stop2.v"] < -1.0
    assert at_stop.state_after["stop2.s"] == -0.4 and res["stop2.s"].min() > -0.4 - 1e-9
    assert out["dv"] < 0.05       # the table's interpolation error and stop1's 1.001


def eddy_brake_speed(t, m=1.0, v0=20.0, f=100.0, vn=10.0, alpha=3.92e-3, C=1.0):
    """Speed of EddyCurrentBrake in closed form (implicit).  The energy balance
    T = T0 + m (v0^2 - v^2) / (2 C) makes r = v / D(v), D = vn (1 + beta (v0^2 - v^2)),
    beta = alpha m / (2 C), so m v' = -e(t)^2 2 f r / (1 + r^2) separates:
    G(v) = int_v^v0 m (D / u + u / D) / (2 f) du = E(t) = int_0^t e^2, with
    G(v) = m / (2 f) [vn A ln(v0 / v) - vn beta (v0^2 - v^2) / 2
                      + ln(A - beta v^2) / (2 beta vn)],  A = 1 + beta v0^2,
    and e the ramp 0 .. 1 over 0.1 .. 0.2 s: E = (t - 0.1)^3 / 0.03, then
    1 / 30 + (t - 0.2).  v(t) is the root of G(v) = E(t) (G falls with v)."""
    from scipy.optimize import brentq
    beta = alpha * m / (2 * C)
    A = 1 + beta * v0 ** 2

    def G(v):
        return m / (2 * f) * (vn * A * math.log(v0 / v) - vn * beta * (v0 ** 2 - v ** 2) / 2
                              + math.log(A - beta * v ** 2) / (2 * beta * vn))

    def E(tt):
        if tt <= 0.1:
            return 0.0
        if tt <= 0.2:
            return (tt - 0.1) ** 3 / 0.03
        return 1 / 30 + (tt - 0.2)
    out = []
    for tt in np.atleast_1d(t):
        e = E(tt)
        out.append(v0 if e == 0 else brentq(lambda v: G(v) - e, 1e-12, v0, xtol=1e-15,
                                            rtol=1e-15))
    return np.array(out)


def test_eddy_current_brake():
    """The speed on the 1 ms grid against its implicit closed form
    (:func:`eddy_brake_speed`), and the fin temperature against the energy balance
    T = T0 + m (v0^2 - v^2) / (2 C) of that speed, to 1e-6 of their scales."""
    out = example("eddy_current_brake").main()
    assert out["v_before"] == 0.0                  # no excitation before 0.1 s
    assert out["T_error"] < 1e-5                   # heat = kinetic energy lost, 1 J/K
    assert out["T_end"] == pytest.approx(293.15 + (400 - out["v_end"] ** 2) / 2, abs=1e-5)
    assert 0 < out["v_end"] < 0.01 and out["T_end"] > 493.1
    assert out["min_loss"] >= -1e-9
    grid = modelica_grid(1.0, 0.001)
    v = eddy_brake_speed(grid)
    e = np.clip((grid - 0.1) / 0.1, 0.0, 1.0)
    r = v / (10.0 * (1 + 3.92e-3 / 2 * (400 - v ** 2)))
    assert_grid(out, {"mass.v": lambda t: v,
                      "eddyCurrentForce.T": lambda t: 293.15 + (400 - v ** 2) / 2,
                      "eddyCurrentForce.lossPower": lambda t: e ** 2 * 200 * r * v / (1 + r ** 2)},
                1.0, 0.001)


def test_sign_convention():
    """All three masses: s = t^2 / 2, v = t on the 1 ms grid (measured: 1e-12)."""
    out = example("sign_convention").main()
    assert out["final"] == pytest.approx([0.5, 0.5, 0.5], abs=1e-9)
    exact = {}
    for i in (1, 2, 3):
        exact[f"mass{i}.s"] = lambda t: t ** 2 / 2
        exact[f"mass{i}.v"] = lambda t: t
    assert_grid(out, exact, 1.0, 0.001)


def test_accelerate():
    """s = 0.5 + t^2 / 2 (the centre of a 1 m mass), v = t and the force 1 N on the
    1 ms grid."""
    out = example("accelerate").main()
    assert out["s_end"] == pytest.approx(1.0, abs=1e-9)
    assert out["v_end"] == pytest.approx(1.0, abs=1e-9)
    assert out["force"] == pytest.approx(1.0, abs=1e-9)
    assert_grid(out, {"mass.s": lambda t: 0.5 + t ** 2 / 2, "mass.v": lambda t: t,
                      "mass.flange_a.f": lambda t: 1.0}, 1.0, 0.001)


def test_why_arrows():
    """Rod ends at -1, 1, 1 m; both masses -0.9 (1 - cos(w t)), w = sqrt(11) rad/s,
    and their velocities on the 1 ms grid."""
    out = example("why_arrows").main()
    assert out["sensors"] == [-1.0, 1.0, 1.0]
    w = math.sqrt(11.0)
    exact = {f"positionSensor{i}.s": (lambda t, x=x: x) for i, x in ((1, -1.0), (2, 1.0),
                                                                     (3, 1.0))}
    for name in ("mass1", "inertia2"):
        exact[f"{name}.s"] = lambda t: -0.9 * (1 - np.cos(w * t))
        exact[f"{name}.v"] = lambda t: -0.9 * w * np.sin(w * t)
    assert_grid(out, exact, 1.0, 0.001)


def test_sensors():
    """Every sensor against the mass under 10 sin(w t) N from rest (w = 8 pi rad/s):
    f, a = f / m, v = (10 / w)(1 - cos w t), s = (10 / w)(t - sin(w t) / w) -+ L / 2,
    power f v, on the 1 ms grid."""
    out = example("sensors").main()
    assert out["pos1_end"] == pytest.approx(10 / (8 * math.pi) - 0.5, abs=1e-8)
    w = 8 * math.pi

    def f(t):
        return 10 * np.sin(w * t)

    def v(t):
        return 10 / w * (1 - np.cos(w * t))

    def s(t):
        return 10 / w * (t - np.sin(w * t) / w)
    assert_grid(out, {"forceSensor.f": f, "multiSensor.f": f, "accSensor1.a": f,
                      "speedSensor1.v": v, "multiSensor.v": v,
                      "multiSensor.power": lambda t: f(t) * v(t),
                      "positionSensor1.s": lambda t: s(t) - 0.5,
                      "positionSensor2.s": lambda t: s(t) + 0.5}, 1.0, 0.001)


def test_compare_braking_force():
    """The four braking laws on Modelica's 0.1 ms grid (50001 samples; issue 8 item 1:
    212 of them used to be the state of a later root, worst 0.35 m/s) against their
    closed forms, to 1e-6 of the 100 m/s scale (measured: 1.8e-11, 5.5e-11, 4.0e-10,
    and 4.2e-7 for the inverse law, whose v' = -1e4 m/s2 at v0 turns the 6e-9 s
    timing error of its switch into 6e-5 m/s)."""
    mod = example("compare_braking_force")
    out = mod.main(grid=True)
    assert out["t_coulomb"] == pytest.approx(0.99, abs=1e-9)
    assert out["t_inverse"] == pytest.approx((100 ** 2 - 1) / (2 * 100 * 100), abs=2e-8)
    exact = {f"mass{i}.v": (lambda t, k=k: mod.exact(t)[0][k])
             for k, i in enumerate((1, 2, 3, 4))}
    errors = assert_grid(out, exact, 5.0, 1e-4)
    assert max(errors["mass1.v"], errors["mass2.v"], errors["mass3.v"]) < 1e-8
    assert out["final"][1] == pytest.approx(100 * math.exp(-5), rel=1e-7)
    assert out["final"][2] == pytest.approx(100 / 6, rel=1e-7)


def test_initial_conditions():
    out = example("initial_conditions").main()
    assert out["start"] == pytest.approx({"m1.s": 0.0, "m2.s": 2.5, "m3.s": 4.5,
                                          "m4.s": 12.5}, abs=1e-12)
    assert out["rest"] < 1e-12
    mod = example("initial_conditions")
    m1s, m2s, m1v, m2v = (lambda t, k=k: mod.exact(t)[k] for k in range(4))
    assert_grid(out, {"m1.s": m1s, "m2.s": m2s, "m1.v": m1v, "m2.v": m2v}, 5.0, 0.001)
    res, grid = out["result"], modelica_grid(5.0, 0.001)       # the motion alone
    exact = mod.exact(grid)
    for name, want, rest in (("m1.s", exact[0], 0.5), ("m2.s", exact[1], 3.0)):
        assert np.abs(on_grid(res, name, grid) - want).max() \
            < 1e-6 * np.abs(want - rest).max()


def test_generation_of_fmus_as_physical_networks():
    out = example("generation_of_fmus").main()
    assert out["s1_end"] == pytest.approx(10 / (3.3 * 4 * math.pi), abs=1e-9)
    assert out["centre"] < 1e-8
    mod = example("generation_of_fmus")
    w, M = 2 * math.pi * mod.FREQ, mod.M1 + mod.M2
    grid = modelica_grid(1.0, 0.001)
    x2 = mod.two_mass_exact(grid, mod.K, mod.D)
    x3 = mod.two_mass_exact(grid, mod.K, 0.0)
    exact = {"directMass.s": lambda t: mod.F0 / (M * w) * (t - np.sin(w * t) / w),
             "directMass.v": lambda t: mod.F0 / (M * w) * (1 - np.cos(w * t))}
    for k, name in enumerate(("mass2a.s", "mass2b.s", "mass2a.v", "mass2b.v")):
        exact[name] = lambda t, k=k: x2[k]
    for k, name in enumerate(("mass3a.s", "mass3b.s", "mass3a.v", "mass3b.v")):
        exact[name] = lambda t, k=k: x3[k]
    assert_grid(out, exact, 1.0, 0.001)


def _riccati(v0, P, q, m, tau):
    """v(tau) of m v' = P - q v^2 from v0 > 0: a tanh / a coth (P > 0, a^2 = P / q)
    or c tan (P < 0, c^2 = -P / q)."""
    b = q / m
    if P > 0:
        a = math.sqrt(P / q)
        if v0 < a:
            return a * np.tanh(a * b * tau + math.atanh(v0 / a))
        return a / np.tanh(a * b * tau + math.atanh(a / v0))
    c = math.sqrt(-P / q)
    return c * np.tan(math.atan(v0 / c) - c * b * tau)


def test_vehicle():
    """Vehicle on Modelica's 10 ms grid: the three vehicles alike, and between the
    table's steps (u and the slope constant, |v| > 1 mm/s where the rolling force is
    constant) m v' = k u / R - m g sin(atan i) - sign(v) Cr m g cos(atan i) - q v |v|,
    q = Cd A rho / 2: a Riccati equation in closed form (tanh, coth, tan), started from
    the state vibrolib logs at the phase's first instant; to 1e-6 of the largest speed
    (measured <= 8e-10 in six phases, 5084 samples)."""
    mod = example("vehicle")
    out = mod.main(grid=True)
    assert out["dv"] < 1e-8                       # vehicle1 + trailer = 2 x vehicle
    assert out["force_error"] < 1e-6              # coupling force = k u / R
    assert out["v_before"] < 1e-12                # no torque before 5 s
    res = out["result"]
    grid = modelica_grid(60.0, 0.01)
    v = on_grid(res, "vehicle_mass.v", grid)
    scale = np.abs(v).max()
    q = mod.CD * mod.A * mod.RHO_VEHICLE / 2
    steps = [5.0, 10.8, 20.0, 25.0, 50.0, 55.0, 60.0]
    starts = {round(e.t, 9): e for e in res.events if e.component == "u"}
    roll = [e for e in res.events if e.component == "vehicle_roll" and 5 < e.t < 10.8]
    checked = 0
    for t0, t1 in zip(steps[:-1], steps[1:]):
        first = roll[0] if t0 == 5.0 else starts[round(t0, 9)]   # 5 s: from 1 mm/s on
        v0, ts = first.state_after["vehicle_mass.v"], first.t
        u = float(np.interp(t0 + 1e-6, [r[0] for r in mod.TABLE], [r[1] for r in mod.TABLE]))
        incl = float(np.interp(t0 + 1e-6, [r[0] for r in mod.TABLE], [r[2] for r in mod.TABLE]))
        if abs(v0) < 0.999e-3:
            continue                              # the regularised rolling force
        sign = 1.0 if v0 > 0 else -1.0
        P = (mod.K_TORQUE * u / mod.R - mod.M * mod.G_N * math.sin(math.atan(incl))
             - sign * mod.CR * mod.M * mod.G_N * math.cos(math.atan(incl)))
        sel = (grid > ts) & (grid < t1 - 1e-9)
        want = sign * _riccati(sign * v0, sign * P, q, mod.M, grid[sel] - ts)
        keep = sign * want > 2e-3                 # until it nears the regularised band
        err = np.abs(v[sel][keep] - want[keep]).max() / scale
        assert err < 1e-6, (t0, err)
        checked += int(keep.sum())
    assert checked > 4500                         # most of 5 .. 55 s
