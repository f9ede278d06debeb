"""Hard cases of the hybrid loop (issue 3, item 5): each must give an accurate result or a
clear vibrolib error, in bounded time, and never crash, hang or silently drop an event.

Every run has a step budget (``max_steps``) as a hang guard (a hang then fails the
test with BudgetExceededError instead of blocking the suite); no wall-clock budget
(it would fail on a loaded machine) and no run time is asserted.

* A guard at zero right after a restart: the plug's yield guard after an arrest
  (must not re-fire; the next yield at the exact instant), and a plug held
  exactly at its threshold by the thrust W = D when a blow arrives (must fire
  at once, not be masked).
* Two components switching at the same instant: two identical scene-A
  networks in one system, and two identical media in parallel under one bit
  (equivalent to one medium 2 K3, 2 D).
* Grazing: an oscillator whose free motion just touches a contact with zero
  penetration velocity (no event or a harmless touch); and a near-grazing one
  penetrating by 1e-5 of the amplitude, against its exact hybrid solution.
* Events exactly at t_end: not applied, the final state is the left limit.
* D near 0 (1e-6 of the impact force) and D = 1e12 (no slip ever, the plug
  stays put); zeta = 0 and zeta = 10; a contact stiffness of 1e10 N/m.
* A 1 kHz impulse train over 0.5 s: all 500 impulses and every switch logged.
* Chattering: a relay in sliding mode (a real Zeno/chattering network) stops
  with ChatteringError naming the component and guard; with on_failure="return"
  the partial result is returned.  (Guards that never settle at one instant:
  test_failures.py, test_mode_selection_that_never_settles.)
"""

import math

import numpy as np
import pytest

import vibrolib as vl
from vibrolib import FALLING, RISING, Guard, Mode, Parameter

import test_contact as tc
import test_friction as tf
import test_scene_a_exact as ta
from networks import D, I, K3, M1, build, c3, scene_a, scene_a_parts
from references.scene_a import SceneAExact, damped, first_crossing, left_mask, single_impulse

RTOL, ATOL = 1e-10, 1e-12
REL = 1e-8
STEPS = 200_000        # hang guard of every run (the longest here takes ~20 000 steps)


def simulate(model, t_end, **kw):
    kw.setdefault("rtol", RTOL)
    kw.setdefault("atol", ATOL)
    kw.setdefault("max_steps", STEPS)
    return vl.simulate(model, t_end, **kw)


def blows(T=0.01):
    return vl.ImpulseTrain("blow", I=I, T=T)


def plug_log(res, component="medium.plug"):
    return [(e.t, e.guard) for e in res.events if e.component == component]


# ----------------------------------------------------------------------------- zero at restart
def test_yield_guard_zero_after_arrest_does_not_refire():
    """After an arrest the spring force is exactly D: the yield guard is born at zero.
    It must not fire again there, and the next blow (during the elastic recovery)
    must yield at the exact instant.  Blows at 10 ms and 13.5 ms."""
    model = scene_a(vl.ImpulseTrain("first", I=I, T=0.01),
                    vl.ImpulseTrain("second", I=I, T=0.0135), name="twice")
    t_end = 0.0195
    res = simulate(model, t_end)
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(t_end, impulses=[(0.01, I), (0.0135, I)])
    want = [(t, n) for t, n in ref.events if n in ("yield", "arrest")]
    assert [n for _, n in want] == ["yield", "arrest", "yield", "arrest"]
    got = plug_log(res)
    assert [g for _, g in got] == [n for _, n in want]
    np.testing.assert_allclose([t for t, _ in got], [t for t, _ in want], rtol=0,
                               atol=REL * 0.01)
    assert res.final("medium.plug.s") == pytest.approx(ref.final["x4"], rel=REL)


def test_yield_guard_zero_at_blow_is_not_lost():
    """The thrust W = D holds the plug exactly at its threshold (static equilibrium
    x3 = D / K3).  A blow then makes the force rise from exactly D: the plug must slip
    at once; with W = D the slip never ends (M1 x'' = -C3 x'), so
    x4(t) = (M1 / C3) v0 (1 - exp(-C3 (t - T0) / M1))."""
    c = c3(0.5)
    model = scene_a(vl.Force("thrust", F=D), vl.ImpulseTrain("blow", I=I, T=0.01),
                    name="at_threshold")
    t_end = 0.0195
    res = simulate(model, t_end, init={"bit.s": D / K3})
    log = plug_log(res)
    assert [g for _, g in log] == ["yield"]
    assert 0.01 <= log[0][0] <= 0.01 + 1e-9
    x4 = M1 / c * (I / M1) * (1 - math.exp(-c * (t_end - 0.01) / M1))
    assert res.final("medium.plug.s") == pytest.approx(x4, rel=1e-7)
    # nothing moves before the blow
    before = res.t < 0.01
    assert np.all(np.abs(res["bit.v"][before]) <= 1e-9)
    assert np.all(np.abs(res["medium.plug.s"][before]) <= 1e-12)


# ----------------------------------------------------------------------------- simultaneous
def test_two_identical_networks_switch_at_the_same_instant():
    """Two identical scene-A networks in one system, hit by identical trains: every
    switch of one coincides with the same switch of the other, both logged."""
    comps, conns = [], []
    for side in ("left", "right"):
        parts = scene_a_parts(vl.ImpulseTrain(f"blow_{side}", I=I, T=0.01), suffix=f"_{side}")
        comps += parts[0]
        conns += parts[1]
    model = build(comps, conns, "pair")
    res = simulate(model, 0.0195)
    t1, t2, dx4, _ = single_impulse(M1, K3, D, c3(0.5), I)
    for guard, exact in (("yield", 0.01 + t1), ("arrest", 0.01 + t2)):
        times = {side: [e.t for e in res.events
                        if e.component == f"medium_{side}.plug" and e.guard == guard]
                 for side in ("left", "right")}
        assert len(times["left"]) == 1 and len(times["right"]) == 1, times
        assert times["left"][0] == pytest.approx(times["right"][0], rel=1e-14)
        assert times["left"][0] == pytest.approx(exact, rel=REL)
    for side in ("left", "right"):
        assert res.final(f"medium_{side}.plug.s") == pytest.approx(dx4, rel=REL)
        seps = [e for e in res.events if e.component == f"medium_{side}.spring"]
        assert [e.guard for e in seps] == ["touch", "separate"]


def test_two_media_in_parallel_switch_together():
    """Two identical media under one bit yield and arrest at the same instant and
    behave as one medium of stiffness 2 K3 and threshold 2 D."""
    c = c3(0.5)
    model = scene_a(vl.ImpulseTrain("blow", I=2 * I, T=0.01), media=2, name="parallel")
    res = simulate(model, 0.0195)
    t1, t2, dx4, _ = single_impulse(M1, 2 * K3, 2 * D, c, 2 * I)
    for name in ("medium1.plug", "medium2.plug"):
        log = plug_log(res, name)
        assert [g for _, g in log] == ["yield", "arrest"], log
        assert log[0][0] == pytest.approx(0.01 + t1, rel=REL)
        assert log[1][0] == pytest.approx(0.01 + t2, rel=REL)
        assert res.final(f"{name}.s") == pytest.approx(dx4, rel=REL)
    assert plug_log(res, "medium1.plug")[0][0] == pytest.approx(
        plug_log(res, "medium2.plug")[0][0], rel=1e-14)


# ----------------------------------------------------------------------------- grazing
MG, KS, AMP = 1.0, 1e4, 1e-3        # oscillator: mass, spring, amplitude
WG = math.sqrt(KS / MG)
KC = 1e7
CC = 2 * 0.1 * math.sqrt(KC * MG)   # contact damping ratio 0.1


def build_grazing(gap, law="linear"):
    """support -- spring KS -- bit -- contact (gap) -- wall."""
    bit, spring, support = vl.Mass("bit", m=MG), vl.Spring("spring", k=KS), vl.Fixed("support")
    contact = vl.KelvinVoigtContact("contact", k=KC, c=CC, g=gap, law=law)
    wall = vl.Fixed("wall")
    return vl.assemble(vl.System("graze", components=[bit, spring, support, contact, wall],
                                 connections=[
        vl.connect(support.flange, spring.flange_a),
        vl.connect(spring.flange_b, bit.flange_a, contact.flange_a),
        vl.connect(contact.flange_b, wall.flange)]))


def grazing_exact(gap, t_end):
    """Exact hybrid solution (linear law): harmonic while open, damped about
    x_eq = KC gap / (KS + KC) while closed; from x = 0, v = AMP * WG."""
    x_eq = KC * gap / (KS + KC)
    t, x, v, mode, touches = 0.0, 0.0, AMP * WG, "open", []
    while t < t_end:
        if mode == "open":
            X, V = damped(x, v, MG, KS, 0.0)
        else:
            Xr, V = damped(x - x_eq, v, MG, KS + KC, CC)
            X = lambda s, Xr=Xr: x_eq + Xr(s)
        direction = +1 if mode == "open" else -1
        s = first_crossing(lambda u: X(u) - gap, direction, t_end - t, dt_max=0.01 / WG)
        if s is None:
            return float(X(t_end - t)), float(V(t_end - t)), touches
        t, x, v = t + s, gap, float(V(s))
        if mode == "open":
            touches.append(t)
        mode = "closed" if mode == "open" else "open"
    return x, v, touches


@pytest.mark.parametrize("law", ["linear", "elastogap", "max"])
def test_grazing_contact_exact_tangency(law):
    """Free amplitude exactly equal to the gap: zero penetration velocity at the top.
    Either no event, or a touch whose force is negligible; the motion stays the free
    harmonic one within tolerance, and the run ends normally."""
    t_end = 3 * 2 * math.pi / WG
    res = simulate(build_grazing(AMP, law), t_end, init={"bit.s": 0.0, "bit.v": AMP * WG},
                   atol=1e-14)
    assert res.success
    F = np.abs(res["contact.F"])
    assert F.max() <= 1e-6 * KS * AMP
    np.testing.assert_allclose(res["bit.s"], AMP * np.sin(WG * res.t), rtol=0,
                               atol=1e-7 * AMP)
    for e in res.events:
        assert e.component == "contact"


def test_near_grazing_shallow_penetration_not_dropped():
    """Amplitude exceeding the gap by 1e-5 (penetration 1e-8 m, 1e4 times the guard
    band, lasting ~0.1 ms at each top): every touch must be found; the state after
    three periods agrees with the exact hybrid solution."""
    gap = AMP * (1 - 1e-5)
    t_end = 3 * 2 * math.pi / WG
    # rtol 1e-12: over three periods IDA's global (phase) error at 1e-10 is about
    # 1e-7 of the amplitude, more than the 1e-8 checked below
    res = simulate(build_grazing(gap), t_end, init={"bit.s": 0.0, "bit.v": AMP * WG},
                   atol=1e-14, rtol=1e-12)
    x_end, v_end, touches = grazing_exact(gap, t_end)
    assert len(touches) == 3
    got = [e.t for e in res.events if e.guard == "touch"]
    assert len(got) == len(touches), (got, touches)
    # a grazing root is ill-conditioned: its time is off by the position error
    # (bounded below by 1e-8 AMP, as for the final state) over the penetration rate
    rate = WG * math.sqrt(AMP ** 2 - gap ** 2)
    np.testing.assert_allclose(got, touches, rtol=0, atol=1e-8 * AMP / rate)
    assert res.final("bit.s") == pytest.approx(x_end, rel=0, abs=1e-8 * AMP)
    assert res.final("bit.v") == pytest.approx(v_end, rel=0, abs=1e-8 * AMP * WG)


# ----------------------------------------------------------------------------- end time
def free_bit(source):
    """bit with a dashpot to the ground and one source."""
    bit, ground, dashpot = vl.Mass("bit", m=1.0), vl.Fixed("ground"), vl.Dashpot("dashpot",
                                                                                 c=5.0)
    return vl.assemble(vl.System("free", components=[bit, ground, dashpot, source],
                                 connections=[
        vl.connect(bit.flange_b, dashpot.flange_a, source.flange),
        vl.connect(dashpot.flange_b, ground.flange)]))


@pytest.mark.parametrize("T, n", [(0.01, 2), (0.02, 10), (0.1, 3)])
def test_impulse_at_end_time_not_applied(T, n):
    """t_end = n T: the n-th impulse falls on t_end (exactly, or within rounding of the
    schedule: 0.02 + 9 * 0.02 = 0.19999999999999998).  It is not applied: n - 1 impulses,
    the final state is the left limit v = (1 / 1) sum exp(-5 (t_end - t_k))."""
    t_end = n * T
    res = simulate(free_bit(vl.ImpulseTrain("blow", I=1.0, T=T)), t_end)
    assert res.success, res.message
    imps = [e.t for e in res.events if e.guard == "impulse"]
    assert len(imps) == n - 1
    v_left = sum(math.exp(-5.0 * (t_end - (T + k * T))) for k in range(n - 1))
    assert res.final("bit.v") == pytest.approx(v_left, rel=1e-8)
    assert res.t[-1] == pytest.approx(t_end, rel=1e-15)


def test_pulse_edge_at_end_time():
    """A pulse rising exactly at t_end is not applied: the final force is zero."""
    T, tau = 0.02, 0.002
    t_end = T + T      # second rise
    src = vl.PulseTrain("pulse", F0=10.0, tau=tau, T=T)
    res = simulate(free_bit(src), t_end)
    assert res.success
    assert [e.guard for e in res.events] == ["rise", "fall"]
    assert res.evaluate(src.gate)[-1] == 0.0
    # after the pulse the bit coasts: v = v(T + tau) exp(-5 (t - T - tau))
    v_fall = 10.0 / 5.0 * (1 - math.exp(-5.0 * tau))
    assert res.final("bit.v") == pytest.approx(v_fall * math.exp(-5.0 * (t_end - T - tau)),
                                               rel=1e-8)


def test_guard_root_at_end_time():
    """Stick-slip ending exactly at the breakaway instant t* = Fs / (K V): the run ends
    cleanly at t_end with the block still at rest (the left limit)."""
    res = simulate(tf.build(), tf.T_BREAK, rtol=1e-11, atol=1e-13)
    assert res.success
    assert res.t[-1] == tf.T_BREAK
    assert res.final("block.s") == 0.0 and res.final("block.v") == 0.0
    for e in res.events:
        assert e.t <= tf.T_BREAK


# ----------------------------------------------------------------------------- extreme D
def test_tiny_threshold():
    """D = 1e-6 of the impact force scale (peak K3 x of the free response, ~2.3e5 N):
    the plug yields 1e-9 s after touch and slips for ~0.08 s; one blow against the
    closed form, then nine more against the event-driven exact solution."""
    d = 1e-6 * 2.3e5
    t1, t2, dx4, _ = single_impulse(M1, K3, d, c3(0.5), I)
    t_end = 0.0999
    res = simulate(ta.build(blows(), d=d), t_end)
    ref = SceneAExact(M1, K3, d, c3(0.5)).run(
        t_end, impulses=[(ta.instant(0.01, n), I) for n in range(1, 10)])
    log = plug_log(res)
    assert log[0][1] == "yield"
    assert log[0][0] - 0.01 == pytest.approx(t1, rel=1e-6)       # t1 = 7.7e-10 s
    assert [g for _, g in log] == [n for _, n in ref.events if n in ("yield", "arrest")]
    ta.assert_same_log(res, ref, 0.01)
    assert res.final("medium.plug.s") == pytest.approx(ref.final["x4"], rel=REL)


def test_huge_threshold_never_slips():
    """D = 1e12 N: no slip ever; the plug stays exactly put through nine impacts and
    the bit follows the exact contact / free-flight solution."""
    d, t_end = 1e12, 0.0999
    res = simulate(ta.build(blows(), d=d), t_end)
    ref = SceneAExact(M1, K3, d, c3(0.5)).run(
        t_end, impulses=[(ta.instant(0.01, n), I) for n in range(1, 10)])
    assert plug_log(res) == []
    ta.assert_same_log(res, ref, 0.01)
    X, _, _ = ref.evaluate(res.t, left_mask(res.t))
    scale = np.abs(X).max()
    np.testing.assert_allclose(res["bit.s"], X, rtol=0, atol=REL * scale)
    # a stuck plug does not move: at most the guard band 10 (rtol |x| + atol)
    assert np.abs(res["medium.plug.s"]).max() <= 10 * (RTOL * scale + ATOL)


# ----------------------------------------------------------------------------- extreme zeta
@pytest.mark.parametrize("zeta, d", [(0.0, 1e5), (10.0, 1e4)])
def test_extreme_damping_scene_a(zeta, d):
    """zeta = 0 (no dashpot: slip ends at t1 + M1 v1 / D, x4 = M1 v1^2 / (2 D)) and
    zeta = 10 (overdamped; the plug still yields, the bit never separates)."""
    c = c3(zeta)
    t1, t2, dx4, _ = single_impulse(M1, K3, d, c, I)
    t_end = 0.0195
    res = simulate(ta.build(blows(), zeta=zeta, d=d), t_end)
    ref = SceneAExact(M1, K3, d, c).run(t_end, impulses=[(0.01, I)])
    log = plug_log(res)
    assert [g for _, g in log] == ["yield", "arrest"]
    assert log[0][0] - 0.01 == pytest.approx(t1, rel=REL)
    assert log[1][0] - 0.01 == pytest.approx(t2, rel=REL)
    assert res.final("medium.plug.s") == pytest.approx(dx4, rel=REL)
    ta.assert_same_log(res, ref, 0.01)
    ta.assert_trajectories(res, ref)
    separates = [e for e in res.events if e.guard == "separate"]
    assert len(separates) == (1 if zeta == 0.0 else 0)


def test_overdamped_contact_max_law():
    """A KV contact with zeta = 10, law="max": release when K delta + C delta' = 0,
    t_r = ln(r2 / r1) / sqrt(a^2 - omega^2), then free flight at the (tiny) release
    velocity."""
    t_r, x_r, v_r, t_s = tc.max_law_exact(10.0)
    res = simulate(tc.build("max", 10.0), 2 * tc.T_TOUCH + t_s,
                   init={"bit.s": 0.0, "bit.v": tc.V0}, rtol=tc.RTOL, atol=tc.ATOL)
    assert tc.sequence(res) == [("touch", "open", "closed"),
                                ("release", "closed", "releasing"),
                                ("separate", "releasing", "open")]
    t_touch = tc.event_time(res, "touch")
    assert tc.event_time(res, "release") - t_touch == pytest.approx(t_r, rel=REL)
    assert tc.event_time(res, "separate") - t_touch == pytest.approx(t_s, rel=REL)
    assert tc.event(res, "separate").state_after["bit.v"] == pytest.approx(v_r, rel=1e-7)


@pytest.mark.parametrize("zeta", [0.0, 0.2, 0.5])
def test_very_stiff_contact(zeta):
    """K = 1e10 N/m (contact time 3e-5 s after a 1e-3 s approach): restitution and
    contact time still exact."""
    k = 1e10
    t_contact, v_exit, _ = tc.linear_exact(zeta, k=k)
    res = simulate(tc.build("linear", zeta, k=k), 2 * tc.T_TOUCH + 3 * t_contact,
                   init={"bit.s": 0.0, "bit.v": tc.V0}, rtol=tc.RTOL, atol=tc.ATOL)
    assert tc.sequence(res) == [("touch", "open", "closed"), ("separate", "closed", "open")]
    t_touch, t_sep = tc.event_time(res, "touch"), tc.event_time(res, "separate")
    assert t_sep - t_touch == pytest.approx(t_contact, rel=REL)
    e = -tc.event(res, "separate").state_after["bit.v"] / tc.V0
    assert e == pytest.approx(-v_exit / tc.V0, rel=0, abs=1e-8)


# ----------------------------------------------------------------------------- 1 kHz
@pytest.mark.slow
def test_impulse_train_1khz():
    """Scene A under 1 kHz blows of 100 N s (mean force = D) for 0.5 s: 500 impulses at
    T + k T, each a jump of I / M1; every yield and arrest as in the exact solution;
    the plug displacement to 1e-5 (run at rtol 1e-8 to keep the test fast)."""
    Ii, T, t_end = 100.0, 1e-3, 0.5005
    res = simulate(ta.build(vl.ImpulseTrain("blow", I=Ii, T=T)), t_end, rtol=1e-8,
                   atol=1e-10)
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(
        t_end, impulses=[(ta.instant(T, n), Ii) for n in range(1, 501)])
    imps = [e for e in res.events if e.guard == "impulse"]
    assert len(imps) == 500
    np.testing.assert_allclose([e.t for e in imps], [ta.instant(T, n) for n in range(1, 501)],
                               rtol=1e-14)
    t, v = res.t, res["bit.v"]
    for e in imps:
        i = np.flatnonzero(t == e.t)
        assert v[i[-1]] - v[i[0]] == pytest.approx(Ii / M1, rel=1e-10)
    for name in ("yield", "arrest", "touch", "separate"):
        n_ref = sum(n == name for _, n in ref.events)
        assert sum(e.guard == name for e in res.events) == n_ref, name
    assert sum(n == "yield" for _, n in ref.events) > 400
    assert res.final("medium.plug.s") == pytest.approx(ref.final["x4"], rel=1e-5)


# ----------------------------------------------------------------------------- chattering
class Relay(vl.PartialOneFlange):
    """Ideal relay: pushes its flange towards 0 with a force of magnitude F0."""

    F0 = Parameter(1.0, "N", "relay force", min=0.0, min_open=True)

    def modes(self):
        x = self.flange.s
        return {"push_neg": Mode([self.flange.f - self.F0],
                                 [Guard("cross_down", x, FALLING, "push_pos")]),
                "push_pos": Mode([self.flange.f + self.F0],
                                 [Guard("cross_up", x, RISING, "push_neg")])}

    def initial_mode(self, value):
        return "push_neg" if value(self.flange.s) > 0 else "push_pos"


def build_sliding_mode():
    """Relay on a massless node held by a dashpot: C x' = -F0 sign(x).  From x = 1 mm it
    reaches 0 at t = 1 ms and then must switch infinitely often (sliding mode)."""
    relay, dashpot, ground = Relay("relay", F0=1.0), vl.Dashpot("dashpot", c=1.0), \
        vl.Fixed("ground")
    return vl.assemble(vl.System("sliding", components=[relay, dashpot, ground], connections=[
        vl.connect(relay.flange, dashpot.flange_b), vl.connect(dashpot.flange_a,
                                                               ground.flange)]))


SLIDE_INIT = {"dashpot.s_rel": 1e-3}


def test_chattering_detected_by_default():
    """With the default chatter settings the sliding mode must stop with ChatteringError
    (not run until a budget runs out)."""
    with pytest.raises(vl.ChatteringError, match=r"relay\.cross_(up|down)"):
        vl.simulate(build_sliding_mode(), 2e-3, init=SLIDE_INIT, rtol=1e-8, atol=1e-12,
                    max_steps=STEPS)


def test_chattering_error_names_component_and_guard():
    with pytest.raises(vl.ChatteringError, match=r"relay\.cross_(up|down)") as info:
        vl.simulate(build_sliding_mode(), 2e-3, init=SLIDE_INIT, rtol=1e-8, atol=1e-12,
                    chatter=(20, 1e-6), max_steps=STEPS)
    partial = info.value.result
    assert partial is not None and not partial.success
    # stopped by the count limit or, earlier, by three firings within tolerance
    assert len(partial.events) >= 3


def test_chattering_returns_partial_result():
    res = vl.simulate(build_sliding_mode(), 2e-3, init=SLIDE_INIT, rtol=1e-8, atol=1e-12,
                      chatter=(20, 1e-6), on_failure="return", max_steps=STEPS)
    assert res.success is False
    assert isinstance(res.error, vl.ChatteringError)
    assert "relay" in res.message
    assert len(res.events) >= 3
    assert all(e.component == "relay" for e in res.events)
    # the approach phase is in the result: x(t) = 1e-3 - t until the first switch
    first = res.events[0]
    assert first.t == pytest.approx(1e-3, rel=1e-6)
    t = res.t
    before = t < first.t
    np.testing.assert_allclose(res["relay.flange.s"][before], 1e-3 - t[before], rtol=0,
                               atol=1e-9)
    assert t[-1] <= first.t + 1e-6
    assert all(e.t <= t[-1] for e in res.events)
