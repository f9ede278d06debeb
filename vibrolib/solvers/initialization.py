"""Consistent initial values: Newton's method on ``F(t, y, y') = 0``.

At the start of a run the user fixes some values; the other unknowns (all of
``y`` and the derivatives of the differential variables) are solved, with the
states the user left free held at their start values so that the system is
square.  After an event the differential variables are held and only the
algebraic variables and the derivatives are solved, for the new mode.

Re-initialisation runs at every event, so for small dense systems it is set up
once per mode (:class:`_ReinitPlan`): the mode's compiled residual and Jacobian
parts where its IDA callbacks were compiled, Newton's iteration in C for the
ordinary path (:mod:`vibrolib.solvers.cnewton`, handing anything else back to
:func:`newton`), and no second equilibration, condition estimate and LU of a
matrix equal bit for bit to one factored before.  The iterates are those of the
general path (:func:`_reinitialize_general`, the generated Python functions):
scene B's re-initialisations agree bit for bit (``tests/test_reinit_plan.py``).
"""

from __future__ import annotations

import math
from threading import get_ident as _thread_id

import numpy as np
import scipy.sparse as sps
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dgecon as _gecon, dgetrf as _getrf, dgetrs as _getrs

from ..errors import InitializationError
from ..assembly.structure import augment_path, maximum_matching


COND_ESTIMATE_LIMIT = 1e8
"""Equilibrated matrices whose estimated 1-norm condition number is below
``COND_ESTIMATE_LIMIT / n`` are taken as regular without the SVD (whose limit,
1e14, is 1e6 times further away)."""

DENSE_MAX = 64
"""Systems up to this size are solved with dense numpy/LAPACK (faster than sparse
factorisations below it, and exact pivoting)."""


class JacobianParts:
    """``dF/dy`` and ``dF/dy'`` of a compiled mode: dense arrays for small systems
    (``n <= DENSE_MAX``), sparse matrices otherwise."""

    def __init__(self, mode):
        self.mode = mode
        self.jy = np.zeros(mode.nnz)
        self.jyp = np.zeros(mode.nnz)
        self.dense = mode.n <= DENSE_MAX
        # the pattern's entries by flat index, where each (row, column) comes once
        # (assignment instead of np.add.at, which sums repeated entries)
        cached = mode.__dict__.get("_jac_flat")
        if cached is None:
            flat = np.asarray(mode.jac_rows, int) * mode.n + np.asarray(mode.jac_cols, int)
            cached = mode._jac_flat = (flat if np.unique(flat).size == flat.size else None,)
        self.flat = cached[0]

    def __call__(self, t, y, yp, p):
        m = self.mode
        m.jacobian_parts(t, y, yp, p, self.jy, self.jyp)
        shape = (m.n, m.n)
        if self.dense:
            Jy, Jyp = np.zeros(shape), np.zeros(shape)
            if self.flat is None:
                np.add.at(Jy, (m.jac_rows, m.jac_cols), self.jy)
                np.add.at(Jyp, (m.jac_rows, m.jac_cols), self.jyp)
            else:
                Jy.flat[self.flat] = self.jy
                Jyp.flat[self.flat] = self.jyp
            return Jy, Jyp
        Jy = sps.csc_matrix((self.jy, (m.jac_rows, m.jac_cols)), shape=shape)
        Jyp = sps.csc_matrix((self.jyp, (m.jac_rows, m.jac_cols)), shape=shape)
        return Jy, Jyp


def _columns(*blocks):
    """Columns side by side, dense or sparse like the blocks."""
    if all(isinstance(b, np.ndarray) for b in blocks):
        return np.hstack(blocks)
    return sps.hstack([sps.csc_matrix(b) for b in blocks]).tocsc()


FACTOR_CACHE_SIZE = 8
"""Factorisations kept per re-initialisation plan (:func:`_factor`'s ``cache``)."""


def _factor(A, cache=None):
    """LU factors of ``A``; returns a solve function.  Raises LinAlgError if singular.

    With ``cache`` (a dict), a dense matrix equal to one factored before, bit for bit,
    takes that factorisation and its verdict (the same matrix passes the same checks:
    nothing is judged again): the Jacobian of re-initialisation is the same matrix at
    most Newton steps (constant where the residual is linear in the unknowns, and
    again at the next step wherever only linearly determined unknowns moved).  The
    cache keeps the last :data:`FACTOR_CACHE_SIZE` matrices."""
    n = A.shape[0]
    if n == 0:
        return lambda b: np.zeros(0)
    if n <= 300:
        dense = A.toarray() if sps.issparse(A) else np.asarray(A)
        key = None
        if cache is not None:
            key = (dense.shape, dense.dtype.str, dense.tobytes())
            solve = cache.get(key)
            if solve is not None:
                return solve
        if not np.isfinite(dense).all():
            raise np.linalg.LinAlgError("the matrix has non-finite entries")
        # judge singularity after equilibration: a stiff spring (1e8 N/m) beside a
        # unit coefficient is badly scaled, not singular
        r = np.abs(dense).max(axis=1)
        if not r.min() > 0:
            raise np.linalg.LinAlgError("singular matrix (a zero row or column)")
        rows = dense / r[:, None]
        c = np.abs(rows).max(axis=0)
        if not c.min() > 0:
            raise np.linalg.LinAlgError("singular matrix (a zero row or column)")
        scaled = rows / c[None, :]
        # the condition number of the equilibrated matrix decides (2-norm, by SVD:
        # some 10x the cost of the LU); an estimate of its 1-norm condition number
        # from an LU (LAPACK gecon, a lower bound, in practice within a factor 10)
        # far below the limit answers first: kappa_2 <= n kappa_1
        lu_s, _, info = _getrf(scaled)
        rcond = _gecon(lu_s, np.abs(scaled).sum(axis=0).max())[0] if info == 0 else 0.0
        if not rcond * COND_ESTIMATE_LIMIT > n and np.linalg.cond(scaled) > 1e14:
            raise np.linalg.LinAlgError("singular matrix")
        lu, piv, info = _getrf(dense)
        if info < 0:
            raise np.linalg.LinAlgError(f"LAPACK getrf refused argument {-info}")
        # (scipy's lu_factor and lu_solve call the same getrf and getrs)
        def solve(b):
            return _getrs(lu, piv, b)[0]
        if key is not None:
            if len(cache) >= FACTOR_CACHE_SIZE:
                cache.pop(next(iter(cache)))        # the oldest
            cache[key] = solve
        return solve
    lu = spla.splu(sps.csc_matrix(A))
    return lu.solve


def _solve(A, b):
    return _factor(A)(b)


def _guarded(fn):
    """``fn`` returning ``None`` instead of raising on overflow, a domain error or a
    complex value (the step is then shortened, as for a non-finite value)."""
    def call(x):
        try:
            return fn(x)
        except (ArithmeticError, ValueError, TypeError):
            return None
    return call


def newton(fun, jac, x0, rtol, atol, what, max_iter: int = 30, held_terms=None,
           factors=None):
    """Damped Newton iteration with an affine-invariant step control.

    A step is accepted when the simplified Newton correction at the new point is
    smaller than the step (Deuflhard's natural monotonicity test), which does
    not depend on how the equations are scaled (a force of 1e6 N beside a
    position of 1 m).  Converged when the update is below 1e-3 of IDA's error
    weights ``rtol * |x| + atol``, or when every residual is down to the
    rounding error of evaluating its equation (:func:`rounding_floor`): with a
    tight ``atol`` (1e-12 m beside forces of 1e3 N) the update of an
    ill-conditioned system can stay above the weights although nothing better
    can be computed in double precision.  ``held_terms`` (per residual row) are
    the sizes of the terms in variables held fixed, not among the unknowns
    ``x`` (see :func:`rounding_floor`; an array, or a :class:`_Lazy` computed
    when first needed); they raise the floor only where the iteration would
    otherwise fail (no progress, or no convergence), and after them the rounding
    of the LU solve itself (:func:`_lu_bound`).

    ``what`` names the solve in error messages: a string, or a function returning
    it (called only for a message).  ``factors``: a dict of factorisations for
    :func:`_factor` to reuse (bit-identical Jacobians are factored once).
    """
    x = np.array(x0, dtype=float)
    if x.size == 0:
        return x
    fun, jac = _guarded(fun), _guarded(jac)
    ax0 = np.abs(np.asarray(x0, float))
    f = fun(x)
    if f is None or not np.isfinite(f).all():
        raise InitializationError(f"{_name(what)}: the residual is not finite at the start "
                                  "values (check the parameters and initial values)")
    f0, absJ = np.abs(f), None
    for _ in range(max_iter):
        try:
            J = jac(x)
            if J is None:
                raise np.linalg.LinAlgError("the Jacobian cannot be evaluated there")
            solve = _factor(J, factors)
            dx = solve(-f)
        except (np.linalg.LinAlgError, RuntimeError) as exc:
            raise InitializationError(f"{_name(what)}: the Jacobian is singular ({exc}); "
                                      "the fixed values leave some unknowns undetermined "
                                      "or conflict")
        absJ = abs(J) if sps.issparse(J) else np.abs(J)   # (for the rounding floor)
        weights = rtol * np.abs(x) + atol
        if (np.abs(dx) / weights).max() < 1e-3:
            return x + dx
        v = dx / weights
        norm_dx = math.sqrt(v.dot(v))      # (np.linalg.norm's sum, a tenth of its cost)
        lam = 1.0
        for _ in range(30):
            xn = x + lam * dx
            fn = fun(xn)
            if fn is not None and np.isfinite(fn).all():
                v = solve(-fn) / weights
                bar = math.sqrt(v.dot(v))
                if bar <= (1 - lam / 4) * norm_dx or norm_dx == 0:
                    break
            lam *= 0.5
        else:
            # no decrease: at round-off level the correction is within tolerance
            floor = rounding_floor(absJ, x, ax0, f0)
            if (np.abs(dx) / weights).max() < 1.0 or (np.abs(f) <= floor).all():
                return x
            # a residual with a jump (sign(v) at v = 0) defeats the monotonicity test;
            # undamped Newton steps settle on the side where the equations hold
            plain = _plain_newton(fun, jac, x, rtol, atol, factors)
            if plain is not None:
                return plain
            # the floor with the terms of the held variables: the last resort only,
            # so that every solve that converged without it is unchanged
            floor = rounding_floor(absJ, x, ax0, f0, _value(held_terms))
            if (np.abs(f) <= floor).all():
                return x
            # and the rounding of the LU solves themselves: a row whose own terms are
            # tiny (der(s) = v at v = 0) picks up the rounding of its pivot rows
            floor = rounding_floor(_lu_bound(J, absJ), x, ax0, f0, _value(held_terms))
            if (np.abs(f) <= floor).all():
                return x
            worst = int(np.argmax(np.abs(f) / np.maximum(floor, 1e-300)))
            raise InitializationError(
                f"{_name(what)}: Newton's method made no progress (largest residual "
                f"{np.max(np.abs(f)):.3g}, {np.abs(f[worst]) / max(floor[worst], 1e-300):.3g} "
                "times its rounding floor); the equations may be inconsistent here, or "
                "too badly scaled for double precision: loosen atol for the smallest "
                "variables, or rescale the parameters")
        start, x, f = x, xn, fn
        weights = rtol * np.abs(x) + atol
        # (the floor at the step's start, as :func:`rounding_floor` of that Jacobian)
        if (np.abs(lam * dx) / weights).max() < 1e-3 or not f.any() or \
                (np.abs(f) <= rounding_floor(absJ, start, ax0, f0)).all():
            return x
    if absJ is not None and \
            ((np.abs(f) <= rounding_floor(absJ, x, ax0, f0, _value(held_terms))).all() or
             (np.abs(f) <= rounding_floor(_lu_bound(J, absJ), x, ax0, f0, _value(held_terms))).all()):
        return x
    raise InitializationError(f"{_name(what)}: Newton's method did not converge in "
                              f"{max_iter} iterations (largest residual "
                              f"{np.max(np.abs(f)):.3g})")


def _lu_bound(J, absJ):
    """``|J|`` raised entrywise to ``|P L| |U|`` of its LU factors (dense ``J``; else
    ``|J|``): the solution of an LU solve satisfies ``(J + dJ) x = b`` with ``|dJ|``
    a small multiple of ``eps |P L| |U|`` (Higham, *Accuracy and Stability of
    Numerical Algorithms*, 2nd ed., Thm. 9.4), so a residual row is only as exact as
    that bound allows, which exceeds its own terms ``|J_i| |x|`` where pivoting
    brought larger rows into it.  (Newton's last resort only: computed where the
    iteration would otherwise fail.)"""
    if sps.issparse(J):
        return absJ
    try:
        P, L, U = sla.lu(np.asarray(J, float))
    except (ValueError, np.linalg.LinAlgError):
        return absJ
    return np.maximum(absJ, np.abs(P @ L) @ np.abs(U))


def _value(held_terms):
    """``held_terms`` as an array (or None): a :class:`_Lazy` is evaluated here."""
    return held_terms.value() if isinstance(held_terms, _Lazy) else held_terms


def _name(what) -> str:
    """The name of a solve for a message: ``what`` or, if callable, ``what()``."""
    return what() if callable(what) else what


def _plain_newton(fun, jac, x, rtol, atol, factors=None, iterations=10):
    """Undamped Newton iterations; the solution if they converge, else ``None``."""
    for _ in range(iterations):
        f = fun(x)
        J = jac(x)
        if f is None or J is None or not np.all(np.isfinite(f)):
            return None
        try:
            dx = _factor(J, factors)(-f)
        except (np.linalg.LinAlgError, RuntimeError):
            return None
        x = x + dx
        if np.max(np.abs(dx) / (rtol * np.abs(x) + atol)) < 1e-3:
            return x
    return None


_FLOOR_ULPS = 1e3 * np.finfo(float).eps


def rounding_floor(absJ, x, ax0, f0, held_terms=None):
    """What each residual is off by when evaluated in double precision near ``x``
    (``absJ``: ``|J|``, dense or sparse; ``ax0``: ``|x0|``, both taken once per
    Jacobian and per solve by the caller).

    A residual row is a sum of terms of the size ``|J_ij| |x_j|`` in the
    unknowns, ``held_terms`` in the variables held fixed, and a constant of
    parameters (at most ``|f(x0)|`` plus the other two); its rounding error is
    some hundreds of ulps of the largest of them.  The held terms matter after an
    event, where only the accelerations are solved: in a contact network the
    momentum balance of a 10 g plate holds terms ``k s`` of 3e5 N (1e6 N/m
    beside positions of 0.1 m, against a constant ``k L`` of the same size) that
    cancel to a net force of 0.1 N, so its residual cannot get below ~1e-11 N,
    while the unknowns' terms ``m der(v)`` alone put the floor at 6e-13 N.
    """
    size = np.asarray(absJ @ (np.abs(x) + ax0)).ravel() + f0
    if held_terms is not None:
        size = size + held_terms
    return _FLOOR_ULPS * size


def _split(mode):
    """``(differential, algebraic)`` indices of ``mode`` (computed once per mode)."""
    split = mode.__dict__.get("_dif_alg")
    if split is None:
        split = mode._dif_alg = (np.flatnonzero(mode.differential),
                                 np.flatnonzero(~mode.differential))
    return split


def algebraic_rates(mode, t, y, yp, p):
    """``y'`` of the algebraic variables, from the time derivative of ``F = 0``.

    ``F_t + F_y y' + F_y' y'' = 0`` is linear in the algebraic ``y'`` and the
    differential ``y''``, with the same (regular) matrix as re-initialisation.
    IDA's error test includes algebraic variables, so a wrong ``y'`` there would
    force tiny first steps after every restart.
    """
    dif, alg = _split(mode)
    if alg.size == 0:
        return yp
    Jy, Jyp = JacobianParts(mode)(t, y, yp, p)
    ft = np.zeros(mode.n)
    mode.dFdt(t, y, yp, p, ft)
    rhs = -(ft + Jy[:, dif] @ yp[dif])
    A = _columns(Jy[:, alg], Jyp[:, dif])
    try:
        x = _solve(A, rhs)
    except (np.linalg.LinAlgError, RuntimeError):
        return yp
    out = np.array(yp, dtype=float)
    out[alg] = x[:alg.size]
    return out


PLANNED = True
"""Whether :func:`reinitialize` solves systems of up to :data:`DENSE_MAX` unknowns
with a per-mode :class:`_ReinitPlan` (False: the general path for every size, as
before the plans; ``benchmarks/scene_b_events.py`` compares the two)."""


COMPILED = True
"""Whether a :class:`_ReinitPlan` evaluates the mode's compiled functions where they
exist (False: the generated Python ones; for benchmarks and tests)."""

C_NEWTON = True
"""Whether a :class:`_ReinitPlan` with compiled functions runs Newton's iteration in
C (:mod:`vibrolib.solvers.cnewton`: the ordinary path of :func:`newton`, anything
else handed back to it); False: :func:`newton` with the compiled functions."""


def reinitialize(mode, t, y, yp, p, rtol=1e-10, atol=1e-12, hold=None):
    """Hold the differential ``y`` (or ``hold``), solve the algebraic ``y`` and ``y'``.

    Newton's method (:func:`newton`) on the residual of ``mode`` at ``t``, the
    unknowns the algebraic ``y`` and the differential ``y'``; the algebraic ``y'``
    then from :func:`algebraic_rates`.  Up to :data:`DENSE_MAX` unknowns the
    residual and the Jacobian come from the mode's compiled C functions where its
    IDA callbacks were compiled (:class:`_ReinitPlan`; the same values as the Python
    ones, bit for bit), and a Jacobian equal to one factored before is not factored
    again."""
    n = mode.n
    if n == 0:
        return np.zeros(0), np.zeros(0)
    if not PLANNED or n > DENSE_MAX:
        return _reinitialize_general(mode, t, y, yp, p, rtol, atol, hold)
    plans = mode.__dict__.get("_reinit_plans")
    if plans is None:
        plans = mode._reinit_plans = {}
    # (one plan per thread: its buffers are written between the calls it makes)
    key = (None if hold is None else np.asarray(hold, bool).tobytes(), _thread_id())
    plan = plans.get(key)
    if plan is None:
        plan = plans[key] = _ReinitPlan(mode, mode.differential if hold is None
                                        else np.asarray(hold, bool))
    return plan.solve(t, y, yp, p, rtol, atol)


class _ReinitPlan:
    """Re-initialisation of one mode (the differential ``y``, or ``hold``, held), set
    up once and reused at every event in that mode.

    It keeps the unknowns' indices, the state buffers the residual is evaluated
    on, where each entry of the Jacobian's pattern goes in Newton's dense matrix
    ``[dF/dy[:, alg], dF/dy'[:, dif]]`` and in the held states' ``dF/dy[:, held]``
    (the rounding floor's held terms, computed only if the floor needs them), and
    the factorisations of the matrices seen (:func:`_factor`'s cache).  The
    residual and the Jacobian's parts are the mode's compiled ``vl_res_arrays``
    and ``vl_jac_parts`` (:mod:`vibrolib.assembly.ccode`) where its IDA callbacks
    are compiled (looked up at each solve: they may be compiled after the plan),
    else the generated Python functions; the sums and products that follow are
    those of :func:`_reinitialize_general`, so both give the same iterates.
    """

    def __init__(self, mode, hold):
        n = mode.n
        self.mode, self.n = mode, n
        self.alg = np.flatnonzero(~hold)
        self.dif = np.flatnonzero(mode.differential)
        self.held = np.flatnonzero(hold)
        self.na = self.alg.size
        self.nx = self.na + self.dif.size
        self.rest = np.flatnonzero(~mode.differential)      # y' zeroed before the solve
        rows = np.asarray(mode.jac_rows, np.int64)
        cols = np.asarray(mode.jac_cols, np.int64)

        def place(columns, first, width):
            # pattern entries in ``columns`` -> flat indices of a (n, width) matrix
            pos = np.full(n, -1, np.int64)
            pos[columns] = first + np.arange(columns.size)
            sel = np.flatnonzero(pos[cols] >= 0)
            flat = rows[sel] * width + pos[cols[sel]]
            return sel, flat

        self.y_sel, self.y_flat = place(self.alg, 0, self.nx)
        self.yp_sel, self.yp_flat = place(self.dif, self.na, self.nx)
        self.h_sel, self.h_flat = place(self.held, 0, self.held.size)
        # a pattern listing an entry twice sums it (np.add.at), as JacobianParts does
        self.unique = all(np.unique(f).size == f.size
                          for f in (self.y_flat, self.yp_flat, self.h_flat))
        self.ybuf, self.ypbuf, self.res = np.zeros(n), np.zeros(n), np.zeros(n)
        self.jy, self.jyp = np.zeros(mode.nnz), np.zeros(mode.nnz)
        self.factors = {}
        self._cc = None                 # the compiled callbacks bound below
        self._res_c = self._parts_c = None
        self._c = None                  # cnewton.Solver, False where it does not apply
        self.handed_back = 0            # solves the C iteration left to newton()
        self.t, self.p = 0.0, None

    # -- the functions Newton's method calls ------------------------------------------
    def _bind(self, t, y, yp, p):
        """Evaluate at ``t`` and ``p``, the held values from ``y`` and ``yp``."""
        cc = self.mode.__dict__.get("_ida_c") if COMPILED else None
        if cc is not self._cc:
            self._cc = cc
            self._res_c = getattr(cc, "res_arrays", None)
            self._parts_c = getattr(cc, "jac_parts", None)
            self.p = None           # (the addresses are taken again below)
            self._c = None          # (the C iteration is bound again when first used)
        if (self._res_c is not None or self._parts_c is not None) and p is not self.p:
            # (the C functions read p where it is: the loop's own array, whose values
            # a time event changes in place; the address is looked up once per array)
            if not (p.dtype == np.float64 and p.flags.c_contiguous):
                p = np.ascontiguousarray(p, dtype=np.float64)
            self._addr = (self.ybuf.ctypes.data, self.ypbuf.ctypes.data, p.ctypes.data,
                          self.res.ctypes.data, self.jy.ctypes.data, self.jyp.ctypes.data)
        self.t, self.p = t, p
        self.ybuf[:] = y
        self.ypbuf[:] = yp
        if self.rest.size:
            self.ypbuf[self.rest] = 0.0

    def _set(self, x):
        if self.na:
            self.ybuf[self.alg] = x[:self.na]
        self.ypbuf[self.dif] = x[self.na:]

    def fun(self, x):
        """The residual at the unknowns ``x`` (a new array)."""
        self._set(x)
        if self._res_c is not None:
            a = self._addr
            self._res_c(self.t, a[0], a[1], a[2], a[3])   # (-1: not finite, seen by newton)
        else:
            self.mode.residual(self.t, self.ybuf, self.ypbuf, self.p, self.res)
        return self.res.copy()

    def _parts(self):
        if self._parts_c is not None:
            a = self._addr
            self._parts_c(self.t, a[0], a[1], a[2], a[4], a[5])
        else:
            self.mode.jacobian_parts(self.t, self.ybuf, self.ypbuf, self.p, self.jy, self.jyp)

    def jac(self, x):
        """Newton's matrix ``[dF/dy[:, alg], dF/dy'[:, dif]]`` at ``x`` (a new array)."""
        self._set(x)
        self._parts()
        A = np.zeros((self.n, self.nx))
        if self.unique:
            A.flat[self.y_flat] = self.jy[self.y_sel]
            A.flat[self.yp_flat] = self.jyp[self.yp_sel]
        else:
            np.add.at(A.reshape(-1), self.y_flat, self.jy[self.y_sel])
            np.add.at(A.reshape(-1), self.yp_flat, self.jyp[self.yp_sel])
        return A

    def held_terms(self, y0, yp0):
        """``|dF/dy[:, held]| |y[held]|`` at the start values (see :func:`rounding_floor`)."""
        self.ybuf[:] = y0
        self.ypbuf[:] = yp0
        self._parts()
        Jh = np.zeros((self.n, self.held.size))
        if self.unique:
            Jh.flat[self.h_flat] = self.jy[self.h_sel]
        else:
            np.add.at(Jh.reshape(-1), self.h_flat, self.jy[self.h_sel])
        return np.asarray(np.abs(Jh) @ np.abs(y0[self.held])).ravel()

    # -- one re-initialisation ----------------------------------------------------------
    def solve(self, t, y, yp, p, rtol, atol):
        mode = self.mode
        y = np.array(y, dtype=float)
        yp = np.array(yp, dtype=float)
        if self.rest.size:
            yp[self.rest] = 0.0
        self._bind(t, y, yp, p)
        x0 = np.concatenate([y[self.alg], yp[self.dif]]) if self.na else yp[self.dif]
        # the terms of the held states in each residual, which the rounding floor
        # needs only where the iteration would otherwise fail
        x = None
        if C_NEWTON and self._res_c is not None and self._parts_c is not None:
            if self._c is None:
                from . import cnewton
                self._c = cnewton.solver(self, self._res_c, self._parts_c,
                                         COND_ESTIMATE_LIMIT) or False
            if self._c:
                status, x = self._c.solve(t, self._addr[2], rtol, atol, x0)
                self.handed_back += x is None
        if x is None:
            # (also where the C iteration stopped short: from the start values again)
            held = _Lazy(lambda: self.held_terms(y, yp))
            x = newton(self.fun, self.jac, x0, rtol, atol,
                       lambda: f"re-initialisation at t = {t:.17g} s in "
                               f"{mode.model.mode_label(mode.key)}",
                       held_terms=held, factors=self.factors)
        y_new, yp_new = y, yp          # (fresh copies of the inputs)
        if self.na:
            y_new[self.alg] = x[:self.na]
        yp_new[self.dif] = x[self.na:]
        if self.rest.size:
            return y_new, algebraic_rates(mode, t, y_new, yp_new, p)
        return y_new, yp_new           # (no algebraic variables: no algebraic rates)


class _Lazy:
    """A value computed on first use (``value()``)."""

    def __init__(self, make):
        self.make, self.done, self.v = make, False, None

    def value(self):
        if not self.done:
            self.v, self.done = self.make(), True
        return self.v


def _reinitialize_general(mode, t, y, yp, p, rtol=1e-10, atol=1e-12, hold=None):
    """:func:`reinitialize` with the generated Python functions and new matrices at
    every step (dense or sparse, any size)."""
    n = mode.n
    if n == 0:
        return np.zeros(0), np.zeros(0)
    hold = mode.differential if hold is None else hold
    alg = np.flatnonzero(~hold)
    dif = np.flatnonzero(mode.differential)
    parts = JacobianParts(mode)
    y = np.array(y, dtype=float)
    yp = np.array(yp, dtype=float)
    yp[~mode.differential] = 0.0
    res = np.zeros(n)
    na = alg.size

    def unpack(x):
        yy, ypp = y.copy(), yp.copy()
        yy[alg] = x[:na]
        ypp[dif] = x[na:]
        return yy, ypp

    def fun(x):
        yy, ypp = unpack(x)
        mode.residual(t, yy, ypp, p, res)
        return res.copy()

    def jac(x):
        yy, ypp = unpack(x)
        Jy, Jyp = parts(t, yy, ypp, p)
        return _columns(Jy[:, alg], Jyp[:, dif])

    x0 = np.concatenate([y[alg], yp[dif]])
    # the terms of the held states (positions, velocities) in each residual: they
    # set its rounding floor as much as those of the unknowns
    Jy0, _ = parts(t, y, yp, p)
    held = np.flatnonzero(hold)
    absJ = abs(Jy0[:, held]) if sps.issparse(Jy0) else np.abs(Jy0[:, held])
    held_terms = np.asarray(absJ @ np.abs(y[held])).ravel()
    x = newton(fun, jac, x0, rtol, atol, f"re-initialisation at t = {t:.17g} s in "
                                     f"{mode.model.mode_label(mode.key)}",
               held_terms=held_terms)
    y_new, yp_new = unpack(x)
    return y_new, algebraic_rates(mode, t, y_new, yp_new, p)


def impulse_jump(mode, t, y, yp, p, impulses):
    """Jump of the differential variables under impulses ``{input symbol: I}``.

    Integrating ``F = 0`` across the instant: ``dF/dy'[:, diff] dy + dF/dy[:, alg]
    Lambda = -dF/du * I``, where ``Lambda`` are the impulses carried by the
    algebraic variables (constraint forces).  Positions do not jump.
    """
    n = mode.n
    rhs = np.zeros(n)
    col = np.zeros(n)
    for u, magnitude in impulses.items():
        mode.impulse_fns[u](t, y, yp, p, col)
        rhs -= col * magnitude
    Jy, Jyp = JacobianParts(mode)(t, y, yp, p)
    dif = np.flatnonzero(mode.differential)
    alg = np.flatnonzero(~mode.differential)
    A = _columns(Jyp[:, dif], Jy[:, alg])
    try:
        x = _solve(A, rhs)
    except (np.linalg.LinAlgError, RuntimeError):
        raise InitializationError(f"impulse at t = {t:g} s: the momentum balance is singular")
    dy = np.zeros(n)
    dy[dif] = x[:dif.size]
    return dy


def initial_values(mode, t0, p, fixes: dict, start, rtol=1e-10, atol=1e-12):
    """Solve ``F = 0`` with the user's ``fixes`` ({symbol: value}) at ``t0``.

    Unknowns are all of ``y`` and ``y'`` of the differential variables.  States
    the user left free are held at ``start`` (their start values), chosen by
    matching so that the system is square; a fix that cannot be satisfied
    together with the equations is an over-specification.
    """
    n = mode.n
    dif = np.flatnonzero(mode.differential)
    nd = dif.size
    names = {s: i for i, s in enumerate(mode.y_syms)}
    # unknown columns: y (0..n-1), yp of differential (n..n+nd-1)
    col_of_yp = {int(i): n + k for k, i in enumerate(dif)}
    def columns(expr):
        cols = set()
        for s in expr.free_symbols:
            if s in names:
                cols.add(names[s])
            elif s in mode.yp_role:
                cols.add(col_of_yp[mode.yp_role[s]])
            elif s in mode.links:
                cols.add(col_of_yp[mode.links[s]])
        return sorted(cols)

    rows = [columns(expr) for expr in mode.equations]
    fix_exprs = []
    fix_labels = []
    for sym, value in fixes.items():
        expr = mode.to_mode_expr(sym, f"initial value of {sym}")
        fix_exprs.append((expr, float(value)))
        fix_labels.append(f"{sym} = {value:g}")
        rows.append(columns(expr))
    n_cols = n + nd
    match_eq, match_var = maximum_matching(rows, n_cols)
    unmatched = [r for r, v in enumerate(match_eq) if v == -1]
    if unmatched:
        bad = [fix_labels[r - n] for r in unmatched if r >= n]
        raise InitializationError(
            "over-specified initial values: " + (", ".join(bad) if bad else
                                                 "the fixed values")
            + " cannot all hold together with the model's equations; fix fewer values "
            "(free: any state not determined by the others)")
    seen = [0] * n_cols
    stamp = 0
    defaults = []
    matched = sum(1 for v in match_eq if v != -1)
    for i in dif:                       # hold free states at their start values
        if matched >= n_cols:
            break
        stamp += 1
        rows.append([int(i)])
        match_eq.append(-1)
        if augment_path(len(rows) - 1, rows, match_eq, match_var, seen, stamp):
            defaults.append(int(i))
            matched += 1
        else:
            rows.pop()
            match_eq.pop()
    if len(rows) != n_cols or -1 in match_var:
        free = [mode.names[c] if c < n else f"der({mode.names[dif[c - n]]})"
                for c, e in enumerate(match_var) if e == -1]
        raise InitializationError("under-specified initial values: nothing determines "
                                  + ", ".join(free))
    from ..assembly.codegen import array_function
    from ..symbols import fast_diff
    y_refs = dict(mode.refs)
    fix_fn = array_function(y_refs, [e for e, _ in fix_exprs] or [0])
    grads = []
    for e, _ in fix_exprs:
        row = {}
        for s in e.free_symbols:
            if s in names:
                row[names[s]] = fast_diff(e, s)
            elif s in mode.yp_role:
                row[col_of_yp[mode.yp_role[s]]] = fast_diff(e, s)
        grads.append(row)
    grad_fns = [(list(r), array_function(y_refs, list(r.values()) or [0])) for r in grads]
    fix_values = np.array([v for _, v in fix_exprs])
    parts = JacobianParts(mode)
    res = np.zeros(n)
    y0 = np.array([start.get(s, 0.0) for s in mode.y_syms], dtype=float)
    for sym, value in fixes.items():   # start Newton from the user's values
        if sym in names:
            y0[names[sym]] = float(value)

    def unpack(x):
        yy = x[:n]
        ypp = np.zeros(n)
        ypp[dif] = x[n:]
        return yy, ypp

    def fun(x):
        yy, ypp = unpack(x)
        mode.residual(t0, yy, ypp, p, res)
        out = [res.copy()]
        if fix_exprs:
            out.append(fix_fn(t0, yy, ypp, p)[:len(fix_exprs)] - fix_values)
        out.append(x[defaults] - y0[defaults])
        return np.concatenate(out)

    def jac(x):
        yy, ypp = unpack(x)
        Jy, Jyp = parts(t0, yy, ypp, p)
        top = _columns(Jy, Jyp[:, dif])
        extra = []
        for cols, fn in grad_fns:
            row = np.zeros(n_cols)
            if cols:
                row[cols] = fn(t0, yy, ypp, p)
            extra.append(row)
        for i in defaults:
            row = np.zeros(n_cols)
            row[i] = 1.0
            extra.append(row)
        if isinstance(top, np.ndarray):
            return np.vstack([top] + ([np.array(extra)] if extra else []))
        mats = [top] + ([sps.csr_matrix(np.array(extra))] if extra else [])
        return sps.vstack(mats).tocsc()

    x0 = np.concatenate([y0, np.zeros(nd)])
    x = newton(fun, jac, x0, rtol, atol, f"initialisation at t = {t0:g} s")
    y_new, yp_new = unpack(x)
    return y_new, algebraic_rates(mode, t0, y_new, yp_new, p)
