"""The paper's claims about scene A (SCENES.md, A1-A5), as tests with numbers.

Setting (unless a test says otherwise): the paper's pulses of 2 ms, m1 = 10 kg
(our assumption), zeta = 0.5, D = 100 kN, W = 0 (Eq. 1).  Independent numbers
come from ``references/scene_a.py`` (SCENES.md's equations integrated by
scipy's DOP853, no vibrolib): the no-slip peak medium force ``N_peak`` of a
pulse, single blows, and the bound ``f I / c3`` on the ROP.  vibrolib runs at
rtol 1e-8, atol 1e-10 (the scenes' default).

What the reconstruction shows and the paper's wording do not always match;
where they differ the test says so (A3).
"""

import math

import numpy as np
import pytest

from vibrolib.scenes import metrics, penetration, run

from references.scene_a import SceneA, pulse_edges, pulse_peak_force, slip_band

pytestmark = pytest.mark.slow          # each claim: 20-100 s on two loaded cores

M1, TAU, D = 10.0, 0.002, 1e5


@pytest.fixture(scope="module")
def pulses():
    return penetration("pulse")


def rop_of(model, blows, **params):
    res = run(model, blows / params["f"], params=params)
    return metrics.rop(res), res


def yields(res):
    return metrics.event_times(res, "medium.plug", "yield", (0.0, res.t_end))


def reference_rop(k3, F0, d, f=10.0, blows=10, zeta=0.5):
    """ROP of the reference over the second half of ``blows`` pulses [m/s]."""
    t_end = blows / f
    ref = SceneA(M1, k3, d, zeta).run(t_end, edges=pulse_edges(F0, TAU, f, t_end),
                                      t_eval=[t_end / 2])
    return (ref.final[2] - ref.samples[3][0]) / (t_end / 2)


# ----------------------------------------------------------------------------- A1
def test_A1_soft_medium_takes_the_impacts_as_oscillation(pulses):
    """Very soft medium (k3 = 1 MN/m), impact forces 150-250 kN: the bit oscillates
    by 50-85 mm, the plug does not move at all, and all the work of the pulses
    goes into the oscillation (dissipated by the dashpot).  The same pulses on a
    5 MN/m medium move the plug and spend > 20 % of their work on penetration."""
    for F0 in (1.5e5, 2e5, 2.5e5):
        n_peak = pulse_peak_force(M1, 1e6, 0.5, F0, TAU)        # independent: 51, 68, 85 kN
        assert n_peak < 0.9 * D
        params = dict(k3=1e6, F0=F0, f=10.0, zeta=0.5, D=D)
        res = run(pulses, 0.35, params=params)                   # three pulses
        assert yields(res).size == 0
        assert np.max(np.abs(res["medium.plug.s"])) < 1e-12       # x4 stays put
        assert np.max(res["bit.s"]) > 0.045                       # x3 oscillates (m)
        assert np.max(res["medium.spring.F"]) == pytest.approx(n_peak, rel=1e-4)
        work, dashpot, plastic = energy(res, 1e6, F0)
        assert abs(plastic) < 1e-9 * work
        assert dashpot == pytest.approx(work, rel=2e-3)           # kinetic/elastic ~ 0 at end
    # contrast: a hard medium turns part of the same impacts into penetration
    res = run(pulses, 0.35, params=dict(k3=5e6, F0=2.5e5, f=10.0, zeta=0.5, D=D))
    work, dashpot, plastic = energy(res, 5e6, 2.5e5)
    assert yields(res).size == 3 and plastic / work > 0.2         # measured 0.23


def energy(res, k3, F0):
    """Work of the pulses, dashpot dissipation and plastic work D * x4 [J] (trapezoid)."""
    t, v = res.t, res["bit.v"]
    c3 = 2 * 0.5 * math.sqrt(k3 * M1)
    work = np.trapezoid(F0 * res["pulses.gate"] * v, t)
    dashpot = np.trapezoid(c3 * v * v, t)
    return work, dashpot, D * res.final("medium.plug.s")


def test_A1_sweep_no_slip_above_the_resonance():
    """Fig. 4: the sweep's defaults (5 MN/m, zeta = 0.1, 10 kN on a 65 kN thrust, D = 100 kN)
    from 60 Hz to twice the resonance (225 Hz) at 40 Hz/s.  The plug slips only in
    the band where the linear steady-state force W + F0 A(f) exceeds D (closed form
    99.1-122.5 Hz around the 112.5 Hz resonance; simulated 99.7-122.8 Hz, within 1 %);
    above it, up to 225 Hz, it never slips again and x4 does not change."""
    f_lo, f_hi = slip_band(M1, 5e6, 0.1, 6.5e4, 1e4, D)
    f_n = math.sqrt(5e6 / M1) / (2 * math.pi)
    assert f_lo < f_n < f_hi
    rate, f0 = 40.0, 60.0
    res = run(penetration("sweep", f0=f0, rate=rate), (2 * f_n - f0) / rate, t_eval=None)
    freq = f0 + rate * yields(res)
    assert freq.size > 20
    assert freq.min() > 0.99 * f_lo and freq.max() < 1.01 * f_hi
    after = res.t > (1.01 * f_hi - f0) / rate
    assert np.ptp(res["medium.plug.s"][after]) == 0.0
    assert metrics.event_times(res, "medium.spring", "separate", (0.0, res.t_end)).size == 0


# ----------------------------------------------------------------------------- A2
def test_A2_rop_rises_with_impact_intensity_and_hardness(pulses):
    """At 10 blows/s, D = 100 kN: ROP grows with the impact force (150-300 kN, k3 = 5 MN/m)
    and with the stiffness (1-5 MN/m at 300 kN); the 300 kN value against the reference."""
    by_force = [rop_of(pulses, 10, k3=5e6, F0=F0, f=10.0, zeta=0.5, D=D)[0]
                for F0 in (1.5e5, 2e5, 2.5e5, 3e5)]
    by_k3 = [rop_of(pulses, 10, k3=k3, F0=3e5, f=10.0, zeta=0.5, D=D)[0]
             for k3 in (1e6, 2e6, 3.5e6, 5e6)]
    # 150 kN: 0 (after the first blow the bit rebounds off the medium and the next
    # blows meet it below the threshold); 200, 250, 300 kN: 0.073, 0.164, 0.263 m/s
    assert by_force[0] >= 0.0 and np.all(np.diff(by_force) > 0)
    assert by_k3[0] >= 0.0 and np.all(np.diff(by_k3) > 0)
    # k3 = 1 MN/m barely yields: its no-slip peak is 101.9 kN, just above D
    assert pulse_peak_force(M1, 1e6, 0.5, 3e5, TAU) == pytest.approx(1.019e5, rel=1e-3)
    assert by_force[-1] == pytest.approx(reference_rop(5e6, 3e5, D), rel=1e-6)   # 0.263 m/s


# ----------------------------------------------------------------------------- A3
def test_A3_linear_when_blows_add_up_nonlinear_when_the_medium_weakens(pulses):
    """Linear: a soft medium (1 MN/m) under small impacts (150 kN), D = 40 kN, P/D raised
    by the blow rate (5-40 blows/s, P/D 0.04-0.3): every blow advances the plug by
    the same 5.48 mm (within 0.2 %), so ROP is proportional to P/D, as the
    reference train gives.  Non-linear: a stiff medium (5 MN/m) under large impacts
    (300 kN), P/D raised by lowering D from 0.8 to 0.1 N_peak: the slope of ROP
    against P/D falls more than 5-fold and ROP stays below the bound f I / c3.

    (In our reconstruction the contrast comes from *how* P/D grows; the stiff medium
    is also linear in the blow rate, unlike the paper's wording.)"""
    base = dict(k3=1e6, F0=1.5e5, zeta=0.5, D=4e4, tau=TAU)
    rates = (5.0, 10.0, 20.0, 40.0)
    rops = np.array([rop_of(pulses, 10, f=f, **base)[0] for f in rates])
    step = rops / np.array(rates)
    assert np.max(np.abs(step / step[0] - 1)) < 2e-3
    assert step[1] == pytest.approx(reference_rop(1e6, 1.5e5, 4e4) / 10.0, rel=1e-6)

    n_peak = pulse_peak_force(M1, 5e6, 0.5, 3e5, TAU)            # 213 kN
    P = 3e5 * TAU * 10.0
    x = P / n_peak * np.array([1.25, 2.5, 5.0, 10.0])
    rops = np.array([rop_of(pulses, 10, k3=5e6, F0=3e5, zeta=0.5, D=P / xi, tau=TAU, f=10.0)[0]
                     for xi in x])
    slopes = np.diff(rops) / np.diff(x)
    assert np.all(rops > 0) and np.all(np.diff(rops) > 0)
    assert np.all(np.diff(slopes) < 0) and slopes[0] / slopes[-1] > 5     # measured 7.8
    c3 = 2 * 0.5 * math.sqrt(5e6 * M1)
    assert np.all(rops < 10.0 * 3e5 * TAU / c3)                  # 0.85 m/s


# ----------------------------------------------------------------------------- A4
def test_A4_a_fifth_of_the_threshold_as_impacts_moves_the_plug(pulses):
    """Fig. 10's setting (5 MN/m, 300 kN x 2 ms): the first blow moves the plug exactly
    when P/D exceeds P / N_peak (0.028, 0.070, 0.141 at 10, 25, 50 blows/s, all
    below 0.2); at P/D = 0.2 the plug advances at every rate, while a static load
    of 0.2 D alone never moves it."""
    n_peak = pulse_peak_force(M1, 5e6, 0.5, 3e5, TAU)
    for f in (10.0, 25.0, 50.0):
        P = 3e5 * TAU * f
        onset = P / n_peak
        assert onset < 0.2
        for factor, slips in ((0.97, 0), (1.03, 1)):
            res = run(pulses, 1.5 / f, params=dict(k3=5e6, F0=3e5, zeta=0.5, tau=TAU, f=f,
                                                   D=P / (factor * onset)))
            assert yields(res).size == slips
        assert rop_of(pulses, 10, k3=5e6, F0=3e5, zeta=0.5, tau=TAU, f=f, D=P / 0.2)[0] > 0.1
    static = run(pulses, 1.0, params=dict(k3=5e6, F0=0.0, zeta=0.5, D=D, W=0.2 * D, f=10.0))
    assert yields(static).size == 0 and static.final("medium.plug.s") == 0.0


# ----------------------------------------------------------------------------- A5
@pytest.mark.parametrize("zeta", [0.5, 1.0, 1.5])
def test_A5_under_critical_and_over_damped_follow_one_pattern(pulses, zeta):
    """At 25 blows/s, 300 kN, 5 MN/m, for zeta = 0.5, 1 (critical) and 1.5: no penetration
    below the onset P / N_peak(zeta) (0.070, 0.104, 0.139), then ROP rising with
    P/D at a falling slope, the same shape for every damping."""
    n_peak = pulse_peak_force(M1, 5e6, zeta, 3e5, TAU)
    P = 3e5 * TAU * 25.0
    x = P / n_peak * np.array([0.9, 1.5, 3.0, 6.0, 12.0])
    rops = np.array([rop_of(pulses, 10, k3=5e6, F0=3e5, zeta=zeta, tau=TAU, f=25.0,
                            D=P / xi)[0] for xi in x])
    assert abs(rops[0]) < 1e-12
    assert np.all(np.diff(rops) > 0)
    slopes = np.diff(rops[1:]) / np.diff(x[1:])
    assert np.all(np.diff(slopes) < 0)
