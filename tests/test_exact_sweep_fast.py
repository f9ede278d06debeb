"""Linear sweeps through the exact solver's Taylor path.

Scene A under a sweep ``F0 sin(2 pi (f0 t + rate t^2 / 2))`` has affine guards, so
the exact solver scans it on per-interval polynomials (``_scan_fast`` with the
sweeps' parts).  Checked here:

* against the ladder path it replaces (refinement rounds on the Faddeeva closed
  form, kept behind ``ExactSolver._sweep_fast = False``): the same events in the
  same order, their times within 1e-12 s, every unknown (x3, x3', x4, the
  forces) on the output grid within 1e-12 of its largest magnitude; an event-free stretch of many windows checks
  that the chained sweep response does not drift from the closed form;
* critical damping (zeta = 1, a repeated eigenvalue without an eigenvector basis,
  which the ladder path refuses) against an independent reference (scipy DOP853 at
  rtol 1e-13 on each phase's ODE, ``tests/references/scene_a.py``) at 1e-9;
* the Taylor coefficients of the swept sine against ``sin`` itself.
"""

import math

import numpy as np
import pytest

import references.scene_a as scene_a_ref
from references.scene_a import SceneA
from vibrolib.errors import SimulationError
from vibrolib.scenes import penetration, run
from vibrolib.solvers.exact import ExactSolver, _phase_series

EXACT = dict(solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0)
M1, K3, D = 10.0, 5e6, 1e5
NAMES = ("bit.s", "bit.v", "medium.plug.s")


def guard_events(res):
    return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]


def on_grid(res, name, times):
    """Values at ``times`` (the right limit where an event falls on one)."""
    idx = np.searchsorted(res.t, times, side="right") - 1
    assert np.all(np.abs(res.t[idx] - times) <= 1e-13 * np.maximum(1.0, times))
    return res[name][idx]


def both_paths(monkeypatch, params, t_end, n=1501):
    model = penetration("sweep", **params)
    grid = np.linspace(0.0, t_end, n)
    fast = run(model, t_end, t_eval=grid, **EXACT)
    monkeypatch.setattr(ExactSolver, "_sweep_fast", False)
    ladder = run(model, t_end, t_eval=grid, **EXACT)
    return fast, ladder, grid


def assert_same(fast, ladder, grid, min_events):
    ef, el = guard_events(fast), guard_events(ladder)
    assert len(el) >= min_events
    assert [e[1:] for e in ef] == [e[1:] for e in el]
    dt = np.abs(np.array([e[0] for e in ef]) - np.array([e[0] for e in el]))
    assert dt.size == 0 or dt.max() <= 1e-12, dt.max()
    # every unknown: states, the algebraic forces (the swept force itself among them)
    assert fast.names() == ladder.names() and set(NAMES) <= set(fast.names())
    for name in fast.names():
        a, b = on_grid(fast, name, grid), on_grid(ladder, name, grid)
        scale = np.abs(b).max()
        assert np.abs(a - b).max() <= 1e-12 * scale, (name, np.abs(a - b).max() / scale)


@pytest.mark.parametrize("params, t_end, min_events", [
    # stuck and slipping near the resonance (112.5 Hz): yields and arrests
    (dict(F0=1e4, W=6.5e4, D=1e5, zeta=0.1, f0=106.0, rate=40.0), 0.3, 20),
    # the force pulls the bit off the medium: touches and separations too
    (dict(F0=1e5, W=6.5e4, D=1e5, zeta=0.1, f0=40.0, rate=200.0), 0.15, 20),
])
def test_taylor_path_matches_the_ladder_path(monkeypatch, params, t_end, min_events):
    fast, ladder, grid = both_paths(monkeypatch, params, t_end)
    assert_same(fast, ladder, grid, min_events)


def test_long_segment_without_events_does_not_drift(monkeypatch):
    """Stuck all along (peak force W + F0 A << D): one segment of ~40 windows, the
    sweep response chained from interval to interval against the closed form."""
    params = dict(F0=2e3, W=6.5e4, D=1e5, zeta=0.1, f0=100.0, rate=40.0)
    fast, ladder, grid = both_paths(monkeypatch, params, 0.6, n=3001)
    assert guard_events(ladder) == []
    assert_same(fast, ladder, grid, 0)


def test_the_ladder_path_refuses_critical_damping_under_a_sweep(monkeypatch):
    monkeypatch.setattr(ExactSolver, "_sweep_fast", False)
    model = penetration("sweep", F0=1e4, W=6.5e4, zeta=1.0, f0=100.0, rate=4.0)
    with pytest.raises(SimulationError, match="repeated eigenvalues.*use solver='ida'"):
        run(model, 0.05, t_eval=np.linspace(0, 0.05, 11), **EXACT)


@pytest.mark.parametrize("k3, t_end", [
    (K3, 0.3),
    # a double real eigenvalue of -1e4 1/s, far faster than the sweep: the grid is
    # cut for the Taylor path (the reference takes most of the time)
    pytest.param(1e9, 0.04, marks=pytest.mark.slow),
])
def test_critical_damping_under_a_sweep_against_the_reference(monkeypatch, k3, t_end):
    """zeta = 1: the stuck mode's matrix is a Jordan block.  The force pulls the
    bit off (F0 A > W) and pushes the plug to slip (W + F0 A > D)."""
    F0, W, f0, rate = 8e4, 6.5e4, 40.0, 50.0
    model = penetration("sweep", F0=F0, W=W, D=D, zeta=1.0, f0=f0, rate=rate, k3=k3)
    grid = np.linspace(0.0, t_end, int(4000 * t_end) + 1)
    res = run(model, t_end, t_eval=grid, **EXACT)
    monkeypatch.setattr(scene_a_ref, "RTOL", 1e-13)
    ref = SceneA(M1, k3, D, 1.0, W=W, force=lambda t: F0 * math.sin(
        2 * math.pi * (f0 * t + rate * t * t / 2))).run(t_end, t_eval=grid)
    names = {"touch", "separate", "yield", "arrest"}
    got = guard_events(res)
    want = [(t, n) for t, n in ref.events if n in names]
    assert len(want) >= 6 and {"yield", "separate"} <= {n for _, n in want}
    assert [g[2] for g in got] == [n for _, n in want]
    dt = np.abs(np.array([g[0] for g in got]) - np.array([t for t, _ in want]))
    assert dt.max() <= 1e-9, dt.max()
    t, x3, v3, x4 = ref.samples
    for name, want_v in (("bit.s", x3), ("bit.v", v3), ("medium.plug.s", x4)):
        got_v = on_grid(res, name, t)
        scale = np.abs(want_v).max()
        assert np.abs(got_v - want_v).max() <= 1e-9 * scale, name


def test_sweep_taylor_coefficients_against_sin():
    """``_sigma_coefs``: the polynomial in s of sin(theta(tau_i + s h)) on [0, 1]."""
    al, be, ph, h = math.pi * 40.0, 2 * math.pi * 150.0, 0.7, 2.0 ** -11

    class Probe:
        sweeps = [(None, None, al, be, ph)]
        nx, N, m = 0, 1, 0

    probe = Probe()
    K = 20
    sd = dict(K=K, M=[_phase_series(al * h * h, K)])
    taus = np.array([0.0, 0.013, 0.2])
    sig, = ExactSolver._sigma_coefs(probe, taus, h, sd)
    s = np.linspace(0.0, 1.0, 33)
    for i, tau in enumerate(taus):
        tt = tau + s * h
        want = np.sin(al * tt * tt + be * tt + ph)
        got = np.polynomial.polynomial.polyval(s, sig[i])
        # the phase itself is rounded to ~eps |theta| either way
        theta = abs(al * tau * tau + be * tau + ph) + 10.0
        assert np.abs(got - want).max() <= 1e-15 * theta
