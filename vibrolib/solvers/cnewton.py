"""Newton's method of re-initialisation in C, for small dense square systems.

:data:`vibrolib.assembly.ccode.NEWTON_SOURCE` is compiled once (cached on disk like
the modes' callbacks, :mod:`vibrolib.assembly.cbuild`) and takes, per
:class:`~vibrolib.solvers.initialization._ReinitPlan`, the mode's compiled
``vl_res_arrays`` and ``vl_jac_parts`` and scipy's LAPACK (``getrf``, ``getrs``,
``gecon`` of :mod:`scipy.linalg.cython_lapack`, the library behind
:mod:`scipy.linalg.lapack`).  It runs the ordinary path of
:func:`~vibrolib.solvers.initialization.newton` (the same steps and tests; its
sums run in index order where numpy's ``dot`` and ``@`` may block them, so a
value can differ by rounding, and a test right at its threshold could then
decide otherwise, within Newton's tolerance: on 200 perturbed scene-B solves
and 525 events every iterate was bit-identical) and returns anything else (a residual that is not finite, a matrix
that is not finite, has a zero row or column or needs the SVD to be judged, a
line search without progress, no convergence) to the Python iteration, which
starts again from the same values and reports what is wrong: the C path changes
the cost of a re-initialisation, not its outcome.

:func:`solver` returns ``None`` where this is not available (no compiler,
``VIBROLIB_COMPILE=0``, no LAPACK capsules); the Python iteration is then used.
As for IDA's callbacks, the first use in a process decides: a mode whose
callbacks are compiled keeps them, and the library once loaded (or refused)
stays so, whatever ``VIBROLIB_COMPILE`` says later in the same process.
"""

from __future__ import annotations

import ctypes

import numpy as np

_vp, _int, _d, _long = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_long

OK = 0
REASONS = {1: "the residual is not finite at the start", 2: "a matrix is not finite",
           3: "a zero row or column", 4: "the condition estimate is not conclusive",
           5: "LAPACK refused", 6: "no progress", 7: "no convergence"}
"""Why the C iteration handed a solve to the Python one (its return values)."""


class NewtonData(ctypes.Structure):
    """``vl_newton`` of :data:`~vibrolib.assembly.ccode.NEWTON_SOURCE`, field by field."""

    _fields_ = [("n", _int), ("na", _int), ("ny", _int), ("nyp", _int),
                ("alg", _vp), ("dif", _vp), ("y_sel", _vp), ("y_flat", _vp),
                ("yp_sel", _vp), ("yp_flat", _vp),
                ("res", _vp), ("parts", _vp), ("getrf", _vp), ("getrs", _vp),
                ("gecon", _vp),
                ("y", _vp), ("yp", _vp), ("jy", _vp), ("jyp", _vp),
                ("f", _vp), ("fn", _vp), ("f0", _vp), ("ax0", _vp), ("dx", _vp),
                ("v", _vp), ("w", _vp), ("xn", _vp), ("start", _vp),
                ("A", _vp), ("absA", _vp), ("last", _vp), ("lu", _vp), ("scaled", _vp),
                ("r", _vp), ("c", _vp), ("work", _vp),
                ("ipiv", _vp), ("iwork", _vp),
                ("have_last", _int), ("factorizations", _long), ("reused", _long),
                ("cond_limit", _d)]


_STATE: dict = {}      # "fn": the compiled vl_newton_solve (or False), "lapack": pointers


def _lapack():
    """Addresses of scipy's ``dgetrf``, ``dgetrs``, ``dgecon`` (None if not found)."""
    if "lapack" not in _STATE:
        try:
            from scipy.linalg import cython_lapack
            api = ctypes.pythonapi
            api.PyCapsule_GetName.restype = ctypes.c_char_p
            api.PyCapsule_GetName.argtypes = [ctypes.py_object]
            api.PyCapsule_GetPointer.restype = _vp
            api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
            ptrs = []
            for name in ("dgetrf", "dgetrs", "dgecon"):
                cap = cython_lapack.__pyx_capi__[name]
                ptrs.append(api.PyCapsule_GetPointer(cap, api.PyCapsule_GetName(cap)))
            _STATE["lapack"] = tuple(ptrs) if all(ptrs) else None
        except Exception:   # noqa: BLE001 - the Python iteration still works
            _STATE["lapack"] = None
    return _STATE["lapack"]


def _function():
    """The compiled ``vl_newton_solve`` (once per process; cached on disk), or None."""
    fn = _STATE.get("fn")
    if fn is None:
        from ..assembly import cbuild, ccode
        lib, _ = cbuild.build(ccode.NEWTON_SOURCE, "vibrolib_newton")
        fn = False
        if lib is not None and _lapack() is not None:
            fn = lib.vl_newton_solve
            fn.argtypes = [ctypes.POINTER(NewtonData), _d, _vp, _d, _vp, _vp, _int]
            fn.restype = _int
        _STATE["fn"] = fn
    return fn or None


class Solver:
    """The C iteration bound to one plan's buffers and index maps."""

    def __init__(self, plan, res_c, parts_c, cond_limit):
        n = plan.n
        self.fn = _function()
        getrf, getrs, gecon = _lapack()
        keep = self._keep = {}

        def arr(name, size, dtype=float):
            a = keep[name] = np.zeros(size, dtype)
            return a.ctypes.data

        def ints(name, values):
            a = keep[name] = np.ascontiguousarray(values, dtype=np.int64)
            return a.ctypes.data

        d = self.data = NewtonData()
        d.n, d.na = n, plan.na
        d.ny, d.nyp = plan.y_sel.size, plan.yp_sel.size
        d.alg, d.dif = ints("alg", plan.alg), ints("dif", plan.dif)
        d.y_sel, d.y_flat = ints("y_sel", plan.y_sel), ints("y_flat", plan.y_flat)
        d.yp_sel, d.yp_flat = ints("yp_sel", plan.yp_sel), ints("yp_flat", plan.yp_flat)
        d.res = ctypes.cast(res_c, _vp).value
        d.parts = ctypes.cast(parts_c, _vp).value
        d.getrf, d.getrs, d.gecon = getrf, getrs, gecon
        d.y, d.yp = plan.ybuf.ctypes.data, plan.ypbuf.ctypes.data
        d.jy, d.jyp = plan.jy.ctypes.data, plan.jyp.ctypes.data
        for name in ("f", "fn", "f0", "ax0", "dx", "v", "w", "xn", "start", "r", "c"):
            setattr(d, name, arr(name, n))
        for name in ("A", "absA", "last", "lu", "scaled"):
            setattr(d, name, arr(name, n * n))
        d.work = arr("work", 4 * n)
        d.ipiv, d.iwork = arr("ipiv", n, np.int32), arr("iwork", n, np.int32)
        d.cond_limit = float(cond_limit)
        self.ref = ctypes.byref(d)
        self.x, self.atol = np.zeros(n), np.zeros(n)
        self._xa, self._aa = self.x.ctypes.data, self.atol.ctypes.data

    @property
    def factorizations(self) -> int:
        """LU factorisations done in C so far (each after the full check)."""
        return int(self.data.factorizations)

    @property
    def reused(self) -> int:
        """Newton matrices equal to the last factored, whose factor was reused."""
        return int(self.data.reused)

    def solve(self, t, p_addr, rtol, atol, x0, max_iter=30):
        """``(status, x)``: :data:`OK` and the solution (a new array), or a key of
        :data:`REASONS` and ``None``."""
        x = self.x
        x[:] = x0
        try:
            self.atol[:] = atol         # (a number, or one per unknown)
        except ValueError:
            return -1, None             # (the Python iteration says what is wrong)
        status = self.fn(self.ref, float(t), p_addr, float(rtol), self._aa, self._xa,
                         int(max_iter))
        return status, (x.copy() if status == OK else None)


def solver(plan, res_c, parts_c, cond_limit):
    """A :class:`Solver` for ``plan`` with the mode's compiled functions, or None where
    the C iteration is not available or does not apply (a system that is not
    square, a pattern listing an entry twice)."""
    if res_c is None or parts_c is None or plan.nx != plan.n or not plan.unique:
        return None
    if _function() is None:
        return None
    return Solver(plan, res_c, parts_c, cond_limit)
