"""The event loop's fast paths give the same numbers, to the bit, as their plain forms.

At every event the loop asks for guard bands, restart shifts and the projection
onto a switching surface, and copies the state into the next mode.  For small
modes these run on Python floats (``guards.SCALAR_MAX``) and the transfer stores
its expressions in place; both must repeat the numpy forms operation for
operation (same IEEE operations, same summation order), so that a run's event
sequence and values do not depend on which path ran.  Checked here on the modes
of scene A at random states (magnitudes from 1e-12 to 1e3, signed zeros, NaN).
The exact solver's re-initialisation and impulse jump (cached ``M^-1 c``,
``ndarray.dot`` for ``@``) are held to their plain formulas the same way, and the
event log's records (dicts built on first access) to the states stored around
each event.
"""

import numpy as np
import pytest

from vibrolib.scenes import penetration, run
from vibrolib.solvers import guards as guards_module
from vibrolib.solvers import hybrid


@pytest.fixture(scope="module")
def scene():
    """A short scene-A run that compiles its modes; the run object is kept."""
    model = penetration("impulse", I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5)
    res, kept = _run_kept(model, 0.3)
    assert res.success and len(res.events) > 10
    modes = [m for m in model._modes.values() if m.guards]
    assert len(modes) >= 3
    return kept, modes


def _run_kept(model, t_end, **params):
    """An exact run of ``model``, and the loop's run object (its ``p`` and state)."""
    runs = []
    original = hybrid._Run.run

    def keep(self):
        runs.append(self)
        return original(self)

    hybrid._Run.run = keep
    try:
        res = run(model, t_end, params=params or None, solver="exact", rtol=1e-8)
    finally:
        hybrid._Run.run = original
    return res, runs[-1]


def _states(mode, rng, count=200):
    out = []
    for i in range(count):
        y = rng.standard_normal(mode.n) * 10.0 ** rng.uniform(-12, 3, mode.n)
        yp = rng.standard_normal(mode.n) * 10.0 ** rng.uniform(-6, 3, mode.n)
        if i % 7 == 0:
            y[rng.integers(mode.n)] = -0.0
        if i % 11 == 0:
            y[rng.integers(mode.n)] = 0.0
        out.append((float(rng.uniform(0, 2)), y, yp))
    return out


def _near_surfaces(r, mode, rng, count=200):
    """States of the run at its events (on a switching surface), perturbed by 1e-9
    relative and 1e-15 absolute: where the projection really moves the state."""
    ends = [(s.t[k], s.rows()[0][k], s.rows()[1][k]) for s in r.result.segments
            if s.mode is mode and s.t for k in (0, -1)]
    assert ends
    out = []
    for i in range(count):
        t, y, yp = ends[i % len(ends)]
        y = np.asarray(y) * (1 + 1e-9 * rng.standard_normal(mode.n)) \
            + 1e-15 * rng.standard_normal(mode.n)
        out.append((t, y, np.asarray(yp)))
    return out


def _same(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True) and \
        np.array_equal(np.signbit(a), np.signbit(b))


def test_bands_offsets_and_projection_match_numpy_forms(scene, monkeypatch):
    r, modes = scene
    tools = r.guards
    rng = np.random.default_rng(7)
    checked = moved = 0
    for mode in modes:
        mg = tools.plan(mode)
        assert mg.small and mg.scalar_projection
        for t, y, yp in _states(mode, rng) + _near_surfaces(r, mode, rng):
            # the magnitudes seen so far enter the bands and the weights
            # (large ones widen the projection's limit: shifts as large as the state,
            # where every rounding of the shift shows in the result)
            r.tol._mag[mg.slots] = 10.0 ** rng.uniform(-1, 9, mode.n) * np.abs(y)
            fast_band = tools.bands(mode, t, y, yp)
            g = tools.values(mode, t, y, yp)
            fast_off = tools.restart_offsets(mode, g, fast_band)
            fired = [gi for gi in mode.guards]
            fast_y = tools.project(mode, t, y.copy(), yp, fired)
            mg.small, mg.scalar_projection = False, False
            monkeypatch.setattr(guards_module, "SCALAR_MAX", -1)
            try:
                band = tools.bands(mode, t, y, yp)
                off = tools.restart_offsets(mode, g, band)
                y_np = tools.project(mode, t, y.copy(), yp, fired)
            finally:
                mg.small, mg.scalar_projection = True, True
                monkeypatch.setattr(guards_module, "SCALAR_MAX", 32)
            assert _same(fast_band, band), (mode.key, y)
            assert _same(fast_off, off), (mode.key, y)
            assert _same(fast_y, y_np), (mode.key, y)
            checked += 1
            moved += not np.array_equal(y_np, y)
    assert checked == 400 * len(modes)
    assert moved > 300          # the projection really moved most states


def test_bands_with_nan_state_match(scene, monkeypatch):
    r, modes = scene
    tools = r.guards
    for mode in modes:
        y = np.full(mode.n, np.nan)
        yp = np.zeros(mode.n)
        mg = tools.plan(mode)
        fast = tools.bands(mode, 0.1, y, yp)
        mg.small = False
        try:
            slow = tools.bands(mode, 0.1, y, yp)
        finally:
            mg.small = True
        assert _same(fast, slow)


def test_transfer_stores_match_the_array_evaluator(scene):
    r, modes = scene
    select = r.select
    rng = np.random.default_rng(3)
    pairs = 0
    for old in modes:
        for new in modes:
            if old is new:
                continue
            plan = select._transfer_plan(old, new)
            for t, y, yp in _states(old, rng, 50):
                y_new, yp_new = select.transfer(old, new, t, y, yp)
                # the same values through the mode's array evaluators
                want_y, want_yp = np.zeros(new.n), np.zeros(new.n)
                dif = [s for i, s in enumerate(new.y_syms) if new.differential[i]]
                alg = [s for i, s in enumerate(new.y_syms) if not new.differential[i]]
                dsyms = list(new.yp_role)
                for target, syms, where, missing in (
                        ("y", dif, new.differential, None),
                        ("y", alg, ~new.differential, 0.0),
                        ("yp", dsyms, [new.yp_role[d] for d in dsyms], 0.0)):
                    if not syms:
                        continue
                    out = want_y if target == "y" else want_yp
                    out[where] = old.evaluator(syms, missing=missing)(t, y, yp, r.p).ravel()
                assert _same(y_new, want_y) and _same(yp_new, want_yp), (old.key, new.key)
            pairs += 1
            assert plan
    assert pairs >= 4


def test_projection_only_for_integrators_whose_roots_are_off_the_surface(monkeypatch):
    """IDA's roots leave the state off the guard surface by its tolerance, so the
    loop projects them (``needs_projection``); the exact solver's roots are the
    closed form at the root instant, so the loop leaves them alone."""
    from vibrolib.solvers.exact import ExactSolver
    from vibrolib.solvers.ida import IDASolver
    assert IDASolver.needs_projection and not ExactSolver.needs_projection
    model = penetration("impulse", I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5)
    calls = []
    original = guards_module.GuardTools.project

    def counted(self, *args):
        calls.append(1)
        return original(self, *args)

    monkeypatch.setattr(guards_module.GuardTools, "project", counted)
    exact = run(model, 0.4, solver="exact", rtol=1e-8)
    assert exact.success and sum(e.kind == "guard" for e in exact.events) >= 10
    assert not calls
    ida = run(model, 0.4, solver="ida", rtol=1e-8)
    assert ida.success
    # once per event with guards that fired (a cascade of switches that follows in
    # the same settling starts from the projected state; time events are not)
    assert 10 <= len(calls) <= sum(e.kind == "guard" for e in ida.events)


# -- the exact solver's re-initialisation and impulse jump ------------------------------

@pytest.fixture(scope="module")
def linear_modes(scene):
    """The linear modes of scene A (constant forcing) and of scene A under a sweep
    (forcing in time), compiled by short exact runs; with the run's ``p``."""
    from vibrolib.scenes import SweepPenetration, model_for
    r, modes = scene
    out = [(mode, r.p) for mode in modes]
    sweep = model_for(SweepPenetration)
    # (the sweep of Figs. 3-6 near the first resonance: touches, yields, separations)
    res, kept = _run_kept(sweep, 0.1, k3=5e6, rate=1.0, f0=100.0, zeta=0.1, W=6.5e4,
                          F0=1e4, D=1e5)
    assert res.success and res.events
    out += [(mode, kept.p) for mode in sweep._modes.values() if mode.n]
    assert any(m.offset_varies for m, _ in out) and not all(m.offset_varies for m, _ in out)
    return out


def _plain_reinitialize(mode, t, y, yp, p):
    """The re-initialisation written out: every product with ``@``, the forcing
    evaluated at ``t``."""
    from vibrolib.solvers import exact
    red = exact._reduction(mode, t, y, yp, p)
    c, dc = exact._forcing(mode, t, y, yp, p)
    y, yp = np.array(y, dtype=float), np.array(yp, dtype=float)
    x = y[red.dif]
    sol = red.L @ x - red.Minv @ c
    xp = sol[:red.nx]
    y[red.alg] = sol[red.nx:]
    yp[red.dif] = xp
    yp[red.alg] = red.Pz @ xp - (red.Minv @ dc)[red.nx:]
    return y, yp


def test_exact_reinitialize_matches_its_plain_form(linear_modes):
    """The cached ``M^-1 c`` of a mode whose forcing is constant, the one-product
    form when every unknown is a state, and ``ndarray.dot`` for ``@`` give the
    numbers of the plain formula to the bit (the branch for algebraic unknowns is
    run too, on the same modes)."""
    from vibrolib.solvers import exact
    rng = np.random.default_rng(11)
    checked = 0
    for mode, p in linear_modes:
        red = exact._reduction(mode, 0.0, np.zeros(mode.n), np.zeros(mode.n), p)
        for t, y, yp in _states(mode, rng, 60):
            want = _plain_reinitialize(mode, t, y, yp, p)
            got = exact.ExactSolver.reinitialize(mode, t, y, yp, p, 1e-8, 1e-10)
            assert _same(got[0], want[0]) and _same(got[1], want[1]), (mode.key, t)
            assert got[0] is not y and got[1] is not yp      # fresh arrays
            every, red.all_dif = red.all_dif, False
            try:
                general = exact.ExactSolver.reinitialize(mode, t, y, yp, p, 1e-8, 1e-10)
            finally:
                red.all_dif = every
            assert _same(general[0], want[0]) and _same(general[1], want[1])
            checked += 1
    assert checked == 60 * len(linear_modes)


def test_exact_impulse_jump_matches_its_plain_form(linear_modes):
    from vibrolib.solvers import exact
    rng = np.random.default_rng(5)
    jumps = 0
    for mode, p in linear_modes:
        if not mode.impulse_fns:
            continue
        for t, y, yp in _states(mode, rng, 30):
            impulses = {u: float(rng.uniform(-1e3, 1e3)) for u in mode.impulse_fns}
            red = exact._reduction(mode, t, y, yp, p)
            rhs, col = np.zeros(mode.n), np.zeros(mode.n)
            for u, magnitude in impulses.items():
                mode.impulse_fns[u](t, y, yp, p, col)
                rhs -= col * magnitude
            want = np.zeros(mode.n)
            want[red.dif] = (red.Minv @ rhs)[:red.nx]
            got = exact.ExactSolver.impulse_jump(mode, t, y, yp, p, impulses)
            assert _same(got, want)
            jumps += bool(np.any(want))
    assert jumps > 30            # the blows really move the bit


# -- the event log's records --------------------------------------------------------------

def test_event_records_hold_the_states_at_the_event():
    """A record's state dicts (built on first access) hold the states stored in the
    segments around the event: before it, the last instant of the segment that ends
    there; after the settling, the first instant of the next segment.  Records
    compare, print and pickle as the dataclass they replaced."""
    import pickle

    model = penetration("impulse", I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5)
    res = run(model, 0.3, solver="exact", rtol=1e-8)
    assert res.success and len(res.events) > 10
    segments = res.segments
    # the first record of each event is followed by a new segment starting at its t
    starts = {s.t[0]: k for k, s in enumerate(segments) if k}
    checked = 0
    for e in res.events:
        k = starts.get(e.t)
        if k is None:
            continue
        before, after = segments[k - 1], segments[k]
        if e is next(r for r in res.events if r.t == e.t):
            assert before.t[-1] == e.t
            for i, name in enumerate(before.mode.names):
                if before.mode.differential[i]:
                    assert e.state_before[name] == float(before.rows()[0][-1][i]), (e, name)
        last = [r for r in res.events if r.t == e.t][-1]
        if e is last:
            for i, name in enumerate(after.mode.names):
                if after.mode.differential[i]:
                    assert e.state_after[name] == float(after.rows()[0][0][i]), (e, name)
        checked += 1
    assert checked >= len(res.events) // 2
    e = res.events[1]
    copy = pickle.loads(pickle.dumps(e))
    assert copy == e and copy is not e and copy.state_before == e.state_before
    assert repr(copy) == repr(e) and repr(e).startswith(f"EventRecord(t={e.t!r}, ")
    other = pickle.loads(pickle.dumps(e))
    other.state_after = {}
    assert other != e and other.state_after == {}


def test_segment_rows_follow_the_stored_rows():
    """A segment keeps its rows in the blocks they were added in; ``rows``,
    ``flat_y`` and ``arrays`` give them in order, also after the loop removes
    instants when it rewinds a step (``drop_after``, inside a block and across
    blocks); ``Tolerances.remember`` takes each unknown's largest magnitude."""
    from vibrolib.solvers.result import Segment
    from vibrolib.solvers.tolerances import Tolerances

    model = penetration("impulse", I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5)
    mode = model.mode(model.default_key)
    n = mode.n
    rng = np.random.default_rng(2)
    seg = Segment(mode, np.zeros(3))
    rows, times = [], []

    def add(t, y):
        seg.add(t, y, -y)
        rows.append(y), times.append(t)

    def add_many(t, Y):
        seg.add_many(t, Y, -np.asarray(Y))
        rows.extend(np.asarray(Y)), times.extend(t)

    def check():
        want = np.array(rows).reshape(-1, n)
        assert seg.t == times
        assert _same(seg.rows()[0], want) and _same(seg.rows()[1], -want)
        assert _same(seg.flat_y(), want.reshape(-1))
        t, Y, YP = seg.arrays()
        assert _same(t, np.array(times)) and _same(Y, want.T) and _same(YP, -want.T)

    add(0.0, rng.standard_normal(n))
    add_many(list(np.linspace(0.1, 0.5, 5)), rng.standard_normal((5, n)))
    add_many([0.6, 0.7], [rng.standard_normal(n), rng.standard_normal(n)])
    check()
    seg.drop_after(0.65)                    # a rewind inside the last block
    del rows[-1:], times[-1:]
    check()
    add(0.65, np.full(n, -7.0))
    check()
    seg.drop_after(0.35)                    # across blocks: into the second one
    del rows[4:], times[4:]
    check()
    add_many([0.4, 0.5], np.full((2, n), 3.0))
    check()
    seg.drop_after(1.0)                     # nothing after: unchanged
    check()
    tol = Tolerances(1e-8, 1e-10, {})
    tol.remember(seg)
    want = np.abs(np.array(rows)).max(axis=0)
    assert _same(tol.scale_of(mode), want) and 3.0 in tol.scale_of(mode).tolist()
