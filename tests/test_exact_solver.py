"""solver="exact": closed-form integration of linear hybrid networks.

References, each with its tolerance:

* scene A (impulse, pulse): the event-driven closed form of tests/references/scene_a.py
  (independent of vibrolib), 1e-10 relative in x3, x3', x4 and in event times;
* scene A under all four excitations: IDA at rtol 1e-10 (its own error is
  ~1e-7 relative on these runs), 1e-6 relative in x3, x4 and 1e-8 s in event times;
* critical (zeta = 1) and over-critical (zeta = 1.01) damping of the bit on the
  stuck medium after one impulse: the analytic damped oscillator, 1e-12 relative;
* a mass-spring oscillator, free and under a sine, against cos/sin, 1e-12;
* a 3-mass chain against scipy.linalg.expm of its first-order system, 1e-11;
* a Kelvin-Voigt bounce (law="linear"): restitution exp(-zeta pi/sqrt(1-zeta^2))
  and contact time pi/omega_d, 1e-10 relative;
* a contact that is only grazed (penetration 1e-6 of the amplitude, shorter than
  the solver's grid step): found, at the analytic instant to 1e-9 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla
import sympy as sp

import vibrolib as vl
from vibrolib.scenes import penetration, run
from references.scene_a import SceneAExact

M1, K3, D = 10.0, 5e6, 1e5
EXACT = dict(solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0)


def c3(zeta, k3=K3):
    return 2.0 * zeta * math.sqrt(k3 * M1)


def scene_a(source, zeta=0.5, thrust=None):
    bit = vl.Mass("bit", m=M1)
    medium = vl.PrandtlPlug("medium", k=K3, D=D)
    rock = vl.Fixed("rock")
    dashpot = vl.Dashpot("dashpot", c=c3(zeta))
    comps = [bit, medium, rock, dashpot, source]
    node = [bit.flange_b, medium.flange_a, dashpot.flange_a, source.flange]
    if thrust is not None:
        w = vl.Force("thrust", F=thrust)
        comps.append(w)
        node.append(w.flange)
    return vl.assemble(vl.System("scene_a", components=comps, connections=[
        vl.connect(*node), vl.connect(medium.flange_b, rock.flange, dashpot.flange_b)]))


def on_grid(res, name, times):
    """Values at ``times`` (the right limit where an event falls on one)."""
    t = res.t
    idx = np.searchsorted(t, times, side="right") - 1
    assert np.all(np.abs(t[idx] - times) <= 1e-13 * np.maximum(1.0, times))
    return res[name][idx]


def guard_events(res):
    return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]


# ----------------------------------------------------------------- scene A, exact reference
NAMES = {"touch": ("medium.spring", "touch"), "separate": ("medium.spring", "separate"),
         "yield": ("medium.plug", "yield"), "arrest": ("medium.plug", "arrest")}


def check_against_reference(res, ref, t_end):
    got = guard_events(res)
    want = [(t,) + NAMES[n] for t, n in ref.events if n in NAMES]
    assert [g[1:] for g in got] == [w[1:] for w in want]
    err = np.abs(np.array([g[0] for g in got]) - np.array([w[0] for w in want]))
    assert err.max() <= 1e-10 * t_end
    times = np.unique(res.t)
    times = times[times < t_end]
    X, V, X4 = ref.evaluate(times)
    for name, want_v in (("bit.s", X), ("bit.v", V), ("medium.plug.s", X4)):
        scale = np.abs(want_v).max()
        np.testing.assert_allclose(on_grid(res, name, times), want_v, rtol=0,
                                   atol=1e-10 * scale, err_msg=name)


def test_impulse_train_against_closed_form():
    """Impulses of 600 N s every 10 ms: stuck, slipping, separated flight, re-contact."""
    T, I, t_end = 0.01, 600.0, 0.0595
    res = vl.simulate(scene_a(vl.ImpulseTrain("blow", I=I, T=T)), t_end,
                      t_eval=np.linspace(0, t_end, 300), **EXACT)
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(
        t_end, impulses=[((T + 0.0) + (n - 1) * T, I) for n in range(1, 6)])
    assert sum(n == "yield" for _, n in ref.events) == 5
    check_against_reference(res, ref, t_end)


def test_pulse_train_against_closed_form():
    """Pulses F0 = 3 D of 2 ms every 20 ms with a thrust 0.3 D: edges as time events."""
    F0, tau, T, t_end, W = 3 * D, 0.002, 0.02, 0.099, 0.3 * D
    res = vl.simulate(scene_a(vl.PulseTrain("pulse", F0=F0, tau=tau, T=T), thrust=W), t_end,
                      init={"bit.s": W / K3}, t_eval=np.linspace(0, t_end, 400), **EXACT)
    edges = ([(T + (n - 1) * T, F0) for n in range(1, 5)]
             + [((T + tau) + (n - 1) * T, 0.0) for n in range(1, 5)])
    ref = SceneAExact(M1, K3, D, c3(0.5), W=W).run(t_end, x0=W / K3, force_edges=edges)
    assert sum(n == "yield" for _, n in ref.events) == 4
    check_against_reference(res, ref, t_end)


def test_touch_from_rest_against_closed_form():
    """W = 0: the bit rests just touching the medium; each pulse pushes it in from
    rest (zero penetration, zero rate, positive acceleration).  The touch is at the
    pulse edge itself, not a tolerance band later (IDA: sqrt(2 band / a) late)."""
    F0, tau, T, t_end = 3 * D, 0.002, 0.02, 0.059
    res = vl.simulate(scene_a(vl.PulseTrain("pulse", F0=F0, tau=tau, T=T)), t_end,
                      t_eval=np.linspace(0, t_end, 300), **EXACT)
    edges = ([(T + (n - 1) * T, F0) for n in range(1, 3)]
             + [((T + tau) + (n - 1) * T, 0.0) for n in range(1, 3)])
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(t_end, force_edges=edges)
    assert [n for _, n in ref.events][:2] == ["touch", "yield"]
    assert guard_events(res)[0] == (T, "medium.spring", "touch")
    check_against_reference(res, ref, t_end)


def counted_steps(monkeypatch):
    """Count the calls of ``ExactSolver.step`` (the loop's returns from the solver)."""
    from vibrolib.solvers import exact as exact_module
    calls = {"n": 0}
    step = exact_module.ExactSolver.step

    def counted(self, tstop):
        calls["n"] += 1
        return step(self, tstop)

    monkeypatch.setattr(exact_module.ExactSolver, "step", counted)
    return calls


SCENE_A = dict(I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5, W=0.0)


def test_one_return_per_event(monkeypatch):
    """Scene A through ``scenes.run`` (its default outputs): the solver returns to the
    loop once per event (blow, touch, yield, arrest, separation) and once at the end,
    however many scan windows and output instants lie between, and the outputs are
    on the grid of the IDA step cap (0.1 / 112.5 Hz) plus the event instants."""
    calls = counted_steps(monkeypatch)
    t_end = 0.6
    res = run(penetration("impulse", **SCENE_A), t_end, solver="exact", rtol=1e-8)
    assert len(res.events) == 5 * 8             # 8 cycles (the blow at t_end is not applied)
    assert calls["n"] <= len(res.events) + 1
    cap = 0.1 / 112.5
    assert np.unique(res.t).size >= t_end / cap


def test_dense_output_against_closed_form():
    """20001 output instants over 0.5 s of scene A (7 blows, 35 events), each taken
    from the closed form between events: x3, x3' and x4 equal the independent
    event-driven closed form to 1e-12 of their largest magnitude."""
    T, t_end = 1 / SCENE_A["f"], 0.5
    grid = np.linspace(0.0, t_end, 20001)
    res = run(penetration("impulse", **SCENE_A), t_end, solver="exact", rtol=1e-8,
              t_eval=grid)
    ref = SceneAExact(M1, SCENE_A["k3"], SCENE_A["D"], c3(SCENE_A["zeta"], SCENE_A["k3"])).run(
        t_end, impulses=[(n * T, SCENE_A["I"]) for n in range(1, 8)])
    assert len(guard_events(res)) == 28
    X, V, X4 = ref.evaluate(grid)
    for name, want in (("bit.s", X), ("bit.v", V), ("medium.plug.s", X4)):
        got = on_grid(res, name, grid)
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max(), name


def test_restart_offset_released_inside_one_advance():
    """A ball (c = 0) pushed by a constant force onto a Kelvin-Voigt contact leaves it
    at the contact surface; the loop shifts 'touch' by its band (1e-7 m at rtol 1e-6)
    at that restart.  The flight out and back is one advance of the solver, so the
    shift must be dropped inside it, once the gap exceeds the band: the ball then
    touches again after exactly 2 v / a (a parabola), not a band early."""
    m, k, F, v0, gap = 0.5, 2e5, 50.0, 2.0, 1e-3
    mass = vl.Mass("ball", m=m)
    contact = vl.KelvinVoigtContact("contact", k=k, c=0.0, g=gap, law="linear")
    wall = vl.Fixed("wall")
    push = vl.Force("push", F=F)
    model = vl.assemble(vl.System("bounce", components=[mass, contact, wall, push],
                                  connections=[
        vl.connect(mass.flange_b, contact.flange_a, push.flange),
        vl.connect(contact.flange_b, wall.flange)]))
    res = vl.simulate(model, 0.05, init={"ball.s": 0.0, "ball.v": v0}, solver="exact",
                      rtol=1e-6, atol=1e-8)
    ev = [e for e in res.events if e.kind == "guard"]
    assert [e.guard for e in ev][:3] == ["touch", "separate", "touch"]
    a = F / m
    v_sep = -ev[1].state_after["ball.v"]
    assert v_sep > 1.0
    flight = 2 * v_sep / a
    assert ev[2].t - ev[1].t == pytest.approx(flight, rel=1e-11)


# ------------------------------------------------------------- scene A, four excitations vs IDA
CASES = {
    "impulse": (dict(I=600.0, f=15.0, D=1.4e5, zeta=0.5), 0.5),
    "pulse": (dict(F0=3e5, tau=0.002, f=20.0), 0.3),
    # the force pulls the bit off the medium every cycle; the plug slips at the peaks
    "sine": (dict(F0=1.2e5, f=30.0, W=6.5e4, zeta=0.1), 0.3),
    # through the resonance at 112.5 Hz
    "sweep": (dict(F0=2e4, f0=90.0, rate=100.0, W=6.5e4, zeta=0.1), 0.25),
}


@pytest.mark.slow
@pytest.mark.parametrize("excitation", sorted(CASES))
def test_scene_a_against_ida(excitation):
    """x3, x4 on a grid and every event time agree with IDA at rtol 1e-10."""
    params, t_end = CASES[excitation]
    model = penetration(excitation, **params)
    grid = np.linspace(0.0, t_end, 801)
    ida = run(model, t_end, rtol=1e-10, atol=1e-13, t_eval=grid)
    ex = run(model, t_end, t_eval=grid, **EXACT)
    assert len(guard_events(ida)) >= 4
    assert [e[1:] for e in guard_events(ex)] == [e[1:] for e in guard_events(ida)]
    dt = np.abs(np.array([e[0] for e in guard_events(ex)])
                - np.array([e[0] for e in guard_events(ida)]))
    # IDA finds a touch from rest (the pulse's bit resting on the medium) when the
    # penetration reaches its tolerance band, sqrt(2 band / a) ~ 1e-8 s late
    slack = np.array([1e-7 if e[2] == "touch" else 1e-8 for e in guard_events(ida)])
    assert np.all(dt <= slack), dt.max()
    for name in ("bit.s", "medium.plug.s"):
        a, b = on_grid(ida, name, grid), on_grid(ex, name, grid)
        assert np.abs(a - b).max() <= 1e-6 * np.abs(a).max(), name


# ------------------------------------------------------------------ damping at and above critical
@pytest.mark.parametrize("zeta", [1.0, 1.01])
def test_critical_damping_closed_form(zeta):
    """One impulse on the bit resting on the medium (W = 0): it never separates nor
    yields (peak force ~ 260 N << D), and follows the damped oscillator."""
    I, T, t_end = 1.0, 0.1, 0.19
    model = penetration("impulse", I=I, f=1 / T, zeta=zeta)
    grid = np.linspace(T, t_end, 500)
    res = run(model, t_end, t_eval=grid, **EXACT)
    assert [e.guard for e in res.events if e.kind == "guard"] in (["touch"], [])
    w = math.sqrt(K3 / M1)
    v0 = I / M1
    s = grid - T
    if zeta == 1.0:
        x = v0 * s * np.exp(-w * s)
    else:
        root = w * math.sqrt(zeta ** 2 - 1)
        r1, r2 = -zeta * w + root, -zeta * w - root
        x = v0 / (r1 - r2) * (np.exp(r1 * s) - np.exp(r2 * s))
    got = on_grid(res, "bit.s", grid)
    np.testing.assert_allclose(got, x, rtol=0, atol=1e-12 * np.abs(x).max())
    assert np.all(on_grid(res, "medium.plug.s", grid) == 0.0)


# ----------------------------------------------------------------------- plain linear networks
def oscillator(force=None):
    mass = vl.Mass("mass", m=2.0)
    spring = vl.Spring("spring", k=800.0)
    wall = vl.Fixed("wall")
    comps = [mass, spring, wall]
    node = [mass.flange_b, spring.flange_a]
    if force is not None:
        comps.append(force)
        node.append(force.flange)
    return vl.assemble(vl.System("osc", components=comps, connections=[
        vl.connect(*node), vl.connect(spring.flange_b, wall.flange)]))


def test_free_oscillator():
    w = math.sqrt(800.0 / 2.0)
    t = np.linspace(0, 3.0, 700)
    res = vl.simulate(oscillator(), 3.0, init={"mass.s": 0.01, "mass.v": -0.3}, t_eval=t,
                      **EXACT)
    want = 0.01 * np.cos(w * t) - 0.3 / w * np.sin(w * t)
    np.testing.assert_allclose(on_grid(res, "mass.s", t), want, rtol=0, atol=1e-12 * 0.02)


def test_long_advance_returns_every_max_windows(monkeypatch):
    """8000 periods without an event: 160 000 grid steps of h = 2^-6 s, 2500 blocks
    of WINDOW = 64 steps.  The windows grow from one block, doubling while none
    holds a root, to WINDOW_GROWTH = 8 blocks; the solver returns to the loop (which
    checks for an interrupt at each return) once MAX_WINDOWS = 1000 blocks are
    scanned: 3 returns, as when every window was one block (the time between
    returns and the windows kept per return stay bounded).  The phase w t reaches
    5e4 rad, whose rounding (5.5e-12) bounds the comparison with cos/sin."""
    from vibrolib.solvers import exact as exact_module
    calls = counted_steps(monkeypatch)
    scanned = []
    scan = exact_module.ExactSolver._scan_window

    def counted_scan(self, tau_stop):
        blocks = scan(self, tau_stop)
        scanned.append(blocks)
        return blocks

    monkeypatch.setattr(exact_module.ExactSolver, "_scan_window", counted_scan)
    w, T = math.sqrt(400.0), 2500.0
    t = np.linspace(0, T, 5001)
    res = vl.simulate(oscillator(), T, init={"mass.s": 0.01, "mass.v": -0.3}, t_eval=t,
                      **EXACT)
    assert sum(scanned) == 2500 and max(scanned) == exact_module.WINDOW_GROWTH
    assert scanned[:4] == [1, 2, 4, 8]
    assert calls["n"] == 3 == math.ceil(2500 / exact_module.MAX_WINDOWS)
    want = 0.01 * np.cos(w * t) - 0.3 / w * np.sin(w * t)
    np.testing.assert_allclose(on_grid(res, "mass.s", t), want, rtol=0, atol=1e-11 * 0.02)


def test_sine_forced_oscillator():
    """From rest: x = F0 / (m (w^2 - W^2)) (sin W t - (W / w) sin w t)."""
    F0, f = 5.0, 1.7
    Om, w = 2 * math.pi * f, math.sqrt(400.0)
    t = np.linspace(0, 4.0, 900)
    res = vl.simulate(oscillator(vl.Sine("drive", F0=F0, f=f)), 4.0, t_eval=t, **EXACT)
    want = F0 / (2.0 * (w ** 2 - Om ** 2)) * (np.sin(Om * t) - Om / w * np.sin(w * t))
    np.testing.assert_allclose(on_grid(res, "mass.s", t), want, rtol=0,
                               atol=1e-12 * np.abs(want).max())


def test_three_mass_chain_against_expm():
    """wall -k1- m1 -k2,c2- m2 -k3- m3 under a constant force on m3."""
    m, k, c, F = (1.0, 2.0, 0.5), (1e4, 2e4, 5e3), 3.0, 10.0
    masses = [vl.Mass(f"m{i + 1}", m=m[i]) for i in range(3)]
    s1 = vl.Spring("s1", k=k[0])
    s2 = vl.SpringDamper("s2", k=k[1], c=c)
    s3 = vl.Spring("s3", k=k[2])
    wall = vl.Fixed("wall")
    push = vl.Force("push", F=F)
    model = vl.assemble(vl.System("chain", components=[*masses, s1, s2, s3, wall, push],
                                  connections=[
        vl.connect(wall.flange, s1.flange_a), vl.connect(s1.flange_b, masses[0].flange_a),
        vl.connect(masses[0].flange_b, s2.flange_a), vl.connect(s2.flange_b, masses[1].flange_a),
        vl.connect(masses[1].flange_b, s3.flange_a), vl.connect(s3.flange_b, masses[2].flange_a),
        vl.connect(masses[2].flange_b, push.flange)]))
    t = np.linspace(0, 0.5, 400)
    init = {"m1.s": 1e-3, "m2.v": 0.2}
    res = vl.simulate(model, 0.5, init=init, t_eval=t, **EXACT)
    # first-order system in (s1, s2, s3, v1, v2, v3) and a constant-force state
    A = np.zeros((7, 7))
    A[0:3, 3:6] = np.eye(3)
    A[3, 0], A[3, 1], A[3, 3], A[3, 4] = -(k[0] + k[1]), k[1], -c, c
    A[4, 0], A[4, 1], A[4, 2], A[4, 3], A[4, 4] = k[1], -(k[1] + k[2]), k[2], c, -c
    A[5, 1], A[5, 2] = k[2], -k[2]
    A[5, 6] = F
    A[3:6] /= np.array(m)[:, None]
    x0 = np.array([1e-3, 0, 0, 0, 0.2, 0, 1.0])
    want = np.array([sla.expm(A * ti) @ x0 for ti in t])
    for i, name in enumerate(["m1.s", "m2.s", "m3.s", "m1.v", "m2.v", "m3.v"]):
        scale = np.abs(want[:, i]).max()
        np.testing.assert_allclose(on_grid(res, name, t), want[:, i], rtol=0,
                                   atol=1e-11 * scale, err_msg=name)


def bouncer(zeta, v0, gap=1e-3):
    m, k = 0.5, 2e5
    mass = vl.Mass("ball", m=m)
    contact = vl.KelvinVoigtContact("contact", k=k, c=2 * zeta * math.sqrt(k * m), g=gap,
                                    law="linear")
    wall = vl.Fixed("wall")
    model = vl.assemble(vl.System("bounce", components=[mass, contact, wall], connections=[
        vl.connect(mass.flange_b, contact.flange_a), vl.connect(contact.flange_b, wall.flange)]))
    return model, m, k


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3])
def test_kelvin_voigt_bounce(zeta):
    v0, gap = 2.0, 1e-3
    model, m, k = bouncer(zeta, v0, gap)
    res = vl.simulate(model, 0.01, init={"ball.s": 0.0, "ball.v": v0}, **EXACT)
    ev = [e for e in res.events if e.kind == "guard"]
    assert [e.guard for e in ev] == ["touch", "separate"]
    w = math.sqrt(k / m)
    wd = w * math.sqrt(1 - zeta ** 2)
    assert ev[0].t == pytest.approx(gap / v0, rel=1e-12)
    assert ev[1].t - ev[0].t == pytest.approx(math.pi / wd, rel=1e-10)
    e = math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
    assert -ev[1].state_after["ball.v"] / v0 == pytest.approx(e, rel=1e-10)
    assert res.final("ball.v") == pytest.approx(-e * v0, rel=1e-10)


def test_grazing_contact_is_found():
    """An oscillator of amplitude A reaches a contact at A (1 - 1e-6): the penetration
    lasts 2 sqrt(2e-6) / w, 1/2000 of a period, well inside one grid step; its
    first instant is arccos(1 - 1e-6) / w after the turning point."""
    A, frac = 0.01, 1e-6
    mass = vl.Mass("mass", m=2.0)
    spring = vl.Spring("spring", k=800.0)
    wall = vl.Fixed("wall")
    contact = vl.KelvinVoigtContact("stop", k=1e3, c=0.0, g=A * (1 - frac), law="linear")
    stop_wall = vl.Fixed("stop_wall")
    model = vl.assemble(vl.System("graze", components=[mass, spring, wall, contact, stop_wall],
                                  connections=[
        vl.connect(mass.flange_b, spring.flange_a, contact.flange_a),
        vl.connect(spring.flange_b, wall.flange), vl.connect(contact.flange_b, stop_wall.flange)]))
    w = math.sqrt(400.0)
    # start at the far side, -A, at rest: the mass reaches +A at t = pi / w
    res = vl.simulate(model, 0.5 * math.pi / w * 2.2, init={"mass.s": -A, "mass.v": 0.0},
                      **EXACT)
    touch = [e for e in res.events if e.guard == "touch"]
    assert touch, "the grazing contact was missed"
    want = (math.pi - math.acos(1 - frac)) / w
    assert touch[0].t == pytest.approx(want, abs=1e-9)


# ------------------------------------------------------------------------- refused networks
def test_nonlinear_friction_refused():
    mass = vl.Mass("block", m=1.0)
    fr = vl.DryFriction("pad", Fs=1.0, Fk=0.8, law="exponential")
    ground = vl.Fixed("ground")
    push = vl.Force("push", F=2.0)
    model = vl.assemble(vl.System("slider", components=[mass, fr, ground, push], connections=[
        vl.connect(mass.flange_b, fr.flange_a, push.flange), vl.connect(fr.flange_b,
                                                                         ground.flange)]))
    with pytest.raises(vl.ParameterError, match=r"solver='exact'.*pad.*use solver='ida'"):
        vl.simulate(model, 0.1, solver="exact")


def test_non_polynomial_force_refused():
    # polynomials in t are accepted (tests/test_exact_ramp.py); t sin(t) is not
    model = oscillator(vl.PrescribedForce("ramp", force=3.0 * vl.t * sp.sin(vl.t)))
    with pytest.raises(vl.ParameterError, match=r"solver='exact'.*ramp.*not a constant, a "
                       r"polynomial, a sine"):
        vl.simulate(model, 0.1, solver="exact")


def test_unknown_solver_lists_exact():
    with pytest.raises(vl.ParameterError, match="exact"):
        vl.simulate(oscillator(), 0.1, solver="exactly")


@pytest.mark.parametrize("case", ["impulse", "sweep"])
def test_grown_windows_find_the_switches_of_one_block_windows(monkeypatch, case):
    """The windows' growth (WINDOW_GROWTH) changes how many grid intervals one
    vectorised scan covers, not the grid or the polynomials: with growth off
    (windows of WINDOW intervals, as before it) the same switches in the same order,
    their instants within 1e-13 s, x3 and x4 within 1e-13 of the motion's scale.
    Blows at 2 Hz on a preloaded medium (a yield and an arrest each, then half a
    second of ringing in contact), and a sweep that is far from resonance most of
    the time (40-200 Hz at 40 Hz/s through 112.5 Hz); in both the windows grow to
    WINDOW_GROWTH blocks."""
    from vibrolib.scenes import SweepPenetration, model_for, parameter_values, run
    from vibrolib.solvers import exact as exact_module
    if case == "impulse":
        from vibrolib.scenes import penetration
        model, t_end = penetration("impulse"), 2.0
        params = dict(f=2.0, I=600.0, W=5e4, zeta=0.05)
        times = np.linspace(0.0, t_end, 4001)
    else:
        model, t_end = model_for(SweepPenetration), 4.0
        params = dict(k3=5e6, rate=40.0, f0=40.0, zeta=0.1, W=6.5e4, F0=1e4, D=1e5)
        times = model.system.output_times(parameter_values(model.system, params), t_end,
                                          per_cycle=16)
    blocks = []
    scan = exact_module.ExactSolver._scan_window
    monkeypatch.setattr(exact_module.ExactSolver, "_scan_window",
                        lambda self, tau_stop: blocks.append(scan(self, tau_stop)) or blocks[-1])
    grown = run(model, t_end, params=params, t_eval=times, solver="exact", rtol=1e-10,
                max_step=0.0)
    assert max(blocks) == exact_module.WINDOW_GROWTH        # the windows did grow
    monkeypatch.setattr(exact_module, "WINDOW_GROWTH", 1)
    plain = run(model, t_end, params=params, t_eval=times, solver="exact", rtol=1e-10,
                max_step=0.0)
    got = [(e.t, e.component, e.guard) for e in grown.events]
    want = [(e.t, e.component, e.guard) for e in plain.events]
    assert [g[1:] for g in got] == [w[1:] for w in want] and len(want) >= 8
    assert max(abs(a[0] - b[0]) for a, b in zip(got, want)) < 1e-13
    scale = max(np.abs(plain["bit.s"]).max(), params.get("D", 1e5) / params.get("k3", 5e6))
    for name in ("bit.s", "medium.plug.s"):
        assert np.abs(on_grid(grown, name, times) - on_grid(plain, name, times)).max() \
            < 1e-13 * scale
