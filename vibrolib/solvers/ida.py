"""SUNDIALS IDA for one compiled DAE.

It knows nothing of components: it takes the residual, Jacobian and guard
functions of a compiled mode, a parameter vector and tolerances, chooses the
linear solver from the Jacobian's structure, counts residual and Jacobian
evaluations and steps.  It advances one internal step at a time (``step``), in
IDA's normal mode up to the next output instant (``advance``), or step after step
keeping each (``record``, when every step is output); outputs, events and stop
times are all handled by the caller.  IDA's memory is our own
(:class:`~vibrolib.solvers.sundials.NativeIDA`, through ctypes: the callbacks get
numpy views of IDA's vectors, no conversion per call); ``sksundae.ida.IDA`` is
the fallback where the libraries cannot be driven directly.  The callbacks are
the mode's compiled C functions where they compiled (:func:`compiled_callbacks`),
else the generated Python ones (``callbacks`` says which, and why).

Three choices that make the runs cheaper or more accurate than a direct port:

* The root functions are generated per mode in one function
  (:func:`_root_function`): guards and their rates less the loop's restart
  shifts, and per shifted guard a root where it leaves its band, so that the
  loop need not step one step at a time until the shift is released.
* Tolerances are scaled by ``sqrt(n_moving / n)``: states held by ``der(x) = 0``
  in a mode have no local error and would otherwise loosen IDA's RMS error norm.
* A linear mode is re-initialised after an event with its cached ``M^-1``
  (:meth:`IDASolver.reinitialize`).
"""

from __future__ import annotations

import math
import time as _time
import warnings
from types import SimpleNamespace

import numpy as np
from scipy.sparse import csc_matrix, csr_matrix
from sksundae.ida import IDA

from ..assembly import cbuild, ccode
from ..assembly.codegen import Program

from . import sundials
from .schedule import rounding
from .integrator import (ADVANCE_LIMIT, ROOT_RETURN, SUCCESS, TSTOP_RETURN, Integrator,
                         StepResult, register)

IDA_SUCCESS, IDA_TSTOP_RETURN, IDA_ROOT_RETURN = SUCCESS, TSTOP_RETURN, ROOT_RETURN

_EPS = float(np.finfo(float).eps)
_ExactSolver = None      # vibrolib.solvers.exact.ExactSolver, imported on first use

ROUNDING_FLOOR = 100.0
"""No absolute tolerance below ``ROUNDING_FLOOR * eps * |y|max``: IDA's error test
compares differences of the solution history, whose rounding error is some tens of
ulps of the largest value the variable had; below that the test can never pass
(zeta = 0.01, rtol 1e-11, atol 1e-13: a velocity of 58 m/s falling to 0 during a
slip failed with IDA_ERR_FAIL; the floor 1.3e-12 lets it pass).  Where the floor
raises a user's atol, the run says so in ``result.warnings``."""

_FLOOR_ULPS = ROUNDING_FLOOR * _EPS     # (the same double as ROUNDING_FLOOR * np eps)

RELEASE_MARGIN = 1e-9
"""A band-exit root fires where ``d g`` is this much (relative) beyond the band, so
that the loop's strict test ``d g < -|offset|`` holds at the returned state."""

LINEAR_FAST_PATH_MIN_SIZE = 64
"""Linear modes with at least this many unknowns evaluate their residual as sparse
products (below it the generated Python function is as fast)."""

_FLAG_NAMES = {
    -1: "IDA_TOO_MUCH_WORK", -2: "IDA_TOO_MUCH_ACC", -3: "IDA_ERR_FAIL", -4: "IDA_CONV_FAIL",
    -5: "IDA_LINIT_FAIL", -6: "IDA_LSETUP_FAIL", -7: "IDA_LSOLVE_FAIL", -8: "IDA_RES_FAIL",
    -9: "IDA_REP_RES_ERR", -10: "IDA_RTFUNC_FAIL", -11: "IDA_CONSTR_FAIL",
    -12: "IDA_FIRST_RES_FAIL", -13: "IDA_LINESEARCH_FAIL", -14: "IDA_NO_RECOVERY",
    -15: "IDA_NLS_INIT_FAIL", -16: "IDA_NLS_SETUP_FAIL", -17: "IDA_NLS_FAIL",
}


def _flag_messages() -> dict:
    """IDA's return flags with scikit-sundae's own messages and SUNDIALS' names."""
    try:
        from sksundae._cy_ida import IDAMESSAGES as messages
    except ImportError:      # pragma: no cover - a scikit-sundae without the table
        messages = {}
    out = {}
    for flag in set(messages) | set(_FLAG_NAMES):
        if flag >= 0:
            continue
        text = str(messages.get(flag, "IDA failed")).rstrip(".")
        name = _FLAG_NAMES.get(flag)
        out[flag] = f"{text} ({name})" if name else text
    return out


IDA_FLAGS = _flag_messages()
"""IDA's negative return flags -> message (scikit-sundae's text, SUNDIALS' name)."""


def _exact():
    """:class:`~vibrolib.solvers.exact.ExactSolver` (imported here, not at the top:
    "ida" registers first; an import statement per event costs more than the rest
    of a linear mode's re-initialisation)."""
    global _ExactSolver
    if _ExactSolver is None:
        from .exact import ExactSolver
        _ExactSolver = ExactSolver
    return _ExactSolver


def _root_function(mode):
    """The mode's root functions for IDA in one generated function (once per mode):
    guards and rates less their shifts, then the band-exit roots
    (:meth:`vibrolib.assembly.codegen.Program.root_function`)."""
    fn = mode.__dict__.get("_ida_roots")
    if fn is None:
        fn = mode._ida_roots = Program(mode.refs).root_function(
            mode.guard_exprs, mode.rate_exprs, mode.directions, RELEASE_MARGIN)
    return fn


class CompiledCallbacks:
    """The C callbacks of one mode (:mod:`vibrolib.assembly.ccode`), or the reason
    there are none (``lib`` None): the addresses of ``vl_res``, ``vl_jac`` and
    ``vl_roots`` (None where the mode has no guards), and for the Newton iterations
    of re-initialisation (:func:`vibrolib.solvers.initialization.reinitialize`)
    ``res_arrays`` and ``jac_parts``, ``vl_res_arrays`` and ``vl_jac_parts`` as
    ctypes functions of plain array addresses (None where the source has none)."""

    def __init__(self, lib=None, reason=None):
        self.lib, self.reason = lib, reason
        self.res = self.jac = self.roots = None
        self.res_arrays = self.jac_parts = None
        if lib is not None:
            import ctypes
            self.res = ctypes.cast(lib.vl_res, ctypes.c_void_p).value
            self.jac = ctypes.cast(lib.vl_jac, ctypes.c_void_p).value
            if hasattr(lib, "vl_roots"):
                self.roots = ctypes.cast(lib.vl_roots, ctypes.c_void_p).value
            vp = ctypes.c_void_p
            if hasattr(lib, "vl_res_arrays"):
                self.res_arrays = lib.vl_res_arrays
                self.res_arrays.argtypes = (ctypes.c_double, vp, vp, vp, vp)
                self.res_arrays.restype = ctypes.c_int
            if hasattr(lib, "vl_jac_parts"):
                self.jac_parts = lib.vl_jac_parts
                self.jac_parts.argtypes = (ctypes.c_double, vp, vp, vp, vp, vp)
                self.jac_parts.restype = ctypes.c_int


def compiled_callbacks(mode) -> CompiledCallbacks:
    """The mode's compiled callbacks, generated and compiled on first use (the time
    spent joins ``mode.compile_time``), cached on the mode; never raises."""
    cc = mode.__dict__.get("_ida_c")
    if cc is not None:
        return cc
    reason = cbuild.disabled_reason()
    if reason is None:
        t0 = _time.perf_counter()
        try:
            plan = getattr(_root_function(mode), "plan", None) if mode.guards else None
            src = ccode.mode_source(mode.refs, mode.residual_plan, plan, mode.directions,
                                    RELEASE_MARGIN)
        except ccode.UnprintableError as exc:
            cc = CompiledCallbacks(None, str(exc))
        except Exception as exc:  # noqa: BLE001 - the Python callbacks still work
            cc = CompiledCallbacks(None, f"the C source could not be generated ({exc})")
        else:
            lib, reason = cbuild.build(src, "vibrolib_mode")
            cc = CompiledCallbacks(lib, reason)
            cc.source = src
        mode.compile_time += _time.perf_counter() - t0
    else:
        cc = CompiledCallbacks(None, reason)
    mode._ida_c = cc
    return cc


def choose_linear_solver(mode, requested: str = "auto") -> str:
    """``dense`` for small systems, ``band`` for narrow bands, ``sparse`` otherwise."""
    if requested != "auto":
        if requested not in ("dense", "band", "sparse"):
            raise ValueError(f"linear solver must be auto, dense, band or sparse, "
                             f"not {requested!r}")
        return requested
    n = mode.n
    if n <= 40:
        return "dense"
    width = mode.lband + mode.uband + 1
    if width <= max(10, n // 20):
        return "band"
    return "sparse"


class _Evaluations:
    """A solver's count of evaluations (``nres``, ``njac``): what its Python callbacks
    counted (kept in ``_nres``, ``_njac``; assigning sets it) plus what the compiled
    ones counted (the field of the same name in IDA's user data)."""

    def __set_name__(self, owner, name):
        self.name, self.slot = name, "_" + name

    def __get__(self, solver, owner=None):
        if solver is None:
            return self
        nat = solver.__dict__.get("native")
        own = getattr(solver, self.slot)
        return own + (int(getattr(nat.data, self.name)) if nat is not None else 0)

    def __set__(self, solver, value):
        setattr(solver, self.slot, value)


class IDASolver(Integrator):
    """One IDA instance for one compiled mode; reinitialised at every restart.

    ``callbacks`` says which callbacks IDA calls: ``"C"`` (compiled, see
    :func:`compiled_callbacks`) or ``"Python (<reason>)"``.
    """

    name = "ida"
    label = "IDA"
    needs_extremum_check = True

    def __init__(self, mode, p, rtol, atol, linear_solver="auto", max_step=0.0,
                 first_step=0.0):
        super().__init__(mode, p, rtol, atol, linear_solver, max_step, first_step)
        self.n = mode.n
        self.rtol = float(rtol)
        self.atol = np.array(atol, dtype=float)
        self.atol_now = self.atol.copy()
        self.raised: dict = {}        # index -> (user atol, floor) where the floor won
        self.linsolver = choose_linear_solver(mode, linear_solver)
        # IDA's error norm is the root mean square over all unknowns; a state held by
        # der(x) = 0 in this mode (a stuck plug's position) has no local error, and
        # counted in the mean it would loosen the test on the others by
        # sqrt(n / n_moving) (scene A at rtol 1e-8: 5.5 times the error of the same
        # model without the held state).  The tolerances given to IDA are scaled
        # so that the norm is the one over the moving unknowns.
        moving = int(np.count_nonzero(~mode.pinned))
        self.wscale = math.sqrt(moving / mode.n) if moving else 1.0
        residual, jacobian = mode.residual, mode.jacobian
        rows, cols = mode.jac_rows, mode.jac_cols
        # large linear modes: residual A y + B y' + c(t) by sparse products, with A
        # and B evaluated at every (re)start (parameters and inputs are fixed between)
        self.linear = bool(mode.linear) and mode.n >= LINEAR_FAST_PATH_MIN_SIZE
        if self.linear:
            self._jy = np.zeros(mode.nnz)
            self._jyp = np.zeros(mode.nnz)
            self._A = self._B = None
            cvals = np.zeros(mode.offset_index.size)
            cidx = mode.offset_index
            offset_fn = mode.offset_fn

            self._c = cvals
            varies = mode.offset_varies

            def resfn(t, y, yp, res):
                self._nres += 1
                res[:] = self._A @ y + self._B @ yp
                if cidx.size:
                    if varies:
                        offset_fn(t, y, yp, p, cvals)
                    res[cidx] += cvals
        else:
            def resfn(t, y, yp, res):
                self._nres += 1
                residual(t, y, yp, p, res)

        # the Jacobian's values on the pattern (rows, cols), in CSC order
        if self.linear:
            def jacvals(t, y, yp, cj, vals):
                self._njac += 1
                np.multiply(self._jyp, cj, out=vals)
                vals += self._jy
        else:
            def jacvals(t, y, yp, cj, vals):
                self._njac += 1
                jacobian(t, y, yp, p, cj, vals)
        # scikit-sundae's form (the fallback): a dense matrix, or the values
        buf = np.zeros(mode.nnz)
        if self.linsolver == "sparse":
            def jacfn(t, y, yp, res, cj, JJ):
                jacvals(t, y, yp, cj, buf)
                JJ[:] = buf
        else:
            def jacfn(t, y, yp, res, cj, JJ):
                jacvals(t, y, yp, cj, buf)
                JJ[rows, cols] = buf

        options = dict(rtol=rtol * self.wscale, atol=self.atol * self.wscale,
                       linsolver=self.linsolver, jacfn=jacfn,
                       max_step=max_step, max_num_steps=100000, first_step=first_step)
        alg = np.flatnonzero(~mode.differential)
        if alg.size:
            options["algebraic_idx"] = alg
        if self.linsolver == "band":
            options["lband"], options["uband"] = mode.lband, mode.uband
        elif self.linsolver == "sparse":
            options["sparsity"] = csc_matrix((np.ones(mode.nnz), (rows, cols)),
                                             shape=(self.n, self.n))
        if mode.guards:
            m = len(mode.guards)
            dirs = list(mode.directions)
            # subtracted from the root functions: the guards' restart offsets (a view:
            # the loop writes ``self.offsets`` in place), then a shift of each rate off
            # zero to the side it fires to (a rate at rest is exactly zero; IDA masks
            # and warns about zero roots, and an extremum at the restart instant
            # itself needs no report)
            shift = np.concatenate([self.offsets, [dirs[k] * 1e-300 for k in mode.rate_index]])
            self.offsets = shift[:m]
            nr = len(shift)
            roots = _root_function(mode)

            def eventsfn(t, y, yp, events):
                # guards (shifted by their restart offsets), the guards' rates, then
                # per guard the exit from its restart band while it is shifted
                if not math.isfinite(roots(t, y, yp, p, shift, events)):
                    # a NaN guard never changes sign: the loop must stop the run
                    self.nonfinite_guard_t = t
                    if self.native is not None:
                        self.native.halt = True     # (ends a batch of record())

            eventsfn.direction = dirs + [-dirs[k] for k in mode.rate_index] + [-1] * m
            eventsfn.terminal = [True] * len(eventsfn.direction)
            self._reported = nr
            options["eventsfn"] = eventsfn
            options["num_events"] = len(eventsfn.direction)
            self.eventsfn = eventsfn
        else:
            self.eventsfn = None
            self._reported = 0
        self._nroots = len(self.eventsfn.direction) if self.eventsfn is not None else 0
        self.t = None
        self._start = None            # (t, y, y') of the last restart
        self._steps_before = 0        # steps of earlier segments (IDAReInit resets nst)
        self._steps_fallback = 0
        self._record_buf = None       # rows of record(): times, y, y' by step
        self.native = None            # sundials.NativeIDA: our own IDA memory
        self.ida = None               # sksundae.ida.IDA where the native calls fail
        compiled, self.callbacks = None, None
        if sundials.available():
            compiled, self.callbacks = self._compiled(mode)
            try:
                self.native = sundials.NativeIDA(
                    self.n, resfn, jacvals, rows, cols, self.linsolver, mode.lband,
                    mode.uband, rtol * self.wscale, self.atol * self.wscale * np.ones(self.n),
                    ~mode.differential,
                    max_step=max_step, first_step=first_step, events=self.eventsfn,
                    directions=self.eventsfn.direction if self.eventsfn is not None else (),
                    compiled=compiled, params=p,
                    shifts=shift if mode.guards else None)
            except OSError:
                self.native = None
        self._skip = None             # sundials.SkipData: extremum roots record() passes
        if self.native is not None and mode.rate_index:
            self._skip = self.native.extremum_skip(len(mode.guards), mode.rate_index,
                                                   mode.directions)
        if self.native is None or not self.native.compiled["res"]:
            if self.callbacks is None or self.callbacks == "C":
                self.callbacks = "Python (scikit-sundae's IDA)" if self.native is None \
                    else "Python"
        if self.native is None:
            with warnings.catch_warnings():
                # scikit-sundae notes that our analytic Jacobian replaces its sparse
                # finite differences: that is the intent
                warnings.filterwarnings("ignore", message="Custom sparse Jacobian")
                self.ida = IDA(resfn, **options)

    def _compiled(self, mode):
        """``(callbacks for NativeIDA or None, description)``: the residual and the
        Jacobian in C except where they stay Python (the sparse products of a large
        linear mode, the sparse linear solver's matrix), the roots in C wherever the
        mode compiled."""
        cc = compiled_callbacks(mode)
        if cc.lib is None:
            return None, f"Python ({cc.reason})"
        if self.linear or self.linsolver == "sparse":
            why = "sparse products of a linear mode" if self.linear else "sparse linear solver"
            return SimpleNamespace(res=None, jac=None, roots=cc.roots), f"Python ({why})"
        return SimpleNamespace(res=cc.res, jac=cc.jac, roots=cc.roots), "C"

    # evaluations: the Python callbacks' counts plus the compiled ones' (IDA's user data)
    nres = _Evaluations()
    njac = _Evaluations()

    @property
    def nonfinite_guard_t(self):
        """The time a guard was not finite (the compiled roots' report, else the
        Python one's), or None."""
        nat = self.__dict__.get("native")
        if nat is not None and nat.data.nonfinite:
            return float(nat.data.nonfinite_t)
        return self._nonfinite_guard_t

    @nonfinite_guard_t.setter
    def nonfinite_guard_t(self, value):
        self._nonfinite_guard_t = value

    @staticmethod
    def reinitialize(mode, t, y, yp, p, rtol, atol):
        """Consistent ``(y, y')`` after an event, the differential variables held.

        A linear mode with constant coefficients is solved in closed form with its
        cached ``M^-1`` (:meth:`ExactSolver.reinitialize`: one product instead of
        Newton's method, two LU factorisations and their condition estimates, about
        1 ms per event); a mode that this form does not cover (derivatives of
        algebraic unknowns, a singular ``M``) goes to Newton's method, which reports
        what is wrong.  Newton's method evaluates the mode's compiled functions
        (:func:`compiled_callbacks`, compiled here on the first event in the mode
        rather than when IDA first starts in it: the same compilation)."""
        if mode.linear and mode.n:
            try:
                y1, yp1 = _exact().reinitialize(mode, t, y, yp, p, rtol, atol)
            except Exception:   # noqa: BLE001 - Newton's method below names the cause
                pass
            else:
                if np.isfinite(y1).all() and np.isfinite(yp1).all():
                    return y1, yp1
        if mode.n and "_ida_c" not in mode.__dict__ and sundials.available():
            compiled_callbacks(mode)
        return Integrator.reinitialize(mode, t, y, yp, p, rtol, atol)

    @staticmethod
    def impulse_jump(mode, t, y, yp, p, impulses):
        """Jump of the differential variables under impulses (as :meth:`reinitialize`:
        the cached ``M^-1`` of a linear mode, else a linear solve)."""
        if mode.linear and mode.n:
            try:
                dy = _exact().impulse_jump(mode, t, y, yp, p, impulses)
            except Exception:   # noqa: BLE001 - the linear solve below names the cause
                pass
            else:
                if np.all(np.isfinite(dy)):
                    return dy
        return Integrator.impulse_jump(mode, t, y, yp, p, impulses)

    @property
    def dense_output(self) -> bool:
        """Whether :meth:`interpolate` works anywhere inside the last step, even behind
        a root just returned (IDAGetDky); otherwise the loop re-integrates."""
        return self.native is not None

    @property
    def steps(self) -> int:
        """IDA's internal steps so far (all segments of this instance)."""
        if self.native is not None:
            return self._steps_before + self.native.num_steps()
        return self._steps_fallback

    def start(self, t0, y0, yp0, scale=None):
        """Restart at a consistent state; ``scale`` (largest |y| seen) sets the
        rounding floor of the absolute tolerances (:data:`ROUNDING_FLOOR`)."""
        if self.linear:
            m = self.mode
            m.jacobian_parts(t0, np.asarray(y0, float), np.asarray(yp0, float), self.p,
                             self._jy, self._jyp)
            shape = (m.n, m.n)
            self._A = csr_matrix((self._jy, (m.jac_rows, m.jac_cols)), shape=shape)
            self._B = csr_matrix((self._jyp, (m.jac_rows, m.jac_cols)), shape=shape)
            if m.offset_index.size:
                m.offset_fn(t0, np.asarray(y0, float), np.asarray(yp0, float), self.p, self._c)
        if self.native is not None:
            self._steps_before += self.native.num_steps()
            self.native.reinit(float(t0), np.asarray(y0, dtype=float),
                               np.asarray(yp0, dtype=float))
        else:
            self.ida.init_step(float(t0), np.asarray(y0, dtype=float),
                               np.asarray(yp0, dtype=float))
        if self.native is not None and self.n:
            size = np.abs(np.asarray(y0, float))
            if scale is not None:
                size = np.maximum(size, scale)
            floor = _FLOOR_ULPS * size
            atol = np.maximum(self.atol, floor)
            # (positive numbers: equal bytes are equal values; np.any costs 10x more)
            if atol.tobytes() != self.atol_now.tobytes():
                self.native.set_tolerances(self.rtol * self.wscale, atol * self.wscale)
                self.atol_now = atol
                for i in np.flatnonzero(floor > self.atol):
                    self.raised[int(i)] = (float(self.atol[i]), float(floor[i]))
        self.t = float(t0)
        self._start = (self.t, np.array(y0, dtype=float), np.array(yp0, dtype=float))

    @property
    def advances(self) -> bool:
        """Whether :meth:`advance` can integrate several steps per call (IDA_NORMAL,
        through the native calls)."""
        return self.native is not None

    def _at_stop(self, tstop):
        """Right after a restart at ``tstop`` itself (a guard re-armed at the instant
        of a time event), IDA refuses to start ("tout too close to t0"): the stop is
        reached already, a TSTOP return at the start state."""
        nat = self.native
        if nat is None or self._start is None:
            return None
        t0, y0, yp0 = self._start
        # (the time test first: it is Python, the step count a C call)
        if tstop - t0 > 4 * _EPS * max(abs(t0), abs(tstop)) or nat.num_steps() != 0:
            return None
        # stamped tstop (at most 4 rounding units of t later: the state's change over
        # them is below its own rounding), so that the loop sees the stop reached and
        # handles what is due there; stamped t0 it asked again, forever
        return StepResult(max(float(tstop), t0), y0.copy(), yp0.copy(), TSTOP_RETURN)

    def step(self, tstop):
        """One internal step towards ``tstop`` (never past it)."""
        if self.native is not None:
            at = self._at_stop(float(tstop))
            if at is not None:
                return at
            self.native.set_max_steps(100000)
            return self._result(*self.native.solve(float(tstop), False, float(tstop)))
        r = self.ida.step(float(tstop), method="onestep", tstop=float(tstop))
        if r.status != IDA_ROOT_RETURN:
            self._steps_fallback += 1
        return r

    def advance(self, tout, tstop, max_steps=500):
        """Integrate up to ``tout`` (never past ``tstop``) in IDA's normal mode: the
        solution at ``tout`` from IDA's interpolant, or at an earlier root or stop.
        After ``max_steps`` internal steps it returns early, at the end of the last
        step, with status :data:`ADVANCE_LIMIT` (not a failure: call again)."""
        at = self._at_stop(float(tstop))
        if at is not None:
            return at
        self.native.set_max_steps(max_steps)
        return self._result(*self.native.solve(float(tout), True, float(tstop)))

    @property
    def records_steps(self) -> bool:
        """Whether :meth:`record` can take several steps per call (native calls)."""
        return self.native is not None

    def record(self, tstop, max_steps=500, t_end=None):
        """Up to ``max_steps`` internal steps towards ``tstop``, each step's end kept:
        the output of a run that stores every step, without a return to the loop
        per step (the same IDA calls as :meth:`step` repeated, so the same steps).

        Returns ``(T, Y, YP, r, exc)``: the steps completed before the last one
        (rows by step, fresh arrays), the last call's result ``r`` as :meth:`step`
        returns it (a root, the stop, a failure, or the last step allowed), and
        an exception a callback raised (then ``r`` is ``None``; the rows are the
        steps before it).

        With ``t_end`` (the run's end) and compiled roots, a root return of
        extremum roots only, each of a guard on its non-firing side there (no guard
        shifted, ``t_end`` not reached), does not end the batch: the loop would
        dismiss it (``guards.missed_crossing`` needs the guard past zero at its
        extremum) and ask for the same steps again; its state is a row like any
        step's.  Same IDA calls, same steps, fewer returns (scene B: about 1500 of
        1700 per Fig. 13 run)."""
        n = self.n
        at = self._at_stop(float(tstop))
        if at is not None:
            return np.empty(0), np.empty((0, n)), np.empty((0, n)), at, None
        buf = self._record_buf
        if buf is None or buf[0].size < max_steps:
            buf = self._record_buf = (np.empty(max_steps), np.empty((max_steps, n)),
                                      np.empty((max_steps, n)))
        # (the buffers themselves where they have the size: the same arrays at every
        # call, whose addresses NativeIDA.record keeps)
        T, Y, YP = buf if buf[0].size == max_steps else (b[:max_steps] for b in buf)
        nat = self.native
        nat.set_max_steps(100000)
        try:
            skip = self._skip if t_end is not None else None
            if skip is not None:
                skip.t_end, skip.t_end_rounding = float(t_end), rounding(float(t_end))
            k, flag, t = nat.record(float(tstop), T, Y, YP, skip)
        except BaseException as exc:   # noqa: BLE001 - the caller raises it
            k = nat.recorded
            return T[:k].copy(), Y[:k].copy(), YP[:k].copy(), None, exc
        if flag < 0:
            return T[:k].copy(), Y[:k].copy(), YP[:k].copy(), self._result(flag, t), None
        j = k - 1
        roots = nat.root_info(self._nroots) if flag == IDA_ROOT_RETURN else None
        last = StepResult(t, Y[j].copy(), YP[j].copy(), flag, "", roots)
        return T[:j].copy(), Y[:j].copy(), YP[:j].copy(), last, None

    def last_step_start(self, t_before, y_before, yp_before):
        """The state at the start of IDA's last internal step (from its interpolant),
        or the given one if that is later: where a crossing missed inside the last
        step of an advance must be looked for."""
        nat = self.native
        t0 = nat.current_time() - nat.last_step()
        if not t0 > t_before:
            return t_before, y_before, yp_before
        y0, yp0 = nat.dky(t0, 0), nat.dky(t0, 1)
        if y0 is None or yp0 is None:
            return t_before, y_before, yp_before
        return t0, y0, yp0

    def _result(self, flag, t):
        nat = self.native
        if flag == -1 and nat.max_steps < 100000:
            flag = ADVANCE_LIMIT
        roots = nat.root_info(self._nroots) if flag == IDA_ROOT_RETURN else None
        return StepResult(t, nat.y.copy(), nat.yp.copy(), flag,
                          "" if flag >= 0 else IDA_FLAGS.get(flag, "IDA failed"), roots)

    def interpolate(self, t):
        """Solution at ``t`` inside the last internal step, from IDA's interpolating
        polynomial (IDAGetDky): no stepping, no root reports, IDA's state untouched.
        ``None`` where that is not available (the loop then re-integrates)."""
        if self.native is None:
            return None
        y = self.native.dky(t, 0)
        if y is None:
            return None
        return StepResult(float(t), y, self.native.dky(t, 1), SUCCESS)

    #: a root return where a shifted guard leaves its restart band (all flags zero in
    #: :meth:`root_flags`): the loop may advance while shifts are live, releasing
    #: them at these returns instead of after every step
    reports_release = True

    def root_flags(self, r):
        """Root flags of the last root return: the guards', then the extremum roots
        (the band-exit roots are not reported: they only return to the loop).  The
        event lists of scikit-sundae's path are emptied (they would otherwise grow
        with every root of a long run)."""
        roots = getattr(r, "roots", None)     # scikit-sundae's result has none
        if roots is not None:
            return np.asarray(roots)[:self._reported]
        fn = self.eventsfn
        info = r.i_events[-1] if r.i_events is not None and len(r.i_events) else None
        if fn is not None:
            for lst in (fn._i, fn._t, fn._y, fn._yp):
                lst.clear()
        if info is None:
            return np.zeros(len(self.mode.guards))
        return np.asarray(info)[:self._reported]

    @staticmethod
    def describe_status(status, message=""):
        return IDA_FLAGS.get(status, message)


register("ida", IDASolver)

