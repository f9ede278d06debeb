"""IDA's compiled C callbacks (assembly/ccode.py, assembly/cbuild.py, solvers/ida.py).

Checked against the generated Python functions (the reference: they are what
ran before), at random points for every mode a short run of each scene enters;
whole runs with C and with Python callbacks must give the same events, times and
final states; a missing or failing compiler and ``VIBROLIB_COMPILE=0`` fall back
to the Python callbacks and say why; the on-disk cache is reused by another
process and survives concurrent compiles of the same source.
"""

import ctypes
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.assembly import cbuild, ccode
from vibrolib.scenes import penetration, run, self_excited
from vibrolib.solvers import ida as ida_mod
from vibrolib.solvers import sundials

pytestmark = pytest.mark.skipif(
    not sundials.available() or cbuild.compiler() is None or bool(cbuild.disabled_reason()),
    reason="no native IDA, no C compiler, or compilation switched off")

EPS = np.finfo(float).eps
ULPS = 4


def _use(monkeypatch, model, callbacks):
    """Make the next runs of ``model`` use ``callbacks`` ("C" or "Python")."""
    monkeypatch.setenv("VIBROLIB_COMPILE", "1" if callbacks == "C" else "0")
    for m in model._modes.values():
        m.__dict__.pop("_ida_c", None)


# ------------------------------------------------------------------ C against Python
SCENES = {
    "A impulse": (lambda: penetration("impulse"), 0.3),
    "B coupled": (lambda: self_excited("coupled", f=15.0, k3=1e6, D=22.0), 0.5),
    "B rigid": (lambda: self_excited("rigid", f=15.0), 0.5),
}


@pytest.fixture(scope="module", params=list(SCENES))
def visited(request):
    """A scene's model after a short run, with the modes that run entered."""
    build, t_end = SCENES[request.param]
    model = build()
    res = run(model, t_end)
    assert res.success and len(model._modes) >= 2
    return model


class _Caller:
    """The compiled callbacks of one mode called on plain arrays (``vl_identity``
    stands in for IDA's vector and matrix accessors)."""

    def __init__(self, mode, p):
        sundials._record_fn()
        ident = ctypes.cast(sundials._RECORD_LIB.vl_identity, ctypes.c_void_p).value
        self.cc = ida_mod.compiled_callbacks(mode)
        assert self.cc.lib is not None, self.cc.reason
        self.p = np.array(p, dtype=float)
        self.s = np.zeros(len(mode.guard_exprs) + len(mode.rate_exprs))
        self.flat = np.arange(mode.nnz, dtype=np.int32)
        d = self.data = sundials.CallbackData()
        d.vdata = d.mdata = ident
        d.p, d.s, d.jflat = self.p.ctypes.data, self.s.ctypes.data, self.flat.ctypes.data
        self.res = sundials.RES_FN(self.cc.res)
        self.jac = sundials.JAC_FN(self.cc.jac)
        self.roots = sundials.ROOT_FN(self.cc.roots) if self.cc.roots else None

    def residual(self, t, y, yp, out):
        return self.res(t, y.ctypes.data, yp.ctypes.data, out.ctypes.data,
                        ctypes.byref(self.data))

    def jacobian(self, t, y, yp, cj, out):
        return self.jac(t, cj, y.ctypes.data, yp.ctypes.data, None, out.ctypes.data,
                        ctypes.byref(self.data), None, None, None)

    def root(self, t, y, yp, out):
        return self.roots(t, y.ctypes.data, yp.ctypes.data, out.ctypes.data,
                          ctypes.byref(self.data))


def _ulps(c, py):
    """Differences in units of the last place of the Python value."""
    same = (c == py) | (np.isnan(c) & np.isnan(py))      # also equal infinities
    scale = np.maximum(np.abs(py), np.finfo(float).tiny)
    with np.errstate(invalid="ignore"):
        d = np.abs(c - py) / (EPS * scale)
    return np.where(same, 0.0, np.where(np.isnan(d), np.inf, d))


def _compare(model, modes, rng, per_mode=200):
    """Largest difference C - Python in ulps over random points of ``modes``, and the
    number of points compared (a point where the Python residual raises a domain
    error has no reference and is left out)."""
    p = model.defaults
    worst, points = 0.0, 0
    for mode in modes:
        if not mode.n:
            continue
        c = _Caller(mode, p)
        roots_py = ida_mod._root_function(mode) if mode.guards else None
        n, m = mode.n, len(c.s)
        before = points
        for _ in range(per_mode):
            y = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-6, 1, n)
            yp = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-4, 2, n)
            t, cj = rng.uniform(0, 2), 10.0 ** rng.uniform(0, 6)
            r_py, r_c = np.zeros(n), np.zeros(n)
            try:
                mode.residual(t, y, yp, p, r_py)
            except (ValueError, ArithmeticError):
                continue
            assert c.residual(t, y, yp, r_c) == (0 if np.isfinite(r_py).all() else -1)
            j_py, j_c = np.zeros(mode.nnz), np.zeros(mode.nnz)
            mode.jacobian(t, y, yp, p, cj, j_py)
            # a value that is not finite fails the C call (as a domain error fails
            # the Python one); the values are compared where both are finite
            finite = np.isfinite(j_py).all()
            assert c.jacobian(t, y, yp, cj, j_c) == (0 if finite else -1)
            worst = max(worst, _ulps(r_c, r_py).max(initial=0),
                        _ulps(j_c, j_py).max(initial=0) if finite else 0.0)
            if roots_py is not None:
                c.s[:] = np.where(rng.random(m) < 0.5, 0.0, rng.normal(size=m) * 1e-6)
                g_py, g_c = np.zeros(m + len(mode.guards)), np.zeros(m + len(mode.guards))
                roots_py(t, y, yp, p, c.s, g_py)
                assert c.root(t, y, yp, g_c) == 0
                worst = max(worst, _ulps(g_c, g_py).max(initial=0))
            points += 1
        # both counted their calls
        assert c.data.nres >= points - before and c.data.njac > 0
    return worst, points


def test_compiled_functions_equal_the_python_ones(visited):
    """Residual, Jacobian values and root functions of every mode a short run of the
    scene enters: C and Python within 4 ulps at 200 random points per mode
    (measured: bit-identical, 0 ulps)."""
    worst, points = _compare(visited, list(visited._modes.values()),
                             np.random.default_rng(7))
    assert points > 400
    assert worst <= ULPS


@pytest.mark.slow
@pytest.mark.parametrize("scene", list(SCENES))
def test_every_mode_combination_compiles_to_the_python_values(scene):
    """As above for every combination of component modes that compiles (scene B
    coupled: 27 of 36, rigid: 9 of 9, scene A: 3 of 4; the others are singular and
    refused by assembly): 50 random points each (about 20 s with a cold cache)."""
    import itertools
    from vibrolib.errors import VibrolibError
    model = SCENES[scene][0]()
    modes = []
    for key in itertools.product(*[list(c.modes()) for c in model.flat.hybrid]):
        try:
            modes.append(model.mode(tuple(key)))
        except VibrolibError:
            continue
    assert len(modes) >= 3
    worst, points = _compare(model, modes, np.random.default_rng(11), per_mode=50)
    assert points > 100 and worst <= ULPS


def test_sign_is_zero_at_zero_and_floats_are_exact():
    """The printer's conventions: sign(0) = 0 (as _copysign_sign), floats printed
    exactly, DiracDelta 0, -1/2 powers as 1/sqrt (as the Python printer)."""
    import sympy as sp
    x = sp.Symbol("x")
    pr = ccode._CPrinter({x: "y[0]"})
    assert pr.doprint_checked(sp.sign(x)) == "vl_sign(y[0])"
    assert pr.doprint_checked(sp.Float(0.1) * x) == "0.1*y[0]"
    assert float(pr.doprint_checked(sp.Float(1 / 3))) == 1 / 3
    assert pr.doprint_checked(sp.DiracDelta(x)) == "0.0"
    assert pr.doprint_checked(x ** -sp.S.Half) == "1.0/sqrt(y[0])"
    assert pr.doprint_checked(x ** sp.Rational(3, 2)) == "pow(y[0], 3.0/2.0)"
    with pytest.raises(ccode.UnprintableError, match="no C form"):
        pr.doprint_checked(sp.Function("mystery")(x))


# ------------------------------------------------------------------ whole runs
def _log(res):
    return [(e.component, e.guard) for e in res.events], np.array([e.t for e in res.events])


RUNS = {
    "B coupled": (lambda: self_excited("coupled", f=15.0, k3=1e6, D=22.0), 0.6),
    "B rigid": (lambda: self_excited("rigid", f=15.0), 0.6),
    "A impulse": (lambda: penetration("impulse"), 0.3),
    # the pulse edges write the force into the parameter vector in place: the compiled
    # functions must read that array, not a copy taken at the start
    "A pulse": (lambda: penetration("pulse"), 0.3),
}


@pytest.mark.parametrize("scene", list(RUNS))
def test_runs_with_c_and_python_callbacks_agree(scene, monkeypatch):
    """Same events (kinds, components) at the same instants to 1e-9 s, final states
    to 1e-9 relative, step counts within 2 (measured: identical runs, equal steps,
    residual and Jacobian counts)."""
    build, t_end = RUNS[scene]
    model = build()
    out = {}
    for cb in ("C", "Python"):
        _use(monkeypatch, model, cb)
        out[cb] = run(model, t_end)
        assert out[cb].success, out[cb].message
    c, py = out["C"], out["Python"]
    assert c.stats.callbacks == "C"
    assert py.stats.callbacks == "Python (VIBROLIB_COMPILE=0)"
    (nc, tc), (npy, tpy) = _log(c), _log(py)
    assert len(nc) > 5 and nc == npy
    assert np.abs(tc - tpy).max() < 1e-9
    assert c.segments[-1].mode.key == py.segments[-1].mode.key
    yc, ypy = c.segments[-1].arrays()[1][:, -1], py.segments[-1].arrays()[1][:, -1]
    np.testing.assert_allclose(yc, ypy, rtol=1e-9, atol=1e-15)
    assert abs(c.stats.steps - py.stats.steps) <= 2
    for st in (c.stats, py.stats):
        assert st.residual_evals > st.steps > 0 and 0 < st.jacobian_evals < st.residual_evals
    assert abs(c.stats.residual_evals - py.stats.residual_evals) <= 0.01 * py.stats.residual_evals


def test_the_python_record_loop_gives_the_same_run(monkeypatch):
    """The C record loop against the Python one (both with C callbacks): the same
    steps, events and final state."""
    model = self_excited("coupled", f=15.0, k3=1e6, D=22.0)
    a = run(model, 0.3)
    monkeypatch.setattr(sundials, "_RECORD", False)
    b = run(model, 0.3)
    assert a.stats.steps == b.stats.steps and _log(a)[0] == _log(b)[0]
    assert np.array_equal(a.t, b.t)
    assert np.array_equal(a.segments[-1].arrays()[1], b.segments[-1].arrays()[1])


# ------------------------------------------------------------------ fallbacks
def _decay_model():
    bit, rock = vl.Mass("bit", m=1.0), vl.Fixed("rock")
    sd = vl.SpringDamper("sd", k=100.0, c=1.0)
    return vl.assemble(vl.System("osc", components=[bit, sd, rock], connections=[
        vl.connect(bit.flange_b, sd.flange_a), vl.connect(sd.flange_b, rock.flange)]))


def _closed_form_error(res):
    # m x'' + c x' + k x = 0, x(0) = 1, v(0) = 0
    w0, z = 10.0, 0.05
    wd = w0 * np.sqrt(1 - z * z)
    t = res.t
    x = np.exp(-z * w0 * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    return np.abs(res["bit.s"] - x).max()


def test_switch_off_falls_back_to_python(monkeypatch):
    monkeypatch.setenv("VIBROLIB_COMPILE", "0")
    res = vl.simulate(_decay_model(), 2.0, init={"bit.s": 1.0}, rtol=1e-9, atol=1e-12)
    assert res.success and res.stats.callbacks == "Python (VIBROLIB_COMPILE=0)"
    assert _closed_form_error(res) < 1e-6


def test_a_failing_compiler_falls_back_to_python(monkeypatch, tmp_path):
    """CC=/bin/false and an empty cache: the run succeeds with Python callbacks and
    says that the compiler failed; with a working compiler the same run is in C."""
    monkeypatch.setenv("VIBROLIB_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "/bin/false")
    res = vl.simulate(_decay_model(), 2.0, init={"bit.s": 1.0}, rtol=1e-9, atol=1e-12)
    assert res.success
    assert res.stats.callbacks.startswith("Python (the C compiler /bin/false failed")
    assert _closed_form_error(res) < 1e-6
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".so")]
    monkeypatch.setenv("CC", "/no/such/compiler")
    res = vl.simulate(_decay_model(), 2.0, init={"bit.s": 1.0})
    assert res.success and "could not be run" in res.stats.callbacks
    monkeypatch.delenv("CC")
    res = vl.simulate(_decay_model(), 2.0, init={"bit.s": 1.0}, rtol=1e-9, atol=1e-12)
    assert res.stats.callbacks == "C" and _closed_form_error(res) < 1e-6


def test_an_unprintable_mode_falls_back_to_python(monkeypatch):
    def refuse(*args, **kwargs):
        raise ccode.UnprintableError("no C form for mystery")
    monkeypatch.setattr(ccode, "mode_source", refuse)
    res = vl.simulate(_decay_model(), 1.0, init={"bit.s": 1.0})
    assert res.success and res.stats.callbacks == "Python (no C form for mystery)"


# ------------------------------------------------------------------ non-finite guards
@pytest.mark.parametrize("callbacks", ["C", "Python"])
def test_a_nan_guard_halts_the_run_in_both_modes(callbacks, monkeypatch):
    """test_failures' overflowing guard and its guard sqrt(s) + 1: both stop the run
    naming the guard.  The sqrt guard differs in where: Python's math.sqrt raises
    inside the step that reaches s < 0 (the run ends at the step before, t in
    (0.5, 1) s); the C roots give NaN there, the step completes and the run halts at
    its end (IDA at most doubles its step: t in (1, 2) s, s < 0)."""
    import re
    import sympy as sp
    from test_failures import assert_partial, both, probe_model
    monkeypatch.setenv("VIBROLIB_COMPILE", "1" if callbacks == "C" else "0")
    model = probe_model(lambda s: sp.exp(1e3 * (1 - s)) - 1.0000001 * sp.exp(1e3 * (1 - s)),
                        level=-1e9)
    res = vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0}, on_failure="return")
    assert res.stats.callbacks.startswith(callbacks)
    assert_partial(res)
    assert re.search(both(r"probe\.cross", "not finite", "Probe 'probe'"), res.message)
    model = probe_model(sp.sqrt)
    res = vl.simulate(model, 3.0, init={"bit.s": 1.0, "bit.v": -1.0}, on_failure="return")
    assert_partial(res)
    assert re.search(both(r"probe\.cross", "guard", "Probe 'probe'"), res.message)
    if callbacks == "C":
        assert "not finite" in res.message and 1.0 < res.t[-1] < 2.0
        assert res["bit.s"][-1] < 0 < res["bit.s"][-2]
    else:
        assert 0.5 < res.t[-1] < 1.0


# ------------------------------------------------------------------ the record contract
def _native_decay(residual_fn, compiled=None):
    """y' = -y (one unknown) in a NativeIDA of its own."""
    def jac(t, y, yp, cj, vals):
        vals[0] = 1.0 + cj
    return sundials.NativeIDA(1, residual_fn, jac, [0], [0], "dense", 0, 0, 1e-8,
                              np.array([1e-12]), np.array([False]))


@pytest.mark.parametrize("c_loop", [True, False])
def test_record_keeps_the_rows_before_a_python_exception(c_loop, monkeypatch):
    """A residual that raises once t > 0.5 s: record() raises it after the batch,
    ``recorded`` rows are the steps before it, all with t <= 0.5 s and y = exp(-t)
    to 1e-6; the C and the Python loop give the same rows."""
    if not c_loop:
        monkeypatch.setattr(sundials, "_RECORD", False)

    def res(t, y, yp, r):
        if t > 0.5:
            raise ValueError("past half a second")
        r[0] = yp[0] + y[0]
    nat = _native_decay(res)
    nat.reinit(0.0, np.array([1.0]), np.array([-1.0]))
    T, Y, YP = np.zeros(500), np.zeros((500, 1)), np.zeros((500, 1))
    with pytest.raises(ValueError, match="past half"):
        nat.record(2.0, T, Y, YP)
    k = nat.recorded
    assert k > 10 and np.all(T[:k] <= 0.5) and np.all(np.diff(T[:k]) > 0)
    np.testing.assert_allclose(Y[:k, 0], np.exp(-T[:k]), rtol=1e-6)
    assert nat.data.err == 0          # cleared when raised


@pytest.mark.parametrize("c_loop", [True, False])
def test_record_stops_at_tstop_and_after_a_halt(c_loop, monkeypatch):
    if not c_loop:
        monkeypatch.setattr(sundials, "_RECORD", False)
    calls = []

    def res(t, y, yp, r):
        r[0] = yp[0] + y[0]
        calls.append(t)
    nat = _native_decay(res)
    nat.reinit(0.0, np.array([1.0]), np.array([-1.0]))
    T, Y, YP = np.zeros(5000), np.zeros((5000, 1)), np.zeros((5000, 1))
    k, flag, t = nat.record(0.25, T, Y, YP)
    assert flag == 1 and t == 0.25 and T[k - 1] == 0.25 and nat.stop is None
    np.testing.assert_allclose(Y[:k, 0], np.exp(-T[:k]), rtol=1e-6)
    k2, flag, t = nat.record(1.0, T[:3], Y[:3], YP[:3])
    assert k2 == 3 and flag == 0 and 0.25 < T[0] < T[1] < T[2] < 1.0 and nat.stop == 1.0
    nat.halt = True               # reset at the start of a batch
    k3, flag, t = nat.record(1.0, T, Y, YP)
    assert k3 > 1 and t == 1.0


# ------------------------------------------------------------------ the cache
_PROBE = textwrap.dedent("""
    import sys
    from vibrolib.assembly import cbuild
    lib, why = cbuild.build(sys.argv[1], "vibrolib_test")
    assert lib is not None, why
    assert lib.answer() == 42
    print(cbuild.timings["compiles"])
""")


def _source(tag):
    return f"/* {tag} */\nint answer(void) {{ return 42; }}\n"


def _probe(src, cache, wait=True):
    env = dict(os.environ, VIBROLIB_CACHE_DIR=str(cache),
               PYTHONPATH=os.pathsep.join([os.path.dirname(os.path.dirname(vl.__file__)),
                                           os.environ.get("PYTHONPATH", "")]))
    env.pop("VIBROLIB_COMPILE", None)
    proc = subprocess.Popen([sys.executable, "-c", _PROBE, src], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc.communicate(timeout=300) if wait else proc


def test_a_second_process_reuses_the_compiled_object(tmp_path):
    src = _source(f"reuse {os.getpid()}")
    first, err = _probe(src, tmp_path)
    assert first.strip() == "1", err
    second, err = _probe(src, tmp_path)
    assert second.strip() == "0", err
    assert len([f for f in os.listdir(tmp_path) if f.endswith(".so")]) == 1


def test_concurrent_compiles_of_one_source_are_safe(tmp_path):
    """Four processes compile the same source into an empty cache at once: all load
    a working object, one file remains, no temporary file is left behind."""
    src = _source(f"race {os.getpid()}")
    procs = [_probe(src, tmp_path, wait=False) for _ in range(4)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [e for _, e in outs]
    files = os.listdir(tmp_path)
    assert len(files) == 1 and files[0].startswith("vibrolib_test-"), files


@pytest.mark.parametrize("scene", ["B coupled", "B rigid"])
def test_stepping_through_dismissed_extremum_roots_changes_nothing(scene, monkeypatch):
    """The C record loop steps through the extremum roots the loop would dismiss
    (ida.IDASolver.record with t_end): the same trajectory bit for bit, the same
    events and steps as with every root returned to the loop, and it did pass some
    (measured on 2 s of scene B coupled: about 1370 of 1700 returns)."""
    build, t_end = RUNS[scene]
    model = build()
    passed = []
    orig = ida_mod.IDASolver.record

    def counting(self, tstop, max_steps=500, t_end=None):
        out = orig(self, tstop, max_steps, t_end)
        if self._skip is not None:
            passed.append(self._skip.passed)
        return out
    monkeypatch.setattr(ida_mod.IDASolver, "record", counting)
    a = run(model, t_end)

    def returning(self, tstop, max_steps=500, t_end=None):
        return orig(self, tstop, max_steps, None)
    monkeypatch.setattr(ida_mod.IDASolver, "record", returning)
    b = run(model, t_end)
    # (measured over 0.6 s: coupled 224 extremum roots passed, rigid 1)
    assert a.stats.callbacks == "C" and max(passed) > (20 if "coupled" in scene else 0)
    assert a.stats.steps == b.stats.steps and _log(a)[0] == _log(b)[0]
    assert np.array_equal(_log(a)[1], _log(b)[1]) and np.array_equal(a.t, b.t)
    assert all(np.array_equal(p.arrays()[1], q.arrays()[1])
               for p, q in zip(a.segments, b.segments))
