"""Scene A (SCENES.md, the paper's Eqs. 1-3) against its exact piecewise solution.

The bit (mass M1) sits on the Prandtl medium (unilateral spring K3 in series
with the one-sided plug D) with the dashpot C3 = 2 zeta sqrt(K3 M1) parallel
to it, from rest at x3 = x4 = 0 (or at the static equilibrium W / K3 under a
thrust W).

* A single impulse I at T0 (closed form, the lead's a.py): the bit leaves with
  v0 = I / M1; slip starts at t1 where K3 x3(t1) = D on the damped free
  response, ends at t2 = t1 + (M1 / C3) ln(1 + C3 v1 / D), and the plug moves
  by (M1 / C3) v1 - (D / C3)(t2 - t1).  Required to 1e-8 relative (issue 3).
* Trains of impulses and of rectangular pulses, with and without a thrust,
  against :class:`references.scene_a.SceneAExact`, the event-driven closed-form
  solution (every switching instant a root of a closed form, to ~1e-16 s).

Tolerances: RTOL = 1e-10, ATOL = 1e-12 (the lead's settings; positions are
O(1e-2) m); times and plug displacement within REL = 1e-8 (measured 1e-9 to
3e-9), trajectories within 1e-8 of their scale (measured ~3e-9), the event log
identical in order and kind to the reference's.
"""

import math

import numpy as np
import pytest

import vibrolib as vl

from networks import D, I, K3, M1, c3, scene_a
from references.scene_a import SceneAExact, left_mask, single_impulse

RTOL, ATOL = 1e-10, 1e-12
REL = 1e-8
T0 = 0.01        # s, first impulse


def build(source, zeta=0.5, k3=K3, d=D, thrust=None):
    """Scene A with one excitation source on the bit (and optionally the thrust W)."""
    sources = [source] + ([vl.Force("thrust", F=thrust)] if thrust is not None else [])
    return scene_a(*sources, zeta=zeta, k3=k3, d=d)


def instant(T, n, offset=0.0):
    """The n-th instant of a train, rounded as the schedule computes it
    (start + (n - 1) period, start = T + offset): 6 * 0.01 != 0.01 + 5 * 0.01."""
    return (T + offset) + (n - 1) * T


NAMES = {"touch": ("medium.spring", "touch"), "separate": ("medium.spring", "separate"),
         "yield": ("medium.plug", "yield"), "arrest": ("medium.plug", "arrest")}


def guard_log(res):
    return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]


def reference_log(ref):
    return [(t,) + NAMES[n] for t, n in ref.events if n in NAMES]


def assert_same_log(res, ref, time_scale, touch_from_rest=0.0):
    """Same events in the same order, at the same times (within REL * time_scale).

    A touch from rest under a force step (the first pulse) is found when the
    penetration reaches the guard band (~1e-11 m), ``sqrt(2 band / a)`` late:
    ``touch_from_rest`` is that slack.
    """
    got, want = guard_log(res), reference_log(ref)
    assert [g[1:] for g in got] == [w[1:] for w in want]
    tol = [REL * time_scale + (touch_from_rest if w[2] == "touch" else 0.0) for w in want]
    err = np.abs(np.array([g[0] for g in got]) - np.array([w[0] for w in want]))
    assert np.all(err <= np.array(tol)), (err.max(), [w for w, e, tl in zip(want, err, tol)
                                                      if e > tl][:3])


def assert_trajectories(res, ref):
    X, V, X4 = ref.evaluate(res.t, left_mask(res.t))
    sx = max(np.abs(X).max(), 1e-300)
    sv = np.abs(V).max()
    np.testing.assert_allclose(res["bit.s"], X, rtol=0, atol=REL * sx)
    np.testing.assert_allclose(res["bit.v"], V, rtol=0, atol=REL * sv)
    np.testing.assert_allclose(res["medium.plug.s"], X4, rtol=0, atol=REL * sx)


# ----------------------------------------------------------------------------- one impulse
@pytest.mark.parametrize("zeta, k3, d", [(0.5, 5e6, 1e5), (0.2, 1e6, 1e5), (1.5, 5e6, 5e4)])
def test_single_impulse_closed_form(zeta, k3, d):
    """Slip start t1, slip end t2 and the plug displacement to 1e-8 relative."""
    t1, t2, dx4, _ = single_impulse(M1, k3, d, c3(zeta, k3), I)
    res = vl.simulate(build(vl.ImpulseTrain("blow", I=I, T=T0), zeta, k3, d), T0 + 1.5 * t2,
                      rtol=RTOL, atol=ATOL)
    plug = [e for e in res.events if e.component == "medium.plug"]
    assert [(e.guard, e.mode_before, e.mode_after) for e in plug] == [
        ("yield", "stuck", "slipping"), ("arrest", "slipping", "stuck")]
    assert plug[0].t - T0 == pytest.approx(t1, rel=REL)
    assert plug[1].t - T0 == pytest.approx(t2, rel=REL)
    assert res.final("medium.plug.s") == pytest.approx(dx4, rel=REL)
    # at slip start the spring force is D; at slip end the bit is at rest, psi = D / K3
    assert plug[0].state_after["bit.s"] * k3 == pytest.approx(d, rel=REL)
    assert abs(plug[1].state_after["bit.v"]) <= REL * I / M1
    impulses = [e for e in res.events if e.kind == "time"]
    assert [(e.t, e.component, e.guard) for e in impulses] == [(T0, "blow", "impulse")]


def test_single_impulse_whole_trajectory():
    """x3, x3' and x4 over stuck, slipping, elastic recovery and separated flight."""
    t_end = 0.0195      # before the second blow at 2 T0
    res = vl.simulate(build(vl.ImpulseTrain("blow", I=I, T=T0)), t_end, rtol=RTOL, atol=ATOL)
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(t_end, impulses=[(T0, I)])
    assert [n for _, n in ref.events] == ["impulse", "touch", "yield", "arrest", "separate"]
    assert_same_log(res, ref, t_end)
    assert_trajectories(res, ref)


# ----------------------------------------------------------------------------- trains
def test_impulse_train_with_thrust():
    """Ten impulses (T = 10 ms) with a static thrust W = 0.3 D from the static
    equilibrium: every switch, the trajectories and the plug's advance."""
    W, Ii, T, t_end = 0.3 * D, 300.0, 0.01, 0.095
    res = vl.simulate(build(vl.ImpulseTrain("blow", I=Ii, T=T), thrust=W), t_end,
                      init={"bit.s": W / K3}, rtol=RTOL, atol=ATOL)
    ref = SceneAExact(M1, K3, D, c3(0.5), W=W).run(
        t_end, x0=W / K3, impulses=[(instant(T, n), Ii) for n in range(1, 10)])
    assert sum(n == "yield" for _, n in ref.events) == 9
    assert_same_log(res, ref, T)
    assert_trajectories(res, ref)
    assert res.final("medium.plug.s") == pytest.approx(ref.final["x4"], rel=REL)


@pytest.mark.slow
def test_pulse_train():
    """Rectangular pulses F0 = 3 D, tau = 2 ms, T = 20 ms: separation and re-contact
    every period, edges hit exactly."""
    F0, tau, T, t_end = 3 * D, 0.002, 0.02, 0.19
    res = vl.simulate(build(vl.PulseTrain("pulse", F0=F0, tau=tau, T=T)), t_end,
                      rtol=RTOL, atol=ATOL)
    edges = ([(instant(T, n), F0) for n in range(1, 10)]
             + [(instant(T, n, tau), 0.0) for n in range(1, 10)])
    ref = SceneAExact(M1, K3, D, c3(0.5)).run(t_end, force_edges=edges)
    assert sum(n == "separate" for _, n in ref.events) == 9
    assert_same_log(res, ref, T, touch_from_rest=math.sqrt(2 * 1e-10 / (F0 / M1)))
    assert_trajectories(res, ref)
    assert res.final("medium.plug.s") == pytest.approx(ref.final["x4"], rel=REL)
    edges_logged = [(e.guard, e.t) for e in res.events if e.kind == "time"]
    want = sorted([("rise", instant(T, n)) for n in range(1, 10)]
                  + [("fall", instant(T, n, tau)) for n in range(1, 10)], key=lambda p: p[1])
    assert [g for g, _ in edges_logged] == [g for g, _ in want]
    np.testing.assert_allclose([t for _, t in edges_logged], [t for _, t in want],
                               rtol=1e-14)


def test_the_reference_turns_a_rounding_dip_at_a_pulse_edge_into_no_separation():
    """Over-damped, no preload (crosscheck --seed 11, pulse case 194): after the first
    pulse the bit creeps back to the surface, psi = 0+ with v ~ -1e-17 m/s, when the
    next pulse starts.  The closed form took that for a separation, the push for a
    touch at the same instant, and so on (over 170 000 events at t = 2/f in 20 s,
    without end); the free motion's dip, v^2 / (2 a), is ~1e-34 m, far inside the rounding of
    psi: no separation.  The reference now logs one touch, as vibrolib's exact solver
    and IDA do, and the trajectories agree to 1e-10 of the motion's scale.  (Without
    the fix the reference never returns: a budget of 1000 events stops it, a
    failure.)"""
    from vibrolib.scenes import penetration, run
    P = dict(k3=3266977.762971906, D=198110.73988940637, zeta=1.035226298702804, W=0.0,
             F0=179059.14742585612, tau=0.002, f=12.88315105041113)
    blows, m1 = 7, 10.0
    t_end = (blows + 0.5) / P["f"]
    times = [n / P["f"] for n in range(1, blows + 1)]
    edges = sorted([(t, P["F0"]) for t in times] + [(t + P["tau"], 0.0) for t in times])
    ref = SceneAExact(m1, P["k3"], P["D"], 2 * P["zeta"] * math.sqrt(P["k3"] * m1))
    ref.run(t_end, force_edges=edges, max_events=1000)
    assert [n for _, n in ref.events] == ["touch"]
    grid = np.linspace(0.0, t_end, 601)
    X, _, X4 = ref.evaluate(grid)
    for solver, bound in (("exact", 1e-10), ("ida", 1e-6)):
        res = run(penetration("pulse"), t_end, params=P, t_eval=grid, solver=solver,
                  rtol=1e-10, **({"max_step": 0.0} if solver == "exact" else {}))
        assert [e.guard for e in res.events if e.kind == "guard"] == ["touch"]
        idx = np.searchsorted(res.t, grid, side="right") - 1
        scale = max(np.abs(X).max(), P["D"] / P["k3"])
        assert np.abs(res["bit.s"][idx] - X).max() < bound * scale
        assert np.abs(res["medium.plug.s"][idx] - X4).max() < bound * scale
