"""SUNDIALS IDA driven directly, through :mod:`ctypes`, from the libraries that
scikit-sundae ships.

scikit-sundae 1.2 wraps each callback so that it converts the three
``N_Vector`` arguments into new numpy arrays at every call (about 12 us of a
callback's 15 us on a two-unknown mode: more than the residual itself), and it
exposes neither ``IDAGetDky`` (the solution anywhere inside the last step) nor
the step counters.  Both are needed to be exact: an output instant behind a root
that IDA has just returned can only be interpolated with ``IDAGetDky``, and the
statistics must count real steps.

:class:`NativeIDA` therefore owns its IDA memory: it creates the context, the
vectors, the matrix and linear solver (dense, band or SuperLU_MT sparse, as
scikit-sundae would) and registers :mod:`ctypes` callbacks that hand the model's
functions numpy *views* of IDA's vectors, made once per vector and cached by
its address (IDA passes the same few work vectors every time).  A Python
exception inside a callback is kept, the callback returns a failure flag, and
the exception is raised again when ``IDASolve`` returns.  Where the mode's
callbacks are compiled (:mod:`vibrolib.assembly.ccode`), their addresses are
registered instead, with :class:`CallbackData` as IDA's user data; the batches
of :meth:`NativeIDA.record` run in C (``vl_record``) with either kind.  If the libraries or a
symbol cannot be found, :func:`available` is false and the integrator falls
back to ``sksundae.ida.IDA`` (see ``ida.py``).
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

import numpy as np

_LIB = None          # libsundials_ida
_NVEC = None         # libsundials_nvecserial
_LIBS: dict = {}     # the other libraries by short name
_FAILED = None

IDA_NORMAL, IDA_ONE_STEP = 1, 2               # SUNDIALS ida.h
CSC_MAT = 0                                   # sunmatrix_sparse.h
MAX_NUM_STEPS = 100000
"""IDA's step limit per call of IDASolve outside an advance."""

_vp, _d, _int = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
_dp, _lp = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long)
# sunindextype: scikit-sundae's SUNDIALS is built with 32-bit indices
_idx = ctypes.c_int
RES_FN = ctypes.CFUNCTYPE(_int, _d, _vp, _vp, _vp, _vp)
ROOT_FN = ctypes.CFUNCTYPE(_int, _d, _vp, _vp, _vp, _vp)
JAC_FN = ctypes.CFUNCTYPE(_int, _d, _d, _vp, _vp, _vp, _vp, _vp, _vp, _vp, _vp)
ERR_FN = ctypes.CFUNCTYPE(None, _int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p,
                          _int, _vp, _vp)


class CallbackData(ctypes.Structure):
    """IDA's user data for the compiled callbacks and the C record loop: the
    ``vl_data`` struct of :data:`vibrolib.assembly.ccode.HEADER`, field by field."""

    _fields_ = [("vdata", _vp), ("mdata", _vp), ("p", _vp), ("s", _vp), ("jflat", _vp),
                ("nres", ctypes.c_long), ("njac", ctypes.c_long), ("halt", _int),
                ("err", _int), ("err_t", _d), ("nonfinite", _int), ("nonfinite_t", _d)]


class SkipData(ctypes.Structure):
    """``vl_skip`` of :data:`vibrolib.assembly.ccode.RECORD_SOURCE`: what the C record
    loop needs to step through the extremum roots the hybrid loop would dismiss."""

    _fields_ = [("roots", _vp), ("rootinfo", _vp), ("m", _int), ("nrates", _int),
                ("nroots", _int), ("rate_index", _vp), ("dirs", _vp), ("g", _vp),
                ("info", _vp), ("t_end", _d), ("t_end_rounding", _d),
                ("passed", ctypes.c_long)]


_RECORD = None       # the C record loop (ctypes function), or False if unavailable
_RECORD_LIB = None   # its library (also holds ``vl_identity``, for the tests)
RECORD_REASON = None
"""Why the C record loop is not used (``None`` while it is, or not tried yet)."""


def _record_fn():
    """The C record loop ``vl_record`` (compiled once, cached on disk), or None."""
    global _RECORD, _RECORD_LIB, RECORD_REASON
    if _RECORD is None:
        from ..assembly import cbuild, ccode
        lib, RECORD_REASON = cbuild.build(ccode.RECORD_SOURCE, "vibrolib_record")
        _RECORD_LIB = lib
        if lib is None:
            _RECORD = False
        else:
            fn = lib.vl_record
            fn.argtypes = [ctypes.POINTER(CallbackData), _vp, _vp, _d, _int, _int,
                           _vp, _vp, _vp, _vp, _vp, _vp, _vp,
                           ctypes.POINTER(_int), ctypes.POINTER(_d), _vp]
            fn.restype = _int
            _RECORD = fn
    return _RECORD or None


def _libdirs():
    import sksundae
    root = os.path.dirname(os.path.dirname(sksundae.__file__))
    pkg = os.path.dirname(sksundae.__file__)
    return (os.path.join(root, "scikit_sundae.libs"), os.path.join(pkg, ".dylibs"),
            os.path.join(root, "sksundae.libs"), pkg)


def _find(name):
    for folder in _libdirs():
        hits = sorted(glob.glob(os.path.join(folder, f"*sundials_{name}[.-]*")))
        if hits:
            # PyDLL: the GIL is kept during the call (IDASolve calls back into Python)
            return ctypes.PyDLL(hits[0])
    raise OSError(f"the SUNDIALS library {name} of scikit-sundae was not found")


def _sig(lib, name, args, res=_int):
    fn = getattr(lib, name)
    fn.argtypes = args
    fn.restype = res


def _check_build():
    """The declarations below assume scikit-sundae's SUNDIALS build: double
    precision, 32-bit indices (``sunindextype`` = int), version 7.  Another build
    would be misread silently (sizes, sparse patterns), so it is refused here and
    scikit-sundae's own IDA is used instead."""
    from sksundae import _cy_common
    config = getattr(_cy_common, "config", {})
    want = {"SUNDIALS_FLOAT_TYPE": "double", "SUNDIALS_INT_TYPE": "int"}
    for key, value in want.items():
        if config.get(key) != value:
            raise OSError(f"scikit-sundae's SUNDIALS has {key} = {config.get(key)!r}; "
                          f"the native layer needs {value!r}")
    if not str(config.get("SUNDIALS_VERSION", "")).startswith("7."):
        raise OSError("scikit-sundae's SUNDIALS is version "
                      f"{config.get('SUNDIALS_VERSION')!r}; the native layer needs 7.x")


def _load():
    """Load the SUNDIALS libraries of scikit-sundae and declare the calls used."""
    global _LIB, _NVEC, _FAILED
    if _LIB is not None or _FAILED is not None:
        return _LIB is not None
    try:
        _check_build()
        core, lib, nv = _find("core"), _find("ida"), _find("nvecserial")
        dense_m, band_m, sparse_m = _find("sunmatrixdense"), _find("sunmatrixband"), \
            _find("sunmatrixsparse")
        dense_s, band_s = _find("sunlinsoldense"), _find("sunlinsolband")
        vp, d, i = _vp, _d, _int
        _sig(core, "SUNContext_Create", [i, ctypes.POINTER(vp)])
        _sig(core, "SUNContext_Free", [ctypes.POINTER(vp)])
        _sig(core, "SUNContext_ClearErrHandlers", [vp])
        _sig(core, "SUNContext_PushErrHandler", [vp, ERR_FN, vp])
        _sig(core, "SUNMatDestroy", [vp], None)
        _sig(core, "SUNLinSolFree", [vp])
        _sig(nv, "N_VNew_Serial", [_idx, vp], vp)
        _sig(nv, "N_VGetArrayPointer_Serial", [vp], _dp)
        _sig(nv, "N_VDestroy_Serial", [vp], None)
        _sig(dense_m, "SUNDenseMatrix", [_idx, _idx, vp], vp)
        _sig(dense_m, "SUNDenseMatrix_Data", [vp], vp)
        _sig(band_m, "SUNBandMatrix", [_idx, _idx, _idx, vp], vp)
        _sig(band_m, "SUNBandMatrix_Data", [vp], vp)
        _sig(band_m, "SUNBandMatrix_LDim", [vp], _idx)
        _sig(band_m, "SUNBandMatrix_StoredUpperBandwidth", [vp], _idx)
        _sig(sparse_m, "SUNSparseMatrix", [_idx, _idx, _idx, i, vp], vp)
        _sig(sparse_m, "SUNSparseMatrix_Data", [vp], vp)
        _sig(sparse_m, "SUNSparseMatrix_IndexValues", [vp], vp)
        _sig(sparse_m, "SUNSparseMatrix_IndexPointers", [vp], vp)
        _sig(dense_s, "SUNLinSol_Dense", [vp, vp, vp], vp)
        _sig(band_s, "SUNLinSol_Band", [vp, vp, vp], vp)
        _sig(lib, "IDACreate", [vp], vp)
        _sig(lib, "IDAFree", [ctypes.POINTER(vp)], None)
        _sig(lib, "IDAInit", [vp, RES_FN, d, vp, vp])
        _sig(lib, "IDAReInit", [vp, d, vp, vp])
        _sig(lib, "IDASetLinearSolver", [vp, vp, vp])
        _sig(lib, "IDASetJacFn", [vp, JAC_FN])
        _sig(lib, "IDARootInit", [vp, i, ROOT_FN])
        _sig(lib, "IDASetRootDirection", [vp, vp])
        _sig(lib, "IDASetId", [vp, vp])
        _sig(lib, "IDASetMaxStep", [vp, d])
        _sig(lib, "IDASetMaxOrd", [vp, i])
        _sig(lib, "IDASetMaxNonlinIters", [vp, i])
        _sig(lib, "IDASetMaxConvFails", [vp, i])
        _sig(lib, "IDAGetDky", [vp, d, i, vp])
        for name in ("IDAGetCurrentTime", "IDAGetLastStep", "IDAGetCurrentStep"):
            _sig(lib, name, [vp, _dp])
        for name in ("IDAGetNumSteps", "IDAGetNumErrTestFails", "IDAGetNumNonlinSolvIters",
                     "IDAGetNumNonlinSolvConvFails", "IDAGetNumResEvals"):
            _sig(lib, name, [vp, _lp])
        _sig(lib, "IDASVtolerances", [vp, d, vp])
        _sig(lib, "IDAGetErrWeights", [vp, vp])
        _sig(lib, "IDAGetEstLocalErrors", [vp, vp])
        _sig(lib, "IDASetInitStep", [vp, d])
        _sig(lib, "IDASetNoInactiveRootWarn", [vp])
        _sig(lib, "IDASolve", [vp, d, _dp, vp, vp, i])
        _sig(lib, "IDAGetRootInfo", [vp, ctypes.POINTER(ctypes.c_int)])
        _sig(lib, "IDASetStopTime", [vp, d])
        _sig(lib, "IDAClearStopTime", [vp])
        _sig(lib, "IDASetMaxNumSteps", [vp, ctypes.c_long])
        _sig(lib, "IDASetUserData", [vp, vp])
        _LIBS.update(core=core, dense_m=dense_m, band_m=band_m, sparse_m=sparse_m,
                     dense_s=dense_s, band_s=band_s)
        _LIB, _NVEC = lib, nv
        return True
    except (OSError, AttributeError, ImportError) as exc:
        _FAILED = str(exc)
        return False


def _superlumt():
    """SuperLU_MT's linear solver (loaded on first use: only sparse modes need it)."""
    if "superlumt" not in _LIBS:
        lib = _find("sunlinsolsuperlumt")
        _sig(lib, "SUNLinSol_SuperLUMT", [_vp, _vp, _int, _vp], _vp)
        _LIBS["superlumt"] = lib
    return _LIBS["superlumt"]


def available() -> bool:
    """Whether the native calls can be used (the libraries and their symbols found)."""
    return _load()


def _rows_ok(a, m, n):
    """Whether ``a`` holds ``m`` contiguous float rows of ``n`` (the C loop's layout)."""
    return (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.flags.c_contiguous
            and a.size == m * n and a.shape[0] == m)


def _array(ptr, n):
    return np.ctypeslib.as_array(ctypes.cast(ptr, _dp), shape=(n,))


class _Views(dict):
    """Numpy views of N_Vectors by address, made on first sight (IDA hands its
    callbacks the same few work vectors every time)."""

    def __init__(self, n):
        super().__init__()
        self.n = n

    def __missing__(self, ptr):
        a = self[ptr] = _array(_NVEC.N_VGetArrayPointer_Serial(ptr), self.n)
        return a


class NativeIDA:
    """An IDA memory of our own, for one compiled mode.

    Parameters
    ----------
    n : int
        Number of unknowns (at least 1).
    residual : callable ``residual(t, y, yp, r)``
        Fills ``r`` (views of IDA's vectors; do not keep them).
    jacobian : callable ``jacobian(t, y, yp, cj, values)``
        Fills ``values`` (a work array of ``len(rows)``) with ``dF/dy + cj dF/dy'``
        on the pattern ``(rows, cols)`` in column-major (CSC) order.
    rows, cols : int arrays
        The Jacobian's pattern.
    linsolver : {"dense", "band", "sparse"}
    lband, uband : int
        Bandwidths (``band``).
    rtol : float
    atol : array
        Absolute tolerances per unknown.
    algebraic : bool array
        Which unknowns are algebraic (``IDASetId``).
    max_step, first_step : float
        0: no cap, IDA's own estimate.
    events : callable ``events(t, y, yp, g)`` or None
        Root functions; ``directions`` their directions (+1, -1, 0).
    compiled : object or None
        Compiled callbacks (:mod:`vibrolib.assembly.ccode`): attributes ``res``,
        ``jac``, ``roots``, each the address of a C function with IDA's signature or
        None (then the Python function above is used).  They read ``params`` (the
        parameter vector) and ``shifts`` (the root functions' shifts, written in
        place by the caller) through :attr:`data`, IDA's user data.
    """

    def __init__(self, n, residual, jacobian, rows, cols, linsolver, lband, uband, rtol,
                 atol, algebraic, max_step=0.0, first_step=0.0, events=None,
                 directions=(), max_num_steps=None, compiled=None, params=None,
                 shifts=None):
        if not _load():
            raise OSError(_FAILED)
        if n < 1:
            raise OSError("IDA needs at least one unknown")
        self.n = n
        self.max_steps = MAX_NUM_STEPS   # IDASetMaxNumSteps as last set
        # IDA's user data: counters and flags of the compiled callbacks, the halt
        # flag of a batch of record() (Python callbacks set it too)
        self.data = CallbackData()
        self._data_ref = ctypes.byref(self.data)
        self.halt = False                # set by a callback: end a batch of record()
        self.recorded = 0                # rows filled by record() before an exception
        self._exc = None
        self._views = _Views(n)
        self.mem = None
        self._ctx = _vp()
        self._owned_vecs = []
        self._A = self._LS = None
        core = _LIBS["core"]
        if core.SUNContext_Create(0, ctypes.byref(self._ctx)) != 0 or not self._ctx:
            raise OSError("SUNContext_Create failed")
        core.SUNContext_ClearErrHandlers(self._ctx)
        self._cb_err = ERR_FN(self._error_cb)
        core.SUNContext_PushErrHandler(self._ctx, self._cb_err, None)
        self._yy, self._yy_data = self._new_vector()
        self._ypv, self._yp_data = self._new_vector()
        self._vec, self._data = self._new_vector()        # IDAGetDky, weights
        self._tol, self._tol_data = self._new_vector()
        self._idv, id_data = self._new_vector()
        # the returned solution of IDASolve
        self._yret, self.y = self._new_vector()
        self._ypret, self.yp = self._new_vector()
        self._make_matrix(linsolver, rows, cols, lband, uband)
        mem = _LIB.IDACreate(self._ctx)
        if not mem:
            raise OSError("IDACreate failed")
        self.mem = _vp(mem)
        c_res = c_jac = c_roots = None
        if compiled is not None:
            c_res, c_roots = compiled.res, compiled.roots
            c_jac = compiled.jac if self._kind != "sparse" else None
            self._set_data(params, shifts)
        self.compiled = {"res": bool(c_res), "jac": bool(c_jac), "roots": False}
        self._cb_res = RES_FN(c_res) if c_res else RES_FN(self._residual_cb(residual))
        self._cb_jac = JAC_FN(c_jac) if c_jac else JAC_FN(self._jacobian_cb(jacobian,
                                                                           len(rows)))
        check = self._check
        check(_LIB.IDASetUserData(self.mem, self._data_ref), "IDASetUserData")
        check(_LIB.IDAInit(self.mem, self._cb_res, 0.0, self._yy, self._ypv), "IDAInit")
        self._tol_data[:] = atol
        check(_LIB.IDASVtolerances(self.mem, float(rtol), self._tol), "IDASVtolerances")
        check(_LIB.IDASetLinearSolver(self.mem, self._LS, self._A), "IDASetLinearSolver")
        check(_LIB.IDASetJacFn(self.mem, self._cb_jac), "IDASetJacFn")
        # scikit-sundae's defaults (they are SUNDIALS' own)
        check(_LIB.IDASetMaxNonlinIters(self.mem, 4), "IDASetMaxNonlinIters")
        check(_LIB.IDASetMaxConvFails(self.mem, 10), "IDASetMaxConvFails")
        check(_LIB.IDASetMaxOrd(self.mem, 5), "IDASetMaxOrd")
        self.nroots = len(directions) if events is not None else 0
        if self.nroots:
            if c_roots and shifts is not None:
                self._cb_root = ROOT_FN(c_roots)
                self.compiled["roots"] = True
            else:
                self._cb_root = ROOT_FN(self._events_cb(events, self.nroots))
            check(_LIB.IDARootInit(self.mem, self.nroots, self._cb_root), "IDARootInit")
            self._dirs = (ctypes.c_int * self.nroots)(*[int(x) for x in directions])
            check(_LIB.IDASetRootDirection(self.mem, self._dirs), "IDASetRootDirection")
            self._roots = (ctypes.c_int * self.nroots)()
        id_data[:] = np.where(np.asarray(algebraic, bool), 0.0, 1.0)
        check(_LIB.IDASetId(self.mem, self._idv), "IDASetId")
        check(_LIB.IDASetInitStep(self.mem, float(first_step)), "IDASetInitStep")
        check(_LIB.IDASetMaxStep(self.mem, float(max_step)), "IDASetMaxStep")
        max_num_steps = MAX_NUM_STEPS if max_num_steps is None else int(max_num_steps)
        check(_LIB.IDASetMaxNumSteps(self.mem, max_num_steps), "IDASetMaxNumSteps")
        _LIB.IDASetNoInactiveRootWarn(self.mem)
        self.max_steps = max_num_steps
        self._d = ctypes.c_double()
        self._l = ctypes.c_long()
        self._d_ref, self._l_ref = ctypes.byref(self._d), ctypes.byref(self._l)
        # (numpy's .ctypes.data builds an object per call: the C record loop's
        # addresses are taken once, of IDA's vectors here and of the rows below)
        self._y_addr, self._yp_addr = self.y.ctypes.data, self.yp.ctypes.data
        self._rows = None             # (T, Y, YP, their addresses) of the last record()
        self._tret = ctypes.c_double()
        self._tret_ref = ctypes.byref(self._tret)
        self._flag = _int()
        self._flag_ref = ctypes.byref(self._flag)
        self._solve_addr = ctypes.cast(_LIB.IDASolve, _vp).value
        self.stop = None              # the stop time IDA holds (None: none)

    @property
    def halt(self) -> bool:
        """Set by a callback: :meth:`record` ends its batch after the current step."""
        return bool(self.data.halt)

    @halt.setter
    def halt(self, value) -> None:
        self.data.halt = 1 if value else 0

    def _set_data(self, params, shifts):
        """Fill :attr:`data` for the compiled callbacks (the arrays are kept alive
        here; ``shifts`` must be the caller's own array, written in place)."""
        d = self.data
        d.vdata = ctypes.cast(_NVEC.N_VGetArrayPointer_Serial, _vp).value
        if self._kind == "dense":
            d.mdata = ctypes.cast(_LIBS["dense_m"].SUNDenseMatrix_Data, _vp).value
        elif self._kind == "band":
            d.mdata = ctypes.cast(_LIBS["band_m"].SUNBandMatrix_Data, _vp).value
        # (the caller's own array: the loop writes a time event's inputs into it in
        # place, and a copy would leave the compiled functions with the old values)
        if not (isinstance(params, np.ndarray) and params.dtype == np.float64
                and params.flags.c_contiguous):
            raise OSError("the parameters must be a contiguous float array")
        self._p_c = params
        d.p = params.ctypes.data
        if shifts is not None:
            if not (isinstance(shifts, np.ndarray) and shifts.dtype == np.float64
                    and shifts.flags.c_contiguous):
                raise OSError("the shifts must be a contiguous float array")
            self._shifts_c = shifts
            d.s = shifts.ctypes.data
        if self._jflat is not None:
            self._jflat_c = np.ascontiguousarray(self._jflat, dtype=np.int32)
            d.jflat = self._jflat_c.ctypes.data

    # -- set-up ---------------------------------------------------------------------
    @staticmethod
    def _check(flag, what):
        if flag < 0:
            raise OSError(f"{what} failed (flag {flag})")

    def _new_vector(self):
        v = _NVEC.N_VNew_Serial(self.n, self._ctx)
        if not v:
            raise OSError("N_VNew_Serial failed")
        self._owned_vecs.append(v)
        return v, _array(_NVEC.N_VGetArrayPointer_Serial(v), self.n)

    def _make_matrix(self, linsolver, rows, cols, lband, uband):
        n = self.n
        rows = np.asarray(rows, dtype=np.int64)
        cols = np.asarray(cols, dtype=np.int64)
        self._sparse = None
        self._kind = linsolver
        self._band_ldim = None
        if linsolver == "dense":
            A = _LIBS["dense_m"].SUNDenseMatrix(n, n, self._ctx)
            if not A:
                raise OSError("SUNDenseMatrix failed")
            self._A = A
            self._LS = _LIBS["dense_s"].SUNLinSol_Dense(self._yy, A, self._ctx)
            self._jflat = rows + cols * n                   # column-major
        elif linsolver == "band":
            A = _LIBS["band_m"].SUNBandMatrix(n, int(uband), int(lband), self._ctx)
            if not A:
                raise OSError("SUNBandMatrix failed")
            self._A = A
            self._LS = _LIBS["band_s"].SUNLinSol_Band(self._yy, A, self._ctx)
            ldim = _LIBS["band_m"].SUNBandMatrix_LDim(A)
            smu = _LIBS["band_m"].SUNBandMatrix_StoredUpperBandwidth(A)
            self._band_ldim = ldim
            self._jflat = cols * ldim + smu + rows - cols   # sunmatrix_band.h
        elif linsolver == "sparse":
            nnz = len(rows)
            sm = _LIBS["sparse_m"]
            A = sm.SUNSparseMatrix(n, n, max(nnz, 1), CSC_MAT, self._ctx)
            if not A:
                raise OSError("SUNSparseMatrix failed")
            self._A = A
            self._LS = _superlumt().SUNLinSol_SuperLUMT(self._yy, A, 1, self._ctx)
            # IDA zeroes the matrix (values and indices) before every Jacobian call
            indptr = np.searchsorted(cols, np.arange(n + 1)).astype(np.int32)
            self._sparse = (rows.astype(np.int32), indptr,
                            sm.SUNSparseMatrix_IndexValues(A),
                            sm.SUNSparseMatrix_IndexPointers(A))
            self._jflat = None
        else:
            raise OSError(f"no native linear solver {linsolver!r}")
        if not self._LS:
            raise OSError("the linear solver could not be created")

    # -- callbacks --------------------------------------------------------------------
    def _residual_cb(self, residual):
        views = self._views

        def cb(t, y, yp, r, user_data):
            try:
                residual(t, views[y], views[yp], views[r])
                return 0
            except BaseException as exc:   # noqa: BLE001 - raised again after IDASolve
                self._exc = exc
                self.data.err = 1
                return -1
        return cb

    def _jacobian_cb(self, jacobian, nnz):
        views = self._views
        buf = np.zeros(nnz)
        flat = self._jflat
        sparse = self._sparse
        mats: dict = {}

        def cb(t, cj, y, yp, r, J, user_data, t1, t2, t3):
            try:
                jacobian(t, views[y], views[yp], cj, buf)
                a = mats.get(J)
                if a is None:
                    a = mats[J] = self._matrix_view(J)
                if sparse is None:
                    a[flat] = buf
                else:
                    a[:nnz] = buf
                    rows, indptr, iv, ip = sparse
                    ctypes.memmove(iv, rows.ctypes.data, rows.nbytes)
                    ctypes.memmove(ip, indptr.ctypes.data, indptr.nbytes)
                return 0
            except BaseException as exc:   # noqa: BLE001
                self._exc = exc
                self.data.err = 1
                return -1
        return cb

    def _matrix_view(self, J):
        """The numpy view of the values of the matrix ``J`` (IDA passes its own)."""
        if self._kind == "sparse":
            return _array(_LIBS["sparse_m"].SUNSparseMatrix_Data(J), max(len(self._sparse[0]), 1))
        if self._kind == "dense":
            return _array(_LIBS["dense_m"].SUNDenseMatrix_Data(J), self.n * self.n)
        return _array(_LIBS["band_m"].SUNBandMatrix_Data(J), self.n * self._band_ldim)

    def _events_cb(self, events, m):
        views = self._views
        gviews: dict = {}

        def cb(t, y, yp, g, user_data):
            try:
                out = gviews.get(g)
                if out is None:
                    out = gviews[g] = _array(g, m)
                events(t, views[y], views[yp], out)
                return 0
            except BaseException as exc:   # noqa: BLE001
                self._exc = exc
                self.data.err = 1
                return -1
        return cb

    def _error_cb(self, line, func, file, msg, code, user_data, ctx):
        """SUNDIALS' messages, printed as scikit-sundae prints them (one line on stdout,
        no file or line number), except the step limit of an advance that
        :meth:`set_max_steps` lowered on purpose (the caller continues)."""
        try:
            m = msg.decode("utf-8", "replace").replace(", ,", ",").strip() if msg else ""
            if self.max_steps < MAX_NUM_STEPS and "mxstep" in m:
                return
            f = func.decode("utf-8", "replace") if func else "SUNDIALS"
            print(f"\n[{f}, Error: {code}] {m}\n", file=sys.stdout)
        except Exception:  # noqa: BLE001 - an error handler must not raise into C
            pass

    def _raise_pending(self):
        exc, self._exc = self._exc, None
        err, self.data.err = self.data.err, 0
        if exc is not None:
            raise exc
        if err:
            what = "residual" if err == 2 else "Jacobian"
            # as a domain error of the Python functions (math.sqrt(-1) raises there)
            raise FloatingPointError(f"the {what} is not finite at t = {self.data.err_t!r} s")

    # -- life cycle -------------------------------------------------------------------
    def __del__(self):
        # also for an instance whose __init__ failed part of the way
        if _LIB is None:
            return
        mem = getattr(self, "mem", None)
        if mem:
            _LIB.IDAFree(ctypes.byref(mem))
            self.mem = None
        if getattr(self, "_LS", None):
            _LIBS["core"].SUNLinSolFree(self._LS)
            self._LS = None
        if getattr(self, "_A", None):
            _LIBS["core"].SUNMatDestroy(self._A)
            self._A = None
        for v in getattr(self, "_owned_vecs", ()):
            _NVEC.N_VDestroy_Serial(v)
        self._owned_vecs = []
        ctx = getattr(self, "_ctx", None)
        if ctx:
            _LIBS["core"].SUNContext_Free(ctypes.byref(ctx))
            self._ctx = _vp()

    def reinit(self, t0: float, y0, yp0) -> None:
        """Restart at a consistent state (IDAReInit); no stop time is held after it."""
        self._yy_data[:] = y0
        self._yp_data[:] = yp0
        self._check(_LIB.IDAReInit(self.mem, float(t0), self._yy, self._ypv), "IDAReInit")
        _LIB.IDAClearStopTime(self.mem)
        self.stop = None

    def verify(self, t0: float) -> None:
        """Check that the library reports ``t0`` as the current time (after reinit)."""
        if _LIB.IDAGetCurrentTime(self.mem, ctypes.byref(self._d)) != 0 or \
                self._d.value != float(t0):
            raise OSError("the native IDA memory does not answer as expected")

    # -- calls ------------------------------------------------------------------------
    def set_tolerances(self, rtol: float, atol) -> None:
        """Relative tolerance and the vector of absolute tolerances (IDASVtolerances)."""
        self._tol_data[:] = atol
        if _LIB.IDASVtolerances(self.mem, float(rtol), self._tol) != 0:
            raise ValueError("IDASVtolerances refused the tolerances")

    def weighted_local_errors(self) -> np.ndarray | None:
        """IDA's estimated local errors of the last step attempt times the error
        weights ``1 / (rtol |y| + atol)``: entries above 1 failed the error test."""
        if _LIB.IDAGetEstLocalErrors(self.mem, self._vec) != 0:
            return None
        err = self._data.copy()
        if _LIB.IDAGetErrWeights(self.mem, self._vec) != 0:
            return None
        return np.abs(err) * self._data

    def dky(self, t: float, k: int = 0) -> np.ndarray | None:
        """The k-th derivative of the interpolant at ``t`` (inside the last step), or
        ``None`` if ``t`` lies outside it."""
        if _LIB.IDAGetDky(self.mem, float(t), int(k), self._vec) != 0:
            return None
        return self._data.copy()

    def solve(self, tout: float, normal: bool, tstop: float) -> tuple[int, float]:
        """``IDASolve`` towards ``tout`` without passing ``tstop``: one internal step
        (``normal`` false) or up to ``tout`` (IDA_NORMAL: the solution there from
        its interpolant, or an earlier root).  The solution is left in :attr:`y`
        and :attr:`yp`; returns ``(flag, t)``.  IDA keeps a stop time until it is
        reached, so it is only set when it changes."""
        if tstop != self.stop:
            if _LIB.IDASetStopTime(self.mem, tstop) != 0:
                raise ValueError(f"IDASetStopTime refused {tstop!r}")
            self.stop = tstop
        flag = _LIB.IDASolve(self.mem, tout, self._tret_ref, self._yret, self._ypret,
                             IDA_NORMAL if normal else IDA_ONE_STEP)
        if self._exc is not None or self.data.err:
            self._raise_pending()
        t = self._tret.value
        if flag == 1 or t == tstop:
            self.stop = None          # IDA deactivates a stop time once reached
        return flag, t

    def extremum_skip(self, m, rate_index, directions):
        """A :class:`SkipData` for :meth:`record` (compiled roots only; else None):
        ``m`` guards, the guards ``rate_index`` whose rates are root functions
        ``m ..``, the guards' ``directions``."""
        if not self.compiled.get("roots") or self.data.s is None:
            return None
        sk = SkipData()
        keep = self._skip_arrays = (np.ascontiguousarray(rate_index, dtype=np.int32),
                                    np.ascontiguousarray(directions, dtype=float),
                                    np.zeros(self.nroots), np.zeros(self.nroots, np.int32))
        sk.roots = ctypes.cast(self._cb_root, _vp).value
        sk.rootinfo = ctypes.cast(_LIB.IDAGetRootInfo, _vp).value
        sk.m, sk.nrates, sk.nroots = int(m), len(rate_index), self.nroots
        sk.rate_index, sk.dirs, sk.g, sk.info = (a.ctypes.data for a in keep)
        return sk

    def record(self, tstop: float, T, Y, YP, skip=None) -> tuple[int, int, float]:
        """Internal steps one after another towards ``tstop`` (IDA_ONE_STEP), the end
        of each stored in the rows of ``T``, ``Y``, ``YP`` (preallocated), until a
        root return, the stop, a failure, or the rows run out.

        Returns ``(k, flag, t)``: ``k`` rows filled; ``flag`` and ``t`` of the last
        call (a failed call fills no row; its state stays in :attr:`y`).  An
        exception of a callback is raised after the ``k`` rows before it are
        filled (:attr:`recorded` holds ``k`` then).  A callback that sets :attr:`halt`
        ends the batch after the step it was called in.

        With ``skip`` (:meth:`extremum_skip`, its ``t_end`` and ``t_end_rounding``
        set), a root return of extremum roots only, each of a guard on its
        non-firing side there, with no guard shifted and the end of the run not
        reached, does not end the batch (its row is kept): the hybrid loop would
        dismiss it and make the same next IDA call (``guards.missed_crossing``).
        Only the C loop does this; the Python loop ignores ``skip``.

        The loop runs in C (``vl_record``, :mod:`vibrolib.assembly.ccode`) where it
        could be compiled, else here; the same IDA calls either way."""
        self.recorded = 0
        if tstop != self.stop:
            if _LIB.IDASetStopTime(self.mem, tstop) != 0:
                raise ValueError(f"IDASetStopTime refused {tstop!r}")
            self.stop = tstop
        fn = _record_fn()
        m = len(T)
        rows = self._rows
        if rows is None or rows[0] is not T or rows[1] is not Y or rows[2] is not YP:
            # the same arrays as last time (IDASolver's buffers) keep their check
            ok = _rows_ok(T, m, 1) and _rows_ok(Y, m, self.n) and _rows_ok(YP, m, self.n)
            rows = self._rows = (T, Y, YP, (T.ctypes.data, Y.ctypes.data, YP.ctypes.data)
                                 if ok else None)
        if fn is not None and rows[3] is not None:
            t_addr, y_addr, yp_addr = rows[3]
            k = fn(self._data_ref, self.mem, self._solve_addr, tstop, m, self.n,
                   t_addr, y_addr, yp_addr, self._yret, self._ypret,
                   self._y_addr, self._yp_addr, self._flag_ref, self._tret_ref,
                   ctypes.addressof(skip) if skip is not None else None)
            flag, t = self._flag.value, self._tret.value
            if self._exc is not None or self.data.err:
                self.recorded = k
                self._raise_pending()
            if flag >= 0 and (flag == 1 or t == tstop):
                self.stop = None          # IDA deactivates a stop time once reached
            return k, flag, t
        solve, mem, tref, tret = _LIB.IDASolve, self.mem, self._tret_ref, self._tret
        yret, ypret, y, yp = self._yret, self._ypret, self.y, self.yp
        flag, t = 0, float("nan")
        self.halt = False
        for k in range(len(T)):
            flag = solve(mem, tstop, tref, yret, ypret, IDA_ONE_STEP)
            if self._exc is not None or self.data.err:
                self.recorded = k
                self._raise_pending()
            t = tret.value
            if flag < 0:
                return k, flag, t
            T[k] = t
            Y[k] = y
            YP[k] = yp
            if flag != 0 or t == tstop or self.halt:
                if flag == 1 or t == tstop:
                    self.stop = None      # IDA deactivates a stop time once reached
                return k + 1, flag, t
        return len(T), flag, t

    def set_max_steps(self, n: int) -> None:
        """Internal steps allowed per call of :meth:`solve` (IDASetMaxNumSteps)."""
        if n != self.max_steps:
            _LIB.IDASetMaxNumSteps(self.mem, int(n))
            self.max_steps = n

    def root_info(self, m: int) -> np.ndarray:
        """IDAGetRootInfo after a root return: per root function, +1/-1 where it
        crossed (the direction of the crossing), 0 elsewhere."""
        _LIB.IDAGetRootInfo(self.mem, self._roots)
        view = self.__dict__.get("_roots_view")
        if view is None:
            view = self._roots_view = np.frombuffer(self._roots, dtype=np.intc)
        return view[:m].astype(int)

    def _get_double(self, fn) -> float:
        fn(self.mem, self._d_ref)
        return self._d.value

    def _get_long(self, fn) -> int:
        fn(self.mem, self._l_ref)
        return int(self._l.value)

    def current_time(self) -> float:
        """``tn``: the end of IDA's last internal step."""
        return self._get_double(_LIB.IDAGetCurrentTime)

    def last_step(self) -> float:
        """``hu``: the size of the last successful step."""
        return self._get_double(_LIB.IDAGetLastStep)

    def current_step(self) -> float:
        """The step size IDA will try next."""
        return self._get_double(_LIB.IDAGetCurrentStep)

    def num_steps(self) -> int:
        return self._get_long(_LIB.IDAGetNumSteps)

    def num_error_test_fails(self) -> int:
        return self._get_long(_LIB.IDAGetNumErrTestFails)

    def num_nonlinear_iterations(self) -> int:
        return self._get_long(_LIB.IDAGetNumNonlinSolvIters)

    def num_convergence_fails(self) -> int:
        return self._get_long(_LIB.IDAGetNumNonlinSolvConvFails)

    def set_init_step(self, h: float) -> None:
        """First step size of the next (re)start (0: IDA's own estimate)."""
        _LIB.IDASetInitStep(self.mem, float(h))
