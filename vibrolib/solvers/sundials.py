"""Direct calls into the SUNDIALS IDA library that scikit-sundae has loaded.

scikit-sundae 1.2 wraps ``IDASolve`` and the set-up calls, but exposes neither
``IDAGetDky`` (the solution anywhere inside the last step) nor the step
counters.  Both are needed to be exact: an output instant behind a root that
IDA has just returned can only be interpolated with ``IDAGetDky`` (asking
``IDASolve`` for it in normal mode returns the root again, and its state would
be stored under the wrong time), and the statistics must count real steps.

This module finds IDA's memory block through the solver object of
scikit-sundae (``sksundae._cy_ida.IDA``, whose first C fields are ``void* mem``
and ``SUNContext ctx``) and calls the C functions of the same shared library
with :mod:`ctypes`.  The layout is *verified* before any use: the first field of
IDA's memory record is its ``SUNContext``, which must equal the object's
``ctx`` field; and after :meth:`NativeIDA.verify` the current time reported by
the library must equal the time the solver was started at.  If anything does
not match (another build of scikit-sundae), :func:`available` is false and the
integrator falls back to scikit-sundae's own calls (see ``ida.py``).
"""

from __future__ import annotations

import ctypes
import glob
import os

import numpy as np

_LIB = None
_NVEC = None
_FAILED = None


def _load():
    """Load libsundials_ida and libsundials_nvecserial from scikit-sundae's copy."""
    global _LIB, _NVEC, _FAILED
    if _LIB is not None or _FAILED is not None:
        return _LIB is not None
    try:
        import sksundae
        root = os.path.dirname(os.path.dirname(sksundae.__file__))
        pkg = os.path.dirname(sksundae.__file__)
        candidates = []
        for folder in (os.path.join(root, "scikit_sundae.libs"), os.path.join(pkg, ".dylibs"),
                       os.path.join(root, "sksundae.libs"), pkg):
            candidates += glob.glob(os.path.join(folder, "*sundials_ida*"))
        nvec = []
        for folder in (os.path.join(root, "scikit_sundae.libs"), os.path.join(pkg, ".dylibs"),
                       os.path.join(root, "sksundae.libs"), pkg):
            nvec += glob.glob(os.path.join(folder, "*sundials_nvecserial*"))
        if not candidates or not nvec:
            raise OSError("the SUNDIALS libraries of scikit-sundae were not found")
        # PyDLL: the GIL is kept during the call (IDASolve calls back into Python)
        lib = ctypes.PyDLL(candidates[0])
        nv = ctypes.PyDLL(nvec[0])
        vp, dp, lp = ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long)
        lib.IDAGetDky.argtypes = [vp, ctypes.c_double, ctypes.c_int, vp]
        lib.IDAGetDky.restype = ctypes.c_int
        for name in ("IDAGetCurrentTime", "IDAGetLastStep", "IDAGetCurrentStep"):
            getattr(lib, name).argtypes = [vp, dp]
            getattr(lib, name).restype = ctypes.c_int
        for name in ("IDAGetNumSteps", "IDAGetNumErrTestFails", "IDAGetNumNonlinSolvIters",
                     "IDAGetNumNonlinSolvConvFails", "IDAGetNumResEvals"):
            getattr(lib, name).argtypes = [vp, lp]
            getattr(lib, name).restype = ctypes.c_int
        lib.IDASVtolerances.argtypes = [vp, ctypes.c_double, vp]
        lib.IDASVtolerances.restype = ctypes.c_int
        lib.IDAGetErrWeights.argtypes = [vp, vp]
        lib.IDAGetErrWeights.restype = ctypes.c_int
        lib.IDAGetEstLocalErrors.argtypes = [vp, vp]
        lib.IDAGetEstLocalErrors.restype = ctypes.c_int
        lib.IDASetInitStep.argtypes = [vp, ctypes.c_double]
        lib.IDASetInitStep.restype = ctypes.c_int
        lib.IDASetNoInactiveRootWarn.argtypes = [vp]
        lib.IDASetNoInactiveRootWarn.restype = ctypes.c_int
        lib.IDASolve.argtypes = [vp, ctypes.c_double, dp, vp, vp, ctypes.c_int]
        lib.IDASolve.restype = ctypes.c_int
        lib.IDAGetRootInfo.argtypes = [vp, ctypes.POINTER(ctypes.c_int)]
        lib.IDAGetRootInfo.restype = ctypes.c_int
        lib.IDASetStopTime.argtypes = [vp, ctypes.c_double]
        lib.IDASetStopTime.restype = ctypes.c_int
        lib.IDAClearStopTime.argtypes = [vp]
        lib.IDAClearStopTime.restype = ctypes.c_int
        lib.IDASetMaxNumSteps.argtypes = [vp, ctypes.c_long]
        lib.IDASetMaxNumSteps.restype = ctypes.c_int
        nv.N_VNew_Serial.argtypes = [ctypes.c_long, vp]
        nv.N_VNew_Serial.restype = vp
        nv.N_VGetArrayPointer_Serial.argtypes = [vp]
        nv.N_VGetArrayPointer_Serial.restype = dp
        nv.N_VDestroy_Serial.argtypes = [vp]
        nv.N_VDestroy_Serial.restype = None
        _LIB, _NVEC = lib, nv
        return True
    except (OSError, AttributeError, ImportError) as exc:
        _FAILED = str(exc)
        return False


def available() -> bool:
    """Whether the native calls can be used (library found; layout checked per solver)."""
    return _load()


class NativeIDA:
    """Native access to one ``sksundae.ida.IDA`` solver (after its ``init_step``)."""

    def __init__(self, solver, n: int):
        if not _load():
            raise OSError(_FAILED)
        inner = getattr(solver, "_IDA__IDA", None)
        if inner is None:
            raise OSError("unexpected scikit-sundae solver object")
        size = type(inner).__basicsize__
        if size < 5 * ctypes.sizeof(ctypes.c_void_p):
            raise OSError("unexpected scikit-sundae object layout")
        words = (ctypes.c_void_p * (size // ctypes.sizeof(ctypes.c_void_p))).from_address(
            id(inner))
        mem, ctx = words[3], words[4]
        if not mem or not ctx or mem % 8 or ctx % 8:
            raise OSError("scikit-sundae solver memory not found")
        if ctypes.c_void_p.from_address(mem).value != ctx:
            raise OSError("scikit-sundae solver layout differs from the one expected")
        self._owner = solver          # keeps the memory alive
        self.mem = ctypes.c_void_p(mem)
        self.n = n
        self._vec = _NVEC.N_VNew_Serial(max(n, 1), ctypes.c_void_p(ctx))
        if not self._vec:
            raise OSError("N_VNew_Serial failed")
        self._data = np.ctypeslib.as_array(_NVEC.N_VGetArrayPointer_Serial(self._vec),
                                           shape=(max(n, 1),))
        self._tol = _NVEC.N_VNew_Serial(max(n, 1), ctypes.c_void_p(ctx))
        if not self._tol:
            raise OSError("N_VNew_Serial failed")
        self._tol_data = np.ctypeslib.as_array(_NVEC.N_VGetArrayPointer_Serial(self._tol),
                                               shape=(max(n, 1),))
        self._d = ctypes.c_double()
        self._l = ctypes.c_long()
        # the returned solution of IDASolve (our own vectors: scikit-sundae's are
        # copied into new arrays and wrapped in a result object at every call)
        self._yret = _NVEC.N_VNew_Serial(max(n, 1), ctypes.c_void_p(ctx))
        self._ypret = _NVEC.N_VNew_Serial(max(n, 1), ctypes.c_void_p(ctx))
        if not self._yret or not self._ypret:
            raise OSError("N_VNew_Serial failed")
        self.y = np.ctypeslib.as_array(_NVEC.N_VGetArrayPointer_Serial(self._yret),
                                       shape=(max(n, 1),))[:n]
        self.yp = np.ctypeslib.as_array(_NVEC.N_VGetArrayPointer_Serial(self._ypret),
                                        shape=(max(n, 1),))[:n]
        self._tret = ctypes.c_double()
        self._tret_ref = ctypes.byref(self._tret)
        self.stop = None              # the stop time IDA holds (None: none)
        self.max_steps = None         # IDASetMaxNumSteps as last set
        self._roots = None
        _LIB.IDASetNoInactiveRootWarn(self.mem)

    def verify(self, t0: float) -> None:
        """Check, right after ``init_step(t0, ...)``, that the library sees ``t0``."""
        if _LIB.IDAGetCurrentTime(self.mem, ctypes.byref(self._d)) != 0 or \
                self._d.value != float(t0):
            raise OSError("the native IDA memory does not answer as expected")

    def __del__(self):
        for name in ("_vec", "_tol", "_yret", "_ypret"):
            vec = getattr(self, name, None)
            if vec and _NVEC is not None:
                _NVEC.N_VDestroy_Serial(vec)
                setattr(self, name, None)

    def set_tolerances(self, rtol: float, atol) -> None:
        """Relative tolerance and the vector of absolute tolerances (IDASVtolerances)."""
        self._tol_data[:self.n] = atol
        if _LIB.IDASVtolerances(self.mem, float(rtol), self._tol) != 0:
            raise ValueError("IDASVtolerances refused the tolerances")

    def weighted_local_errors(self) -> np.ndarray | None:
        """IDA's estimated local errors of the last step attempt times the error
        weights ``1 / (rtol |y| + atol)``: entries above 1 failed the error test."""
        if _LIB.IDAGetEstLocalErrors(self.mem, self._vec) != 0:
            return None
        err = self._data[:self.n].copy()
        if _LIB.IDAGetErrWeights(self.mem, self._vec) != 0:
            return None
        return np.abs(err) * self._data[:self.n]

    def dky(self, t: float, k: int = 0) -> np.ndarray | None:
        """The k-th derivative of the interpolant at ``t`` (inside the last step), or
        ``None`` if ``t`` lies outside it."""
        if _LIB.IDAGetDky(self.mem, float(t), int(k), self._vec) != 0:
            return None
        return self._data[:self.n].copy()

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
        # IDA_NORMAL = 1, IDA_ONE_STEP = 2 (SUNDIALS ida.h)
        flag = _LIB.IDASolve(self.mem, tout, self._tret_ref, self._yret, self._ypret,
                             1 if normal else 2)
        t = self._tret.value
        if flag == 1 or t == tstop:
            self.stop = None          # IDA deactivates a stop time once reached
        return flag, t

    def restarted(self) -> None:
        """After ``IDAReInit`` (scikit-sundae's ``init_step``): no stop time is held."""
        _LIB.IDAClearStopTime(self.mem)
        self.stop = None

    def set_max_steps(self, n: int) -> None:
        """Internal steps allowed per call of :meth:`solve` (IDASetMaxNumSteps)."""
        if n != self.max_steps:
            _LIB.IDASetMaxNumSteps(self.mem, int(n))
            self.max_steps = n

    def root_info(self, m: int) -> np.ndarray:
        """IDAGetRootInfo after a root return: per root function, +1/-1 where it
        crossed (the direction of the crossing), 0 elsewhere."""
        if self._roots is None or len(self._roots) != m:
            self._roots = (ctypes.c_int * m)()
        _LIB.IDAGetRootInfo(self.mem, self._roots)
        return np.array(self._roots[:], dtype=int)

    def _get_double(self, fn) -> float:
        fn(self.mem, ctypes.byref(self._d))
        return self._d.value

    def _get_long(self, fn) -> int:
        fn(self.mem, ctypes.byref(self._l))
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
