"""Forced failures keep what was computed (issue 5, items 2-3, Python API).

A run that fails or is stopped -- step budget, wall-clock budget, a numeric
failure of the model's functions, a finite-time blow-up, chattering, a
non-finite guard, Ctrl-C -- must

* with ``on_failure="return"``: return a :class:`~vibrolib.Result` with
  ``success`` False, ``status`` "failed" (or "interrupted" for Ctrl-C), a
  ``message`` that says what happened, and everything computed up to the
  failure: the trajectory (``result.t`` non-empty and non-decreasing; event
  instants appear twice) and the event log, equal to that of a full run up to
  the failure time;
* with ``on_failure="raise"``: raise a :class:`~vibrolib.SimulationError`
  subclass whose ``result`` attribute is that same partial result.

Solver failures must be explained: the time, the modes of the hybrid
components ("Modes: ...") and the component whose equation failed.  A guard
that becomes NaN must stop the run with a message naming the guard, never
silently stop detecting switches.

The hybrid reference is the paper's scene A (bit, Prandtl medium, dashpot,
impulse train), built here from components.
"""

import math
import os
import re
import signal

import numpy as np
import pytest
import sympy as sp
from scipy.special import ellipk

import vibrolib as vl
from vibrolib.components.base import FALLING, RISING, Guard, Mode, Parameter, Variable, der
from vibrolib.components.ports import PartialOneFlange
from vibrolib.errors import BudgetExceededError, SimulationInterrupted
from vibrolib.solvers.schedule import rounding


def both(*parts):
    """Regex matching a message that contains every one of ``parts`` (any order)."""
    return "(?s)" + "".join(f"(?=.*{p})" for p in parts)


# ----------------------------------------------------------------------------- builders
def build(components, connections):
    return vl.assemble(vl.System("net", components=components, connections=connections))


def scene_a(extra_force=None):
    """Scene A: a bit (10 kg) on a Prandtl medium (k = 5e6 N/m, D = 1e5 N) with a
    dashpot (zeta = 0.5), struck every 10 ms by a 600 N s blow.  Every period has
    five events: impulse, touch, yield, arrest, separate.  ``extra_force`` is an
    optional force expression on the bit."""
    m1, k3, D, zeta, I = 10.0, 5e6, 1e5, 0.5, 600.0
    c3 = 2 * zeta * math.sqrt(k3 * m1)
    bit = vl.Mass("bit", m=m1)
    medium = vl.PrandtlPlug("medium", k=k3, D=D)
    rock = vl.Fixed("rock")
    dashpot = vl.Dashpot("dashpot", c=c3)
    blow = vl.ImpulseTrain("blow", I=I, T=0.01)
    comps = [bit, medium, rock, dashpot, blow]
    at_bit = [bit.flange_b, medium.flange_a, dashpot.flange_a, blow.flange]
    if extra_force is not None:
        push = vl.PrescribedForce("push", force=extra_force(bit))
        comps.append(push)
        at_bit.append(push.flange)
    return build(comps, [vl.connect(*at_bit),
                         vl.connect(medium.flange_b, rock.flange, dashpot.flange_b)])


@pytest.fixture(scope="module")
def model_a():
    return scene_a()


@pytest.fixture(scope="module")
def full_a(model_a):
    """The reference: a complete run of scene A over 0.105 s (eleven blows; t_end is
    not a multiple of the period, see test_t_end_a_rounding_error_after_an_impulse)."""
    res = vl.simulate(model_a, 0.105)
    assert res.success and len(res.events) == 49
    return res


def assert_partial(res, status="failed"):
    """The common shape of a partial result."""
    assert isinstance(res, vl.Result)
    assert res.success is False
    assert res.status == status
    assert res.message
    assert isinstance(res.error, vl.SimulationError)
    assert res.error.result is res
    assert res.t.size > 1
    assert np.all(np.diff(res.t) >= 0), "time must be non-decreasing"
    assert res.t[0] == res.t_start
    assert res.t[-1] < res.t_end


def same_events(partial, full, until, strict=False):
    """The partial event log equals the full run's log up to ``until`` (before it,
    if ``strict``)."""
    def keep(e):
        return e.t < until if strict else e.t <= until
    ref = [e for e in full.events if keep(e)]
    got = [e for e in partial.events if keep(e)]
    assert len(got) == len(ref) > 0
    for a, b in zip(got, ref):
        assert (a.component, a.guard, a.kind, a.mode_before, a.mode_after) == \
            (b.component, b.guard, b.kind, b.mode_before, b.mode_after)
        assert a.t == pytest.approx(b.t, rel=1e-9, abs=1e-12)
        assert a.state_before.keys() == b.state_before.keys()
        for key in a.state_after:
            assert a.state_after[key] == pytest.approx(b.state_after[key], rel=1e-6,
                                                       abs=1e-9)


def failure_time(message):
    """The time a failure message reports (``t = 0.0163 s``)."""
    found = re.search(r"t = ([-+0-9.eE]+) s", message)
    assert found, f"no time in the message: {message}"
    return float(found.group(1))


# ============================================================================ step budget
def test_step_budget_returns_the_partial_run(model_a, full_a):
    """max_steps with on_failure="return": a failed Result that names the budget and
    holds the trajectory and the event log computed so far, identical to the full
    run's up to the failure."""
    res = vl.simulate(model_a, 0.105, max_steps=700, on_failure="return")
    assert_partial(res)
    assert isinstance(res.error, BudgetExceededError)
    assert re.search(r"step budget of 700 steps", res.message)
    t_fail = res.t[-1]
    assert failure_time(res.message) == pytest.approx(t_fail, rel=1e-5)
    assert 0.01 < t_fail < 0.105
    assert res.stats.steps == 700
    same_events(res, full_a, t_fail)
    # the trajectory too: same points as the full run up to the failure
    n = res.t.size
    np.testing.assert_array_equal(res.t, full_a.t[:n])
    np.testing.assert_allclose(res["bit.s"], full_a["bit.s"][:n], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["medium.plug.s"], full_a["medium.plug.s"][:n], rtol=0,
                               atol=1e-12)


def test_step_budget_raises_with_the_same_partial_result(model_a):
    """on_failure="raise": BudgetExceededError (a SimulationError) carrying the same
    partial result as on_failure="return"."""
    returned = vl.simulate(model_a, 0.105, max_steps=700, on_failure="return")
    with pytest.raises(BudgetExceededError, match=r"step budget of 700 steps.*t = ") as info:
        vl.simulate(model_a, 0.105, max_steps=700)
    res = info.value.result
    assert isinstance(info.value, vl.SimulationError)
    assert_partial(res)
    np.testing.assert_array_equal(res.t, returned.t)
    assert [(e.t, e.component, e.guard) for e in res.events] == \
        [(e.t, e.component, e.guard) for e in returned.events]


def test_failure_types_are_exported():
    """The failure types a user catches are reachable as vl.BudgetExceededError and
    vl.SimulationInterrupted, like vl.ChatteringError."""
    assert vl.BudgetExceededError is BudgetExceededError
    assert vl.SimulationInterrupted is SimulationInterrupted
    assert issubclass(vl.ChatteringError, vl.SimulationError)


# ============================================================================ wall clock
def test_wall_clock_budget_returns_the_partial_run(model_a):
    """max_wall_time on a long hybrid run: stopped by the budget, with the partial
    trajectory equal to a full run's up to where it stopped (no claim on how far it
    got in that time: machines here are loaded)."""
    res = vl.simulate(model_a, 100.0, max_wall_time=1.0, on_failure="return")
    assert_partial(res)
    assert isinstance(res.error, BudgetExceededError)
    assert re.search(r"wall-clock budget of 1 s", res.message)
    t_fail = res.t[-1]
    assert 0.0 < t_fail < 100.0
    full = vl.simulate(model_a, t_fail + 0.02, t_eval=[t_fail])
    # the output instant, or an event instant within the loop's rounding of it (1e-13
    # s: an output instant that close after an event is the event's; the run may stop
    # one short step after an event, whose instant the full run finds 1e-16 s apart)
    at = np.flatnonzero(np.abs(full.t - t_fail) <= rounding(t_fail))
    assert at.size and res.final("bit.s") == pytest.approx(full["bit.s"][at[-1]], rel=1e-6,
                                                           abs=1e-9)
    # the events before the stop (a loaded machine can stop the run at the instant
    # of its first event, which then has nothing before it to compare)
    if any(e.t < t_fail for e in res.events):
        same_events(res, full, t_fail, strict=True)


def test_wall_clock_budget_raises(model_a):
    with pytest.raises(BudgetExceededError, match="wall-clock budget") as info:
        vl.simulate(model_a, 100.0, max_wall_time=0.2)
    assert_partial(info.value.result)
    assert info.value.result.events


# ============================================================================ numeric failures
def contact_model(force):
    """bit on a spring to the rock, a far contact (stays open) and a prescribed force
    ``force(bit)``: a hybrid model whose failure message must list the modes."""
    bit, rock, spring = vl.Mass("bit", m=1.0), vl.Fixed("rock"), vl.Spring("spring", k=1.0)
    contact = vl.KelvinVoigtContact("contact", k=1e5, c=10.0, g=100.0)
    wall = vl.Fixed("wall", s0=0.0)
    push = vl.PrescribedForce("push", force=force(bit))
    return build([bit, rock, spring, contact, wall, push],
                 [vl.connect(rock.flange, spring.flange_a),
                  vl.connect(spring.flange_b, bit.flange_a, push.flange, contact.flange_a),
                  vl.connect(contact.flange_b, wall.flange)])


def test_square_root_of_negative_argument():
    """PrescribedForce sqrt(1 - s) + 1 pushes the bit past s = 1, where the force is
    not defined: a SimulationError with the time, the modes and the component whose
    equation failed, and the partial result up to there."""
    model = contact_model(lambda bit: sp.sqrt(1 - bit.s) + 1)
    with pytest.raises(vl.SimulationError,
                       match=both(r"t = [0-9.]+ s", r"Modes: contact=open", "push")) as info:
        vl.simulate(model, 5.0)
    res = info.value.result
    assert_partial(res)
    assert failure_time(str(info.value)) == pytest.approx(res.t[-1], rel=1e-6)
    assert np.all(res["bit.s"] <= 1.0)
    assert res.final("bit.s") > 0.9


def test_square_root_failure_returned():
    model = contact_model(lambda bit: sp.sqrt(1 - bit.s) + 1)
    res = vl.simulate(model, 5.0, on_failure="return")
    assert_partial(res)
    assert re.search(both("Modes: contact=open", "push"), res.message)


def test_logarithm_of_negative_argument_names_the_component():
    """log(s) for s <= 0 fails inside the residual at a trial point; the message must
    still name the component whose equation failed (today: "equations: none found")."""
    bit = vl.Mass("bit", m=1.0)
    push = vl.PrescribedForce("push", force=sp.log(bit.s))
    model = build([bit, push], [vl.connect(bit.flange_a, push.flange)])
    with pytest.raises(vl.SimulationError, match=both(r"t = [0-9.]+ s", "Modes:",
                                                       "PrescribedForce 'push'")) as info:
        vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0})
    assert_partial(info.value.result)


def test_fractional_power_of_negative_argument():
    """s**1.5 for s < 0 is complex in Python: the residual cannot be stored, which
    must be a SimulationError naming the component -- today it escapes as TypeError."""
    bit = vl.Mass("bit", m=1.0)
    push = vl.PrescribedForce("push", force=bit.s ** 1.5)
    model = build([bit, push], [vl.connect(bit.flange_a, push.flange)])
    with pytest.raises(vl.SimulationError, match=both("Modes:", "push")) as info:
        vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0})
    assert_partial(info.value.result)


def test_finite_time_blow_up():
    """m s'' = 1e6 s^3 from s = 0.01 reaches infinity at t* = K(1/sqrt 2) /
    (sqrt(2) s0 sqrt(k/2)) = 0.18541 s: the run fails there, naming the force, with
    the trajectory up to the blow-up."""
    bit = vl.Mass("bit", m=1.0)
    push = vl.PrescribedForce("push", force=1e6 * bit.s ** 3)
    model = build([bit, push], [vl.connect(bit.flange_a, push.flange)])
    s0, k = 0.01, 1e6
    t_star = ellipk(0.5) / math.sqrt(2) / (s0 * math.sqrt(k / 2))
    res = vl.simulate(model, 1.0, init={"bit.s": s0}, on_failure="return")
    assert_partial(res)
    assert re.search(both(r"t = [0-9.]+ s", "Modes:", "push"), res.message)
    assert failure_time(res.message) == pytest.approx(t_star, rel=1e-3)
    assert res.final("bit.s") > 100 * s0


@pytest.mark.parametrize("case", ["sqrt", "blow-up"])
def test_solver_failure_message_gives_the_step_size(case):
    """Issue 5 item 2: a solver failure names the time, the modes, the step size and
    the equation.  Today the step size is missing after a numeric error (sqrt) and
    after a collapse (the last step rounds to 0, so "Last step size" is skipped)."""
    if case == "sqrt":
        model = contact_model(lambda bit: sp.sqrt(1 - bit.s) + 1)
        init = {}
    else:
        bit = vl.Mass("bit", m=1.0)
        push = vl.PrescribedForce("push", force=1e6 * bit.s ** 3)
        model = build([bit, push], [vl.connect(bit.flange_a, push.flange)])
        init = {"bit.s": 0.01}
    res = vl.simulate(model, 5.0, init=init, on_failure="return")
    assert_partial(res)
    assert re.search(r"step size:? (of )?[0-9.]+(e[-+]?[0-9]+)? s", res.message), res.message
    # every step that advanced stored once (a collapse takes steps that do not),
    # every step counted (also those of a batch that failed)
    assert res.events == [] and np.all(np.diff(res.t) > 0)
    assert res.stats.steps >= res.t.size - 1 > 100
    if case == "sqrt":
        assert res.stats.steps == res.t.size - 1


def test_solver_failure_mid_run_keeps_the_event_log():
    """A force defined only for t < 0.025 s on scene A: the run fails during the second
    blow, keeping the nine events so far (five of the first blow, four of the second),
    equal to those of the run without the failure."""
    model = scene_a(extra_force=lambda bit: 1e-9 * sp.sqrt(0.025 - vl.t))
    res = vl.simulate(model, 0.1, on_failure="return")
    assert_partial(res)
    assert re.search(both("Modes:", "medium.spring=", "medium.plug=", "push"), res.message)
    assert failure_time(res.message) == pytest.approx(0.025, abs=1e-3)
    reference = vl.simulate(scene_a(), 0.0245)
    same_events(res, reference, 0.0245)
    assert len(res.events) == 9


def test_t_end_a_rounding_error_after_an_impulse():
    """ImpulseTrain(T=0.01) blows at 0.01 + 9 * 0.01 = 0.09999999999999999 s; with
    t_end = 0.1 the run used to restart one ulp before t_end, where IDA refuses the step
    ("tout too close to t0", flag -60, unknown to scikit-sundae: KeyError -60 escaped
    simulate()).  The run must end normally at t_end, the blow at t_end (within
    rounding) not applied, like any event at t_end."""
    bit, spring, rock = vl.Mass("bit", m=1.0), vl.Spring("spring", k=100.0), vl.Fixed("rock")
    blow = vl.ImpulseTrain("blow", I=1.0, T=0.01)
    model = build([bit, spring, rock, blow], [vl.connect(rock.flange, spring.flange_a),
                                              vl.connect(spring.flange_b, bit.flange_a,
                                                         blow.flange)])
    for t_end in (0.07, 0.1):
        res = vl.simulate(model, t_end, on_failure="return")
        assert res.success, res.message
        assert res.t[-1] == t_end
        assert len(res.events) == round(t_end / 0.01) - 1


# ============================================================================ chattering
class BouncingBall(PartialOneFlange):
    """A ball under gravity with rigid impacts at s = 0 (restitution e): the classic
    Zeno model.  From s = 1 m, e = 0.5, the bounces accumulate at
    t_Z = sqrt(2/g) (1 + 2 e / (1 - e)) = 1.3546 s, infinitely many events before."""

    m = Parameter(1.0, "kg", "mass", min=0.0, min_open=True)
    e = Parameter(0.5, "1", "coefficient of restitution", min=0.0, max=1.0)
    g = Parameter(9.81, "m/s2", "gravity")
    s = Variable("m", "height", priority=2)
    v = Variable("m/s", "velocity", priority=2)

    def equations(self):
        return [self.v - der(self.s), self.m * der(self.v) + self.m * self.g - self.flange.f,
                self.flange.s - self.s]

    def modes(self):
        return {"flight": Mode([], [Guard("impact", self.s, FALLING, "flight",
                                          reset={self.v: -self.e * self.v})])}


def test_zeno_bouncing_ball_is_reported_as_chattering():
    """The bounces accumulate at t_Z: a correct run cannot pass t_Z, so simulate()
    must stop there with a ChatteringError naming the component and guard.  Today
    the guard's tolerance offset turns the accumulation into a spurious limit cycle
    (hundreds of bounces 2.5e-4 s apart after t_Z, energy fed by the projection)
    and the run "succeeds"."""
    model = build([BouncingBall("ball")], [])
    t_zeno = math.sqrt(2 / 9.81) * (1 + 2 * 0.5 / (1 - 0.5))
    with pytest.raises(vl.ChatteringError, match=both(r"ball\.impact", "chatter")) as info:
        vl.simulate(model, 1.5, init={"ball.s": 1.0}, max_wall_time=30.0)
    res = info.value.result
    assert_partial(res)
    assert res.events and all(e.guard == "impact" for e in res.events)
    assert res.t[-1] == pytest.approx(t_zeno, abs=1e-3)


def test_zeno_ball_before_the_accumulation_point_is_correct():
    """Up to t = 1.3 s (before t_Z) the bounces are regular: their times follow
    t_n = sqrt(2/g) (1 + 2 sum_{i<n} e^i)."""
    model = build([BouncingBall("ball")], [])
    res = vl.simulate(model, 1.3, init={"ball.s": 1.0}, rtol=1e-10, atol=1e-12)
    assert res.success
    t1 = math.sqrt(2 / 9.81)
    expected = [t1 * (1 + 2 * sum(0.5 ** i for i in range(1, n + 1))) for n in range(5)]
    assert len(res.events) == 5 and expected[-1] < 1.3 < t1 * (1 + 2 * (1 - 0.5 ** 6))
    np.testing.assert_allclose([e.t for e in res.events], expected, rtol=1e-6)


def shaken_friction():
    """A 1 kg block on a dry-friction pad (Fs = 1 N) shaken by 2 N at 50 Hz: stick-slip
    with four switches per period (stop, breakaway, stop, breakaway_neg)."""
    bit, rock = vl.Mass("bit", m=1.0), vl.Fixed("rock")
    friction = vl.DryFriction("friction", Fs=1.0, Fk=0.8, v_s=0.01)
    shaker = vl.Sine("shaker", F0=2.0, f=50.0)
    return build([bit, rock, friction, shaker],
                 [vl.connect(shaker.flange, bit.flange_a, friction.flange_a),
                  vl.connect(friction.flange_b, rock.flange)])


def test_fast_switching_with_a_tight_chatter_limit():
    """chatter=(5, 0.05): more than 5 switches within 50 ms stops the run with a
    ChatteringError naming the most frequent component and guard; the partial
    result keeps the events before the failure instant."""
    model = shaken_friction()
    full = vl.simulate(model, 0.2)
    assert full.success and len(full.events) > 30
    with pytest.raises(vl.ChatteringError,
                       match=both(r"chattering at t = [0-9.]+ s", r"friction\.stop",
                                  r"chatter=\(max_events, window\)")) as info:
        vl.simulate(model, 0.2, chatter=(5, 0.05))
    res = info.value.result
    assert_partial(res)
    same_events(res, full, res.t[-1], strict=True)


def test_chattering_returned():
    res = vl.simulate(shaken_friction(), 0.2, chatter=(5, 0.05), on_failure="return")
    assert_partial(res)
    assert isinstance(res.error, vl.ChatteringError)
    assert "friction.stop" in res.message


def test_switch_that_trips_the_chatter_limit_is_logged():
    """The message counts 6 switches within the window; the partial event log must
    hold all 6 (today the last one, already applied, is dropped)."""
    res = vl.simulate(shaken_friction(), 0.2, chatter=(5, 0.05), on_failure="return")
    found = re.search(r"(\d+) mode switches within ([0-9.e-]+) s", res.message)
    count, window = int(found.group(1)), float(found.group(2))
    t_fail = failure_time(res.message)
    logged = [e for e in res.events if e.kind == "guard" and e.t >= t_fail - window]
    assert len(logged) == count


class Flipper(PartialOneFlange):
    """Two modes whose guards are both always on the firing side: mode selection can
    never settle (a guard that holds on both sides)."""

    def equations(self):
        return [self.flange.f]

    def modes(self):
        return {"up": Mode([], [Guard("go_down", sp.Integer(1), RISING, "down")]),
                "down": Mode([], [Guard("go_up", sp.Integer(1), RISING, "up")])}


def test_mode_selection_that_never_settles():
    bit, flipper = vl.Mass("bit", m=1.0), Flipper("flipper")
    model = build([bit, flipper], [vl.connect(bit.flange_a, flipper.flange)])
    with pytest.raises(vl.ChatteringError, match=both(r"t = 0 s", "does not settle",
                                                      r"flipper\.go_")):
        vl.simulate(model, 1.0, init={"bit.v": 1.0})


# ============================================================================ non-finite guards
class Probe(PartialOneFlange):
    """A sensor-like component with a guard ``fn(flange.s) - level`` (no force)."""

    level = Parameter(0.5, "1", "threshold")

    def __init__(self, name, fn, **values):
        self.fn = fn
        super().__init__(name, **values)

    def equations(self):
        return [self.flange.f]

    def modes(self):
        g = self.fn(self.flange.s) - self.level
        return {"above": Mode([], [Guard("cross", g, FALLING, "below")]),
                "below": Mode([], [Guard("back", g, RISING, "above")])}


def probe_model(fn, level=-1.0):
    bit, probe = vl.Mass("bit", m=1.0), Probe("probe", fn, level=level)
    return build([bit, probe], [vl.connect(bit.flange_a, probe.flange)])


def test_nan_guard_square_root_is_named():
    """Guard sqrt(s) + 1 is never zero while s > 0 and undefined for s < 0 (at t = 1 s
    from s = 1, v = -1): the run must stop there, naming the guard -- not go on with a
    guard that can no longer fire, and not blame an unrelated equation (today the
    message names the residual of Mass 'bit' and no guard)."""
    model = probe_model(sp.sqrt)
    with pytest.raises(vl.SimulationError, match=both(r"probe\.cross", "Probe 'probe'",
                                                       "guard", "Modes: probe=above")) as info:
        vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0})
    res = info.value.result
    assert_partial(res)
    # the partial run ends at the last step before s = 0 (t = 1 s): IDA at most doubles
    # its step in this free motion, so that step ends in (0.5 s, 1 s).  That holds for
    # the Python callbacks, where math.sqrt raises inside the step reaching s < 0; the
    # compiled ones get NaN there, the step completes, and the run halts at its end
    # (t in (1 s, 2 s)): tests/test_ida_compiled.py
    if res.stats.callbacks == "C":
        assert 1.0 < res.t[-1] < 2.0 and res["bit.s"][-1] < 0 < res["bit.s"][-2]
    else:
        assert 0.5 < res.t[-1] < 1.0


def test_nan_guard_logarithm_is_named():
    model = probe_model(sp.log, level=-1e9)
    res = vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0}, on_failure="return")
    assert_partial(res)
    assert re.search(both(r"probe\.cross", "guard"), res.message)


def test_complex_guard_is_named():
    """s**0.5 is complex for s < 0 in Python; today a TypeError escapes simulate()."""
    model = probe_model(lambda s: s ** 0.5)
    res = vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0}, on_failure="return")
    assert_partial(res)
    assert re.search(both(r"probe\.cross", "guard"), res.message)


def test_overflowing_guard_is_named():
    """A guard that overflows to -inf + inf = NaN without any exception is caught by
    the finiteness check and named."""
    model = probe_model(lambda s: sp.exp(1e3 * (1 - s)) - 1.0000001 * sp.exp(1e3 * (1 - s)),
                        level=-1e9)
    res = vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0}, on_failure="return")
    assert_partial(res)
    assert re.search(both(r"probe\.cross", "not finite", "Probe 'probe'"), res.message)


# ============================================================================ mode not compilable
def test_singular_mode_reached_mid_run_returns_the_partial_run():
    """Two equal plugs in series under a ramp force 2 t: both yield at t = 0.5 s,
    where the split of the slip between them is undetermined.  Either assemble()
    reports it, naming both plugs, or the run stops there with a SimulationError
    (partial result kept) -- today an OverDeterminedError escapes simulate() even with
    on_failure="return", and the 0.5 s computed are lost."""
    bit, rock = vl.Mass("bit", m=1.0), vl.Fixed("rock")
    p1, p2 = vl.Plug("plug1", D=1.0), vl.Plug("plug2", D=1.0)
    push = vl.PrescribedForce("push", force=2 * vl.t)
    try:
        model = build([bit, rock, p1, p2, push],
                      [vl.connect(push.flange, bit.flange_a),
                       vl.connect(bit.flange_b, p1.flange_a),
                       vl.connect(p1.flange_b, p2.flange_a),
                       vl.connect(p2.flange_b, rock.flange)])
    except vl.StructuralError as exc:
        assert re.search(both("plug1", "plug2"), str(exc))
        return
    res = vl.simulate(model, 1.0, on_failure="return")
    assert_partial(res)
    assert re.search(both("plug1", "plug2"), res.message)
    assert res.t[-1] == pytest.approx(0.5, abs=1e-3)


# ============================================================================ Ctrl-C
def interrupt_at(t_sim):
    """A progress callback that sends SIGINT once the run has reached ``t_sim`` [s]
    (simulated time: the test does not depend on how loaded the machine is)."""
    sent = []

    def progress(t, t_end):
        if t >= t_sim and not sent:
            sent.append(t)
            os.kill(os.getpid(), signal.SIGINT)
    return progress


def test_ctrl_c_returns_the_partial_run(model_a):
    """SIGINT during a long run with on_failure="return": status "interrupted", the
    trajectory and event log up to the interruption kept.  The signal only sets a
    flag that the loop checks after every integrator return, so the run stops at a
    clean point (it used to be ignored, now and then, until the wall budget)."""
    res = vl.simulate(model_a, 100.0, max_steps=200000, on_failure="return",
                      progress=interrupt_at(0.05))
    assert_partial(res, status="interrupted")
    assert isinstance(res.error, SimulationInterrupted)
    assert "interrupted" in res.message
    assert 0.05 <= res.t[-1] < 100.0         # stopped by the interrupt, not at t_end
    assert len(res.events) >= 5
    full = vl.simulate(model_a, res.t[-1] + 0.02)
    same_events(res, full, res.t[-1], strict=True)


def test_ctrl_c_raises_with_the_partial_result(model_a):
    with pytest.raises(SimulationInterrupted) as info:
        vl.simulate(model_a, 100.0, max_steps=200000, progress=interrupt_at(0.02))
    assert isinstance(info.value, vl.SimulationError)
    assert_partial(info.value.result, status="interrupted")


def test_failure_message_names_the_integrator():
    """A failure says which integrator failed: IDA's own runs "IDA failed at t = ...";
    the same diagnosis for the exact solver does not blame IDA."""
    from vibrolib.solvers.diagnostics import Diagnostics
    from vibrolib.solvers.tolerances import Tolerances

    model = contact_model(lambda bit: sp.sqrt(1 - bit.s) + 1)
    res = vl.simulate(model, 5.0, on_failure="return")
    assert res.message.startswith("IDA failed at t = "), res.message
    p = model.parameter_vector(None)
    mode = model.mode(model.default_key, model.zero_set(p))
    diag = Diagnostics(model, p, Tolerances(1e-8, 1e-10, {}), "the exact solver")
    text = diag.diagnose(mode, 0.5, np.zeros(mode.n), np.zeros(mode.n), "a test")
    assert text.startswith("The exact solver failed at t = 0.5 s: a test."), text
    assert "IDA" not in text


def test_numeric_failure_while_a_guard_is_one_symbol():
    """A slipping plug's arrest guard is the bit's velocity alone (one sympy symbol,
    which substitutes to a Python float, not a sympy number): the diagnosis of a
    numeric failure in that mode evaluated it with ``.evalf()`` and crashed with an
    AttributeError instead of raising the SimulationError that names the push."""
    from networks import D, K3, M1
    bit, rock = vl.Mass("bit", m=M1), vl.Fixed("rock")
    plug = vl.PrandtlPlug("medium", k=K3, D=D)
    # 1.5 D pushes the plug into slip at once; sqrt(0.05 - s) fails at s = 0.05 m
    push = vl.PrescribedForce("push", force=1.5 * D + sp.sqrt(0.05 - bit.s))
    model = build([bit, rock, plug, push],
                  [vl.connect(bit.flange_b, plug.flange_a, push.flange),
                   vl.connect(plug.flange_b, rock.flange)])
    slipping = model.mode(("closed", "slipping"))
    assert any(e.is_Symbol for e in slipping.guard_exprs)
    with pytest.raises(vl.SimulationError, match=both(r"t = [0-9.]+ s", "medium.plug=slipping",
                                                       "push")) as info:
        vl.simulate(model, 1.0)
    res = info.value.result
    assert_partial(res)
    assert 0.04 < res["bit.s"][-1] <= 0.05
