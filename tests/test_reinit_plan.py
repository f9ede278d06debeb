"""Re-initialisation by a per-mode plan (solvers/initialization.py, ``_ReinitPlan``).

The plan evaluates the mode's compiled ``vl_res_arrays`` and ``vl_jac_parts``
(assembly/ccode.py) where the IDA callbacks are compiled, else the generated Python
functions, and reuses the factorisation of a Newton matrix equal bit for bit to one
factored before.  Checked against the general path (``PLANNED = False``: Python
functions, every matrix factored and checked anew, the code before the plans):
the compiled functions against the Python ones at random points; re-initialised
states at every event of scene B runs and at perturbed states of every mode they
enter; the cache refused for a changed matrix (also a singular one); the error
messages naming the time and the mode on both paths.
"""

import numpy as np
import pytest

from vibrolib.assembly import cbuild
from vibrolib.errors import InitializationError
from vibrolib.scenes import run, self_excited
from vibrolib.solvers import ida as ida_mod
from vibrolib.solvers import initialization as ini
from vibrolib.solvers import sundials

compiled = pytest.mark.skipif(
    not sundials.available() or cbuild.compiler() is None or bool(cbuild.disabled_reason()),
    reason="no native IDA, no C compiler, or compilation switched off")


@pytest.fixture(scope="module")
def scene_b():
    """Scene B (coupled, Fig. 13's first case) after 0.5 s: the model, its
    parameters, and every re-initialisation's inputs ``(mode, t, y, yp, rtol, atol)``."""
    model = self_excited("coupled", f=15.0, k3=1e6, D=22.0)
    calls, params = [], []
    real = ini.reinitialize

    def record(mode, t, y, yp, p, rtol=1e-10, atol=1e-12, hold=None):
        calls.append((mode, t, np.array(y), np.array(yp), rtol, atol))
        params.append(np.array(p))
        return real(mode, t, y, yp, p, rtol, atol, hold)

    ini.reinitialize = record
    try:
        res = run(model, 0.5)
    finally:
        ini.reinitialize = real
    assert res.success and len(calls) >= 40
    # (no time event in scene B: one parameter vector for the whole run)
    assert all(np.array_equal(q, params[0]) for q in params)
    return model, params[0], calls


@pytest.fixture
def path(monkeypatch):
    """``path(name)`` selects "general", "plan, Python", "plan, C fns" (compiled
    functions, Python iteration) or "plan, C" (compiled functions, C iteration)."""
    def select(name):
        monkeypatch.setattr(ini, "PLANNED", name != "general")
        monkeypatch.setattr(ini, "COMPILED", name in ("plan, C fns", "plan, C"))
        monkeypatch.setattr(ini, "C_NEWTON", name == "plan, C")
    yield select


def _plan(mode):
    """The re-initialisation plan of ``mode`` (default hold) in this thread."""
    import threading
    return mode._reinit_plans[(None, threading.get_ident())]


def _weights_diff(a, b, rtol, atol):
    return max(float(np.max(np.abs(u - v) / (rtol * np.abs(v) + atol), initial=0.0))
               for u, v in zip(a, b))


# ------------------------------------------------------------------ compiled functions
@compiled
def test_compiled_residual_and_jacobian_parts_equal_the_python_ones(scene_b):
    """``vl_res_arrays`` and ``vl_jac_parts`` of every mode the run entered against
    ``mode.residual`` and ``mode.jacobian_parts`` at 100 random points each: the
    same expressions, so bit-identical (a part taken from the wrong term of
    ``a + cj b`` would differ by orders of magnitude)."""
    model, p, _ = scene_b
    rng = np.random.default_rng(3)
    modes = [m for m in model._modes.values() if m.n]
    assert len(modes) >= 4
    points = 0
    for mode in modes:
        cc = ida_mod.compiled_callbacks(mode)
        assert cc.res_arrays is not None and cc.jac_parts is not None, cc.reason
        n, nnz = mode.n, mode.nnz
        for _ in range(100):
            y = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-6, 1, n)
            yp = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-4, 2, n)
            t = rng.uniform(0, 2)
            r_py, r_c = np.zeros(n), np.zeros(n)
            jy, jyp, cy, cyp = (np.zeros(nnz) for _ in range(4))
            try:
                mode.residual(t, y, yp, p, r_py)
                mode.jacobian_parts(t, y, yp, p, jy, jyp)
            except (ValueError, ArithmeticError):
                continue     # (exp of a huge y': no reference value there)
            points += 1
            assert cc.res_arrays(t, y.ctypes.data, yp.ctypes.data, p.ctypes.data,
                                 r_c.ctypes.data) == 0
            cc.jac_parts(t, y.ctypes.data, yp.ctypes.data, p.ctypes.data,
                         cy.ctypes.data, cyp.ctypes.data)
            np.testing.assert_array_equal(r_c, r_py)
            np.testing.assert_array_equal(cy, jy)
            np.testing.assert_array_equal(cyp, jyp)
            # the split is the IDA Jacobian's: dF/dy + cj dF/dy'
            cj, comb = 10.0 ** rng.uniform(0, 6), np.zeros(nnz)
            mode.jacobian(t, y, yp, p, cj, comb)
            np.testing.assert_allclose(cy + cj * cyp, comb, rtol=1e-13, atol=1e-300)
    assert points > 200


def test_jacobian_parts_split_refuses_an_entry_not_of_the_form_a_plus_cj_b():
    import sympy as sp
    from vibrolib.assembly import ccode
    x, cj = sp.Symbol("x"), sp.Symbol("cj")
    assert ccode.jacobian_parts([2 * x + cj * x ** 2, sp.S(3), cj * 5]) == \
        ([2 * x, 3, 0], [x ** 2, 0, 5])
    assert ccode.jacobian_parts([x + cj ** 2]) is None
    assert ccode.jacobian_parts([sp.sin(cj * x)]) is None


# ------------------------------------------------------------------ re-initialised states
@pytest.mark.parametrize("name", ["plan, C", "plan, C fns", "plan, Python"])
def test_every_event_of_a_run_reinitialises_as_the_general_path(scene_b, path, name):
    """The inputs of every re-initialisation of 0.5 s of scene B, solved by the plan
    and by the general path: equal within 1e-3 of Newton's error weights (Newton's
    own tolerance; measured: bit-identical, 0)."""
    if name != "plan, Python" and (cbuild.compiler() is None or cbuild.disabled_reason()):
        pytest.skip(cbuild.disabled_reason() or "no C compiler")
    _, p, calls = scene_b
    worst = 0.0
    for mode, t, y, yp, rtol, atol in calls:
        path("general")
        ref = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
        path(name)
        got = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
        worst = max(worst, _weights_diff(got, ref, rtol, atol))
        # the differential states are held, bit for bit
        np.testing.assert_array_equal(got[0][mode.differential], y[mode.differential])
    assert worst <= 1e-3


def test_perturbed_states_of_every_mode_reinitialise_as_the_general_path(scene_b, path):
    """Each mode the run entered, from its recorded states with y' scrambled (each
    entry by a factor 1 +- 1 and 0.1: Newton must iterate, through the non-linear
    friction law) and the states moved: the plan (C where compiled) and the general path
    agree within 1e-3 of the weights, and the residual at the result is zero to its
    rounding."""
    _, p, calls = scene_b
    rng = np.random.default_rng(5)
    seen = {}
    for mode, t, y, yp, rtol, atol in calls:
        seen.setdefault(mode.key, (mode, t, y, yp, rtol, atol))
    assert len(seen) >= 4
    worst, solved = 0.0, 0
    for mode, t, y, yp, rtol, atol in seen.values():
        for _ in range(10):
            y1 = y * (1 + 1e-3 * rng.standard_normal(y.size))
            yp1 = yp * (1 + rng.standard_normal(yp.size)) + 0.1 * rng.standard_normal(yp.size)
            path("general")
            try:
                ref = ini.reinitialize(mode, t, y1, yp1, p, rtol, atol)
            except (InitializationError, ArithmeticError):
                continue        # (an exp overflowing at the start values)
            path("plan, C")
            got = ini.reinitialize(mode, t, y1, yp1, p, rtol, atol)
            worst = max(worst, _weights_diff(got, ref, rtol, atol))
            r = np.zeros(mode.n)
            mode.residual(t, got[0], got[1], p, r)
            assert np.max(np.abs(r)) < 1e-6
            solved += 1
    assert solved >= 30 and worst <= 1e-3


@compiled
def test_the_plan_takes_the_compiled_functions_once_they_exist(scene_b, path):
    """A plan made before the mode's callbacks were compiled uses the Python
    functions, and the compiled ones as soon as they exist (no stale choice)."""
    model, p, calls = scene_b
    mode, t, y, yp, rtol, atol = calls[-1]
    path("plan, C")
    saved = mode.__dict__.pop("_ida_c")
    mode.__dict__.pop("_reinit_plans", None)
    try:
        a = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
        plan = _plan(mode)
        assert plan._res_c is None and plan._parts_c is None
    finally:
        mode._ida_c = saved
    b = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    assert plan._res_c is saved.res_arrays and plan._parts_c is saved.jac_parts
    for u, v in zip(a, b):
        np.testing.assert_array_equal(u, v)


# ------------------------------------------------------------------ the factor cache
def _matrix(seed=0, n=6):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, n)) * np.logspace(-4, 4, n)[:, None] + 5 * np.eye(n)


def test_cached_factor_is_reused_for_the_same_matrix_only():
    A = _matrix()
    b = np.arange(1.0, 7.0)
    cache = {}
    s1 = ini._factor(A, cache)
    assert ini._factor(A.copy(), cache) is s1          # bit for bit the same: reused
    B = A.copy()
    B[2, 3] *= 1 + 1e-15                               # one entry off by an ulp or so
    s2 = ini._factor(B, cache)
    assert s2 is not s1 and len(cache) == 2
    np.testing.assert_allclose(B @ s2(b), b, rtol=1e-12)
    np.testing.assert_allclose(A @ s1(b), b, rtol=1e-12)


def test_cached_factor_is_refused_for_a_singular_change():
    """A regular matrix in the cache does not let a singular one through: the
    changed matrix is judged again (equilibration, then the condition number)."""
    A = _matrix(1)
    cache = {}
    ini._factor(A, cache)
    S = A.copy()
    S[3] = S[1] * 1e6                                  # rows dependent after equilibration
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        ini._factor(S, cache)
    Z = A.copy()
    Z[:, 2] = 0.0
    with pytest.raises(np.linalg.LinAlgError, match="zero row or column"):
        ini._factor(Z, cache)
    N = A.copy()
    N[0, 0] = np.nan
    with pytest.raises(np.linalg.LinAlgError, match="non-finite"):
        ini._factor(N, cache)
    assert len(cache) == 1


def test_factor_cache_keeps_the_last_few():
    cache = {}
    mats = [_matrix(s) for s in range(ini.FACTOR_CACHE_SIZE + 3)]
    solves = [ini._factor(M, cache) for M in mats]
    assert len(cache) == ini.FACTOR_CACHE_SIZE
    assert ini._factor(mats[-1], cache) is solves[-1]
    assert ini._factor(mats[0], cache) is not solves[0]      # evicted, factored again


def test_a_run_refactors_only_changed_matrices(scene_b, path, monkeypatch):
    """Over the run's re-initialisations, the plan (Python iteration) asks LAPACK for
    fewer LU factorisations than the general path (the friction law's entry moves
    only at the first Newton step)."""
    _, p, calls = scene_b
    counts = {}
    real = ini._getrf

    def counting(a, *args, **kw):
        counts[ini.PLANNED] = counts.get(ini.PLANNED, 0) + 1
        return real(a, *args, **kw)

    monkeypatch.setattr(ini, "_getrf", counting)
    for name in ("general", "plan, Python"):
        path(name)
        for mode, t, y, yp, rtol, atol in calls:
            mode.__dict__.pop("_reinit_plans", None)
            ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    assert counts[True] < 0.8 * counts[False]


# ------------------------------------------------------------------ error messages
@pytest.mark.parametrize("name", ["general", "plan, Python", "plan, C fns", "plan, C"])
def test_errors_name_the_time_and_the_mode(scene_b, path, name):
    model, p, calls = scene_b
    mode, t, y, yp, rtol, atol = calls[3]
    label = model.mode_label(mode.key)
    path(name)
    bad = y.copy()
    bad[0] = np.inf
    with pytest.raises(InitializationError, match=r"re-initialisation at t = "
                       + f"{t:.17g}".replace(".", r"\.") + " s in "):
        ini.reinitialize(mode, t, bad, yp, p, rtol, atol)
    try:
        ini.reinitialize(mode, t, bad, yp, p, rtol, atol)
    except InitializationError as exc:
        assert label in str(exc) and "not finite" in str(exc)
    # a zero mass leaves an acceleration undetermined: a zero column
    q = p.copy()
    q[model.p_index[next(s for s in model.p_index if str(s) == "m1")]] = 0.0
    with pytest.raises(InitializationError, match="the Jacobian is singular") as info:
        ini.reinitialize(mode, t, y, yp, q, rtol, atol)
    assert label in str(info.value) and f"{t:.17g}" in str(info.value)


@pytest.mark.parametrize("name", ["plan, C", "plan, Python"])
def test_the_plans_newton_matrix_is_the_general_paths(scene_b, path, name):
    """The plan's matrix ``[dF/dy[:, alg], dF/dy'[:, dif]]`` (the pattern's entries
    scattered into it) equals the general path's (dense parts, then columns), bit
    for bit, in every mode the run entered, also with a ``hold`` that frees a
    differential state (its y becomes an unknown beside its y')."""
    if name == "plan, C" and (cbuild.compiler() is None or cbuild.disabled_reason()):
        pytest.skip(cbuild.disabled_reason() or "no C compiler")
    _, p, calls = scene_b
    path(name)
    seen = {}
    for mode, t, y, yp, rtol, atol in calls:
        seen.setdefault(mode.key, (mode, t, y, yp))
    for mode, t, y, yp in seen.values():
        holds = [mode.differential, mode.differential.copy()]
        holds[1][np.flatnonzero(mode.differential)[0]] = False
        for hold in holds:
            plan = ini._ReinitPlan(mode, hold)
            plan._bind(t, y, yp, p)
            alg = np.flatnonzero(~hold)
            dif = np.flatnonzero(mode.differential)
            x = np.concatenate([y[alg], yp[dif]]) * 1.01
            yy, ypp = y.copy(), yp.copy()
            yy[alg], ypp[dif] = x[:alg.size], x[alg.size:]
            Jy, Jyp = ini.JacobianParts(mode)(t, yy, ypp, p)
            np.testing.assert_array_equal(plan.jac(x), np.hstack([Jy[:, alg], Jyp[:, dif]]))
            r = np.zeros(mode.n)
            mode.residual(t, yy, ypp, p, r)
            np.testing.assert_array_equal(plan.fun(x), r)


# ------------------------------------------------------------------ the C iteration
@compiled
def test_the_c_iteration_solves_every_event_itself(scene_b, path):
    """On the run's events the C iteration hands nothing back to the Python one,
    agrees with it bit for bit (same steps, same LAPACK), and factors fewer
    matrices than it evaluates (the matrix of the last step is reused)."""
    from vibrolib.solvers import cnewton
    _, p, calls = scene_b
    assert cnewton._function() is not None, "the C iteration did not compile"
    for mode, *_ in calls:
        mode.__dict__.pop("_reinit_plans", None)
    path("plan, C")
    got = [ini.reinitialize(mode, t, y, yp, p, rtol, atol)
           for mode, t, y, yp, rtol, atol in calls]
    plans = {id(m): _plan(m) for m, *_ in calls}.values()
    assert all(pl._c for pl in plans)
    assert sum(pl.handed_back for pl in plans) == 0
    factored = sum(pl._c.factorizations for pl in plans)
    reused = sum(pl._c.reused for pl in plans)
    assert reused > 0.3 * len(calls) and factored < 2 * len(calls)
    path("plan, C fns")
    for (mode, t, y, yp, rtol, atol), a in zip(calls, got):
        b = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])


@compiled
def test_the_c_iterations_factor_is_refused_for_a_changed_matrix(scene_b, path):
    """The same re-initialisation twice: the second reuses the factor of the last
    matrix (no new factorisation); at another state the friction law's entry
    differs and the matrix is judged and factored again."""
    _, p, calls = scene_b
    path("plan, C")
    mode, t, y, yp, rtol, atol = next(c for c in calls if "slip_pos" in c[0].key)
    mode.__dict__.pop("_reinit_plans", None)
    ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    c = _plan(mode)._c
    before = (c.factorizations, c.reused)
    ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    assert c.factorizations == before[0] and c.reused > before[1]
    moved = yp * 1.5 + 0.01              # der(bit_x.s) moves the friction entry
    ini.reinitialize(mode, t, y * 1.001, moved, p, rtol, atol)
    assert c.factorizations > before[0]


@compiled
def test_the_c_iteration_hands_a_singular_matrix_back(scene_b, path):
    """A zero mass: the C iteration stops at the zero column, and the Python
    iteration reports it, naming the time and the mode."""
    model, p, calls = scene_b
    mode, t, y, yp, rtol, atol = calls[5]
    path("plan, C")
    mode.__dict__.pop("_reinit_plans", None)
    q = p.copy()
    q[model.p_index[next(s for s in model.p_index if str(s) == "m1")]] = 0.0
    with pytest.raises(InitializationError, match="zero row or column") as info:
        ini.reinitialize(mode, t, y, yp, q, rtol, atol)
    assert model.mode_label(mode.key) in str(info.value)
    assert _plan(mode).handed_back == 1


@compiled
def test_stiff_cancelling_contacts_reinitialise_as_the_general_path(path):
    """Modelica's PreLoad at its hardest event (tests/test_reinit_rounding.py: terms of
    3e5 N cancelling to 0.1 N, the rounding floor decides convergence) and 100
    states near it: the C iteration (or the Python one it hands back to) gives the
    general path's result within 1e-3 of Newton's weights."""
    from test_reinit_rounding import KEY, RATES, STATE, T_EVENT
    from test_msl_examples import example
    model = example("preload").build()
    mode = model.mode(KEY)
    assert ida_mod.compiled_callbacks(mode).jac_parts is not None
    y0 = np.array([STATE[n] for n in mode.names])
    yp0 = np.array([RATES[n] for n in mode.names])
    p = np.array(model.defaults, dtype=float)
    rng = np.random.default_rng(1)
    worst = 0.0
    for k in range(101):
        y = y0 if k == 0 else y0 * (1 + 1e-6 * rng.normal(size=y0.size))
        yp = yp0 if k == 0 else yp0 * (1 + 1e-2 * rng.normal(size=y0.size))
        path("general")
        ref = ini.reinitialize(mode, T_EVENT, y, yp, p, rtol=1e-10, atol=1e-10)
        path("plan, C")
        got = ini.reinitialize(mode, T_EVENT, y, yp, p, rtol=1e-10, atol=1e-10)
        worst = max(worst, _weights_diff(got, ref, 1e-10, 1e-10))
    assert _plan(mode)._c        # the C iteration was there to try
    assert worst <= 1e-3


@compiled
def test_the_c_iteration_hands_non_finite_weights_back(scene_b, path):
    """A tolerance that makes the error weights NaN: the C iteration does not report
    convergence on a comparison that NaN makes false (numpy's max would carry the
    NaN into other branches of newton()): it hands the solve back."""
    from vibrolib.solvers import cnewton
    _, p, calls = scene_b
    mode, t, y, yp, rtol, atol = calls[7]
    path("plan, C")
    ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    plan = _plan(mode)
    plan._bind(t, y, yp, p)
    status, x = plan._c.solve(t, plan._addr[2], rtol, np.nan, yp[plan.dif])
    assert status != cnewton.OK and x is None
    status, x = plan._c.solve(t, plan._addr[2], rtol, atol, yp[plan.dif])
    assert status == cnewton.OK and np.all(np.isfinite(x))


# ------------------------------------------------------------------ the last-resort floor
def test_lu_bound_covers_what_pivoting_brings_into_a_row():
    """``der(s) = v`` beside ``m der(v) + ... + 178 der(s)``: partial pivoting takes
    the second row for the first column, and the LU's ``|P L| |U|`` gives the first
    row a term where ``J`` has none; elsewhere it is at least ``|J|``."""
    J = np.array([[-1.0, 0.0], [-178.0, 1.0]])
    bound = ini._lu_bound(J, np.abs(J))
    assert np.all(bound >= np.abs(J)) and bound[0, 1] > 0 == J[0, 1]
    np.testing.assert_allclose(bound[0, 1], 2 / 178, rtol=1e-15)   # l u12 + u22


def test_tight_tolerances_pass_the_rounding_of_the_lu_solve():
    """Scene B at rtol 1e-12, atol 1e-14 stopped at t = 0.1612 s ("Newton's method
    made no progress"): at the start of a slip the bit is at rest, der(bit_x.s) =
    bit_x.v = 0 has no terms of its own to set a rounding floor, while the LU solve
    brings in the rounding of the bit's momentum balance (forces of 1e3 N).  It runs
    now, and agrees with the run at atol 1e-12 (which never needed the floor)."""
    model = self_excited("coupled", f=15.0)
    tight = run(model, 0.25, rtol=1e-12, atol=1e-14)
    loose = run(model, 0.25, rtol=1e-12, atol=1e-12)
    assert tight.success and loose.success
    assert [(e.t, e.guard) for e in tight.events][0][1] == \
        [(e.t, e.guard) for e in loose.events][0][1]
    assert len(tight.events) == len(loose.events)
    for name in ("bit_x.s", "striker.s", "medium.plug.s"):
        scale = np.max(np.abs(loose[name]))
        assert abs(tight.final(name) - loose.final(name)) <= 1e-8 * scale, name


def test_each_thread_has_its_own_plan(scene_b, path):
    """A plan's buffers are written between the calls it makes: threads (a sweep on
    a thread pool) re-initialising the same mode use a plan each, and agree."""
    import threading
    _, p, calls = scene_b
    mode, t, y, yp, rtol, atol = calls[2]
    path("plan, C")
    mode.__dict__.pop("_reinit_plans", None)
    here = ini.reinitialize(mode, t, y, yp, p, rtol, atol)
    there = []
    th = threading.Thread(target=lambda: there.append(
        ini.reinitialize(mode, t, y, yp, p, rtol, atol)))
    th.start()
    th.join()
    assert len(mode._reinit_plans) == 2
    for u, v in zip(here, there[0]):
        np.testing.assert_array_equal(u, v)
