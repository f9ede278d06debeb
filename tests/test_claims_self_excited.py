"""The paper's claims about scene B (SCENES.md, B1-B6), as tests with numbers.

Scene B is our reconstruction of Fig. 1 (vibrolib.scenes.self_excited), with
the tuned sets of SCENES.md and, coupled, the medium k3 = 3 MN/m, zeta = 0.5,
D = 40 N, W = 20 N (the choices are explained in the scene's docstring; B2
shows why zeta = 0.2 was changed).  Runs: 30 impact periods at rtol 1e-8,
atol 1e-10; "after the transient" is the second half.  Independent numbers:
the designed frequencies, and the closed-form release time of a Kelvin-Voigt
contact ("max" law) on the striker mass.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vibrolib.scenes import metrics, run, self_excited, tuned_set

PERIODS = 30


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


def events(res, component, guard, window=None):
    return metrics.event_times(res, component, guard, window or (0.0, res.t_end))


def second_half(res):
    return (res.t_end / 2, res.t_end)


# ----------------------------------------------------------------------------- B1
@pytest.mark.parametrize("variant", ["rigid", "coupled"])
@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B1_impacts_at_the_designed_frequency_one_per_stick_slip_cycle(runs, variant, f):
    """After the transient the striker hits at f within 2 % (measured: rigid 0.01 %,
    coupled 0.4-0.9 % low), exactly once between two breakaways of the bit."""
    model, res = runs[variant, f]
    window = second_half(res)
    measured = metrics.impact_frequency(res, window)
    assert measured == pytest.approx(f, rel=0.02)
    touches = events(res, "contact", "touch", window)
    breaks = events(res, "friction", "breakaway", window)
    assert touches.size >= PERIODS // 2 - 1
    # one touch in every stick-slip cycle [breakaway_k, breakaway_k+1)
    per_cycle = np.histogram(touches, bins=breaks)[0]
    assert np.all(per_cycle == 1)


# ----------------------------------------------------------------------------- B2
@pytest.mark.parametrize("f", [5.0, 10.0, 15.0])
def test_B2_the_bit_never_leaves_the_medium(runs, f):
    """Coupled: the medium force stays above 10 N (measured 16.7 N; W = 20 N) over the
    whole run, the bit-medium contact never opens.  With SCENES.md's first guess
    of the medium (zeta = 0.2, D = 60 N) the bit does leave it after every blow:
    the claim can fail."""
    model, res = runs["coupled", f]
    assert np.min(res["medium.spring.F"]) > 10.0
    assert events(res, "medium.spring", "separate").size == 0
    if f == 10.0:
        _, loose = simulate("coupled", f, periods=10, zeta=0.2, D=60.0)
        assert events(loose, "medium.spring", "separate").size >= 8


# ----------------------------------------------------------------------------- B3
@pytest.mark.parametrize("f", [10.0, 15.0])
def test_B3_the_plug_moves_stepwise_only_at_the_impacts(runs, f):
    """Coupled: one slip episode per impact; each starts while the striker is in
    contact (0.45-0.5 ms after it touches) and ends less than 0.6 ms after the
    striker leaves; it lasts under 2 % of the cycle (measured 0.8-1.0 %); in between
    x4 does not move (< 1e-12 m)."""
    model, res = runs["coupled", f]
    touch = events(res, "contact", "touch")
    leave = events(res, "contact", "separate")
    start = events(res, "medium.plug", "yield")
    stop = events(res, "medium.plug", "arrest")
    assert start.size == stop.size == touch.size
    k = np.searchsorted(touch, start) - 1                   # the impact of each episode
    assert np.all(k == np.arange(touch.size))
    assert np.all(start < leave[k])                          # slip begins during contact
    assert np.all(stop - leave[k] < 6e-4)
    assert np.all(stop - start < 0.02 / f)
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
def test_B4_the_impact_force_is_the_contact_deflection_for_a_finite_time(runs, f):
    """The force is max(0, k_c delta + c_c delta') while the contact is closed and 0
    while open (to 1e-9 of its peak); on the rigid anvil each impact lasts the
    closed-form release time of the striker on the contact within 3 % (0.94 ms at
    10 Hz; the lever's springs shorten it by 1-2 %); coupled, 0.6-2.2 ms."""
    tuned = tuned_set(f)
    k, c = tuned["k_c"], tuned["c_c"]
    for variant in ("rigid", "coupled"):
        model, res = runs[variant, f]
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
        if variant == "rigid":
            expected = release_time(k, c, 0.16)
            assert np.all(np.abs(duration / expected - 1) < 0.03)
        else:
            assert np.all((duration > 0.5e-3 / (f / 10)) & (duration < 2.5e-3 / (f / 10)))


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
def test_B6_the_limit_cycle_stays_stable_while_drilling(runs, f):
    """Coupled, after the transient: the impact intervals vary by less than 1e-3 of the
    period (measured ~1e-7), the peak impact force by less than 1e-3, while the
    plug advances at every blow."""
    model, res = runs["coupled", f]
    window = second_half(res)
    touches = events(res, "contact", "touch", window)
    intervals = np.diff(touches)
    period = intervals.mean()
    assert np.max(np.abs(intervals - period)) < 1e-3 * period
    peaks = []
    for a, b in zip(touches[:-1], touches[1:]):
        sel = (res.t >= a) & (res.t < b)
        peaks.append(np.max(res["contact.F"][sel]))
    assert np.ptp(peaks) < 1e-3 * np.mean(peaks)
    assert events(res, "medium.plug", "yield", window).size == touches.size
