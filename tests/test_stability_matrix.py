"""The fast cases of the stability matrix (benchmarks/stability.py, issue 8 item 11).

Each case runs scene A or B once through ``vibrolib.scenes.run`` with a step
and a wall budget, and asserts one of:

* correct: the run reached t_end, its yield/arrest sequence equals that of
  the closed-form reference (benchmarks/scene_a_exact.py, no vibrolib inside),
  x3 and x4 at t_end agree within ``max(1e3 rtol, 1e-9)`` of the motion's
  scale, and the energy balance (input work = dashpot + plastic work + change
  of kinetic and elastic energy) closes within ``max(ENERGY_TOL, 10 rtol)``
  of the input work;
  (plus ``10 atol`` over that scale; a motion below 100 atol must come with a
  warning);
* diagnosed: the run stopped and its diagnostic names the cause (``match``).

Cases that currently fail wrongly inside the paper's range (a false failure,
or a silently wrong value) are ``xfail(strict=True)`` with the cause: they
flip to XPASS, and so fail, once the library is fixed, so that the lead
removes the mark.  The reference itself is tested against closed forms below.
"""

from __future__ import annotations

import math
import os
import re
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "benchmarks"))

import stability as S  # noqa: E402
from scene_a_exact import Mode, SceneAExact  # noqa: E402

ENERGY_TOL = 1e-5
"""Energy residual allowed, relative to the input work, or 10 rtol if larger
(measured: 1e-9 .. 2e-7 at rtol 1e-8, 1.4e-6 at 1e-6, 2.5e-4 at 1e-4; the
quadrature of the dissipation is O(h^4) per step)."""

CASES = {c.name: c for c in S.all_cases()}

# name -> expected outcome: "correct", ("diagnosed", regex) or ("xfail", reason)
EXPECT = {
    "A base": "correct",
    "k3 = 1e+05": "correct",
    "k3 = 1e+06": "correct",
    "k3 = 2e+06": "correct",
    "k3 = 1e+08": "correct",
    "zeta = 0": "correct",
    "zeta = 0.9": "correct",
    "zeta = 0.99": "correct",
    "zeta = 1": "correct",
    "zeta = 1.01": "correct",
    "zeta = 1.1": "correct",
    "zeta = 1.5": "correct",
    "zeta = 3": "correct",
    "zeta = 10": "correct",
    "pulse zeta = 0.5": "correct",
    "pulse zeta = 1": "correct",      # was a false ChatteringError (issue 8 item 2)
    "pulse zeta = 1.01": "correct",
    "pulse zeta = 1.1": "correct",
    "pulse zeta = 1.5": "correct",
    "pulse f = 5, zeta = 0.9": "correct",
    "pulse f = 5, zeta = 0.99": "correct",
    "pulse f = 5, zeta = 1": "correct",
    "pulse f = 5, zeta = 1.01": "correct",      # was a false ChatteringError (issue 8 item 2)
    "pulse f = 5, zeta = 1.1": "correct",
    "pulse f = 10, zeta = 0.9": "correct",
    "pulse f = 10, zeta = 0.99": "correct",
    "pulse f = 10, zeta = 1": "correct",      # was a false ChatteringError (issue 8 item 2)
    "pulse f = 10, zeta = 1.01": "correct",
    "pulse f = 10, zeta = 1.1": "correct",
    "pulse f = 25, zeta = 0.9": "correct",
    "pulse f = 25, zeta = 0.99": "correct",
    "pulse f = 25, zeta = 1": "correct",
    "pulse f = 25, zeta = 1.01": "correct",
    "pulse f = 25, zeta = 1.1": "correct",
    "D = 1e+00": "correct",
    "D = 1e+03": "correct",
    "D = 5e+04": "correct",
    "D = 3e+05": "correct",
    "I = 1e-06": ("xfail", "the motion (1.4e-10 m) is below atol = 1e-10: the run says so "
                  "(PrecisionWarning), but at that atol its separations are not resolved; "
                  "scenes.run(atol=None) scales atol to the motion and resolves them "
                  "(tests/test_trust.py)"),
    "I = 1e-03": "correct",
    "I = 1e+00": "correct",
    "I = 1e+04": "correct",
    "m1 = 1e+00": "correct",
    "m1 = 1e+02": "correct",
    "rtol = 1e-04": "correct",
    "rtol = 1e-06": "correct",
    "rtol = 1e-10": "correct",
    "W = 5e4": "correct",
    "pulse W = 5e4": "correct",
    "grazing yield D = peak*(1+1e-06)": "correct",
    "grazing yield D = peak*(1-1e-06)": "correct",
    "grazing yield D = peak*(1+1e-09)": "correct",
    "grazing yield D = peak*(1-1e-09)": "correct",
    "grazing contact +1e-06 of the gap": "correct",
    "grazing contact -1e-06 of the gap": "correct",
    "corner k3 = 1e6, D = 5e4, zeta = 1": "correct",
    "corner k3 = 1e6, D = 3e5, zeta = 1.5": "correct",
}

def params():
    out = []
    for name, expect in EXPECT.items():
        marks = []
        if isinstance(expect, tuple) and expect[0] == "xfail":
            marks.append(pytest.mark.xfail(strict=True, reason=expect[1]))
        out.append(pytest.param(name, expect, id=name, marks=marks))
    return out


@pytest.mark.parametrize("name, expect", params())
def test_matrix_case(name, expect):
    case = CASES[name]
    row = S.run_case(case, repeat=1)
    detail = (f"{name}: verdict {row['verdict']}, status {row['status']}: {row['message']}; "
              f"err_x {row['err_x']} (tol {row['tol']}), yield+arrest/separations "
              f"lib {row['events_lib']} ref {row['events_ref']}, energy {row['energy']}")
    if isinstance(expect, tuple) and expect[0] == "diagnosed":
        assert row["status"] == "failed", detail
        assert re.search(expect[1], row["message"]), detail
        return
    assert row["status"] == "ok", detail
    assert row["verdict"] == "correct", detail
    if case.scene == "A" and row["energy"] is not None:
        assert abs(row["energy"]) <= max(ENERGY_TOL, 10 * case.rtol), detail


# ----------------------------------------------------------------------------- event logs
SEPARATIONS = {
    # (critical and slightly overdamped runs used to log separations at psi ~ 1e-17 m,
    # where the bit creeps back towards the surface without crossing it: fixed, the
    # creeping crossing is re-armed; they are checked below as plain cases)
    # (the second blow of "grazing contact -1e-06 of the gap" drives the bit 1.5e-8 m
    # into the medium, about one guard band: its separation used to be lost, the
    # restart shift of the 'separate' guard being released only two bands out)
}


@pytest.mark.parametrize("name", [
    pytest.param(n, id=n, marks=pytest.mark.xfail(strict=True, reason=r))
    for n, r in SEPARATIONS.items()] + [pytest.param(n, id=n) for n in (
        "zeta = 1", "zeta = 1.01", "f = 5, zeta = 1",
        "grazing contact -1e-06 of the gap")] + [pytest.param("A base", id="A base"),
                                        pytest.param("grazing contact +1e-06 of the gap",
                                                     id="grazing contact +1e-06")])
def test_separations_match_the_reference(name):
    """Contacts and separations are part of the result (the event log): their count
    must equal the reference's, as for yields and arrests."""
    row = S.run_case(CASES[name], repeat=1)
    assert row["status"] == "ok", row["message"]
    lib_seps = int(row["events_lib"].split("/")[1])
    ref_seps = int(row["events_ref"].split("/")[1])
    assert lib_seps == ref_seps, f"{name}: {lib_seps} separations, reference {ref_seps}"


# ----------------------------------------------------------------------------- the reference
def test_reference_free_oscillation_matches_closed_forms():
    """The modal form against textbook closed forms, under, critically and over damped."""
    m, k = 10.0, 5e6
    w0 = math.sqrt(k / m)
    t = np.linspace(0, 0.05, 201)
    for zeta in (0.3, 1.0, 2.0):
        c = 2 * zeta * math.sqrt(k * m)
        x, v = Mode(m, c, k, 0.0).state(0.0, 1.0, t)
        a = zeta * w0
        if zeta < 1:
            wd = w0 * math.sqrt(1 - zeta ** 2)
            exact = np.exp(-a * t) * np.sin(wd * t) / wd
            rate = np.exp(-a * t) * (np.cos(wd * t) - a * np.sin(wd * t) / wd)
        elif zeta == 1:
            exact = t * np.exp(-w0 * t)
            rate = (1 - w0 * t) * np.exp(-w0 * t)
        else:
            root = math.sqrt(zeta ** 2 - 1)
            r1, r2 = -w0 * (zeta - root), -w0 * (zeta + root)
            exact = (np.exp(r1 * t) - np.exp(r2 * t)) / (r1 - r2)
            rate = (r1 * np.exp(r1 * t) - r2 * np.exp(r2 * t)) / (r1 - r2)
        assert np.max(np.abs(x - exact)) <= 1e-14 / w0
        assert np.max(np.abs(v - rate)) <= 1e-13
    # the viscous (open) mode: v = v0 exp(-c t / m), x = v0 m / c (1 - exp(-c t / m))
    x, v = Mode(m, 100.0, 0.0, 0.0).state(0.0, 2.0, t)
    assert np.allclose(v, 2.0 * np.exp(-10.0 * t), rtol=1e-14)
    assert np.allclose(x, 0.2 * -np.expm1(-10.0 * t), rtol=1e-13)


def test_reference_single_impulse_slip():
    """One impulse from rest: slip starts where k3 x3 = D on the damped free response
    and the plug moves by (m v1 - D (t2 - t1)) / c with t2 - t1 = m/c ln(1 + c v1 / D)."""
    m, k, D, zeta, I = 10.0, 5e6, 1e5, 0.5, 600.0
    c = 2 * zeta * math.sqrt(k * m)
    sol = SceneAExact(m1=m, k3=k, D=D, zeta=zeta, I=I, f=1 / 0.01).solve(0.0199)
    kinds = [kind for _, kind in sol.events]
    assert kinds[:2] == ["yield", "arrest"]
    t1, t2 = sol.events[0][0], sol.events[1][0]
    w0 = math.sqrt(k / m)
    wd = w0 * math.sqrt(1 - zeta ** 2)
    s = t1 - 0.01
    v0 = I / m
    assert k * v0 * math.exp(-zeta * w0 * s) * math.sin(wd * s) / wd == pytest.approx(D, rel=1e-12)
    v1 = v0 * math.exp(-zeta * w0 * s) * (math.cos(wd * s) - zeta * w0 / wd * math.sin(wd * s))
    assert t2 - t1 == pytest.approx(m / c * math.log1p(c * v1 / D), rel=1e-11)
    x4 = sol.final[2]
    assert x4 == pytest.approx((m * v1 - D * (t2 - t1)) / c, rel=1e-11)


def test_reference_grazing_peak():
    """The peak medium force of one blow (used to place the grazing cases) is the
    closed-form maximum k3 (v0 / w0) exp(-zeta phi / sqrt(1 - zeta^2)), phi = acos(zeta)."""
    m, k, zeta, I = 10.0, 5e6, 0.5, 600.0
    peak = SceneAExact(m1=m, k3=k, D=1e30, zeta=zeta, I=I, f=15.0).peak_force_single_impulse(1.0)
    w0 = math.sqrt(k / m)
    phi = math.acos(zeta)
    exact = k * (I / m) / w0 * math.exp(-zeta * phi / math.sqrt(1 - zeta ** 2))
    assert peak == pytest.approx(exact, rel=1e-13)


def test_reference_agrees_with_a_tight_ode_solution():
    """The event-driven closed form against scipy's DOP853 at rtol 1e-12 with events
    (a third, independent computation of the same equations), at critical damping."""
    from scipy.integrate import solve_ivp
    m, k, D, zeta, I, f = 10.0, 5e6, 1.4e5, 1.0, 600.0, 15.0
    c = 2 * zeta * math.sqrt(k * m)
    ref = SceneAExact(m1=m, k3=k, D=D, zeta=zeta, I=I, f=f).solve(0.2)
    # stuck / slipping only (zeta = 1 never separates): integrate each stretch
    t, x, v, x4, mode, yields = 0.0, 0.0, 0.0, 0.0, "stuck", []
    for t_stop in (1 / f, 2 / f, 0.2):
        while t < t_stop:
            if mode == "stuck":
                def rhs(_, y):
                    return [y[1], (-c * y[1] - k * (y[0] - x4)) / m]

                def ev(_, y):
                    return k * (y[0] - x4) - D * (1 + 1e-15)
                ev.direction = 1
            else:
                def rhs(_, y):
                    return [y[1], (-c * y[1] - D) / m]

                def ev(_, y):
                    return y[1] + 1e-12
                ev.direction = -1
            ev.terminal = True
            sol = solve_ivp(rhs, (t, t_stop), [x, v], method="DOP853", rtol=1e-12, atol=1e-15,
                            events=ev)
            if sol.status == 1:
                t, (x, v) = sol.t_events[0][0], sol.y_events[0][0]
                if mode == "stuck":
                    mode = "slipping"
                else:
                    mode, x4, v = "stuck", x - D / k, 0.0
                yields.append(t)
            else:
                t, x, v = sol.t[-1], sol.y[0, -1], sol.y[1, -1]
                if mode == "slipping":
                    x4 = x - D / k
        if t_stop < 0.19:
            v += I / m
            if mode == "stuck" and k * (x - x4) >= D * (1 - 1e-12):
                mode = "slipping"
    assert np.allclose(yields, ref.times(), rtol=0, atol=1e-10)
    assert x4 == pytest.approx(ref.final[2], rel=1e-9)
