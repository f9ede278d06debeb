"""The event log and the behaviour of the states at switches.

* Positions and velocities of the masses are continuous across every mode
  switch (a massless plug's slip velocity jumps, of course): at each
  event instant the result holds the values just before and just after, and
  they differ by no more than the guard band (the hybrid loop projects the
  state onto the switching surface, a move of at most ~10 (rtol |y| + atol)).
  The log's ``state_before`` and ``state_after`` agree on the states both
  modes share.  At an impulse only the velocity jumps, by exactly I / m.
* Event times are accurate to the tolerance: against exact instants (closed
  form or :class:`references.scene_a.SceneAExact`), the error stays below 100 rtol
  times the time scale over rtol = 1e-6 ... 1e-10 (measured 1 to 50 rtol), and
  falls with rtol.
* The log is complete and consistent whatever the output grid: the same events
  with ``t_eval`` as without, modes chained per component, times ordered, each
  time event of a train logged once.

Networks: scene A under an impulse train and a pulse train
(test_scene_a_exact.py), the stick-slip oscillator (test_friction.py) and the
elastogap contact (test_contact.py).
"""


import numpy as np
import pytest

import vibrolib as vl

import test_contact as tc
import test_friction as tf
import test_scene_a_exact as ta
from references.scene_a import SceneAExact, left_mask

BAND = 50.0          # allowed jump at a switch, in units of (rtol * scale + atol)


def impulse_model():
    return ta.build(vl.ImpulseTrain("blow", I=ta.I, T=0.01))


def pulse_model():
    return ta.build(vl.PulseTrain("pulse", F0=3 * ta.D, tau=0.002, T=0.02))


CASES = {
    # name: (model builder, t_end, init, positions, velocities)
    "scene_a_pulses": (pulse_model, 0.1, {}, ["bit.s", "medium.plug.s", "medium.spring.delta"],
                       ["bit.v"]),
    "stick_slip": (tf.build, 3.0, {}, ["block.s", "friction.s"], ["block.v", "friction.v"]),
    "elastogap": (lambda: tc.build("elastogap", 0.3), 0.006, {"bit.s": 0.0, "bit.v": tc.V0},
                  ["bit.s", "contact.delta"], ["bit.v"]),
    "scene_a_impulses": (impulse_model, 0.0595, {}, ["bit.s", "medium.plug.s",
                                                     "medium.spring.delta"],
                         ["bit.v"]),
}


def pairs(res):
    """Indices (before, after) of every event instant in the output."""
    i = np.flatnonzero(left_mask(res.t))
    return i, i + 1


@pytest.mark.parametrize("rtol", [1e-6, 1e-10])
@pytest.mark.parametrize("case", list(CASES))
def test_positions_and_velocities_continuous_across_switches(case, rtol):
    builder, t_end, init, positions, velocities = CASES[case]
    atol = 1e-2 * rtol
    res = vl.simulate(builder(), t_end, init=init, rtol=rtol, atol=atol)
    guards = [e for e in res.events if e.kind == "guard"]
    assert len(guards) >= 4
    before, after = pairs(res)
    impulse_times = {e.t for e in res.events if e.kind == "time" and e.guard == "impulse"}
    # every event instant appears twice in the output
    assert {e.t for e in res.events} <= set(res.t[before])
    switch = ~np.isin(res.t[before], list(impulse_times))
    for names in (positions, velocities):
        scale = max(np.abs(res[n]).max() for n in names)
        for n in names:
            x = res[n]
            jump = np.abs(x[after] - x[before])[switch]
            assert jump.max() <= BAND * (rtol * scale + atol), (n, jump.max(), scale)
    for e in guards:
        for key in set(e.state_before) & set(e.state_after):
            scale = max(abs(e.state_before[key]), 1.0)
            assert e.state_after[key] == pytest.approx(e.state_before[key], rel=0,
                                                       abs=BAND * (rtol * scale + atol)), key
    if impulse_times:
        # the impulse: position continuous, velocity up by exactly I / m
        v = res["bit.v"]
        s = res["bit.s"]
        for b, a in zip(before, after):
            if res.t[b] in impulse_times:
                assert v[a] - v[b] == pytest.approx(ta.I / ta.M1, rel=1e-12)
                assert s[a] == s[b]


def scene_a_errors(rtol):
    t_end, T = 0.0595, 0.01
    res = vl.simulate(impulse_model(), t_end, rtol=rtol, atol=1e-2 * rtol)
    ref = SceneAExact(ta.M1, ta.K3, ta.D, ta.c3(0.5)).run(
        t_end, impulses=[(ta.instant(T, n), ta.I) for n in range(1, 6)])
    got, want = ta.guard_log(res), ta.reference_log(ref)
    assert [g[1:] for g in got] == [w[1:] for w in want]
    err = np.abs(np.array([g[0] for g in got]) - np.array([w[0] for w in want]))
    return err.max() / T


def stick_slip_errors(rtol):
    res = vl.simulate(tf.build(), tf.T_BREAK + 3 * tf.PERIOD + 0.1, rtol=rtol,
                      atol=1e-2 * rtol)
    br = np.array([e.t for e in res.events if e.guard == "breakaway"])
    st = np.array([e.t for e in res.events if e.guard == "stop"])
    assert br.size == 4 and st.size == 3
    exact_br = tf.T_BREAK + tf.PERIOD * np.arange(4)
    exact_st = tf.T_BREAK + tf.T_SLIP + tf.PERIOD * np.arange(3)
    return max(np.abs(br - exact_br).max(), np.abs(st - exact_st).max()) / tf.PERIOD


@pytest.mark.parametrize("errors", [pytest.param(scene_a_errors, marks=pytest.mark.slow),
                                    stick_slip_errors], ids=["scene_a", "stick_slip"])
def test_event_times_accurate_to_tolerance(errors):
    found = {rtol: errors(rtol) for rtol in (1e-6, 1e-8, 1e-10)}
    for rtol, err in found.items():
        assert err <= 100 * rtol, (rtol, err)
    assert found[1e-10] < 1e-2 * found[1e-6]


@pytest.mark.slow
def test_log_independent_of_output_grid():
    """A coarse t_eval changes the output, not the events (times, modes and states)."""
    model, t_end = pulse_model(), 0.1
    full = vl.simulate(model, t_end, rtol=1e-10, atol=1e-12)
    coarse = vl.simulate(model, t_end, rtol=1e-10, atol=1e-12,
                         t_eval=np.linspace(0.0, t_end, 11))
    # the output instants are stop times of IDA, so the steps (not the events) differ:
    # the same events, at the same times and states to round-off
    key = lambda e: (e.component, e.guard, e.mode_before, e.mode_after, e.kind)
    assert [key(e) for e in coarse.events] == [key(e) for e in full.events]
    for a, b in zip(coarse.events, full.events):
        assert a.t == pytest.approx(b.t, rel=0, abs=1e-12)
        for name, value in b.state_before.items():
            assert a.state_before[name] == pytest.approx(value, rel=1e-9, abs=1e-10)
        for name, value in b.state_after.items():
            assert a.state_after[name] == pytest.approx(value, rel=1e-9, abs=1e-10)
    # the coarse output holds the grid plus every event instant twice
    grid = set(np.linspace(0.0, t_end, 11))
    assert grid <= set(coarse.t)
    ev_times = [e.t for e in coarse.events]
    for te in set(ev_times):
        assert np.count_nonzero(coarse.t == te) >= 2
    assert coarse.t.size == len(grid) + 2 * len(set(ev_times)) - len(grid & set(ev_times))


def test_log_consistent():
    """Times ordered within [0, t_end]; per component, each switch starts from the mode
    the previous one left; guard events change the mode; each pulse edge logged once."""
    t_end = 0.1
    res = vl.simulate(pulse_model(), t_end, rtol=1e-10, atol=1e-12)
    times = [e.t for e in res.events]
    assert times == sorted(times) and 0.0 <= times[0] and times[-1] < t_end
    last = {}
    for e in res.events:
        if e.kind != "guard":
            continue
        assert e.mode_before != e.mode_after
        if e.component in last:
            assert e.mode_before == last[e.component]
        last[e.component] = e.mode_after
    assert last == {c: m for c, m in res.modes_at_end().items() if c in last}
    edges = [(e.guard, e.t) for e in res.events if e.kind == "time"]
    rises = [t for g, t in edges if g == "rise"]
    falls = [t for g, t in edges if g == "fall"]
    np.testing.assert_allclose(rises, [ta.instant(0.02, n) for n in range(1, 5)], rtol=1e-15)
    np.testing.assert_allclose(falls, [ta.instant(0.02, n, 0.002) for n in range(1, 5)],
                               rtol=1e-15)
