"""MassWithStopAndFriction against closed forms: a spring-loaded mass with viscous and
Coulomb friction (F_Stribeck = 0) thrown into its stops (tests/references/
msl_friction.py's coulomb_oscillator: each phase a damped oscillation, v = 0 from
atan, the stop instants by Brent's method on the closed form); the breakaway at
peak (F_Coulomb + F_Stribeck) under a ramp force; a stop that holds and releases;
the errors for bad stops, bad friction and a start outside the stops."""

import numpy as np
import pytest

import vibrolib as vl
from references.msl_friction import coulomb_oscillator

pytestmark = pytest.mark.filterwarnings("error::vibrolib.DefaultParameterWarning")
K, C, F_C = 500.0, 1.0, 8.0
GRID = np.linspace(0.0, 2.0, 2001)                      # 1 ms, as Modelica's Friction


def spring_loaded(s_fixed, **values):
    """A MassWithStopAndFriction (L = 1 m, stops -0.9 m / 0.9 m: -0.4 <= s <= 0.4 m)
    on a Spring (k = 500 N/m, s_rel0 = 1 m) to a Fixed at s_fixed: the spring is at
    rest at s = s_fixed + 1.5 m."""
    law = dict(m=1.0, L=1.0, smax=0.9, smin=-0.9, F_prop=C, F_Coulomb=F_C, F_Stribeck=0.0,
               fexp=2.0)
    law.update(values)
    body = vl.MassWithStopAndFriction("body", **law)
    spring, wall = vl.Spring("spring", k=K, s_rel0=1.0), vl.Fixed("wall", s0=s_fixed)
    return vl.assemble(vl.System("stop", components=[body, spring, wall], connections=[
        vl.connect(spring.flange_b, body.flange_a), vl.connect(spring.flange_a, wall.flange)]))


def sampled(res, name):
    idx = np.searchsorted(res.t, GRID, side="right") - 1
    assert np.abs(res.t[idx] - GRID).max() < 1e-12
    return res[name][idx]


def compare(res, ref, rest):
    """s, v, f on the grid to 1e-6 of their scales; every switch to 1e-9 s."""
    exp = ref.sample(GRID)
    errors = []
    for name, e, offset in zip(("body.s", "body.v", "body.f"), exp, (rest, 0.0, 0.0)):
        err = np.abs(sampled(res, name) - (e + offset)).max() / np.abs(e + offset).max()
        errors.append(err)
        assert err < 1e-6, (name, err)
    got = [(e.t, e.guard) for e in res.events if e.component == "body"]
    assert [g for _, g in got] == [n for _, n in ref.events]
    np.testing.assert_allclose([t for t, _ in got], [t for t, _ in ref.events], rtol=0,
                               atol=1e-9)
    return errors


def test_thrown_into_the_left_stop_bounces_off_rings_and_sticks():
    """From s = 0 at -5 m/s (rest position -0.25 m): the left stop at 0.061 s, pulled off
    it at once (k 0.15 m = 75 N > 8.008 N), then half periods of pi / wd, each losing
    2 F_C / k = 0.032 m of amplitude, until |k x| <= 1.001 F_C."""
    res = vl.simulate(spring_loaded(-1.75), 2.0, init={"body.s": 0.0, "body.v": -5.0},
                      t_eval=GRID, rtol=1e-10, atol=1e-12)
    ref = coulomb_oscillator(1.0, K, C, F_C, 1.001 * F_C, 0.25, -5.0, 2.0,
                             stops=(-0.4 + 0.25, 0.4 + 0.25))
    compare(res, ref, -0.25)
    names = [n for _, n in ref.events]
    assert names[:2] == ["hit_min", "breakaway"] and names[-1] == "stop"
    assert names.count("stop") >= 4                     # it rings before it sticks
    hit = [e for e in res.events if e.guard == "hit_min"][0]
    assert hit.state_after["body.s"] == -0.4 and hit.state_after["body.v"] == 0.0
    final = res.final("body.s")
    assert abs(K * (final + 0.25)) <= 1.001 * F_C
    assert res.final("body.f") == pytest.approx(-K * (final + 0.25), rel=1e-9)
    assert res.mode_codes("body")[int(res["body.mode"][-1])] == "stuck"


def test_held_by_the_right_stop():
    """Spring at rest at s = 0.6 m, beyond the right stop (0.4 m): the mass flies into
    it and stays, the holding force f = k (0.6 - 0.4) = 100 N; mode stop_max."""
    res = vl.simulate(spring_loaded(-0.9), 2.0, init={"body.s": 0.0, "body.v": 0.0},
                      t_eval=GRID, rtol=1e-10, atol=1e-12)
    ref = coulomb_oscillator(1.0, K, C, F_C, 1.001 * F_C, -0.6, 0.0, 2.0,
                             stops=(-0.4 - 0.6, 0.4 - 0.6))
    compare(res, ref, 0.6)
    assert [n for _, n in ref.events] == ["breakaway", "hit_max"]
    held = res.t > ref.events[-1][0] + 1e-6
    np.testing.assert_array_equal(res["body.s"][held], 0.4)
    np.testing.assert_allclose(res["body.f"][held], 100.0, rtol=1e-12)
    assert res.mode_codes("body")[int(res["body.mode"][-1])] == "stop_max"


def ramp(F, **values):
    body = vl.MassWithStopAndFriction("body", m=2.0, L=0.5, smax=1.0, smin=-1.0, F_prop=1.0,
                                      F_Coulomb=5.0, F_Stribeck=10.0, fexp=2.0, **values)
    push = vl.PrescribedForce("push", force=F)
    return vl.assemble(vl.System("ramp", components=[body, push],
                                 connections=[vl.connect(push.flange, body.flange_b)]))


@pytest.mark.parametrize("peak", [None, 1.0, 1.2])
def test_breakaway_at_peak_times_the_static_force(peak):
    """F = 10 t N from rest: stuck (f = F) until F = peak 15 N, at t = 1.5 peak s
    (default peak 1.001, Modelica's f0_max); then m v' = F - (F_prop v + 5 + 10 e^(-2 v))."""
    values = {} if peak is None else {"peak": peak}
    res = vl.simulate(ramp(10 * vl.t, **values), 2.0, rtol=1e-10, atol=1e-12)
    want = 1.5 * (1.001 if peak is None else peak)
    brk = [e for e in res.events if e.guard == "breakaway"]
    assert len(brk) == 1 and brk[0].t == pytest.approx(want, abs=1e-9)
    stuck = res.t < want - 1e-6
    np.testing.assert_allclose(res["body.f"][stuck], 10 * res.t[stuck], rtol=1e-9, atol=1e-9)
    assert np.all(res["body.v"][stuck] == 0.0)
    # just after breakaway the acceleration is (F - 15) / m: 10 (t - 1.5) / 2
    at = np.flatnonzero(res.t == brk[0].t)[-1]            # the instant, after the switch
    assert res["body.a"][at] == pytest.approx((10 * brk[0].t - 15.0) / 2.0, abs=1e-6)
    assert np.all(res["body.v"][res.t > brk[0].t] > 0)


def test_released_from_the_stop_by_a_pull_above_the_breakaway_force():
    """At rest on the right stop pushed by F = 20 - 10 t N: held (f = F) until the pull
    -F exceeds 1.001 x 15 N at t = (20 + 15.015) / 10 s; never leaves into the stop."""
    model = ramp(20 - 10 * vl.t)
    res = vl.simulate(model, 4.0, init={"body.s": 0.75, "body.v": 0.0}, rtol=1e-10,
                      atol=1e-12)
    assert res.mode_codes("body")[int(res["body.mode"][0])] == "stop_max"
    leave = [e for e in res.events if e.component == "body"]
    assert [e.guard for e in leave] == ["breakaway_neg"]
    assert leave[0].t == pytest.approx(3.5015, abs=1e-9)
    held = res.t < 3.5
    np.testing.assert_array_equal(res["body.s"][held], 0.75)
    np.testing.assert_allclose(res["body.f"][held], 20 - 10 * res.t[held], rtol=1e-9,
                               atol=1e-9)
    assert res.final("body.v") < 0


def test_bad_stops_friction_and_start_are_refused():
    with pytest.raises(vl.ParameterError, match=r"MassWithStopAndFriction 'b'.*closer than "
                       r"the length L = 2 m; smax - smin must be >= L"):
        vl.MassWithStopAndFriction("b", m=1.0, L=2.0, smax=0.5, smin=-0.5, F_prop=1.0,
                                   F_Coulomb=1.0, F_Stribeck=0.0, fexp=1.0)
    with pytest.raises(vl.ParameterError, match=r"F_Coulomb \+ F_Stribeck = 0 N"):
        vl.MassWithStopAndFriction("b", m=1.0, smax=1.0, smin=-1.0, F_prop=1.0,
                                   F_Coulomb=0.0, F_Stribeck=0.0, fexp=1.0)
    with pytest.raises(vl.ParameterError, match=r"parameter peak = 0.9 is out of range; "
                       r"valid: >= 1"):
        vl.MassWithStopAndFriction("b", m=1.0, smax=1.0, smin=-1.0, F_prop=1.0,
                                   F_Coulomb=1.0, F_Stribeck=0.0, fexp=1.0, peak=0.9)
    with pytest.raises(vl.InitializationError, match=r"MassWithStopAndFriction 'body': "
                       r"starts at s = 0.5 m.*valid: -0.4 <= s <= 0.4 m"):
        vl.simulate(spring_loaded(-1.75), 1.0, init={"body.s": 0.5})
    with pytest.raises(vl.InitializationError, match=r"moving into one"):
        vl.simulate(spring_loaded(-1.75), 1.0, init={"body.s": 0.4, "body.v": 1.0})


def test_modelica_names_and_default_warning():
    with pytest.warns(vl.DefaultParameterWarning, match=r"law parameter F_Stribeck"):
        vl.MassWithStopAndFriction("b", m=1.0, smax=1.0, smin=-1.0, F_prop=1.0,
                                   F_Coulomb=1.0, fexp=1.0)
    with pytest.raises(vl.ParameterError, match=r"unknown parameter 'c'.*same names here"):
        vl.MassWithStopAndFriction("b", c=1.0)


def test_energy_balance_with_the_plastic_impact():
    """Energy at the start (1/2 m v0^2 + 1/2 k x0^2, 12.5 + 15.625 J) = energy at the end
    + the friction losses (integral of lossPower = f v >= 0) + the kinetic energy the
    stop destroys (1/2 m v^2 just before it).  The integral by the trapezoidal rule on
    a 0.1 ms grid: to 1e-5 of the energy (measured 1.8e-7: 11.43 J friction, 16.70 J
    impact)."""
    grid = np.linspace(0.0, 1.2, 12001)
    res = vl.simulate(spring_loaded(-1.75), 1.2, init={"body.s": 0.0, "body.v": -5.0},
                      t_eval=grid, rtol=1e-10, atol=1e-12)
    loss = res["body.lossPower"]
    assert loss.min() >= -1e-9
    np.testing.assert_allclose(loss, res["body.f"] * res["body.v"], rtol=1e-12, atol=1e-12)
    t = res.t
    # an event instant is stored twice (before, after): its zero-width pair adds nothing
    friction = float(np.sum(np.diff(t) * (loss[1:] + loss[:-1]) / 2))
    hit = [e for e in res.events if e.guard == "hit_min"][0]
    impact = 0.5 * hit.state_before["body.v"] ** 2
    x_end = res.final("body.s") + 0.25
    start, end = 0.5 * 5.0 ** 2 + 0.5 * K * 0.25 ** 2, 0.5 * K * x_end ** 2
    assert impact > 1.0
    assert start == pytest.approx(end + friction + impact, rel=1e-5)
