"""Plug and PrandtlPlug under a slow force ramp F = R t: elastic-perfectly-plastic response.

* Rigid-plastic ``Plug`` under a mass: stuck (and holding exactly F) until
  F = D at t* = D / R, then ``M x'' = R t - D``: x = R (t - t*)^3 / (6 M).
* ``PrandtlPlug`` (spring K in series with the plug) under a mass M: while
  stuck ``M x'' + K x = R t``, x = (R / K)(t - sin(omega t) / omega), so the
  plug starts moving exactly when ``R (t - sin(omega t) / omega) = D`` (solved
  by Brent's method on this closed form); afterwards the spring holds D,
  ``M x'' = R t - D`` and the plug is at x - D / K (a cubic in t - t*).
* Massless: the ramp on the medium with a dashpot C parallel to it:
  ``C x' + K x = R t`` while stuck, spring force R (t - tau (1 - exp(-t / tau))),
  tau = C / K; yield when it reaches D; then ``C x' = R t - D`` and the plug
  follows at x - D / K.
* Mirror images for the two-sided plug under -R t, and no slip ever for the
  one-sided plug pulled the other way.

Tolerances: RTOL = 1e-12, ATOL = 1e-14 m; event times within 1e-9 relative
(measured <= 2e-10), displacements within 1e-8 of the plug travel; a stuck plug
moves by at most STUCK_TOL = 1e-12 m (measured 1e-13 m, the projection at the
contact's touch).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import vibrolib as vl

RTOL, ATOL = 1e-12, 1e-14
M = 1.0        # kg
K = 1e4        # N/m, omega = 100 rad/s
D = 100.0      # N
R = 100.0      # N/s: slow (dynamic overshoot R / omega = 1 N = 1 % of D)
C = 100.0      # N s/m, massless case: tau = C / K = 0.01 s
OMEGA = math.sqrt(K / M)
TIME_TOL = 1e-9
POS_TOL = 1e-8
STUCK_TOL = 1e-12   # m: a stuck plug stays put (1e-10 of D / K; switches may project
                    # states by about the guard band, ~1e-13 m here)


def build(plug="prandtl", mass=True, dashpot=None, sign=1.0, **options):
    """push (F = sign R t) and optionally a mass on the loaded flange of a Plug or a
    PrandtlPlug (optionally with a parallel dashpot), whose other flange is the rock."""
    rock = vl.Fixed("rock")
    push = vl.PrescribedForce("push", force=sign * R * vl.t)
    if plug == "prandtl":
        medium = vl.PrandtlPlug("medium", k=K, D=D, **options)
    else:
        medium = vl.Plug("medium", D=D, **options)
    comps = [medium, rock, push]
    node, far = [medium.flange_a, push.flange], [medium.flange_b, rock.flange]
    if mass:
        bit = vl.Mass("bit", m=M)
        comps.append(bit)
        node.append(bit.flange_b)
    if dashpot is not None:
        dp = vl.Dashpot("dashpot", c=dashpot)
        comps.append(dp)
        node.append(dp.flange_a)
        far.append(dp.flange_b)
    return vl.assemble(vl.System("ramp", components=comps,
                                 connections=[vl.connect(*node), vl.connect(*far)]))


def plug_events(res, component="medium.plug"):
    return [e for e in res.events if e.component == component]


def yield_time_with_mass():
    """First instant at which R (t - sin(omega t) / omega) = D."""
    f = lambda t: R * (t - math.sin(OMEGA * t) / OMEGA) - D
    t_quasi = D / R
    return brentq(f, t_quasi - 2 / OMEGA, t_quasi + 2 / OMEGA, xtol=1e-16, rtol=1e-15)


def cubic_after(t, t_star, x_star, v_star, F_star):
    """x(t) for M x'' = R t - D from (x*, v*) at t*, where R t* - D = F_star."""
    s = np.asarray(t, float) - t_star
    return x_star + v_star * s + F_star * s ** 2 / (2 * M) + R * s ** 3 / (6 * M)


def test_rigid_plastic_plug_starts_exactly_at_D():
    """Mass on a Plug: stuck and holding exactly F = R t until t* = D / R, then the
    cubic x = R (t - t*)^3 / (6 M)."""
    t_star, t_end = D / R, D / R + 0.2
    res = vl.simulate(build("plug"), t_end, rtol=RTOL, atol=ATOL)
    evs = plug_events(res, "medium")
    assert [(e.guard, e.mode_before, e.mode_after) for e in evs] == [
        ("yield", "stuck", "slipping")]
    assert abs(evs[0].t - t_star) <= TIME_TOL * t_star
    t, x, f = res.t, res["bit.s"], res["medium.f"]
    before = t < t_star
    assert np.all(x[before] == 0.0)
    np.testing.assert_allclose(f[before], R * t[before], rtol=1e-9, atol=1e-9 * D)
    exact = np.where(before, 0.0, R * np.clip(t - t_star, 0, None) ** 3 / (6 * M))
    travel = R * 0.2 ** 3 / (6 * M)
    np.testing.assert_allclose(x, exact, rtol=0, atol=POS_TOL * travel)
    np.testing.assert_allclose(res["medium.s"], x, rtol=0, atol=1e-12 * travel)


@pytest.mark.parametrize("unilateral", [True, False])
def test_prandtl_plug_yields_when_spring_force_reaches_D(unilateral):
    """Mass on the PrandtlPlug: yield at the closed-form instant, with spring force D;
    the plug does not move before; afterwards x4 = x - D / K on the closed-form cubic."""
    t_star = yield_time_with_mass()
    t_end = t_star + 0.1
    res = vl.simulate(build(unilateral=unilateral), t_end, rtol=RTOL, atol=ATOL)
    evs = plug_events(res)
    assert [(e.guard, e.mode_before, e.mode_after) for e in evs] == [
        ("yield", "stuck", "slipping")]
    t_yield = evs[0].t
    assert abs(t_yield - t_star) <= TIME_TOL * t_star
    # the spring force at the instant of yield is D
    x_star = evs[0].state_before["bit.s"]
    assert K * (x_star - 0.0) == pytest.approx(D, rel=1e-9)
    t, x4 = res.t, res["medium.plug.s"]
    assert np.all(np.abs(x4[t < t_yield]) <= STUCK_TOL)
    # after yield: closed-form motion of the bit and the plug
    x_s = (R / K) * (t_star - math.sin(OMEGA * t_star) / OMEGA)
    v_s = (R / K) * (1 - math.cos(OMEGA * t_star))
    after = t > t_yield
    x_exact = cubic_after(t[after], t_star, x_s, v_s, R * t_star - D)
    travel = x_exact[-1] - D / K
    assert travel > 0
    np.testing.assert_allclose(res["bit.s"][after], x_exact, rtol=0, atol=POS_TOL * travel)
    np.testing.assert_allclose(x4[after], x_exact - D / K, rtol=0, atol=POS_TOL * travel)
    np.testing.assert_allclose(res["medium.spring.f" if not unilateral else "medium.spring.F"]
                               [after], (1 if unilateral else -1) * D * np.ones(after.sum()),
                               rtol=1e-9)


def test_prandtl_plug_massless_with_parallel_dashpot():
    """Massless: C x' + K x = R t while stuck; yield when R (t - tau (1 - e^(-t/tau)))
    reaches D; afterwards C x' = R t - D and x4 = x - D / K.  The node moves steadily
    into the medium (x' > 0 for t > 0): one touch, no separation, and the stuck plug
    does not move before it yields."""
    tau = C / K
    f = lambda t: R * (t - tau * (1 - math.exp(-t / tau))) - D
    t_star = brentq(f, 0.5 * D / R, 2 * D / R, xtol=1e-16, rtol=1e-15)
    t_end = t_star + 0.2
    res = vl.simulate(build(mass=False, dashpot=C), t_end, rtol=RTOL, atol=ATOL)
    seq = [(e.component, e.guard) for e in res.events]
    assert seq == [("medium.spring", "touch"), ("medium.plug", "yield")], seq[:6]
    t_yield = res.events[-1].t
    assert abs(t_yield - t_star) <= TIME_TOL * t_star
    t, x4 = res.t, res["medium.plug.s"]
    assert np.all(np.abs(x4[t < t_yield]) <= STUCK_TOL)
    after = t > t_yield
    s = t[after]
    x4_exact = R / (2 * C) * (s ** 2 - t_star ** 2) - D / C * (s - t_star)
    np.testing.assert_allclose(x4[after], x4_exact, rtol=0, atol=POS_TOL * x4_exact[-1])


def test_two_sided_plug_mirror_ramp():
    """Two-sided plug, bilateral spring, ramp -R t: the mirror image (yield_back at t*,
    plug moving in -x by the same amount)."""
    t_star = yield_time_with_mass()
    t_end = t_star + 0.1
    res = vl.simulate(build(unilateral=False, two_sided=True, sign=-1.0), t_end,
                      rtol=RTOL, atol=ATOL)
    evs = plug_events(res)
    assert [(e.guard, e.mode_before, e.mode_after) for e in evs] == [
        ("yield_back", "stuck", "slipping_back")]
    assert abs(evs[0].t - t_star) <= TIME_TOL * t_star
    x_s = (R / K) * (t_star - math.sin(OMEGA * t_star) / OMEGA)
    v_s = (R / K) * (1 - math.cos(OMEGA * t_star))
    x_end = cubic_after(t_end, t_star, x_s, v_s, R * t_star - D)
    travel = x_end - D / K
    assert res.final("medium.plug.s") == pytest.approx(-travel, rel=POS_TOL)


@pytest.mark.slow
def test_one_sided_plug_never_slips_backwards():
    """The paper's one-sided plug pulled in -x through a bilateral spring: the spring
    force passes -D (here -3 D) but the plug never moves."""
    t_end = 3 * D / R
    res = vl.simulate(build(unilateral=False, sign=-1.0), t_end, rtol=RTOL, atol=ATOL)
    assert plug_events(res) == []
    assert np.all(res["medium.plug.s"] == 0.0)
    assert res["medium.plug.f"].min() < -2.5 * D
    # bit: (R / K)(t - sin(omega t) / omega), mirrored
    t = res.t
    exact = -(R / K) * (t - np.sin(OMEGA * t) / OMEGA)
    np.testing.assert_allclose(res["bit.s"], exact, rtol=0, atol=1e-8 * abs(exact[-1]))
