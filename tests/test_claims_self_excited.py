"""The paper's claims about scene B (SCENES.md, B1-B6), as tests with numbers.

Scene B is our reconstruction of Fig. 1 (vibrolib.scenes.self_excited), with
the tuned sets of SCENES.md and, coupled, the medium k3 = 3 MN/m, zeta = 0.5,
D = 40 N, W = 20 N (the choices are explained in the scene's docstring; B2
shows why zeta = 0.2 was changed).  Runs: 30 impact periods at rtol 1e-8,
atol 1e-10; "after the transient" is the second half.  Independent numbers:
the designed frequencies, the closed-form release time of a Kelvin-Voigt
contact ("max" law) on the striker mass, and the reference solution of
tests/references/scene_b.py (SCENES.md's equations written out and integrated
by scipy, no vibrolib inside) run over the same 30 periods: every instant the
claims use agrees with it to 7e-8 s at these tolerances (tests/
test_scene_b_reference.py: 2e-9 s at rtol 1e-10), so the bounds below are the
reference's numbers, with a tolerance of 3e-7 s on instants and 1e-5 on ratios.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from references import scene_b
from vibrolib.scenes import metrics, run, self_excited, tuned_set

PERIODS = 30
INSTANT = 3e-7          # [s] vibrolib (rtol 1e-8) against the reference: measured 7e-8 s

pytestmark = pytest.mark.slow


def simulate(variant, f, periods=PERIODS, **params):
    model = self_excited(variant, f=f, **params)
    return model, run(model, periods / f)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for f in (5.0, 10.0, 15.0):
        out["rigid", f] = simulate("rigid", f)
        out["coupled", f] = simulate("coupled", f)
    return out


@pytest.fixture(scope="module")
def references():
    return {(variant, f): scene_b.solve(PERIODS / f, f, coupled=variant == "coupled")
            for f in (5.0, 10.0, 15.0) for variant in ("rigid", "coupled")}


def events(res, component, guard, window=None):
    return metrics.event_times(res, component, guard, window or (0.0, res.t_end))


def second_half(res):
    return (res.t_end / 2, res.t_end)


# ----------------------------------------------------------------------------- B1
@pytest.mark.parametrize("variant", ["rigid", "coupled"])
@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B1_impacts_at_the_designed_frequency_one_per_stick_slip_cycle(runs, references,
                                                                       variant, f):
    """After the transient the striker hits at the reference's frequency (to 1e-6;
    measured 4e-8), which is f within 1e-4 on the rigid anvil (measured 4e-5) and
    0.5-1 % low coupled (the medium yields under the blows: 4.98, 9.93, 14.86 Hz);
    exactly once between two breakaways of the bit."""
    model, res = runs[variant, f]
    ref = references[variant, f]
    window = second_half(res)
    measured = metrics.impact_frequency(res, window)
    expected = 1.0 / np.mean(np.diff(ref.event_times("contact", "touch", window)))
    assert measured == pytest.approx(expected, rel=1e-6)
    if variant == "rigid":
        assert expected == pytest.approx(f, rel=1e-4)
    else:
        assert 0.985 * f < expected < 0.998 * f
    touches = events(res, "contact", "touch", window)
    breaks = events(res, "friction", "breakaway", window)
    assert touches.size >= PERIODS // 2 - 1
    # one touch in every stick-slip cycle [breakaway_k, breakaway_k+1)
    per_cycle = np.histogram(touches, bins=breaks)[0]
    assert np.all(per_cycle == 1)


# ----------------------------------------------------------------------------- B2
@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B2_the_bit_never_leaves_the_medium(runs, references, f):
    """Coupled: the medium force stays above 16 N (W = 20 N) over the whole run, as in
    the reference at the same instant (to 1e-5), and the bit-medium contact
    never opens, in either.  With SCENES.md's first guess of the medium (zeta =
    0.2, D = 60 N) the bit does leave it after every blow, in both: the claim can
    fail."""
    model, res = runs["coupled", f]
    ref = references["coupled", f]
    k = int(np.argmin(res["medium.spring.F"]))
    state = ref.states(res.t[k:k + 1])[:, 0]
    assert res["medium.spring.F"][k] == pytest.approx(ref.p["k3"] * (state[4] - state[6]),
                                                      rel=1e-5)       # measured 9e-7
    assert res["medium.spring.F"][k] > 16.0
    assert events(res, "medium.spring", "separate").size == 0
    assert ref.event_times("medium.spring", "separate").size == 0
    if f == 10.0:
        _, loose = simulate("coupled", f, periods=10, zeta=0.2, D=60.0)
        ref_loose = scene_b.solve(1.0, f, zeta=0.2, D=60.0)
        opened = events(loose, "medium.spring", "separate")
        assert opened.size >= 8
        np.testing.assert_allclose(opened, ref_loose.event_times("medium.spring", "separate"),
                                   rtol=0, atol=INSTANT)


# ----------------------------------------------------------------------------- B3
@pytest.mark.parametrize("f", [10.0, 15.0])
def test_B3_the_plug_moves_stepwise_only_at_the_impacts(runs, references, f):
    """Coupled: one slip episode per impact; each starts while the striker is in
    contact and ends shortly after the striker leaves, at the reference's instants
    (to 3e-7 s); it lasts under 1.2 % of the cycle (reference: 0.8-1.0 %); in
    between x4 does not move (< 1e-12 m) and after each step it is the reference's (1e-5)."""
    model, res = runs["coupled", f]
    ref = references["coupled", f]
    touch = events(res, "contact", "touch")
    leave = events(res, "contact", "separate")
    start = events(res, "medium.plug", "yield")
    stop = events(res, "medium.plug", "arrest")
    assert start.size == stop.size == touch.size
    for mine, guard in ((start, "yield"), (stop, "arrest")):
        np.testing.assert_allclose(mine, ref.event_times("medium.plug", guard), rtol=0,
                                   atol=INSTANT)
    # x4 after each step (at each arrest): the reference's, to 1e-5
    np.testing.assert_allclose([metrics.value_at(res, "medium.plug.s", t) for t in stop],
                               [ref.plug(t) for t in stop], rtol=1e-5)
    k = np.searchsorted(touch, start) - 1                   # the impact of each episode
    assert np.all(k == np.arange(touch.size))
    assert np.all(start < leave[k])                          # slip begins during contact
    assert np.all(stop - leave[k] < 6e-4)
    assert np.all(stop - start < 0.012 / f)
    x4, t = res["medium.plug.s"], res.t
    for a, b in zip(stop, np.r_[touch[1:], res.t_end]):     # from each arrest to the next blow
        between = (t > a) & (t < b)
        assert np.ptp(x4[between]) < 1e-12
    assert np.all(np.diff(x4) >= -1e-14) and x4[-1] > 0     # stepwise, forward


# ----------------------------------------------------------------------------- B4
def release_time(k, c, m):
    """Closed form: a mass m hitting a Kelvin-Voigt contact (k, c) leaves it ("max" law)
    when k x + c x' = 0, x(t) = v0/wd exp(-zeta w t) sin(wd t), whatever v0."""
    w = math.sqrt(k / m)
    z = c / (2 * math.sqrt(k * m))
    wd = w * math.sqrt(1 - z * z)
    g = lambda t: k * math.sin(wd * t) / wd + c * (math.cos(wd * t)    # noqa: E731
                                                   - z * w / wd * math.sin(wd * t))
    return brentq(g, 1e-12, math.pi / wd)


@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B4_the_impact_force_is_the_contact_deflection_for_a_finite_time(runs, references,
                                                                         f):
    """The force is max(0, k_c delta + c_c delta') while the contact is closed and 0
    while open (to 1e-9 of its peak); each impact lasts as long as in the reference
    (to 3e-7 s); on the rigid anvil that is the closed-form release time of the
    striker on the contact within 3 % (0.94 ms at 10 Hz; the lever's springs
    shorten it by 1-2 %)."""
    tuned = tuned_set(f)
    k, c = tuned["k_c"], tuned["c_c"]
    for variant in ("rigid", "coupled"):
        model, res = runs[variant, f]
        ref = references[variant, f]
        t, F = res.t, res["contact.F"]
        delta, rate = res["contact.delta"], -res["contact.v_rel"]
        at_event = np.isin(t, [e.t for e in res.events])
        inside, outside = (delta > 0) & ~at_event, (delta < 0) & ~at_event
        law = np.maximum(0.0, k * delta + c * rate)
        assert np.max(np.abs(F[inside] - law[inside])) < 1e-9 * F.max()
        assert np.max(np.abs(F[outside])) < 1e-9 * F.max()
        touch = events(res, "contact", "touch")
        done = events(res, "contact", "release")
        duration = done[:touch.size] - touch[:done.size]
        assert np.all(duration > 0)
        ref_duration = ref.event_times("contact", "release") - ref.event_times("contact",
                                                                                "touch")
        np.testing.assert_allclose(duration, ref_duration, rtol=0, atol=INSTANT)
        if variant == "rigid":
            expected = release_time(k, c, 0.16)
            assert np.all(np.abs(duration / expected - 1) < 0.03)


# ----------------------------------------------------------------------------- B5
def test_B5_harder_media_and_stronger_blows_drill_faster():
    """Coupled at 15 Hz.  Media that differ in stiffness only (the same dashpot c3 =
    1732 N s/m, zeta = 0.5 at 3 MN/m): ROP grows with k3 over 1, 2, 3, 5 MN/m at
    D = 25 and 40 N (measured 0.19-0.25 and 0-0.126 mm/s).  At the same damping
    ratio instead, it grows with k3 only near the threshold (D = 40 N: 0.006 to
    0.099 mm/s; below 35 N the softer, less damped media overtake, Fig. 13a).  For
    one medium, ROP grows with the intensity of the blows (the lever ratio 0.9, 1,
    1.1: mean impact force P 0.53, 0.58, 0.65 N).  With D = 60 N nothing moves."""
    f = 15.0
    model = self_excited("coupled", f=f)
    # the default medium drills at the reference's rate (to 1e-5; measured 7e-7)
    res, ref = run(model, 20 / f), scene_b.solve(20 / f, f)
    assert metrics.rop(res) == pytest.approx(ref.rop(), rel=1e-5)
    c3 = 2 * 0.5 * math.sqrt(3e6 * 1.0)

    def measure(**params):
        res = run(model, 20 / f, params=params)
        return metrics.scene_metrics(model, res, params=params)

    stiffness = (1e6, 2e6, 3e6, 5e6)
    for d in (25.0, 40.0):
        rops = [measure(k3=k3, D=d, zeta=c3 / (2 * math.sqrt(k3)))["rop"] for k3 in stiffness]
        assert rops[0] > -1e-15 and np.all(np.diff(rops) > 0), (d, rops)
    rops = [measure(k3=k3)["rop"] for k3 in stiffness]          # zeta = 0.5, D = 40 N
    assert rops[0] > 0 and np.all(np.diff(rops) > 0)
    blows = [measure(lam=lam) for lam in (0.9, 1.0, 1.1)]
    assert np.all(np.diff([m["mean_contact_force"] for m in blows]) > 0)
    assert np.all(np.diff([m["rop"] for m in blows]) > 0)
    assert measure(D=60.0)["rop"] == pytest.approx(0.0, abs=1e-12)


# ----------------------------------------------------------------------------- B6
@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B6_the_limit_cycle_stays_stable_while_drilling(runs, references, f):
    """Coupled, after the transient: the impact intervals vary by less than 5e-5 of the
    period in the reference (measured 1.1e-5 at 5 Hz) and vibrolib's are the
    reference's to 3e-7 s; the peak impact force varies by less than 1e-4 in the
    reference (measured 3.3e-5 at 5 Hz) and
    vibrolib's sampled peaks lie within 1e-3 below it (the output points miss the
    top by ~2e-5); the plug advances at every blow."""
    model, res = runs["coupled", f]
    ref = references["coupled", f]
    window = second_half(res)
    touches = events(res, "contact", "touch", window)
    ref_touches = ref.event_times("contact", "touch", window)
    np.testing.assert_allclose(touches, ref_touches, rtol=0, atol=INSTANT)
    intervals = np.diff(ref_touches)
    period = intervals.mean()
    assert np.max(np.abs(intervals - period)) < 5e-5 * period
    _, ref_peaks = ref.peak_contact_forces(window)
    assert np.ptp(ref_peaks) < 1e-4 * np.mean(ref_peaks)
    peaks = []
    for a, b in zip(touches[:-1], touches[1:]):
        sel = (res.t >= a) & (res.t < b)
        peaks.append(np.max(res["contact.F"][sel]))
    assert np.all((np.array(peaks) < ref_peaks[:-1] * (1 + 1e-6))
                  & (np.array(peaks) > ref_peaks[:-1] * (1 - 1e-3)))
    assert events(res, "medium.plug", "yield", window).size == touches.size
