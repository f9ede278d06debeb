"""solver="exact" on the cases a random cross-check of scene A found wrong.

The cross-check (benchmarks/crosscheck.py: random cases in the paper's ranges,
every excitation, exact and IDA against independent references) found:

* zeta >= 1 under a slow sine: both eigenvalues of the stuck medium are real
  and the grid step long enough that both decays are "fast" (|lambda| h > 1);
  the extra grid points for fast decays were built for one decay only and the
  run failed at t = 0 ("operands could not be broadcast");
* a yield whose guard crosses zero and peaks inside one grid interval, the
  interval ending past the peak: the secant start lay past the maximum, where
  Newton's step points away from the root; it was clamped into the bracket and
  crawled by one rounding unit per iteration until the iterations ran out, and
  the switch was reported 0.18 ms late (x3 off by 2.4e-4, x4 by 3.6e-3:
  silently wrong);
* an arrest whose state leaves the bit at v = 3.6e-15 m/s (rounding of zero):
  the stuck mode's yield guard starts exactly at zero with a rate of 1e-8 N/s
  and has a "maximum" of 1e-27 N 1e-19 s later, which was taken for a yield:
  yield and arrest logged again at the arrest's instant (positions right to
  4e-15, the slip count one too many);
* critical damping (zeta = 1) split by rounding into -681 +- 9e-6 i: the
  grid step came from that "period" (3.3e4 s, two grid points up to the next
  blow) and five of six yield-arrest pairs after blows were missed (x3, x4 off
  by 66 %: silently wrong).

Reference: the DOP853 event-driven solution of tests/references/scene_a.py
(rtol 1e-12, no vibrolib inside); tolerance 1e-9 of the motion's scale in x3
and x4, the same switches in the same order, their instants within 1e-8 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from references.scene_a import SceneA, SceneAExact
from vibrolib.scenes import penetration, run

M1 = 10.0

# the failing case of the cross-check, and an over-damped one at the paper's upper zeta
CASES = [
    dict(k3=3244122.9891452845, D=97575.66930840793, zeta=1.0, W=72332.39149537389,
         F0=89130.83906928045, f=29.53432922851589),
    dict(k3=2e6, D=1e5, zeta=1.5, W=5e4, F0=9e4, f=5.0),
    # the late yield (the guard crosses and peaks inside the grid interval of 0.488 ms
    # that starts at t = 0.0436726 s)
    dict(k3=2229431.6789161423, D=251761.98403375954, zeta=0.2058338053104582,
         W=78990.60722264476, F0=222208.18005561348, f=105.2951394453638),
]


@pytest.mark.parametrize("params", CASES, ids=["zeta=1", "zeta=1.5", "peak-in-interval"])
def test_sine_cases_against_the_reference(params):
    t_end = 8 / params["f"]
    x0 = min(params["W"], params["D"]) / params["k3"]
    force = lambda t: params["F0"] * math.sin(2 * math.pi * params["f"] * t)  # noqa: E731
    ref = SceneA(M1, params["k3"], params["D"], params["zeta"], W=params["W"],
                 force=force).run(t_end, x0=x0, t_eval=np.linspace(0, t_end, 401))
    grid, X, _, X4 = (np.asarray(a) for a in ref.samples)
    res = run(penetration("sine"), t_end, params=params, t_eval=grid, solver="exact",
              rtol=1e-10, max_step=0.0)
    idx = np.searchsorted(res.t, grid, side="right") - 1
    scale = max(np.abs(X).max(), params["D"] / params["k3"])
    assert np.abs(res["bit.s"][idx] - X).max() < 1e-9 * scale
    assert np.abs(res["medium.plug.s"][idx] - X4).max() < 1e-9 * scale
    got = [(e.t, e.guard) for e in res.events if e.kind == "guard"]
    want = list(ref.events)
    assert [g for _, g in got] == [n for _, n in want]
    assert len(want) >= 8, "the case must switch (yield and arrest) to test the switches"
    assert max(abs(a - b) for (a, _), (b, _) in zip(got, want)) < 1e-8


def _impulses_against_closed_form(P, blows, pairs):
    """Scene A under ``blows`` impulses (``P``: the scene's parameters), exact at rtol
    1e-10, against the closed form: ``pairs`` yield-arrest pairs as its, instants
    within 1e-12 s, x3 and x4 within 1e-12 of the motion's scale."""
    t_end = (blows + 0.5) / P["f"]
    c = 2 * P["zeta"] * math.sqrt(P["k3"] * M1)
    ref = SceneAExact(M1, P["k3"], P["D"], c, W=P["W"])
    ref.run(t_end, x0=min(P["W"], P["D"]) / P["k3"],
            impulses=[(n / P["f"], P["I"]) for n in range(1, blows + 1)])
    want = [(t, n) for t, n in ref.events if n != "impulse"]
    grid = np.linspace(0.0, t_end, 601)
    res = run(penetration("impulse"), t_end, params=P, t_eval=grid, solver="exact",
              rtol=1e-10, max_step=0.0)
    got = [(e.t, e.guard) for e in res.events if e.kind == "guard"]
    assert [g for _, g in got] == [n for _, n in want] == ["yield", "arrest"] * pairs
    assert max(abs(a - b) for (a, _), (b, _) in zip(got, want)) < 1e-12
    X, _, X4 = ref.evaluate(grid)
    idx = np.searchsorted(res.t, grid, side="right") - 1
    scale = max(np.abs(X).max(), P["D"] / P["k3"])
    assert np.abs(res["bit.s"][idx] - X).max() < 1e-12 * scale
    assert np.abs(res["medium.plug.s"][idx] - X4).max() < 1e-12 * scale


def test_arrest_at_rounding_velocity_is_not_a_new_yield():
    """Impulses (the cross-check's seed 7, case 8): seven yield-arrest pairs as the
    closed form's; the exact solver logged an eighth pair at 0.0541451 s, both
    switches at the arrest's instant (a maximum of the yield guard below its
    rounding error; since the root search's rework that maximum is also below
    its resolution, see the next test)."""
    _impulses_against_closed_form(
        dict(k3=2761253.86875275, D=109890.99045738083, zeta=0.4257153221112693,
             W=29712.114276319877, I=364.50121120676397, f=58.230542807685175), 7, 7)


def _poly_root(coef, floor):
    """ExactSolver._poly_root on one guard (rising), no offsets, at t0 = 0.054 s."""
    from vibrolib.solvers.exact import ExactSolver

    class One:
        dirs, offsets, t0, _degree = np.array([1.0]), np.array([0.0]), 0.054, 0
        _newton = ExactSolver._newton
        poly_root = ExactSolver._poly_root

    h = 2.0 ** -11
    g = lambda s: sum(c * s ** j for j, c in enumerate(coef))  # noqa: E731
    return One().poly_root(0, coef, 0.0, h, h, {}, False, (g(0.0), g(1.0)), floor)


def test_graze_floor_decides_a_maximum():
    """A maximum between grid points (s = tau / h, h = 0.49 ms) is a crossing only
    above the floor it is given (its guard's rounding error; 1.6e-9 N for the
    arrest above: 16 ulps of its terms' 4.6e5 N): one of 1e-12 N is not (found
    without the floor), one of 1e-6 N is, at the closed form's instant.  (The
    arrest's own "maximum", 2e-29 N 5e-19 s after it, is now below the maximum
    search's resolution too: the test above no longer depends on the floor.)"""
    h = 2.0 ** -11
    for height, floor, found in ((1e-12, 1.6e-9, False), (1e-12, 0.0, True),
                                 (1e-6, 1.6e-9, True)):
        # -1e-3 (s - 0.3)^2 + height: below zero at both grid points
        coef = [-9e-5 + height, 6e-4, -1e-3]
        hit = _poly_root(coef, floor)
        if not found:
            assert hit is None
            continue
        assert hit == pytest.approx(h * (0.3 - math.sqrt(height / 1e-3)), rel=1e-9)


def test_critical_damping_split_into_a_complex_pair_keeps_its_switches():
    """Impulses on a preloaded medium at zeta = 1 exactly (the cross-check's seed
    11, case 169): the stuck mode's double eigenvalue comes out as -680.85 +-
    9.0e-6 i; its decay, not its "period", must size the first window's grid.
    Six yield-arrest pairs as the closed form's (one before the fix)."""
    _impulses_against_closed_form(
        dict(k3=4635523.710191818, D=135960.10987383637, zeta=1.0, W=92723.98071903412,
             I=466.66992968334375, f=12.866527739576966), 6, 6)
