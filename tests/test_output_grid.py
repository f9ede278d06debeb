"""Output instants (t_eval) are exact: also those just before a root IDA returns.

IDA cannot interpolate behind a root it has just returned (it reports the root
again); vibrolib recomputes such instants.  Roots come here from the extremum
roots of a contact guard that is never reached, and from real contact events.
"""

import math

import numpy as np
import pytest

import vibrolib as vl

M, K, AMP = 1.0, 400.0, 1e-3
W = math.sqrt(K / M)


def oscillator_with_contact(gap):
    bit, spring, support = vl.Mass("bit", m=M), vl.Spring("spring", k=K), vl.Fixed("support")
    contact, wall = vl.KelvinVoigtContact("contact", k=1e6, c=0.0, g=gap, law="linear"), \
        vl.Fixed("wall")
    return vl.assemble(vl.System("osc", components=[bit, spring, support, contact, wall],
                                 connections=[vl.connect(support.flange, spring.flange_a),
                                              vl.connect(spring.flange_b, bit.flange_a,
                                                         contact.flange_a),
                                              vl.connect(contact.flange_b, wall.flange)]))


def test_dense_grid_exact_between_extremum_roots():
    """The contact is never reached (gap 2 A): no events, but an extremum root at
    every maximum of the guard; every one of 2000 output instants is on sin."""
    model = oscillator_with_contact(2 * AMP)
    t_end = 4 * 2 * math.pi / W
    grid = np.linspace(0.0, t_end, 2001)
    res = vl.simulate(model, t_end, init={"bit.v": AMP * W}, t_eval=grid, rtol=1e-10,
                      atol=1e-14)
    assert res.events == []
    np.testing.assert_array_equal(res.t, grid)
    # IDA's global error over four periods at rtol 1e-10 is about 1e-8 of the
    # amplitude; a sample taken at a root instead would be off by the amplitude
    np.testing.assert_allclose(res["bit.s"], AMP * np.sin(W * grid), rtol=0, atol=5e-8 * AMP)
    np.testing.assert_allclose(res["bit.v"], AMP * W * np.cos(W * grid), rtol=0,
                               atol=5e-8 * AMP * W)


def test_dense_grid_agrees_with_step_output_across_impacts():
    """With impacts (gap 0.5 A), the grid values agree with an unconstrained run's
    own steps interpolated at the same instants, to the tolerance."""
    model = oscillator_with_contact(0.5 * AMP)
    t_end = 3 * 2 * math.pi / W
    grid = np.linspace(0.0, t_end, 1501)
    on_grid = vl.simulate(model, t_end, init={"bit.v": AMP * W}, t_eval=grid, rtol=1e-10,
                          atol=1e-14)
    steps = vl.simulate(model, t_end, init={"bit.v": AMP * W}, rtol=1e-10, atol=1e-14)
    touches = [e.t for e in on_grid.events if e.guard == "touch"]
    assert len(touches) == len([e for e in steps.events if e.guard == "touch"]) >= 3
    # compare away from the instants of the events (where an instant is stored twice)
    event_times = np.array([e.t for e in steps.events])
    far = np.min(np.abs(grid[:, None] - event_times[None, :]), axis=1) > 1e-4
    x_grid = on_grid["bit.s"][np.isin(on_grid.t, grid[far])]
    x_steps = hermite(steps.t, steps["bit.s"], steps["bit.v"], grid[far])
    np.testing.assert_allclose(x_grid, x_steps, rtol=0, atol=1e-7 * AMP)


def hermite(t, x, v, at):
    """Cubic Hermite interpolation of samples (t, x, x') at the instants ``at``."""
    keep = np.concatenate([np.diff(t) > 0, [True]])      # drop the before-event copies
    t, x, v = t[keep], x[keep], v[keep]
    i = np.clip(np.searchsorted(t, at) - 1, 0, t.size - 2)
    h = t[i + 1] - t[i]
    s = (at - t[i]) / h
    return ((2 * s**3 - 3 * s**2 + 1) * x[i] + (s**3 - 2 * s**2 + s) * h * v[i]
            + (-2 * s**3 + 3 * s**2) * x[i + 1] + (s**3 - s**2) * h * v[i + 1])


def _reintegrating(monkeypatch):
    """Run IDA through scikit-sundae (the fallback where SUNDIALS cannot be driven
    directly): it has no interpolation behind a root, so the loop re-integrates
    from the step's start for such instants."""
    from vibrolib.solvers import sundials
    monkeypatch.setattr(sundials, "available", lambda: False)


def test_instants_behind_roots_by_re_integration_are_on_sin(monkeypatch):
    """The re-integration path gives the same exact grid as IDAGetDky."""
    _reintegrating(monkeypatch)
    model = oscillator_with_contact(2 * AMP)
    t_end = 2 * 2 * math.pi / W
    grid = np.linspace(0.0, t_end, 801)
    res = vl.simulate(model, t_end, init={"bit.v": AMP * W}, t_eval=grid, rtol=1e-10,
                      atol=1e-14)
    np.testing.assert_array_equal(res.t, grid)
    np.testing.assert_allclose(res["bit.s"], AMP * np.sin(W * grid), rtol=0, atol=5e-8 * AMP)
    assert res.warnings == []


def test_instants_the_re_integration_cannot_reach_are_reported(monkeypatch):
    """If the re-integration fails, the instants it could not compute are named in a
    warning (they used to vanish from the result without a word), and no state is
    stored under an instant it does not belong to."""
    from vibrolib.solvers import hybrid
    from vibrolib.solvers.integrator import StepResult

    _reintegrating(monkeypatch)

    class Failing:
        label = "IDA"
        offsets = np.zeros(1)

        def start(self, t0, y0, yp0):
            self.t0, self.y0 = t0, y0

        def step(self, tstop):
            return StepResult(self.t0, self.y0, self.y0, -3)

    original = hybrid._Run._outputs_by_integration

    def with_failing_aux(self, mode, solver, before, times):
        self.aux_solvers[mode.key] = Failing()
        Failing.offsets = np.zeros_like(solver.offsets)
        return original(self, mode, solver, before, times)

    monkeypatch.setattr(hybrid._Run, "_outputs_by_integration", with_failing_aux)
    model = oscillator_with_contact(2 * AMP)
    t_end = 2 * 2 * math.pi / W
    grid = np.linspace(0.0, t_end, 801)
    with pytest.warns(RuntimeWarning, match="missing from the result"):
        res = vl.simulate(model, t_end, init={"bit.v": AMP * W}, t_eval=grid, rtol=1e-10,
                          atol=1e-14)
    missing = np.setdiff1d(grid, res.t)
    assert missing.size > 0, "the test must reach the re-integration path"
    text = " ".join(res.warnings)
    assert "output instant(s)" in text and "missing from the result" in text
    assert "IDA failed there (flag -3)" in text
    # what is stored is on sin: nothing under a wrong instant
    on = np.isin(res.t, grid)
    np.testing.assert_allclose(res["bit.s"][on], AMP * np.sin(W * res.t[on]), rtol=0,
                               atol=5e-8 * AMP)


def test_every_requested_instant_is_stored_also_where_a_root_returns_on_it():
    """Scene A (a blow every 10 ms, five events per period) over 0.1 s, asked for
    the instants of its own every-step run: each is stored, to the loop's rounding
    (1e-13 s: an instant that close to an event is the event's).  Those instants
    include IDA's returns at guard extrema and band exits; asked for again, IDA
    returns such a root on the output instant itself, which the loop consumed and
    never stored (here t = 0.01 s, the first blow; in a longer run t = 0.0858 s, the
    nearest stored instant 1.2e-8 s before it)."""
    from networks import scene_a
    from vibrolib.solvers.schedule import rounding
    model = scene_a(vl.ImpulseTrain("blow", I=600.0, T=0.01))
    every = vl.simulate(model, 0.1)
    grid = np.unique(every.t)
    res = vl.simulate(model, 0.1, t_eval=grid)
    assert len(res.events) == len(every.events) == 45     # 9 blows, 5 events each
    gap = np.abs(res.t[np.clip(np.searchsorted(res.t, grid), 0, res.t.size - 1)] - grid)
    gap = np.minimum(gap, np.abs(res.t[np.clip(np.searchsorted(res.t, grid) - 1, 0,
                                               res.t.size - 1)] - grid))
    assert np.all(gap <= [rounding(t) for t in grid]), grid[gap > 1e-13]
    # and the values there are the every-step run's (same steps up to the output grid)
    at = np.searchsorted(res.t, grid[-1])
    assert res["bit.s"][at] == pytest.approx(every["bit.s"][-1], rel=1e-6)
