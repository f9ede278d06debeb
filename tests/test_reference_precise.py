"""The 40-digit closed form of scene A under a sine (tests/references/scene_a_mp.py)
against the DOP853 reference, and the case that made it necessary.

``benchmarks/crosscheck.py --seed 14`` (40 sine cases) failed both vibrolib solvers
on one case against DOP853 (rtol 1e-12, its guards shifted by hairs of 1e-15 m and
1e-10 m/s): a cascade of nine flights off the medium, each multiplying a
difference of its touch instant by ~2.5.  Against the 40-digit solution the exact
solver is right to 9.7e-14 of the motion's scale, DOP853 is 3.2e-10 off (and IDA
at rtol 1e-10, 1.14e-6: a global error that no tolerance bounds, which
``--estimate-error`` reports).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from references.scene_a import SceneA
from references.scene_a_mp import SceneASinePrecise
from vibrolib.scenes import penetration, run
from vibrolib.work_precision import estimate_errors

M1 = 10.0


def _precise(P, t_end, grid):
    ref = SceneASinePrecise(M1, P["k3"], P["D"], P["zeta"], P["W"], P["F0"], P["f"])
    ref.run(t_end, min(P["W"], P["D"]) / P["k3"])
    X, X4 = (np.asarray(a) for a in ref.evaluate(grid))
    return ref, X, X4


def _dop853(P, t_end, grid):
    force = lambda t: P["F0"] * math.sin(2 * math.pi * P["f"] * t)  # noqa: E731
    ref = SceneA(M1, P["k3"], P["D"], P["zeta"], W=P["W"], force=force)
    ref.run(t_end, x0=min(P["W"], P["D"]) / P["k3"], t_eval=grid)
    _, X, _, X4 = (np.asarray(a) for a in ref.samples)
    return ref, X, X4


def _error(res, grid, X, X4, P):
    idx = np.searchsorted(res.t, grid, side="right") - 1
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    return max(np.abs(res["bit.s"][idx] - X).max(),
               np.abs(res["medium.plug.s"][idx] - X4).max()) / scale


def test_the_two_references_agree_where_nothing_amplifies():
    """A preloaded bit that yields and arrests every cycle and never leaves the
    medium (W = 0.8 D, F0 = 0.5 D at the natural frequency): the same switches,
    instants within 1e-11 s, x3 and x4 within 1e-10 of the motion's scale."""
    P = dict(k3=3e6, D=1e5, zeta=0.3, W=8e4, F0=5e4, f=math.sqrt(3e6 / M1) / (2 * math.pi))
    t_end = 6 / P["f"]
    grid = np.linspace(0.0, t_end, 301)[:-1]
    mp_ref, X, X4 = _precise(P, t_end, grid)
    dop, Xd, X4d = _dop853(P, t_end, grid)
    assert [n for _, n in mp_ref.events] == [n for _, n in dop.events]
    assert mp_ref.events and {"yield", "arrest"} <= {n for _, n in mp_ref.events}
    assert "separate" not in {n for _, n in mp_ref.events}
    assert max(abs(a - b) for (a, _), (b, _) in zip(mp_ref.events, dop.events)) < 1e-11
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    assert max(np.abs(Xd - X).max(), np.abs(X4d - X4).max()) < 1e-10 * scale


# crosscheck --seed 14, sine case 34
FLIGHTS = dict(k3=2216058.256316744, D=74904.24200386016, zeta=0.12935673130235192,
               W=6311.749735496027, F0=49301.513692332956, f=45.07019181455254)
FLIGHTS_T = 0.26625136297124363


@pytest.mark.slow
def test_a_cascade_of_flights_against_the_precise_reference():
    """Exact within 1e-12 of the motion's scale (9.7e-14 measured), its 21 switches
    within 1e-14 s of the 40-digit instants; IDA at rtol 1e-10 is 1.14e-6 off, and
    the error that --estimate-error reports for that run (the exact solver as
    reference, over the run's own output instants) is that error, within 5 %."""
    P, t_end = FLIGHTS, FLIGHTS_T
    grid = np.linspace(0.0, t_end, 601)[:-1]
    mp_ref, X, X4 = _precise(P, t_end, grid)
    names = [n for _, n in mp_ref.events]
    assert len(names) == 21 and names.count("separate") == 9     # nine flights
    model = penetration("sine")
    ex = run(model, t_end, params=P, t_eval=grid, solver="exact", rtol=1e-10, max_step=0.0)
    got = [(e.t, e.guard) for e in ex.events if e.kind == "guard"]
    assert [g for _, g in got] == names
    assert max(abs(a - b) for (a, _), (b, _) in zip(got, mp_ref.events)) < 1e-14
    assert _error(ex, grid, X, X4, P) < 1e-12
    ida = run(model, t_end, params=P, t_eval=grid, solver="ida", rtol=1e-10)
    true = _error(ida, grid, X, X4, P)
    assert 1e-7 < true < 1e-5              # amplified far beyond the tolerance
    est = estimate_errors(model, ida, t_end, params=P, solver="ida", rtol=1e-10)
    assert est["reference"] == "exact"
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    worst = max(est["trajectory"]["x3"], est["trajectory"]["x4"]) / scale
    # (over the run's own instants, the events' included: at least the grid's error)
    assert true * (1 - 1e-3) <= worst <= 1.05 * true


@pytest.mark.parametrize("zeta, k3", [(1.0, 2.5e6), (1.5, 3e6)], ids=["critical", "over"])
def test_the_critical_and_over_damped_closed_forms_against_dop853(zeta, k3):
    """At zeta = 1 with k3 = 2.5 MN/m the discriminant c^2 - 4 m k3 is exactly 0 (c =
    10 kN s/m): the closed form's own branch (A + B s) e^(lam s); zeta = 1.5: two
    real roots.  A preload and a sine at 0.8 of the natural frequency that makes the
    plug yield (every cycle at zeta = 1, once at 1.5): the same switches as DOP853, instants within 1e-11 s, x3
    and x4 within 1e-10 of the motion's scale."""
    P = dict(k3=k3, D=1e5, zeta=zeta, W=6e4, F0=9e4, f=0.8 * math.sqrt(k3 / M1) / (2 * math.pi))
    t_end = 5 / P["f"]
    grid = np.linspace(0.0, t_end, 301)[:-1]
    mp_ref, X, X4 = _precise(P, t_end, grid)
    if zeta == 1.0:
        c = 2.0 * zeta * math.sqrt(k3 * M1)
        assert c * c - 4 * M1 * k3 == 0.0
    dop, Xd, X4d = _dop853(P, t_end, grid)
    names = [n for _, n in mp_ref.events]
    assert names == [n for _, n in dop.events] and names.count("yield") >= (3 if zeta == 1 else 1)
    assert max(abs(a - b) for (a, _), (b, _) in zip(mp_ref.events, dop.events)) < 1e-11
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    assert max(np.abs(Xd - X).max(), np.abs(X4d - X4).max()) < 1e-10 * scale


@pytest.mark.slow
def test_the_swept_reference_against_dop853_and_the_exact_solver():
    """A linear sweep (the crosscheck's form, F0 sin(2 pi (f0 t + rate t^2 / 2))) on
    mpmath's Taylor-series solver at 40 digits: 25 ms at 100 Hz/s through a yield
    and an arrest per cycle: the same switches as DOP853 (instants within 1e-11 s,
    x3 and x4 within 1e-10 of the motion's scale) and the exact solver within 1e-12
    (three crosscheck cases of seed 14, 0.24-0.3 s, 35-69 switches, measured
    2.5e-15 to 1.2e-14 where DOP853 was 1.1e-11 to 9.0e-11 off: too long for the
    suite, 1.5 to 7 min each)."""
    P = dict(k3=3e6, D=1e5, zeta=0.3, W=6e4, F0=9e4, f=0.7 * math.sqrt(3e6 / M1) / (2 * math.pi),
             rate=100.0)
    t_end = 0.025
    grid = np.linspace(0.0, t_end, 201)[:-1]
    ref = SceneASinePrecise(M1, P["k3"], P["D"], P["zeta"], P["W"], P["F0"], P["f"],
                            rate=P["rate"])
    ref.run(t_end, min(P["W"], P["D"]) / P["k3"])
    X, X4 = (np.asarray(a) for a in ref.evaluate(grid))
    force = lambda t: P["F0"] * math.sin(2 * math.pi * (P["f"] * t + P["rate"] * t * t / 2))  # noqa
    dop = SceneA(M1, P["k3"], P["D"], P["zeta"], W=P["W"], force=force)
    dop.run(t_end, x0=min(P["W"], P["D"]) / P["k3"], t_eval=grid)
    _, Xd, _, X4d = (np.asarray(a) for a in dop.samples)
    names = [n for _, n in ref.events]
    assert names == [n for _, n in dop.events] and names.count("yield") >= 2
    assert max(abs(a - b) for (a, _), (b, _) in zip(ref.events, dop.events)) < 1e-11
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    assert max(np.abs(Xd - X).max(), np.abs(X4d - X4).max()) < 1e-10 * scale
    params = dict(k3=P["k3"], D=P["D"], zeta=P["zeta"], W=P["W"], F0=P["F0"], f0=P["f"],
                  rate=P["rate"])
    ex = run(penetration("sweep"), t_end, params=params, t_eval=grid, solver="exact",
             rtol=1e-10, max_step=0.0)
    assert [e.guard for e in ex.events if e.kind == "guard"] == names
    assert _error(ex, grid, X, X4, P) < 1e-12
