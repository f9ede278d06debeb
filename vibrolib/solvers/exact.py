"""The exact integrator: closed-form solution of linear modes, ``solver="exact"``.

A linear mode is ``Jy y + Jyp y' + c(t) = 0`` with constant matrices.  With
``y = [x, z]`` (differential ``x``, algebraic ``z``; the columns of ``Jyp`` of
``z`` are zero) and ``M = [Jyp[:, x], Jy[:, z]]`` regular (index 1)::

    [x'; z] = -M^-1 (Jy[:, x] x + c(t))

The forcing ``c(t)`` (split by :mod:`vibrolib.assembly.linear`) is constants,
polynomials in ``t`` (a drive's ramp), sines and linear sweeps.  Constants,
polynomials and sines have linear generators (a zero block; a nilpotent Jordan
chain ``u_j = t^j / j!``, ``u_j' = u_(j-1)``, started at ``t0^j / j!`` so that the
matrices depend on ``p`` alone; a 2x2 rotation block per sine), so
``w = [x, generators]`` obeys
``w' = Aug w`` and ``w(t0 + tau) = expm(Aug tau) w(t0)``.  The matrix
exponential is exact for any eigenstructure (repeated eigenvalues of critical
damping, the zero eigenvalue of a stuck plug whose constant forcing grows
linearly); no eigenvector basis is used for it.

A linear sweep ``a sin(alpha s^2 + beta s + phi)`` has no finite generator.  Its
response ``int_0^tau expm(A (tau - s)) e sin(theta(s)) ds`` is evaluated in
modal coordinates ``A = V diag(lambda) V^-1``: per mode the integral of
``exp(lambda (tau - s) + i theta(s))`` is a Gaussian integral, by completing
the square ``erf(u(tau)) - erf(u(0))`` with ``u`` linear in ``s``; it is
computed through the Faddeeva function ``w(z) = exp(-z^2) erfc(-i z)``
(``scipy.special.wofz``) as ``erf(u) = sign (1 - exp(-u^2) w(i sign u))``, which
is bounded for every argument, so nothing overflows however long the sweep.
The ladder path below uses it at every instant it evaluates.

Sweeps on modes with affine guards (scene A) take the Taylor path instead
(:meth:`ExactSolver._grid_sweeps`, :meth:`ExactSolver._scan_fast`), which needs
no eigenvector basis, so repeated eigenvalues (critical damping) are exact too.
On a grid interval, ``s = (tau - tau_i) / h`` in [0, 1], ``sin theta(tau_i + s
h)`` is a polynomial in ``s`` whose coefficients follow from ``exp(i theta)``'s
short recursion (:func:`_phase_series`), and the response obeys ``dx_sw/ds = h (A
x_sw + e_x sin theta)``, so its Taylor coefficients follow from ``x_sw(tau_i)``
and those of the sine; both are truncated where the remainder bound of the
propagators (below) holds for ``Aug h`` plus the sine's phase advance over the
interval.  The response at the grid points is summed from interval to interval,
``x_sw(tau_(i+1)) = expm(A h) x_sw(tau_i) + int_0^h expm(A (h - r)) e_x sin
theta(tau_i + r) dr``, the integral by Gauss-Legendre quadrature of an order
whose error bound is below 1e-20 (an entire integrand of bounded rate), all
points of a window in one product with the powers of ``expm(A h)`` (as the
augmented state's), from ``x_sw = 0`` at the restart.  An affine guard is then a
polynomial on each interval, refined as in the next paragraph but one; states at
roots and outputs come from the same polynomials.  Each window keeps, for every
grid point, the row ``z = [w, x_sw, sigma's coefficients]``: the guards'
polynomials on all its intervals are one product ``z C`` (their first two
coefficients are the values and rates at the grid points, which the scan
reads), the outputs' ``z Y``.  The private flag
``ExactSolver._sweep_fast = False`` restores the ladder path (benchmarks); it
refuses a sweep on a mode whose eigenvector basis is ill-conditioned.

Root isolation: the guards (shifted by the loop's restart offsets) are
evaluated on a grid of spacing ``h``, a power of two not longer than 1/16 of the
shortest period of the mode (imaginary parts of the eigenvalues) and of the
forcing, with extra points near the start for fast real decays.  A sign change
in the guard's firing direction brackets a root; a maximum of the guard
between two grid points (a sign change of its rate, the rate computed exactly
along the closed form) that a cubic Hermite estimate does not put clearly
below zero is located and evaluated, so that a grazing crossing is not missed.
The bracket is then shrunk on the closed form: rounds of 63 points at once
(powers of ``expm(Aug h / 64^r)``, tabulated once per ``h``) down to a length
where the degree-4 Taylor polynomial of the matrix exponential is exact to
rounding, then regula falsi (Illinois) to adjacent floating-point instants.
All propagators come from one ladder ``E_m = expm(Aug h / 2^m) - I`` built by
exact doubling (``E_(m-1) = 2 E_m + E_m^2``), so short steps lose no digits
against the identity.  Guards affine in ``y`` and ``y'`` (contacts, stick-slip)
become dot products with the augmented state, their rates exact.

Where ``Aug h`` is moderate (its balanced 1-norm at most 2: every mode of scene
A) a grid interval has a Taylor propagator ``expm(Aug s h) = sum_j s^j Q_j``,
``s`` in [0, 1], truncated where the remainder is below 1e-20
(:meth:`ExactSolver._taylor`); an affine guard is then a polynomial in ``s`` on
each interval.  Candidate intervals of all guards are handled at once: a sign
change, or a maximum (rate from + to -) whose polynomial can reach the firing
side (its largest value on 17 points plus the curvature bound of what lies
between them); the maximum is located by Newton's method on the rate's
polynomial, the crossing by Newton's method on the guard's, kept inside the
bracket and closed to adjacent instants.  Outputs inside an interval come from
the same polynomials (all instants at once).  With a ramp (forcing polynomial in ``t``)
a guard's extrema lie at instants no eigenvalue tells: the step is at most
where the balanced 1-norm of ``Aug h`` is 2 (the Taylor propagators apply), and
every interval whose polynomial can reach the firing side is examined, whatever
the rates at its ends (guards not affine in the state keep the rate test of
``_scan``).

``step`` scans window after window to the first root or the stop (one return
per event, at most ``MAX_WINDOWS`` windows per call); a segment's first window
has ``WINDOW`` grid intervals, each window without a root is followed by one
twice as long, up to ``WINDOW_GROWTH * WINDOW`` intervals (a sweep far from
resonance, where nothing switches for thousands of periods, costs few vectorised
scans).  A restart offset is
dropped inside the scan at the first grid instant where its guard is beyond its
band on the non-firing side (``direction * g < -|offset|``, the loop's rule), so
that a guard which leaves its band and comes back within one advance fires
unshifted.

Where a C compiler is found (:mod:`vibrolib.assembly.cbuild`), a regular window
of the Taylor path (no extra points for fast decays, not ending at the stop) is
computed, screened and its candidates refined by
:mod:`vibrolib.solvers.exact_kernel` in one call: the same rows, polynomials and
candidates to rounding, the same refinement bit for bit, 16 rows at a time up to
the first chunk that holds a candidate (a switch some ten intervals after a
restart costs 16 rows, not the window's 64).  The numpy path above is used
without a compiler, with ``VIBROLIB_COMPILE=0`` or with the private flag
``ExactSolver._use_kernel = False`` (tests, benchmarks).

A guard born on its firing side within tolerance at a restart (the loop
shifts it, see :mod:`vibrolib.solvers.hybrid`) whose rate carries it out at
once fires at the restart instant itself.  Re-initialisation and impulse
jumps of linear modes are solved exactly with the mode's cached ``M^-1``
(:meth:`ExactSolver.reinitialize`, :meth:`ExactSolver.impulse_jump`).

Outputs: with ``t_eval`` exactly at those instants (from the stored grid);
without, at every event, time event and, if ``max_step > 0``, every
``max_step`` (one return each: slow; :func:`vibrolib.scenes.run` passes an
output grid of that spacing instead).  Matrices that depend only on the mode and ``p``
are cached on the compiled mode, so repeated runs skip them.
"""

from __future__ import annotations

import math
import threading

import numpy as np
from scipy.linalg import matrix_balance
from scipy.special import wofz

from ..assembly import cbuild
from ..assembly.codegen import array_function
from ..assembly.linear import affine_guards, linear_form
from ..errors import ParameterError, SimulationError
from . import exact_kernel
from .integrator import ROOT_RETURN, SUCCESS, TSTOP_RETURN, Integrator, StepResult, register

GRID_PER_PERIOD = 16
"""Grid points per shortest period (oscillation of the mode or of the forcing)."""

WINDOW = 64
"""Grid intervals evaluated at once (one vectorised evaluation of the guards) in the
first window of a segment."""

WINDOW_GROWTH = 8
"""A window without a root is followed by one twice as long, up to this many times
``WINDOW`` intervals: a long stretch without switches (a sweep far from resonance)
is scanned in few vectorised evaluations; a window is reckoned in blocks of
``WINDOW`` intervals, each block from the end of the one before, as consecutive
windows were."""

LADDER = 60
"""Levels of the bisection: ``h / 2^60`` is below the rounding of any instant."""

GRAZE_ULPS = 16.0
"""A guard's maximum counts as a crossing only if it is above this many ulps of the
sum of the sizes of the guard's terms (its rounding error): below, it cannot be
told from zero (:meth:`ExactSolver._scan_fast`)."""

_EPS = float(np.finfo(float).eps)

MAX_WINDOWS = 1000
"""Windows scanned per call of :meth:`ExactSolver.step` without a root at most (the
loop checks for an interrupt at every return), counted in blocks of ``WINDOW``
intervals (a grown window counts as the blocks it holds: the time between
returns, and the windows kept for the outputs of one call, stay bounded)."""

TAYLOR_TOL = 1e-20
"""Bound of the truncated remainder of the Taylor propagators (:meth:`ExactSolver._taylor`)."""

_CACHE_SIZE = 64
_POW = np.arange(max(WINDOW, 64) + 1, dtype=float)
_STEPS = np.arange(WINDOW * WINDOW_GROWTH + 1, dtype=float)       # grid offsets / h
_SAMPLES = np.linspace(0.0, 1.0, 17)[None, :] ** _POW[:, None]    # s^j at 17 points
_CURV = _POW * (_POW - 1.0)                                      # j (j - 1)
_POW4 = np.arange(_POW.size) % 4
_FACT = np.array([float(math.factorial(j)) for j in range(_POW.size)])


def _cache(mode):
    c = getattr(mode, "_exact_cache", None)
    if c is None or len(c) > _CACHE_SIZE:
        c = mode._exact_cache = {}
    return c


class _Reduction:
    """The ODE of the differential variables of a mode for one set of matrices."""

    def __init__(self, mode, jy, jyp):
        n = mode.n
        Jy = np.zeros((n, n))
        Jyp = np.zeros((n, n))
        np.add.at(Jy, (mode.jac_rows, mode.jac_cols), jy)
        np.add.at(Jyp, (mode.jac_rows, mode.jac_cols), jyp)
        self.dif = np.flatnonzero(mode.differential)
        self.alg = np.flatnonzero(~mode.differential)
        nx = self.nx = self.dif.size
        self.all_dif = nx == n        # no algebraic unknowns (scene A)
        if np.any(Jyp[:, self.alg] != 0):
            raise ParameterError(f"solver='exact': {mode.model.mode_label(mode.key)} has "
                                 "derivatives of algebraic unknowns; use solver='ida'")
        M = np.hstack([Jyp[:, self.dif], Jy[:, self.alg]])
        scale = np.max(np.abs(M), axis=1)
        if n and (np.any(scale == 0) or np.linalg.cond(M / scale[:, None]) > 1e13):
            raise SimulationError(f"solver='exact': {mode.model.mode_label(mode.key)} is "
                                  "not of index 1 (dF/dy' of the states and dF/dy of the "
                                  "algebraic unknowns are singular)")
        self.Minv = np.linalg.inv(M) if n else np.zeros((0, 0))
        L = self.L = -self.Minv @ Jy[:, self.dif]
        self.A = L[:nx]
        self.Pz = L[nx:]
        lam = np.linalg.eigvals(self.A) if nx else np.zeros(0)
        self.lam = lam
        osc = np.abs(lam.imag)
        self.omega_max = float(osc.max()) if osc.size else 0.0
        real = np.abs(lam.real[osc <= 1e-9 * (np.abs(lam) + 1e-300)])
        # the decay rates of every eigenvalue, real or not: a strongly damped
        # oscillation decays much faster than its period (zeta = 1 split by rounding
        # into -681 +- 9e-6 i gave a "period" of 7e5 s, a grid step of 3.3e4 s, and
        # five yield-arrest pairs after blows were missed), so its decay gets the
        # first window's extra points like a real one
        decay = np.abs(lam.real)
        self.fast = np.unique(decay[decay > 0])
        self.fast_max = float(self.fast[-1]) if self.fast.size else 0.0
        self.slow = float(real[real > 0].min()) if np.any(real > 0) else 0.0
        self._modal = None

    def modal(self, what, strict=True):
        """Eigenvalues, eigenvectors and their inverse (for sweeps), checked: an
        ill-conditioned basis (repeated eigenvalues) raises, or with ``strict``
        False gives ``None`` (the sweep is then summed by Taylor series)."""
        if self._modal is None:
            lam, V = np.linalg.eig(self.A)
            cond = np.linalg.cond(V)
            self._modal = (lam, V, np.linalg.inv(V)) if cond < 1e8 else cond
        if isinstance(self._modal, tuple):
            return self._modal
        if not strict:
            return None
        raise SimulationError(f"solver='exact': {what}: a swept sine drives a mode with "
                              f"repeated eigenvalues (eigenvector condition "
                              f"{self._modal:.2g}); its Taylor form needs guards affine in "
                              "y and y' and a grid step where the Taylor propagator "
                              "applies; use solver='ida'")


def _faddeeva_erf_diff(lam, tau, alpha, beta, phi):
    """``int_0^tau exp(lam (tau - s) + i (alpha s^2 + beta s + phi)) ds``.

    ``lam`` (modes,), ``tau`` (points,) -> (points, modes) complex; ``alpha != 0``.
    Completing the square: ``a = i alpha``, ``b = i beta - lam``, ``s0 = -b / 2a``,
    ``g = sqrt(-a)``, ``u(s) = g (s - s0)``; the integral is
    ``sqrt(pi) / (2 g) exp(K) (erf(u(tau)) - erf(u(0)))`` with
    ``exp(K - u(s)^2) = exp(lam (tau - s) + i theta(s))``, and each erf is written
    with the bounded Faddeeva function.
    """
    lam = np.asarray(lam, complex)[None, :]
    tau = np.asarray(tau, float)[:, None]
    a = 1j * alpha
    b = 1j * beta - lam
    s0 = -b / (2 * a)
    g = np.sqrt(-a + 0j)
    u0 = -g * s0
    u1 = g * (tau - s0)
    sg0 = np.where(u0.real >= 0, 1.0, -1.0)
    sg1 = np.where(u1.real >= 0, 1.0, -1.0)
    theta1 = alpha * tau * tau + beta * tau + phi
    term0 = sg0 * np.exp(lam * tau + 1j * phi) * wofz(1j * sg0 * u0)
    term1 = sg1 * np.exp(1j * theta1) * wofz(1j * sg1 * u1)
    out = term0 - term1
    jump = sg1 != sg0
    if np.any(jump):
        # exp(K) at the instant s* where Re u = 0 (inside [0, tau] when the signs
        # differ): |exp(K)| <= exp(Re lam (tau - s*)), no overflow
        sstar = (g * s0).real / g.real
        us = g * (sstar - s0)
        K = lam * (tau - sstar) + 1j * (alpha * sstar ** 2 + beta * sstar + phi) + us * us
        out = out + np.where(jump, (sg1 - sg0) * np.exp(np.where(jump, K, 0.0)), 0.0)
    return math.sqrt(math.pi) / (2 * g) * out


def _phase_series(a, K):
    """``M`` (K + 1, K + 1) with ``exp(i (b s + a s^2)) = sum_j c_j(b) s^j + O(s^(K+1))``
    and ``c_j(b) = sum_m M[m, j] b^m``: ``c_0 = 1``, ``c_1 = i b``, ``(j + 1) c_(j+1) =
    i (b c_j + 2 a c_(j-1))`` (from ``E' = i (b + 2 a s) E``)."""
    M = np.zeros((K + 1, K + 1), complex)
    M[0, 0] = 1.0
    for j in range(K):
        M[1:, j + 1] = 1j * M[:-1, j] / (j + 1)
        if j:
            M[:, j + 1] += 2j * a * M[:, j - 1] / (j + 1)
    return M


def _horner(rc, x):
    """Value and derivative at ``x`` of the polynomial of reversed coefficients ``rc``."""
    v = dv = 0.0
    for c in rc:
        dv = dv * x + v
        v = v * x + c
    return v, dv


def _reduction(mode, t, y, yp, p):
    """The mode's :class:`_Reduction` for its Jacobian at (t, y, y') (cached by value).

    A linear mode's Jacobian depends on ``p`` alone (constant coefficients), so the
    reduction is also cached by ``p``: a restart then evaluates no Jacobian."""
    cache = _cache(mode)
    pkey = ("red", p.tobytes())
    red = cache.get(pkey)
    if red is not None:
        return red
    jy, jyp = np.zeros(mode.nnz), np.zeros(mode.nnz)
    mode.jacobian_parts(t, np.asarray(y, float), np.asarray(yp, float), p, jy, jyp)
    key = (jy.tobytes(), jyp.tobytes())
    red = cache.get(key)
    if red is None:
        red = cache[key] = _Reduction(mode, jy, jyp)
    cache[pkey] = red
    return red


def _offsets(mode, t, y, yp, p):
    """``c(t)`` of a linear mode (its residual at y = y' = 0)."""
    c = np.zeros(mode.n)
    if mode.offset_index.size:
        vals = np.zeros(mode.offset_index.size)
        mode.offset_fn(t, y, yp, p, vals)
        c[mode.offset_index] = vals
    return c


def _forcing(mode, t, y, yp, p):
    """``c(t)`` and ``c'(t)`` of a linear mode (its residual at y = y' = 0, and dF/dt)."""
    c = _offsets(mode, t, y, yp, p)
    dc = np.zeros(mode.n)
    mode.dFdt(t, y, yp, p, dc)
    return c, dc


def _reinit_data(mode, t, y, yp, p):
    """``(reduction, M^-1 c, (M^-1 c')[z])`` of a linear mode at ``p`` for
    :meth:`ExactSolver.reinitialize` (cached by ``p``); both products ``None``
    when the forcing depends on time (evaluated at each instant instead).  Without
    ``t`` in the offsets no equation has ``t`` (the Jacobian of a linear mode is
    free of it), so ``c`` is the same at every instant and ``c' = 0``."""
    cache = _cache(mode)
    key = ("reinit", p.tobytes())
    entry = cache.get(key)
    if entry is None:
        red = _reduction(mode, t, y, yp, p)
        if mode.offset_varies:
            entry = (red, None, None)
        else:
            c, dc = _forcing(mode, t, y, yp, p)
            entry = (red, red.Minv.dot(c), red.Minv.dot(dc)[red.nx:])
        cache[key] = entry
    return entry


def _constant_generators(mats):
    """The generators' part of ``w0`` when it is the same at every start (no sines,
    no ramps: the constant ``1`` and nothing else), else ``None``."""
    if len(mats["_sines"]) or mats["_degree"]:
        return None
    g0 = np.zeros(mats["N"] - mats["nx"])
    g0[0] = 1.0
    return g0


class ExactSolver(Integrator):
    """Closed-form integration of one linear mode (see the module docstring)."""

    name = "exact"
    label = "the exact solver"
    needs_extremum_check = False
    #: roots are exact: the loop does not project the state onto the guard surface
    needs_projection = False
    interpolates_behind_root = True
    #: tolerances do not enter the closed form (only the loop's guard bands)
    uses_scale = False
    _sweep_fast = True
    """Sweeps on modes with affine guards take the Taylor path (:meth:`_grid_sweeps`);
    False (private, for benchmarks) restores the ladder path of refinement rounds."""
    _use_kernel = True
    """Regular sweep windows through the compiled kernel where there is one
    (:mod:`vibrolib.solvers.exact_kernel`); False (private: tests, benchmarks) keeps
    the numpy path."""
    _use_poly_kernel = True
    """(With the kernel) candidates refined by its compiled :meth:`_poly_root`;
    False (private: tests) by the Python one."""

    def __init__(self, mode, p, rtol, atol, linear_solver="auto", max_step=0.0,
                 first_step=0.0):
        super().__init__(mode, p, rtol, atol, linear_solver, max_step, first_step)
        self.lf = linear_form(mode)        # refuses a non-linear mode, naming the equation
        self.max_step = float(max_step)
        self.n = mode.n
        self.m = len(mode.guards)
        self.dirs = np.array(mode.directions, dtype=float)
        garr = getattr(mode, "_exact_guard_array", None)
        if garr is None and self.m:
            garr = mode._exact_guard_array = array_function(mode.refs, mode.guard_exprs,
                                                             "guards_on_grid")
        self.garr = garr
        self.affine = affine_guards(mode) if self.m else None
        self.fast = False
        self._jy = np.zeros(mode.nnz)
        self._jyp = np.zeros(mode.nnz)
        self._gbuf = np.zeros(self.m)
        self.cache = _cache(mode)
        self._mats = None           # the matrices copied into the attributes last
        # the compiled sweep window (exact_kernel, built on first use) unless
        # VIBROLIB_COMPILE=0 now, whatever an earlier run cached
        self._compiled = cbuild.disabled_reason() is None

    @classmethod
    def check_model(cls, model):
        """Refuse, before the run, a network with a non-linear equation or forcing
        (symbolic, once per model)."""
        if not getattr(model, "_exact_checked", False):
            from ..assembly.linear import check_model
            check_model(model)
            model._exact_checked = True

    @staticmethod
    def reinitialize(mode, t, y, yp, p, rtol, atol):
        """Exact consistent values of a linear mode, the states ``x`` held:
        ``[x'; z] = -M^-1 (Jy[:, x] x + c(t))``, ``z' = Pz x' - (M^-1 c'(t))[z]``."""
        if not mode.linear or mode.n == 0:
            return Integrator.reinitialize(mode, t, y, yp, p, rtol, atol)
        y = np.array(y, dtype=float)
        yp = np.asarray(yp, dtype=float)        # (copied below where it is written)
        red, Mc, Mdc = _reinit_data(mode, t, y, yp, p)
        varies = Mc is None
        if varies:          # forcing in time: c(t) at this instant
            Mc = red.Minv.dot(_offsets(mode, t, y, yp, p))
        # (ndarray.dot: the same BLAS product as ``@`` at a quarter of its call cost)
        if red.all_dif:     # every unknown a state (scene A): y' = L x - M^-1 c
            return y, red.L.dot(y) - Mc
        if varies:          # c'(t), for the algebraic unknowns' derivatives
            dc = np.zeros(mode.n)
            mode.dFdt(t, y, yp, p, dc)
            Mdc = red.Minv.dot(dc)[red.nx:]
        yp = yp.copy()
        sol = red.L.dot(y[red.dif]) - Mc
        xp = sol[:red.nx]
        y[red.alg] = sol[red.nx:]
        yp[red.dif] = xp
        yp[red.alg] = red.Pz.dot(xp) - Mdc
        return y, yp

    @staticmethod
    def impulse_jump(mode, t, y, yp, p, impulses):
        """The momentum balance ``M [dx; Lambda] = -dF/du I`` solved with the cached
        inverse of ``M`` (positions do not jump)."""
        if not mode.linear or mode.n == 0:
            return Integrator.impulse_jump(mode, t, y, yp, p, impulses)
        red = _reduction(mode, t, y, yp, p)
        rhs = np.zeros(mode.n)
        col = np.zeros(mode.n)
        for u, magnitude in impulses.items():
            mode.impulse_fns[u](t, y, yp, p, col)
            rhs -= col * magnitude
        dy = np.zeros(mode.n)
        dy[red.dif] = red.Minv.dot(rhs)[:red.nx]
        return dy

    # -- set-up at every restart ---------------------------------------------------
    def start(self, t0, y0, yp0, scale=None):
        mode, p = self.mode, self.p
        y0 = np.asarray(y0, float)
        # one look-up for the reduction and the matrices of the mode at p (inputs
        # change only at time events, so few values of p recur)
        key = ("start", p.tobytes(), self._sweep_fast)
        entry = self.cache.get(key)
        if entry is None:
            red = _reduction(mode, t0, y0, np.asarray(yp0, float), p)
            mats = self.cache.get((id(red), key[1], key[2]))
            if mats is None:
                mats = self.cache[(id(red), key[1], key[2])] = self._matrices(red, p)
            entry = self.cache[key] = (red, mats, _constant_generators(mats))
        red, mats, g_const = entry
        self.red = red
        if mats is not self._mats:
            # (nothing else assigns these attributes: the same matrices as at the
            # last start need not be copied in again)
            self.__dict__.update(mats)
            self._mats = mats
        self.t0 = t0 = float(t0)
        x0 = y0 if red.all_dif else y0[red.dif]
        if g_const is not None:         # no sines, no ramps: [1, 0, ...]
            self.w0 = np.concatenate([x0, g_const])
        else:
            g0 = np.zeros(self.N - self.nx)
            g0[0] = 1.0
            for k, (a, w, ph) in enumerate(self._sines):
                g0[1 + 2 * k], g0[2 + 2 * k] = math.sin(w * t0 + ph), math.cos(w * t0 + ph)
            # the ramps' chain t^j / j! at the start (absolute time: the matrices stay
            # those of p alone, and t = t0 + tau is carried exactly by the chain)
            i0 = 1 + 2 * len(self._sines)
            for j in range(1, self._degree + 1):
                g0[i0 + j - 1] = g0[i0 + j - 2] * t0 / j if j > 1 else t0
            self.w0 = np.concatenate([x0, g0])
        # sweeps, in local time tau = t - t0: sin(alpha tau^2 + beta tau + phi)
        self.sweeps = [(ex, ez, al, be + 2 * al * t0,
                        math.fmod(al * t0 * t0 + be * t0 + ph, 2 * math.pi), lam, V, coef)
                       for ex, ez, al, be, ph, lam, V, coef in self._sweeps] \
            if self._sweeps else []
        self.tcur = self.t0
        self._front, self._wfront, self._root = 0.0, self.w0, None   # scan frontier
        self._xfront = np.zeros(self.nx)        # the sweeps' response there
        self.first_window = True
        self._window = WINDOW   # intervals of the next window (grows while none has a root)
        self.history = []       # (taus, W, h, ladder) of every window of this segment

    def _matrices(self, red, p):
        """Everything of a start that depends on the mode's matrices and ``p`` only
        (cached: inputs change only at time events, so few combinations recur)."""
        mode, nx, n = self.mode, red.nx, self.n
        c0, sines, sweeps = self.lf.values(p)
        ns = sines.shape[0]
        # the chain reaches the highest power of t in the forcing or in a guard
        deg = max(self.lf.degree, getattr(self.affine, "degree", 0) if self.affine else 0)
        ng = 1 + 2 * ns + deg
        G = np.zeros((n, ng))
        G[:, 0] = c0
        S = np.zeros((ng, ng))
        omegas = [red.omega_max]
        for k, (a, w, ph) in enumerate(sines):
            i = 1 + 2 * k
            G[self.lf.sine_rows[k], i] += a
            S[i, i + 1], S[i + 1, i] = w, -w
            omegas.append(abs(w))
        if deg:
            # ramps: generators u_j = t^j / j! after the sines, a nilpotent Jordan
            # chain u_j' = u_(j-1) ending at the constant u_0 = 1 (index 0)
            i0 = 1 + 2 * ns
            G[:, i0:i0 + self.lf.degree] = self.lf.ramps(p) * np.array(
                [math.factorial(j) for j in range(1, self.lf.degree + 1)])
            for j in range(deg):
                S[i0 + j, i0 + j - 1 if j else 0] = 1.0
        H = -red.Minv @ G
        Qx, Qz = H[:nx], H[nx:]
        N = nx + ng
        aug = np.zeros((N, N))
        aug[:nx, :nx] = red.A
        aug[:nx, nx:] = Qx
        aug[nx:, nx:] = S
        swp = []
        label = mode.model.mode_label(mode.key)
        # the sweeps' fast path (affine guards) can do without an eigenvector basis
        taylor_ok = (self.affine is not None or not self.m) and self._sweep_fast
        for k, (a, al, be, ph) in enumerate(sweeps):
            e = -red.Minv[:, self.lf.sweep_rows[k]] * a
            if al == 0:
                raise ParameterError("solver='exact': a sweep of rate 0 (use a Sine)")
            modal = red.modal(label, strict=not taylor_ok)
            if modal is None:       # repeated eigenvalues: summed by Taylor series
                swp.append((e[:nx], e[nx:], al, be, ph, None, None, None))
            else:
                lam, V, Vinv = modal
                swp.append((e[:nx], e[nx:], al, be, ph, lam, V, Vinv @ e[:nx]))
        # fastest rate of Aug (the sweeps are evaluated in closed form apart)
        rho = max([float(np.max(np.abs(red.lam))) if red.lam.size else 0.0] + omegas)
        # y = Cy w, y' = Cyp w, y'' = Cypp w (without the sweeps' parts)
        Cy, Cyp = np.zeros((n, N)), np.zeros((n, N))
        Cy[red.dif, :nx] = np.eye(nx)
        Cy[red.alg, :nx], Cy[red.alg, nx:] = red.Pz, Qz
        Cyp[red.dif] = aug[:nx]
        Cyp[red.alg] = Cy[red.alg] @ aug
        out = dict(Qx=Qx, Qz=Qz, S=S, aug=aug, nx=nx, N=N, omegas=omegas, Cy=Cy, Cyp=Cyp,
                   Cypp=Cyp @ aug, Ey=Cy[:, :nx], key=aug.tobytes(), _sines=sines.copy(),
                   _degree=deg,
                   Cy_both=np.vstack([Cy, Cyp]).T.copy(),
                   _sweeps=swp, _taylor_span=1e-4 / rho if rho > 0 else math.inf)
        # the grid step of a mode without sweeps does not depend on the stop
        omega = max(omegas)
        h = (2 * math.pi / omega / GRID_PER_PERIOD if omega > 0 else
             1.0 / red.slow if red.slow > 0 else 0.0)
        out["_ramp_norm"] = 0.0
        if deg:
            # a ramp's response is a polynomial with extrema of its own, at instants no
            # eigenvalue tells: a step where the Taylor propagators apply (balanced
            # 1-norm of Aug h at most 2), so that every interval is a polynomial whose
            # largest value is bounded (:meth:`_scan_fast`); with sweeps the cap is
            # applied in :meth:`_grid_step`
            B = matrix_balance(aug, permute=False, separate=True)[0]
            norm = out["_ramp_norm"] = float(np.abs(B).sum(axis=0).max())
            if norm > 0 and not swp:
                h = min(h, 2.0 / norm) if h > 0 else 2.0 / norm
        out["_h_fixed"] = 2.0 ** math.floor(math.log2(h)) if h > 0 and not swp else 0.0
        # affine guards, no sweeps: guard = gw . w + gc, its rate = gw_rate . w
        # guards affine in y, y' and polynomial in t up to the ramps' degree
        affine_ok = self.affine is not None and getattr(self.affine, "degree", 0) <= deg
        out["fast"] = affine_ok and not swp
        # affine guards with sweeps: the same plus the sweeps' parts (_grid_sweeps)
        out["fsw"] = taylor_ok and bool(swp) and (affine_ok or not self.m)
        out["chain"] = any(sw[5] is None for sw in swp)
        out["aug_norm"] = (float(np.abs(matrix_balance(aug, permute=False, separate=True)[0])
                                 .sum(axis=0).max()) if out["chain"] else 0.0)
        if swp:
            # [y, y'] = [w, x_sw, (sigma, sigma') per sweep] @ Mys
            Ey = Cy[:, :nx]
            blocks = [np.hstack([Cy.T, Cyp.T]), np.hstack([Ey.T, (Ey @ red.A).T])]
            for ex, ez, *_ in swp:
                ey = np.zeros(n)
                ey[red.alg] = ez
                blocks += [np.concatenate([ey, Ey @ ex])[None, :],
                           np.concatenate([np.zeros(n), ey])[None, :]]
            out["Mys"] = np.vstack(blocks)
        out["swtay"] = {}
        if (out["fast"] or out["fsw"]) and self.affine is not None:
            rows = self.affine(p)
            gw = rows[:, :n] @ Cy + rows[:, n:2 * n] @ Cyp
            for j in range(1, rows.shape[1] - 2 * n):
                # a guard's b_j t^j on the ramps' chain, u_j = t^j / j!
                gw[:, nx + 2 * ns + j] += rows[:, 2 * n + j] * math.factorial(j)
            out.update(gw=gw, gc=rows[:, 2 * n], gw_rate=gw @ aug,
                       gw_both=np.vstack([gw, gw @ aug]),
                       gw_three=np.vstack([gw, gw @ aug, gw @ aug @ aug]), gq={},
                       gwd_both=(self.dirs[:, None] * np.vstack([gw, gw @ aug]).reshape(
                           2, self.m, -1)).reshape(2 * self.m, -1).T.copy())
            # the constant generator (w[nx] = 1 exactly: its row of Aug is zero, so
            # of every propagator too) carries the guards' constant parts
            out["gwd_both"][nx, :self.m] += self.dirs * rows[:, 2 * n]
        if out["fsw"] and self.affine is not None:
            # guard = gw . w + gc + gx . x_sw + sum (gs sigma + gsp sigma'), from
            # y = Cy w + Ey x_sw + ey sigma, y' = Cyp w + Ey (A x_sw + ex sigma) + ey sigma'
            ry, ryp = rows[:, :n], rows[:, n:2 * n]
            Ey = Cy[:, :nx]
            out["gx"] = ry @ Ey + ryp @ Ey @ red.A
            out["gs"], out["gsp"] = [], []
            for ex, ez, *_ in swp:
                ey = np.zeros(n)
                ey[red.alg] = ez
                out["gs"].append(ryp @ (Ey @ ex) + ry @ ey)
                out["gsp"].append(ryp @ ey)
            out["gx_e"] = [out["gx"] @ ex for ex, *_ in swp]
            out["gx_ae"] = [out["gx"] @ (red.A @ ex) for ex, *_ in swp]
            out["_leave_rows"] = [tuple(x.tolist() for x in rows) for rows in zip(
                out["gs"], out["gsp"], out["gx_e"], out["gx_ae"])]
        return out

    # -- closed form ------------------------------------------------------------------
    def _sweep(self, tau):
        """Sweep parts at local times ``tau``: x_sw, and sigma, sigma', sigma'' per sweep."""
        tau = np.atleast_1d(np.asarray(tau, float))
        xs = self._sweep_x(tau)
        sig = []
        for ex, ez, al, be, ph, *_ in self.sweeps:
            th = al * tau * tau + be * tau + ph
            dth = 2 * al * tau + be
            s, c = np.sin(th), np.cos(th)
            sig.append((s, dth * c, 2 * al * c - dth * dth * s))
        return xs, sig

    def _sweep_x(self, tau):
        """The sweeps' response ``x_sw`` at local times ``tau`` (points by nx): the
        Faddeeva closed form in modal coordinates, or (repeated eigenvalues) the
        Taylor series from the stored grid (:meth:`_chain_x`)."""
        if self.chain or (self.fsw and self.history):
            return self._chain_x(tau)
        return self._faddeeva_x(tau)

    def _faddeeva_x(self, tau):
        """``x_sw`` at ``tau`` by the Faddeeva closed form: with ``sin theta =
        Im exp(i theta)`` and the modes closed under conjugation (``A`` and ``e_x``
        real), ``x_sw = Im(V (J(lambda) coef))``, ``J`` the integral of
        :func:`_faddeeva_erf_diff`."""
        xs = np.zeros((tau.size, self.nx))
        for ex, ez, al, be, ph, lam, V, coef in self.sweeps:
            J = _faddeeva_erf_diff(lam, tau, al, be, ph)
            xs += ((J * coef[None, :]) @ V.T).imag
        return xs

    def _states(self, tau, W):
        """``y, y', y''`` (points by unknowns) from augmented states ``W`` at ``tau``."""
        Y, YP, YPP = W @ self.Cy.T, W @ self.Cyp.T, W @ self.Cypp.T
        if self.sweeps:
            xs, sig = self._sweep(tau)
            red = self.red
            xp = xs @ red.A.T
            for (ex, ez, *_), (s, ds, dds) in zip(self.sweeps, sig):
                xp = xp + s[:, None] * ex
            xpp = xp @ red.A.T
            for (ex, ez, *_), (s, ds, dds) in zip(self.sweeps, sig):
                xpp = xpp + ds[:, None] * ex
            Y = Y + xs @ self.Ey.T
            YP = YP + xp @ self.Ey.T
            YPP = YPP + xpp @ self.Ey.T
            for (ex, ez, *_), (s, ds, dds) in zip(self.sweeps, sig):
                ey = np.zeros(self.n)
                ey[red.alg] = ez
                Y = Y + s[:, None] * ey
                YP = YP + ds[:, None] * ey
                YPP = YPP + dds[:, None] * ey
        return Y, YP, YPP

    def _ys(self, tau, W):
        """``y, y'`` (points by unknowns) from augmented states ``W`` at ``tau``."""
        if self.sweeps and self.fsw:
            parts = [W, self._sweep_x(tau)]
            for ex, ez, al, be, ph, *_ in self.sweeps:
                th = al * tau * tau + be * tau + ph
                parts += [np.sin(th)[:, None], ((2 * al * tau + be) * np.cos(th))[:, None]]
            Z = np.hstack(parts) @ self.Mys
            return Z[:, :self.n], Z[:, self.n:]
        if self.sweeps:
            Y, YP, _ = self._states(tau, W)
            return Y, YP
        Z = W @ self.Cy_both
        return Z[:, :self.n], Z[:, self.n:]

    def _point(self, tau, w, rate=False):
        """Guard values at one local instant from its augmented state ``w`` (fast
        scalar path); with ``rate`` also their rates along the closed form."""
        t = self.t0 + tau
        if self.fast:
            self.nres += 1
            return self.gw @ w + self.gc, (self.gw_rate @ w if rate else None)
        if self.sweeps:
            Y, YP, YPP = self._states(np.array([tau]), w[None, :])
            y, yp, ypp = Y[0], YP[0], YPP[0]
        else:
            y, yp = self.Cy @ w, self.Cyp @ w
            ypp = self.Cypp @ w if rate else None
        g = self._gbuf
        self.mode.guard_fn(t, y, yp, self.p, g)
        self.nres += 1
        if not rate:
            return g.copy(), None
        eps = self._eps
        gp, gm = np.zeros(self.m), np.zeros(self.m)
        self.mode.guard_fn(t + eps, y + eps * yp, yp + eps * ypp, self.p, gp)
        self.mode.guard_fn(t - eps, y - eps * yp, yp - eps * ypp, self.p, gm)
        return g.copy(), (gp - gm) / (2 * eps)

    def _propagators(self, h):
        """Powers ``Phi^i`` (i = 0..WINDOW) of ``Phi = expm(Aug h)``, and the ladder
        ``E_m = expm(Aug h / 2^m) - I`` (m = 0..LADDER).

        ``E_LADDER`` is a third-order Taylor polynomial (``||Aug h / 2^60||`` is far
        below rounding), and ``E_(m-1) = 2 E_m + E_m^2`` doubles the step exactly:
        scaling and squaring carried on ``expm - I``, so that no digit of a short
        step is lost against the identity.  Cached per (matrix, h) on the mode.
        """
        key = (self.key, h)
        got = self.cache.get(key)
        if got is None:
            X = self.aug * (h / 2.0 ** LADDER)
            X2 = X @ X
            E = X + X2 / 2 + X2 @ X / 6
            ladder = [None] * (LADDER + 1)
            ladder[LADDER] = E
            for m in range(LADDER - 1, -1, -1):
                E = 2 * E + E @ E
                ladder[m] = E
            phi = np.eye(self.N) + ladder[0]
            powers = np.empty((WINDOW + 1, self.N, self.N))
            powers[0] = np.eye(self.N)
            for i in range(1, WINDOW + 1):
                powers[i] = powers[i - 1] @ phi
            got = self.cache[key] = (powers, np.array(ladder))
        return got

    def _advance(self, W, delta, h, ladder):
        """States ``W`` (points by N) advanced by ``0 <= delta < h`` each.

        The base-64 digits of ``delta / h`` pick one power of
        ``expm(Aug h / 64^l)`` per level ``l`` (tables built once per (matrix, h)
        from the ladder): nine batched products reach 2^-54 h.
        """
        tables = self._tables(h, ladder)
        W = np.array(W, dtype=float, ndmin=2)
        frac = np.array(delta, dtype=float, ndmin=1) / h
        scale = h
        for table in tables:
            if scale <= self._taylor_span:
                # the rest is shorter than the span where the degree-4 Taylor
                # polynomial of expm is exact to rounding
                rest = (frac * scale)[:, None]
                term, out = W, W.copy()
                for j in range(1, 5):
                    term = (term @ self.aug.T) * (rest / j)
                    out += term
                return out
            frac = frac * 64.0
            scale /= 64.0
            q = np.minimum(frac.astype(np.int64), 63)
            frac = frac - q
            if np.any(q):
                W = np.einsum("kij,kj->ki", table[q], W)
            if not np.any(frac > 0):
                break
        return W

    def _tables(self, h, ladder):
        key = (self.key, h, "tables")
        got = self.cache.get(key)
        if got is None:
            got = []
            eye = np.eye(self.N)
            for lvl in range(1, 10):
                step = eye + ladder[6 * lvl]
                table = np.empty((64, self.N, self.N))
                table[0] = eye
                for q in range(1, 64):
                    table[q] = table[q - 1] @ step
                got.append(table)
            self.cache[key] = got
        return got

    def _taylor(self, h):
        """``Q_j = (Aug h)^j / j!`` (j = 0..K) stacked as ``((K+1) N, N)``, or ``None``.

        On one grid interval ``w(tau_i + s h) = sum_j s^j Q_j w(tau_i)`` for ``s`` in
        [0, 1]: the state, and a guard affine in it, become polynomials in ``s``
        (all instants of an interval at once; roots refined on a scalar
        polynomial).  ``K`` is where the remainder ``theta^(K+1) / (K+1)! e^theta``
        (``theta`` the 1-norm of ``Aug h`` balanced by a diagonal similarity, so that
        units do not weigh) drops below ``1e-20``; ``None`` where ``theta > 2``
        (fast real decays longer than the grid step: the ladder is used there).
        Cached per (matrix, h) on the mode.
        """
        key = (self.key, h, "taylor")
        got = self.cache.get(key, False)
        if got is False:
            got = None
            B = matrix_balance(self.aug, permute=False, separate=True)[0]
            theta = float(np.abs(B).sum(axis=0).max()) * h
            if theta <= 2.0:
                X = self.aug * h
                terms = [np.eye(self.N)]
                bound = theta * math.exp(theta)     # remainder after the terms kept
                j = 0
                while bound > TAYLOR_TOL or j < 2:
                    j += 1
                    terms.append(terms[-1] @ X / j)
                    bound *= theta / (j + 1)
                Q = np.array(terms)
                got = (Q.reshape(-1, self.N), len(terms), Q.reshape(len(terms), -1))
            self.cache[key] = got
        return got

    def _grid_step(self, tau_end):
        if self._h_fixed:
            return self._h_fixed
        omega = max(self.omegas)
        for ex, ez, al, be, *_ in self.sweeps:
            omega = max(omega, abs(be), abs(be + 2 * al * tau_end))
        if omega > 0:
            h = 2 * math.pi / omega / GRID_PER_PERIOD
        elif self.red.slow > 0:
            h = 1.0 / self.red.slow
        else:
            h = max(tau_end - (self.tcur - self.t0), 1e-300) / 4
        if self.chain:
            # repeated eigenvalues under a sweep: only the Taylor path applies, so
            # the grid is short enough for it (a real decay faster than the sweep)
            h = min(h, 1.0 / self.aug_norm) if self.aug_norm > 0 else h
        if self._degree and self._ramp_norm > 0:
            # a ramp with a sweep: the same cap as without one (see _matrices), so that
            # every interval is a bounded polynomial and no rise-and-fall is missed
            h = min(h, 2.0 / self._ramp_norm)
        return 2.0 ** math.floor(math.log2(h))

    # -- guards -------------------------------------------------------------------------
    def _guards(self, tau, Y, YP, YPP):
        """Guard values and rates along the closed form (guards by points)."""
        t = self.t0 + tau
        eps = self._eps
        k = tau.size
        tt = np.concatenate([t, t + eps, t - eps])
        yy = np.vstack([Y, Y + eps * YP, Y - eps * YP]).T
        yyp = np.vstack([YP, YP + eps * YPP, YP - eps * YPP]).T
        g = self.garr(tt, yy, yyp, self.p)
        self.nres += 3 * k
        return g[:, :k], (g[:, k:2 * k] - g[:, 2 * k:]) / (2 * eps)

    # -- stepping -----------------------------------------------------------------------
    def step(self, tstop):
        """Advance to the first root before ``tstop`` (ROOT_RETURN), to ``tstop``
        (TSTOP_RETURN) or, with ``max_step``, by that much (SUCCESS).

        Without ``max_step`` one call scans window after window up to the first
        root or ``tstop``: one return per event.  After ``MAX_WINDOWS`` windows
        without a root it returns at the frontier (SUCCESS), so that the loop can
        check for an interrupt.  The guards are scanned one window ahead of what is
        returned (never past ``tstop``): short steps (``max_step``) are then served
        from the stored closed form without a new scan.
        """
        tstop = float(tstop)
        target = min(tstop, self.tcur + self.max_step) if self.max_step > 0 else tstop
        tau_stop, tau_target = tstop - self.t0, target - self.t0
        if self.first_window and self.offsets.any():
            hit = self._leaving_zero(self._grid_step(tau_stop))
            if hit is not None:
                self.first_window = False
                Y, YP = self._ys(np.array([0.0]), self.w0[None, :])
                return StepResult(self.t0, Y[0], YP[0], ROOT_RETURN, roots=hit)
        hist = self.history
        if len(hist) > 1:
            # only the windows of this advance are interpolated afterwards
            tau_cur = self.tcur - self.t0
            keep = 0
            while keep < len(hist) - 1 and hist[keep][0][-1] <= tau_cur:
                keep += 1
            if keep:
                del hist[:keep]
        windows = 0
        while True:
            if self._root is not None and self._root[0] <= tau_target:
                tau_r, w_r, flags = self._root
                self._root = None
                self.tcur = self.t0 + tau_r
                Y, YP = (self._ys_taylor(np.array([tau_r])) if self.history[-1][4] is not None
                         else self._ys(np.array([tau_r]), w_r[None, :]))
                return StepResult(self.tcur, Y[0], YP[0], ROOT_RETURN, roots=flags)
            if self._root is not None or self._front >= tau_target:
                ys, yps = self.interpolate_many([target])
                self.tcur = target
                status = TSTOP_RETURN if target >= tstop else SUCCESS
                return StepResult(target, ys[0], yps[0], status)
            if windows >= MAX_WINDOWS:
                tau_f = self._front
                self.tcur = self.t0 + tau_f
                Y, YP = self._ys(np.array([tau_f]), self._wfront[None, :])
                return StepResult(self.tcur, Y[0], YP[0], SUCCESS)
            windows += self._scan_window(tau_stop)

    def _from_grid(self, W, delta, h, ladder):
        """States ``W`` (points by N) advanced by ``0 <= delta <= h`` each: the Taylor
        propagators of :meth:`_taylor` where they apply, else :meth:`_advance`."""
        tay = self._taylor(h)
        if tay is None:
            return self._advance(W, delta, h, ladder)
        Qf, K1, Qnn = tay
        S = (np.asarray(delta, float) / h)[:, None] ** _POW[:K1]
        Phi = (S @ Qnn).reshape(S.shape[0], self.N, self.N)
        return np.matmul(Phi, W[:, :, None])[:, :, 0]

    def _scan_window(self, tau_stop):
        """Grid and scan of the next window from the frontier (``self._window``
        steps of ``h``, see :data:`WINDOW_GROWTH`, never past ``tau_stop``); stores
        the first root found.  Returns the window's length in blocks of ``WINDOW``
        intervals (at least 1)."""
        tau_a, w_a = self._front, self._wfront
        h = self._grid_step(tau_stop)
        span = self._window
        k = min(span, int(math.floor((tau_stop - tau_a) / h)))
        taus = tau_a + h * _STEPS[:k + 1]
        powers, ladder = self._propagators(h)
        N = self.N
        self._eps = 1e-4 * h
        sd = self._sweep_data(h) if self.fsw else None
        kern = None
        if sd is not None and self._use_kernel and self._compiled:
            # one kernel per thread: its buffers are written and read around each
            # call, and the sweep data are shared by every run of this mode and p
            kernels = sd.setdefault("kernels", {})
            kern = kernels.get(threading.get_ident(), False)
            if kern is False:
                kern = kernels[threading.get_ident()] = self._window_kernel(sd, powers)
        if (kern is not None and not (k < span and taus[-1] < tau_stop)
                and not (self.first_window and self.red.fast_max * h > 1.0)):
            # a regular window (no extra points, no stop) in one compiled call
            self.first_window = False
            return self._kernel_window(kern, taus, w_a, h, sd, ladder, k, span)
        W = np.empty((k + 1, N))
        W[0] = w_a
        flat = powers.reshape(-1, N)
        for i0 in range(0, max(k, 1), WINDOW):     # blocks of WINDOW intervals
            L = min(WINDOW, k - i0)
            W[i0:i0 + L + 1] = (flat[:(L + 1) * N] @ W[i0]).reshape(L + 1, N)
        regular = True          # taus are tau_a + i h (extra points or the stop: not)
        if self.first_window and self.red.fast.size:
            lam = self.red.fast[self.red.fast * h > 1.0]
            if lam.size:
                # every fast decay gets its points (two with critical or over-damping)
                pts = np.unique(np.outer(2.0 ** np.arange(-3, 6), 1.0 / lam).ravel())
                extra = pts[pts < h]
                if extra.size:
                    regular = False
                    base = np.clip(np.floor((extra - tau_a) / h).astype(int), 0, k)
                    We = self._advance(W[base], extra - taus[base], h, ladder)
                    taus = np.concatenate([taus, extra])
                    W = np.vstack([W, We])
                    order = np.argsort(taus, kind="stable")
                    taus, W = taus[order], W[order]
                    keep = np.concatenate([[True], np.diff(taus) > 0])
                    taus, W = taus[keep], W[keep]
        if k < span and taus[-1] < tau_stop:
            # the stop itself, from the last grid point (less than h before it)
            We = self._from_grid(W[-1:], [tau_stop - taus[-1]], h, ladder)
            regular = False
            taus = np.append(taus, tau_stop)
            W = np.vstack([W, We])
        self.first_window = False
        if self.chain and sd is None:
            raise SimulationError(
                f"solver='exact': {self.mode.model.mode_label(self.mode.key)}: a swept "
                "sine drives a mode with repeated eigenvalues and the Taylor propagator "
                f"does not apply at the grid step {h:.3g} s (a real decay faster than the "
                "grid); use solver='ida'")
        XS = None
        memo = {}
        if sd is not None:
            # z = [w, x_sw, sigma's coefficients] at every grid point, once per window:
            # the scan, the root and the outputs read their rows
            memo["Z"] = self._grid_sweeps(taus, W, h, sd, regular)
            XS = memo["Z"][:, N:N + self.nx]
        entry = (taus, W, h, ladder, XS, memo)
        self.history.append(entry)
        found = None
        if self.m:
            if sd is not None:
                # the guards' polynomials on every interval (their values and rates
                # at the grid points are the first two coefficients)
                found = self._scan_fast(taus, W, h, None,
                                        coefs=self._sweep_coefs(memo["Z"], sd),
                                        terms=(memo["Z"], sd["C"][:, :self.m], self.gc))
            else:
                tay = self._taylor(h) if self.fast else None
                found = (self._scan_fast(taus, W, h, tay) if tay is not None
                         else self._scan(taus, W, h, ladder))
        self._advance_front(found, taus, W, XS, k, span)
        return max(1, -(-k // WINDOW))

    def _advance_front(self, found, taus, W, XS, k, span):
        """The scan frontier after a window: at its root, or at its end (the next
        window then twice as long, see :data:`WINDOW_GROWTH`)."""
        if found is not None:
            self._root = found
            self._front, self._wfront = found[0], found[1]
            self._xfront = None         # at the root: from the window if asked for
        else:
            if k == span:
                self._window = min(2 * span, WINDOW * WINDOW_GROWTH)
            self._front, self._wfront = float(taus[-1]), W[-1]
            if XS is not None:
                self._xfront = XS[-1]

    def _window_kernel(self, sd, powers):
        """The compiled window of :mod:`vibrolib.solvers.exact_kernel` for this
        (mode, ``h``), or ``None`` (no compiler, ``_use_kernel`` False, guards not
        affine, or matrices larger than its buffers)."""
        if not self.m or self.affine is None or self.chain:
            return None
        fn = exact_kernel.kernel()
        if fn is None or max(self.N, self.nx) > exact_kernel.LIMIT:
            return None
        return exact_kernel.WindowKernel(fn, self.N, self.nx, self.m, sd, powers,
                                         self.gc, self.sweeps, WINDOW, _SAMPLES, _CURV,
                                         self.dirs, self._degree)

    def _kernel_window(self, kern, taus, w_a, h, sd, ladder, k, span):
        """:meth:`_scan_window` of a regular window (``taus[0] + i h``) with the
        compiled kernel: the same rows ``z`` and guards' polynomials as
        :meth:`_grid_sweeps` and :meth:`_sweep_coefs` (to rounding) and the same
        screen as :meth:`_scan_fast`, one call; the window ends with the first chunk
        of rows that holds a candidate (:class:`exact_kernel.WindowKernel`)."""
        ta = float(taus[0])
        phase = []
        for ex, ez, al, be, ph, *_ in self.sweeps:
            phase += [al * ta * ta + be * ta + ph, 2 * al * ta + be]
        if self._xfront is None:
            self._xfront = self._chain_x(np.array([ta]))[0]
        n_done, Z, coefs, rel_rows, cand = kern(k, h, phase, w_a, self._xfront,
                                                self.offsets)
        if n_done < k:
            taus = taus[:n_done + 1]
        N = self.N
        W = Z[:, :N]
        XS = Z[:, N:N + self.nx]
        self.history.append((taus, W, h, ladder, XS, {"Z": Z}))
        found = self._scan_screened(taus, W, h, coefs, (Z, sd["C"][:, :self.m], self.gc),
                                    rel_rows, cand, kern)
        # (a window cut short at a candidate that was no root is not grown after)
        self._advance_front(found, taus, W, XS, n_done, span)
        return max(1, -(-n_done // WINDOW))

    # -- sweeps on the Taylor polynomials -----------------------------------------------
    def _sweep_data(self, h):
        """Taylor data of the sweeps on a grid interval of length ``h`` (cached per
        ``h`` with the mode's matrices), or ``None`` where :meth:`_taylor` does not
        apply.

        With ``s = (tau - tau_i) / h`` in [0, 1] and ``sigma(s) = sum_l sigma_l s^l``
        (:meth:`_sigma_coefs`), the response ``x_sw(s) = sum_j s^j X_j`` obeys
        ``dx_sw/ds = h (A x_sw + e_x sigma)``, so ``X_(j+1) = h (A X_j + e_x
        sigma_j) / (j + 1)``: ``X_j = P_j X_0 + R_j sigma`` with ``P_j = (A h)^j / j!``
        and ``R_j[:, l] = h^(j-l) A^(j-1-l) e_x l! / j!`` (``l < j``).  ``K`` terms,
        where the remainder bound of :meth:`_taylor` holds for the 1-norm of ``Aug h``
        plus the sweep's phase advance over the interval (at most ``2 pi / 16``, the
        grid rule, and ``2 |alpha| h^2``).  ``C``: the guards' coefficients from
        ``z = [w, x_sw, sigma of each sweep]``, ``C[z, j, k]`` (:meth:`_sweep_coefs`).
        """
        got = self.swtay.get(h, False)
        if got is not False:
            return got
        tay = self._taylor(h)
        got = None
        if tay is not None:
            Qf, K1, _ = tay
            nx, N, m = self.nx, self.N, self.m
            B = matrix_balance(self.aug, permute=False, separate=True)[0]
            theta = float(np.abs(B).sum(axis=0).max()) * h
            theta += (2 * math.pi / GRID_PER_PERIOD
                      + 2 * max(abs(sw[2]) for sw in self.sweeps) * h * h)
            bound, j = theta * math.exp(theta), 0
            while bound > TAYLOR_TOL or j < 2:
                j += 1
                bound *= theta / (j + 1)
            K = max(j + 1, K1)
            Ah = self.red.A * h
            P = [np.eye(nx)]
            for j in range(1, K):
                P.append(P[-1] @ Ah / j)
            P = np.array(P)
            R = []
            for ex, *_ in self.sweeps:
                Rq = np.zeros((K, nx, K + 1))
                for l in range(K - 1):
                    v = h * ex / (l + 1)
                    Rq[l + 1, :, l] = v
                    for j in range(l + 1, K - 1):
                        v = Ah @ v / (j + 1)
                        Rq[j + 1, :, l] = v
                R.append(Rq)
            PhiA = P.sum(axis=0)
            # Gauss-Legendre on [0, 1]: error ~ (n!)^4 / ((2n+1) (2n)!^3) theta^(2n)
            nq = 4
            while (math.factorial(nq) ** 4 / ((2 * nq + 1) * math.factorial(2 * nq) ** 3)
                   * max(theta, 1.0) ** (2 * nq) > TAYLOR_TOL):
                nq += 1
            x, wq = np.polynomial.legendre.leggauss(nq)
            nodes, wq = (x + 1) / 2, wq / 2
            # expm(A h (1 - r)) = sum_j (1 - r)^j P_j
            Er = np.einsum("qj,jab->qab", (1 - nodes)[:, None] ** _POW[:K], P)
            V = [(wq[:, None] * h) * (Er @ ex) for ex, *_ in self.sweeps]   # (nq, nx)
            PA = np.empty((WINDOW + 1, nx, nx))
            PA[0] = np.eye(nx)
            for i in range(1, WINDOW + 1):
                PA[i] = PA[i - 1] @ PhiA
            # T[i, l] = Phi_A^(i - l) for l <= i (X_(i+1) gets b_l through it), else 0
            idx = np.arange(WINDOW)[:, None] - np.arange(WINDOW)[None, :]
            T = np.where((idx >= 0)[:, :, None, None], PA[np.maximum(idx, 0)], 0.0)
            T = T.transpose(0, 2, 1, 3).reshape(WINDOW * nx, WINDOW * nx)
            M = [_phase_series(sw[2] * h * h, K) for sw in self.sweeps]
            # a regular window's offsets from its first instant: the grid points and
            # the quadrature nodes after each (_grid_sweeps)
            U1 = (h * _STEPS)[:, None] + np.concatenate([[0.0], nodes * h])[None, :]
            got = dict(K=K, P=P, R=R, PhiA=PhiA, nodes=nodes, V=V, PA=PA, T=T, M=M,
                       Mri=[np.stack([Mq.real, Mq.imag], 1).reshape(2 * K + 2, K + 1)
                            for Mq in M], U1=U1,
                       U2=[sw[2] * U1 * U1 for sw in self.sweeps],
                       D2=[2 * sw[2] * h * _STEPS for sw in self.sweeps],
                       PRf=np.concatenate([P] + R, axis=2).reshape(K, -1))
            # [y, y'](s) = sum_j s^j z Y_j, z = [w, x_sw, sigma per sweep]:
            # y = Cy w + Ey x_sw + ey sigma, y' = Cyp w + Ey A x_sw + Ey e_x sigma + ey sigma'
            n = self.n
            Q = Qf.reshape(K1, N, N)
            Ey = self.Cy[:, :nx]
            EA = Ey @ self.red.A
            Yw = np.zeros((N, K, 2 * n))
            Yw[:, :K1, :n] = np.einsum("ar,jrc->cja", self.Cy, Q)
            Yw[:, :K1, n:] = np.einsum("ar,jrc->cja", self.Cyp, Q)
            Yx = np.concatenate([np.einsum("ar,jrc->cja", Ey, P),
                                 np.einsum("ar,jrc->cja", EA, P)], axis=2)
            blocks = [Yw, Yx]
            for (ex, ez, *_), Rq in zip(self.sweeps, R):
                ey = np.zeros(n)
                ey[self.red.alg] = ez
                Ys = np.concatenate([np.einsum("ar,jrl->lja", Ey, Rq),
                                     np.einsum("ar,jrl->lja", EA, Rq)], axis=2)
                for j in range(K):
                    Ys[j, j, :n] += ey
                    Ys[j, j, n:] += Ey @ ex
                    Ys[j + 1, j, n:] += ey * (j + 1) / h
                blocks.append(Ys)
            Yt = np.concatenate(blocks, axis=0)
            got["Y"] = Yt.reshape(Yt.shape[0], K * 2 * n)
            # the root's (y, y', w) in one product: Y and the augmented state's
            # coefficients w(s) = sum_j s^j Q_j w
            Yr = np.zeros((Yt.shape[0], K, 2 * n + N))
            Yr[:, :, :2 * n] = Yt
            Yr[:N, :K1, 2 * n:] = Q.transpose(2, 0, 1)
            got["Yr"] = Yr.reshape(Yt.shape[0], K * (2 * n + N))
            if m:
                Q = Qf.reshape(K1, N, N)
                blocks = [np.zeros((N, K, m)), np.einsum("jrc,kr->cjk", P, self.gx)]
                blocks[0][:, :K1] = np.einsum("jrc,kr->cjk", Q, self.gw)
                for Rq, gs, gsp in zip(R, self.gs, self.gsp):
                    Cs = np.einsum("jrl,kr->ljk", Rq, self.gx)
                    for j in range(K):
                        Cs[j, j] += gs                  # sigma itself
                        Cs[j + 1, j] += gsp * (j + 1) / h   # sigma' = (d/ds) sigma / h
                    blocks.append(Cs)
                C = np.concatenate(blocks, axis=0)
                got["C"] = C.reshape(C.shape[0], K * m)
        self.swtay[h] = got
        return got

    def _sigma_coefs(self, taus, h, sd, trig=None):
        """Per sweep, the Taylor coefficients in ``s`` (points, K + 1) of
        ``sin theta(tau_i + s h)`` at each ``tau_i``: ``exp(i theta) = exp(i theta_i)
        c(b)``, ``b = theta'(tau_i) h``, where ``c_j(b) = sum_m M[j, m] b^m`` are the
        coefficients of ``exp(i (b s + a s^2))`` (``a = alpha h^2``, ``M`` from
        :meth:`_sweep_data`).  ``trig``: per sweep ``(sin theta, cos theta,
        theta')`` at ``taus`` if already computed."""
        taus = np.asarray(taus, float)
        K1 = sd["K"] + 1
        out = []
        for q, ((ex, ez, al, be, ph, *_), M) in enumerate(zip(self.sweeps, sd["M"])):
            if trig is None:
                th = al * taus * taus + be * taus + ph
                sn, cs, dth = np.sin(th), np.cos(th), 2 * al * taus + be
            else:
                sn, cs, dth = trig[q]
            # Im(exp(i theta) c) = sin theta Re c + cos theta Im c = sum_m (sin theta
            # b^m) Re M[m] + (cos theta b^m) Im M[m]: the powers times sin and cos by
            # doubling (U[m + 2^l] = U[m] b^(2^l)), then one product
            U = np.empty((K1, 2, taus.size))
            U[0, 0] = sn
            U[0, 1] = cs
            bp = dth * h
            have = 1
            while have < K1:
                take = min(have, K1 - have)
                np.multiply(U[:take], bp, out=U[have:have + take])
                have += take
                if have < K1:
                    bp = bp * bp
            # (a caller's own table may give only M: its real and imaginary parts then)
            Mri = sd["Mri"][q] if "Mri" in sd else np.stack([M.real, M.imag], 1).reshape(
                2 * K1, K1)
            out.append(U.reshape(2 * K1, taus.size).T @ Mri)
        return out

    def _window_sig(self, entry, idx):
        """:meth:`_sigma_coefs` at the grid points ``idx`` of a stored window (computed
        for all of its points by :meth:`_grid_sweeps`)."""
        Z = entry[5]["Z"][idx]
        i0 = self.N + self.nx
        K1 = (Z.shape[1] - i0) // len(self.sweeps)
        return [Z[:, i0 + q * K1:i0 + (q + 1) * K1] for q in range(len(self.sweeps))]

    def _grid_sweeps(self, taus, W, h, sd, regular=False):
        """The window's points as rows ``z = [w, x_sw, sigma's Taylor coefficients
        (:meth:`_sigma_coefs`) per sweep]``: the guards' polynomials (``z C``) and
        the outputs' (``z Y``) on the interval from each point.

        Over a full step ``X_(i+1) = Phi_A X_i + b_i`` with ``b_i = int_0^h
        expm(A (h - r)) e_x sigma(tau_i + r) dr`` by Gauss-Legendre quadrature
        (:meth:`_sweep_data`: an entire integrand of bounded rate, the rule's error
        far below rounding), summed from the frontier's value as the augmented
        state's powers are: ``X_i = Phi_A^i X_0 + sum_(l < i) Phi_A^(i-1-l) b_l``.
        Intervals shorter than ``h`` (the stop, the first window's extra points)
        use the Taylor series (:meth:`_chain_step`).  ``regular``: ``taus`` are
        ``taus[0] + i h`` (every interval full, nothing to test)."""
        n = taus.size - 1
        N, nx = self.N, self.nx
        K1 = sd["K"] + 1
        Z = np.empty((n + 1, N + nx + len(self.sweeps) * K1))
        Z[:, :N] = W
        b = None
        trig = []
        if regular:
            # theta(tau_a + u) = theta_a + theta'_a u + alpha u^2 on u = i h and
            # i h + (quadrature nodes), one sine for both (tables per h: _sweep_data)
            U1, U2s = sd["U1"][:n + 1], sd["U2"]
        else:
            tq = taus[:-1, None] + (sd["nodes"] * h)[None, :]
        for q, ((ex, ez, al, be, ph, *_), Vq) in enumerate(zip(self.sweeps, sd["V"])):
            if regular:
                ta = float(taus[0])
                th_a, dth_a = al * ta * ta + be * ta + ph, 2 * al * ta + be
                TH = dth_a * U1 + U2s[q][:n + 1]
                TH += th_a
                SN = np.sin(TH)
                sn, cs = SN[:, 0], np.cos(TH[:, 0])
                dth = dth_a + sd["D2"][q][:n + 1]
                bq = SN[:-1, 1:] @ Vq
            else:
                th = al * taus * taus + be * taus + ph
                dth = 2 * al * taus + be
                sn, cs = np.sin(th), np.cos(th)
                bq = np.sin(al * tq * tq + be * tq + ph) @ Vq
            trig.append((sn, cs, dth))
            b = bq if b is None else b + bq
        sig = self._sigma_coefs(taus, h, sd, trig)
        for q, S in enumerate(sig):
            Z[:, N + nx + q * K1:N + nx + (q + 1) * K1] = S
        X = Z[:, N:N + nx]
        if self._xfront is None:
            self._xfront = self._chain_x(np.array([taus[0]]))[0]
        X[0] = self._xfront
        if regular:
            lead = n
        else:
            L = np.diff(taus)
            full = np.abs(L - h) <= 1e-12 * h
            lead = n if full.all() else int(np.argmin(full))
        for i0 in range(0, lead, WINDOW):       # blocks of WINDOW intervals
            nb = min(WINDOW, lead - i0)
            k = nb * nx
            X[i0 + 1:i0 + nb + 1] = ((sd["T"][:k, :k] @ b[i0:i0 + nb].ravel()).reshape(nb, nx)
                                     + sd["PA"][1:nb + 1] @ X[i0])
        for i in range(lead, n):
            if full[i]:
                X[i + 1] = sd["PhiA"] @ X[i] + b[i]
            else:
                X[i + 1] = self._chain_step(X[i:i + 1], [S[i:i + 1] for S in sig],
                                            L[i:i + 1] / h, sd)[0]
        return Z

    def _chain_step(self, X0, sig, s, sd):
        """``x_sw`` at ``s`` (points,) of the grid interval from ``X0`` (points, nx)
        with the sweeps' coefficients ``sig`` there."""
        S = np.asarray(s, float)[:, None] ** _POW[:sd["K"]]
        z = np.concatenate([X0] + sig, axis=1)
        p = S.shape[0]
        return np.matmul((S @ sd["PRf"]).reshape(p, self.nx, -1), z[:, :, None])[:, :, 0]

    def _by_window(self, tau):
        """``(selection, window)`` pairs: which stored window of this segment holds
        each of the local times ``tau`` (the last one whose first instant is at or
        before it; all of them at once when every instant is in the last window)."""
        hist = self.history
        if len(hist) == 1 or tau.min() >= hist[-1][0][0]:
            yield slice(None), hist[-1]
            return
        starts = np.array([w[0][0] for w in hist])
        which = np.maximum(np.searchsorted(starts, tau, side="right") - 1, 0)
        for j in sorted(set(which.tolist())):
            yield np.flatnonzero(which == j), hist[j]

    def _chain_x(self, tau):
        """``x_sw`` at local times ``tau`` of this segment: the Taylor series from the
        stored grid point at or before each instant (the Faddeeva closed form in
        windows scanned without the Taylor data)."""
        tau = np.atleast_1d(np.asarray(tau, float))
        out = np.zeros((tau.size, self.nx))
        if not self.history:
            return out
        for sel, entry in self._by_window(tau):
            tg, _, hj, _, XS = entry[:5]
            if XS is None:
                out[sel] = self._faddeeva_x(tau[sel])
                continue
            i = np.maximum(np.searchsorted(tg, tau[sel], side="right") - 1, 0)
            s = np.maximum(tau[sel] - tg[i], 0.0) / hj
            out[sel] = self._chain_step(XS[i], self._window_sig(entry, i), s,
                                        self._sweep_data(hj))
        return out

    def _ys_taylor(self, tau):
        """``(y, y')`` at local times ``tau`` of this segment (windows scanned on the
        Taylor path): ``[y, y'] = sum_j s^j z Y_j`` from the grid point at or before
        each instant, ``z = [w, x_sw, sigma]`` there (``Y`` from :meth:`_sweep_data`),
        all instants of a window in one product."""
        tau = np.asarray(tau, float).reshape(-1)
        n2 = 2 * self.n
        if tau.size == 1:
            root = self.history[-1][5].get("root")
            if root is not None and root[0] == tau[0]:     # from the scan (_scan_fast)
                return root[1][None, :self.n].copy(), root[1][None, self.n:].copy()
        out = None
        for sel, entry in self._by_window(tau):
            tg, W, hj, _, XS = entry[:5]
            t_sel = tau[sel]
            if XS is None:      # scanned on the ladder path
                Y, YP = self._ys(t_sel, self._from_grid_at(entry, t_sel))
                got = np.concatenate([Y, YP], axis=1)
            else:
                sd = self._sweep_data(hj)
                K = sd["K"]
                i = tg.searchsorted(t_sel, side="right")
                i -= 1
                np.maximum(i, 0, out=i)
                s = t_sel - tg[i]
                np.maximum(s, 0.0, out=s)
                s /= hj
                Zc = (entry[5]["Z"][i] @ sd["Y"]).reshape(i.size, K, n2)
                got = np.matmul((s[:, None] ** _POW[:K])[:, None, :], Zc)[:, 0, :]
            if isinstance(sel, slice):      # every instant in this window
                out = got
                break
            if out is None:
                out = np.empty((tau.size, n2))
            out[sel] = got
        return out[:, :self.n], out[:, self.n:]

    def _from_grid_at(self, entry, tau):
        tg, W, hj, ladder = entry[:4]
        i = np.maximum(np.searchsorted(tg, tau, side="right") - 1, 0)
        return self._from_grid(W[i], np.maximum(tau - tg[i], 0.0), hj, ladder)

    def _sweep_coefs(self, Z, sd):
        """The guards' polynomials on the intervals from each grid point (points, K,
        m), constant parts included, from their rows ``z = [w, x_sw, sigma]`` (one
        product)."""
        C = (Z @ sd["C"]).reshape(Z.shape[0], sd["K"], self.m)
        C[:, 0, :] += self.gc
        return C

    # -- affine guards on the Taylor polynomials ----------------------------------------
    def _scan_fast(self, taus, W, h, tay, coefs=None, terms=None):
        """:meth:`_scan` for affine guards: on each grid interval a guard is the
        polynomial ``sum_j c_j s^j`` (``s = (tau - tau_i) / h``, coefficients from
        the Taylor propagators), so crossings and maxima are refined on a scalar
        polynomial to adjacent floating-point instants.

        Candidates (all guards at once): intervals with a sign change of the
        (shifted) guard in its firing direction, and intervals where its rate
        turns from rising to falling with both ends on the non-firing side (a
        maximum: located on the polynomial of the rate and evaluated, so a grazing
        crossing between grid points is found whatever its depth).  A restart
        offset is dropped from the first grid instant where the guard is beyond
        its band on the non-firing side (``direction * g < -|offset|``, the loop's
        rule), and the scan goes on with the unshifted guard.

        ``coefs``: the polynomials' coefficients (points, K, m) on the intervals from
        every grid point, constant parts included, given when the guards carry more
        than the augmented state (the sweeps, :meth:`_scan_window`); the guards and
        rates at the grid points are then their first two coefficients; ``terms =
        (Z, G, c)`` then gives the guards' values as ``Z @ G + c`` (rows of ``Z`` by
        grid point), for their rounding floors (below).

        A maximum counts only if it rises above the rounding error of its guard's
        value (:data:`GRAZE_ULPS` ulps of the sum of the sizes of its terms): a
        guard left exactly on its surface with a rate of rounding size (a plug
        arrested at v = 3.6e-15 m/s, its yield guard at 0 with a rate of 1e-8 N/s)
        has a maximum of 1e-27 N 1e-19 s later, which cannot be told from zero
        and is no switch (it logged a yield and an arrest at the arrest's instant)."""
        m = self.m
        d = self.dirs
        if coefs is not None:
            raw, rs = d * coefs[:, 0, :], d * coefs[:, 1, :]
        else:
            GR = W @ self.gwd_both          # guards and rates, times their directions
            raw, rs = GR[:, :m], GR[:, m:]
        self.nres += taus.size
        offsets = self.offsets
        offl = offsets.tolist()
        release = {}
        if any(offl):
            s = raw - d * offsets
            for k, off in enumerate(offl):
                if off:
                    out = raw[:, k] < -abs(off)
                    j = int(out.argmax())
                    if out[j]:
                        release[k] = float(taus[j])
                        s[j:, k] = raw[j:, k]
        else:
            s = raw
        lo = s[:-1] <= 0
        cross = lo & (s[1:] > 0)
        if self._degree:
            # a ramp's polynomial response can rise and fall back between two grid
            # points without its rate changing sign at them: every interval is
            # looked at, kept if its polynomial can reach the firing side
            peak = lo & ~cross
        else:
            peak = lo & ~cross & (rs[:-1] > 0) & (rs[1:] < 0)
        # candidates (interval, guard) in time order; a crossing always gives a
        # root, so intervals after the first one with a crossing cannot hold an
        # earlier one
        cflat = cross.ravel()
        cand = np.flatnonzero(cflat | peak.ravel()).tolist()
        best = C = None
        if cand:
            kinds = cflat[cand].tolist()
            if True in kinds:
                last = cand[kinds.index(True)] // m
                while cand[-1] // m > last:
                    cand.pop()
                    kinds.pop()
            if coefs is not None:
                C, K1 = coefs, coefs.shape[1]
                rows = range(taus.size)
            else:
                rows = sorted({f // m for f in cand})
                Qf, K1, _ = tay
                gq = self.gq.get(h)
                if gq is None:
                    # coefficients of the guards' polynomials straight from the state:
                    # C[j, k] = gw_k . Q_j w
                    gq = self.gq[h] = np.einsum("jrc,kr->cjk",
                                                Qf.reshape(K1, self.N, self.N),
                                                self.gw).reshape(self.N, K1 * m)
                C = (W[rows] @ gq).reshape(len(rows), K1, m)        # (rows, K1, m)
                C[:, 0, :] += self.gc
            r_of = rows if coefs is not None else {i: r for r, i in enumerate(rows)}
            dl = d.tolist()
            reach = None
            if kinds.count(False) > 4:
                # many maxima (a ramp looks at every interval): screened at once
                pf = np.array([f for f, crossing in zip(cand, kinds) if not crossing])
                pi, pk = pf // m, pf % m
                cs = C[[r_of[i] for i in pi.tolist()], :, pk]          # (maxima, K1)
                rel = np.array([release.get(k, math.inf) for k in range(m)])
                shift = np.where(taus[pi] < rel[pk], d[pk] * offsets[pk], 0.0)
                top = (d[pk, None] * (cs @ _SAMPLES[:K1])).max(axis=1)
                ok = top - shift + np.abs(cs) @ _CURV[:K1] / 2048.0 > 0
                reach = dict(zip(pf.tolist(), ok.tolist()))
            row = -1
            for f, crossing in zip(cand, kinds):
                i, k = divmod(f, m)
                if i != row:
                    if best is not None:
                        break       # a root in a later interval cannot come earlier
                    row = i
                r = r_of[i]
                tau_i = float(taus[i])
                c = C[r, :, k]
                if not crossing and reach is not None:
                    if not reach[f]:
                        continue
                elif not crossing:
                    # a maximum is looked at only if the polynomial can reach the
                    # firing side: its largest value on 17 points, plus what a
                    # maximum between two of them can add (|p''| / 8 (1/16)^2,
                    # |p''| <= sum j (j - 1) |c_j|)
                    shift = dl[k] * offl[k] if tau_i < release.get(k, math.inf) else 0.0
                    top = float((dl[k] * (c @ _SAMPLES[:K1])).max())
                    if not top - shift + float(np.abs(c) @ _CURV[:K1]) / 2048.0 > 0:
                        continue
                ends = (float(s[i, k]), float(s[i + 1, k]))     # the grid's values
                floor = 0.0 if crossing else self._graze_floor(i, k, W, terms)
                hit = self._poly_root(k, c.tolist(), tau_i, float(taus[i + 1]), h, release,
                                      crossing, ends, floor)
                if hit is not None and (best is None or hit < best[0]):
                    best = (hit, k, i, tau_i, r)
        return self._scan_end(best, release, taus, W, h, C, coefs is None)

    def _scan_screened(self, taus, W, h, coefs, terms, rel_rows, cand, kern):
        """:meth:`_scan_fast` on a window's polynomials ``coefs`` screened by the
        compiled kernel (``rel_rows``: per guard the row where its offset is
        released, or -1; ``cand``: the same candidates as there, crossings and
        maxima that can reach the firing side, in the same order, coded as
        ``2 (i m + k) + crossing``); the candidates are refined as there, by the
        kernel's compiled :meth:`_poly_root` (the same operations: the same instants)
        unless ramps drive the mode.  ``coefs`` is the buffer of ``kern``."""
        m = self.m
        offsets = self.offsets
        self.nres += taus.size
        compiled = self._use_poly_kernel and not self._degree
        K, t0 = coefs.shape[1], self.t0
        Km8 = 8 * K * m
        release = {k: float(taus[j]) for k, j in enumerate(rel_rows) if j >= 0}
        best = None
        row = -1
        if cand:
            dl, offl = self.dirs.tolist(), offsets.tolist()
            for code in cand:
                crossing = code & 1
                i, k = divmod(code >> 1, m)
                if i != row:
                    if best is not None:
                        break       # a root in a later interval cannot come earlier
                    row = i
                d, off, j = dl[k], offl[k], rel_rows[k]
                c = coefs[i, :, k]
                # the shifted values at the grid instants, as _scan_fast's ``s``
                v0, v1 = d * float(c[0]), d * float(coefs[i + 1, 0, k])
                ends = (v0 - d * off if j < 0 or i < j else v0,
                        v1 - d * off if j < 0 or i + 1 < j else v1)
                tau_i = float(taus[i])
                floor = 0.0 if crossing else self._graze_floor(i, k, W, terms)
                if compiled:
                    hit = exact_kernel.poly_root(
                        kern.coefs_addr + Km8 * i + 8 * k, K, m, d, off,
                        release.get(k, math.inf), tau_i, float(taus[i + 1]), h, crossing,
                        ends, floor, t0)
                else:
                    hit = self._poly_root(k, c.tolist(), tau_i, float(taus[i + 1]), h,
                                          release, bool(crossing), ends, floor)
                if hit is not None and (best is None or hit < best[0]):
                    best = (hit, k, i, tau_i, i)
        return self._scan_end(best, release, taus, W, h, coefs, False)

    def _scan_end(self, best, release, taus, W, h, C, from_state):
        """The end of a scan: the offsets released before the root (or the window's
        end) dropped; at the root ``best = (tau, guard, interval, its instant, its
        row of C)`` its state and the flags of the guards that fire there."""
        m = self.m
        offsets = self.offsets
        t_end = best[0] if best is not None else taus[-1]
        for k, tau_k in release.items():
            if tau_k <= t_end:
                offsets[k] = 0.0
        if best is None:
            return None
        tau_r, k_first, i, tau_i, r = best
        sr = (tau_r - tau_i) / h
        K1 = C.shape[1]
        if from_state:
            w_r = self._from_grid(W[i:i + 1], [tau_r - tau_i], h, None)[0]
            g_r = self.gw @ w_r + self.gc
        else:
            # the root's state, guards and (y, y') from the interval's polynomials
            sd = self._sweep_data(h)
            sp = sr ** _POW[:K1]
            g_r = sp @ C[r]
            entry = self.history[-1]
            n2 = 2 * self.n
            yw = sp @ (entry[5]["Z"][i] @ sd["Yr"]).reshape(K1, n2 + self.N)
            w_r = yw[n2:]
            entry[5]["root"] = (tau_r, yw[:n2])
        flags = np.zeros(m)
        for k in range(m):
            # the guard whose crossing was isolated has fired, whatever the last
            # digit of its value re-evaluated here; the others if they are out too
            if k == k_first or self._shifted(k, tau_r, g_r[k], release) > 0:
                flags[k] = self.dirs[k]
        return tau_r, w_r, flags

    def _graze_floor(self, i, k, W, terms):
        """The rounding error of guard ``k``'s value at grid point ``i``: GRAZE_ULPS
        ulps of the sum of the sizes of its terms (``terms`` as in :meth:`_scan_fast`;
        by default the augmented state ``W`` and the guards' rows, whose constant
        generator carries the constant parts)."""
        if terms is None:
            z, g, c = W[i], self.gwd_both[:, k], 0.0
        else:
            z, g, c = terms[0][i], terms[1][:, k], terms[2][k]
        return GRAZE_ULPS * _EPS * (float(np.abs(z) @ np.abs(g)) + abs(float(c)))

    def _poly_root(self, k, coef, tau_i, tau_j, h, release, crossing, ends, floor=0.0):
        """First instant in ``[tau_i, tau_j]`` where guard ``k`` (the polynomial
        ``coef`` in ``s = (tau - tau_i) / h``, shifted as in :meth:`_shifted`) is on
        its firing side; with ``crossing`` False the interval holds a maximum,
        located first (``None`` if the guard stays on the non-firing side).
        ``ends``: the shifted values at both grid instants (from the scan); ``floor``:
        the height a maximum must exceed (its guard's rounding error)."""
        d = float(self.dirs[k])        # Python floats: the loops below are scalar
        off = float(self.offsets[k])
        t_rel = release.get(k, math.inf)
        rc = [d * c for c in coef[::-1]]
        if not crossing:
            # the maximum: the root of the rate (its sign change from + to -)
            rd = [-j * c for j, c in enumerate(rc[::-1])][:0:-1]
            span = (tau_j - tau_i) / h
            fa, _ = _horner(rd, 0.0)
            fb, _ = _horner(rd, span)
            a = tau_i
            if not (fa <= 0 < fb) and self._degree:
                # (ramps) the largest of 257 samples, and the maximum next to it
                ss = np.linspace(0.0, span, 257)
                vals = np.polyval(rc, ss)
                i = int(np.argmax(vals))
                lo_s, hi_s = ss[max(i - 1, 0)], ss[min(i + 1, 256)]
                fa, _ = _horner(rd, lo_s)
                fb, _ = _horner(rd, hi_s)
                a, tau_j = tau_i + lo_s * h, tau_i + hi_s * h
            if not (fa <= 0 < fb):
                return None
            b = self._newton(rd, a, fa, tau_j, fb, tau_i, h, 0.0, math.inf,
                             1e-12 * (tau_j - a))
            fb, _ = _horner(rc, (b - tau_i) / h)
            if b < t_rel:
                fb -= d * off
            if not fb > floor:
                return None     # (below ``floor``: not told from zero, see _scan_fast)
            tau_j = b
        else:
            fb = ends[1]
        fa = ends[0]
        return self._newton(rc, tau_i, fa, tau_j, fb, tau_i, h, d * off, t_rel, None)

    def _newton(self, rc, a, fa, b, fb, tau_i, h, shift, t_rel, tol):
        """Root of ``f(tau) = p((tau - tau_i) / h) - (shift before t_rel)`` (``p`` the
        polynomial of reversed coefficients ``rc``) in a bracket ``f(a) <= 0 < f(b)``:
        Newton's method kept inside the bracket, each step at least half the final
        tolerance so that the bracket closes on both sides; down to ``tol``, by
        default adjacent instants (one rounding unit of ``t0 + tau``).  Returns the
        right end (the first instant found on the positive side).

        A Newton step that leaves the bracket (it points past the other end: an
        end already next to the root, or a curvature that overshoots) is replaced
        by the secant of the bracket, every other time by its midpoint: the secant
        closes at once on an end that lies at the root (a grid instant where the
        guard is zero to rounding), where halving would take some 50 steps."""
        x = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not a < x < b:
            x = 0.5 * (a + b)
        t0 = self.t0
        refused = 0
        for _ in range(200):
            eps = tol if tol is not None else 2.0 ** -52 * abs(t0 + b)
            if b - a <= eps:
                return b
            fx, dfx = _horner(rc, (x - tau_i) / h)
            if x < t_rel:
                fx -= shift
            if fx > 0:
                b, fb = x, fx
            else:
                a, fa = x, fx
            if b - a <= eps:
                return b
            # Newton's step only towards the root (left of x if f(x) > 0): past a
            # maximum of the guard (f > 0, f' < 0) it points away, and clamping it
            # to the bracket would crawl by eps per step
            xn = x - fx * h / dfx if dfx else math.nan
            if fx > 0:
                ok = a < xn <= x
                xn = min(xn, x - 0.5 * eps)
            else:
                ok = x <= xn < b        # f(x) = 0 exactly: the root is just right of x
                xn = max(xn, x + 0.5 * eps)
            if not (ok and a < xn < b):
                refused += 1
                xn = (b - fb * (b - a) / (fb - fa) if refused % 2 and fb > fa
                      else 0.5 * (a + b))
                # at least half the tolerance from both ends, so that one side closes
                xn = min(max(xn, a + 0.5 * eps), b - 0.5 * eps)
                if not a < xn < b:
                    xn = 0.5 * (a + b)
            x = xn
        # not converged in 200 steps (each Newton step shrinks the bracket, every
        # second refused one halves it): close it by bisection, never return early
        while b - a > (tol if tol is not None else 2.0 ** -52 * abs(t0 + b)):
            x = 0.5 * (a + b)
            if not a < x < b:
                break
            fx, _ = _horner(rc, (x - tau_i) / h)
            if x < t_rel:
                fx -= shift
            if fx > 0:
                b = x
            else:
                a = x
        return b

    def _leaving_zero(self, h):
        """Flags of guards born on their firing side within tolerance (the loop shifted
        them) whose rate (or, at rest, acceleration) carries them further out at once:
        they cross at the restart instant itself (a bit hit while it just touches the
        medium), not a band later."""
        self._eps = 1e-4 * h
        if self.fast:
            return self._leaving_zero_fast(h)
        if self.fsw and self.m and self.affine is not None:
            # value, rate and acceleration at tau = 0 (x_sw(0) = 0, x_sw' = e_x sigma,
            # x_sw'' = A e_x sigma + e_x sigma'), with sigma's derivatives there
            m = self.m
            v = self.gw_three @ self.w0
            v[:m] += self.gc
            v = v.tolist()
            # (scalar: a few guards; the same operations, in the same order, as the
            # arrays of _sigma's derivatives and of the guards' rows would do)
            for (s0, s1, s2, s3), (gs, gsp, gxe, gxae) in zip(self._sigma0(),
                                                               self._leave_rows):
                for k in range(m):
                    v[k] += gs[k] * s0 + gsp[k] * s1
                    v[m + k] += gxe[k] * s0 + gs[k] * s1 + gsp[k] * s2
                    v[2 * m + k] += gxae[k] * s0 + gxe[k] * s1 + gs[k] * s2 + gsp[k] * s3
            return self._leaving_zero_fast(h, v)
        g, r = self._point(0.0, self.w0, rate=True)
        side, rate = self.dirs * g, self.dirs * r
        off = np.abs(self.offsets)
        now = (off > 0) & (side >= 0) & (rate * h > 2 * off)
        if self.fast:
            # at rest on the surface and accelerated out (a bit pushed into the
            # medium it just touches by a force step): second order decides
            accel = self.dirs * (self.gw_rate @ (self.aug @ self.w0))
            now |= ((off > 0) & (side >= 0) & (np.abs(rate) * h <= 2 * off)
                    & (accel * h * h / 2 > 2 * off))
        if not np.any(now):
            return None
        return np.where(now, self.dirs, 0.0)

    def _leaving_zero_fast(self, h, v=None):
        """:meth:`_leaving_zero` for affine guards (value, rate and acceleration are
        dot products with the augmented state; scalar, a few guards).  ``v``: values,
        rates and accelerations given (sweeps, constant parts included)."""
        m = self.m
        gc = self.gc.tolist()
        if v is None:
            v = (self.gw_three @ self.w0).tolist()
        else:
            gc = [0.0] * m
        dirs, offsets = self.dirs.tolist(), self.offsets.tolist()
        flags = None
        for k in range(m):
            off = abs(offsets[k])
            if off == 0:
                continue
            d = dirs[k]
            side, rate, accel = d * (v[k] + gc[k]), d * v[m + k], d * v[2 * m + k]
            # leaving at a finite rate, or at rest on the surface and accelerated out
            # (a bit pushed into the medium it just touches by a force step)
            if side >= 0 and (rate * h > 2 * off or
                              (abs(rate) * h <= 2 * off and accel * h * h / 2 > 2 * off)):
                if flags is None:
                    flags = np.zeros(m)
                flags[k] = d
        self.nres += 1
        return flags

    def _scan(self, taus, W, h, ladder):
        """First crossing on the grid ``taus`` (states ``W``), refined; or None."""
        if self.fast:
            g, rate = (W @ self.gw.T + self.gc).T, (W @ self.gw_rate.T).T
            self.nres += taus.size
        else:
            Y, YP, YPP = self._states(taus, W)
            g, rate = self._guards(taus, Y, YP, YPP)
        d = self.dirs[:, None]
        off = self.offsets[:, None]
        raw = d * g
        s = d * (g - off)
        rs = d * rate
        live = np.flatnonzero(self.offsets)
        release = {}
        for k in live:
            out = np.flatnonzero(raw[k] < -abs(self.offsets[k]))     # the loop's rule
            if out.size:
                release[k] = float(taus[out[0]])
                s[k, out[0]:] = raw[k, out[0]:]
        best = None
        npts = taus.size
        for k in range(self.m):
            sk, rk = s[k], rs[k]
            cross = np.flatnonzero((sk[:-1] <= 0) & (sk[1:] > 0))
            first = int(cross[0]) if cross.size else npts
            # maxima between grid points with both ends on the non-firing side
            peak = np.flatnonzero((rk[:-1] > 0) & (rk[1:] < 0) & (sk[:-1] <= 0) & (sk[1:] <= 0))
            peak = peak[peak < first]
            if peak.size:
                # the screen's tolerance: 1 % of the guard's range over the block of
                # WINDOW intervals around each maximum (the same whatever the
                # window's length, see WINDOW_GROWTH; a short last block, as the
                # first window's extra points make, takes the WINDOW intervals
                # before its end, never fewer points than a window had)
                block = peak // WINDOW
                tol = np.empty(peak.size)
                for b in np.unique(block).tolist():
                    lo = max(0, min(b * WINDOW, npts - WINDOW - 1))
                    part = sk[lo:lo + WINDOW + 1]
                    tol[block == b] = 1e-2 * float(part.max() - part.min()) + 1e-300
                dt = np.diff(taus)[peak]
                est = self._hermite_max(sk[peak], sk[peak + 1], rk[peak] * dt,
                                        rk[peak + 1] * dt)
                for i in peak[est > -tol]:
                    if best is not None and taus[i] >= best[0]:
                        break
                    te, we = self._bisect(k, taus[i], W[i], taus[i + 1], h, ladder,
                                          release, rate_mode=True)
                    ge, _ = self._point(te, we)
                    if self._shifted(k, te, ge[k], release) > 0:
                        first = -1
                        hit = self._bisect(k, taus[i], W[i], te, h, ladder, release)
                        if best is None or hit[0] < best[0]:
                            best = (*hit, k)
                        break
            if 0 <= first < npts - 1 and (best is None or taus[first] < best[0]):
                hit = self._bisect(k, taus[first], W[first], taus[first + 1], h, ladder,
                                   release)
                if best is None or hit[0] < best[0]:
                    best = (*hit, k)
        # offsets released before the end of what is consumed
        t_end = best[0] if best is not None else taus[-1]
        for k, tau_k in release.items():
            if tau_k <= t_end:
                self.offsets[k] = 0.0
        if best is None:
            return None
        tau_r, w_r, k_first = best
        g_r, _ = self._point(tau_r, w_r)
        flags = np.zeros(self.m)
        for k in range(self.m):
            # the guard whose crossing was isolated has fired, whatever the last
            # digit of its value re-evaluated here; the others if they are out too
            if k == k_first or self._shifted(k, tau_r, g_r[k], release) > 0:
                flags[k] = self.dirs[k]
        return tau_r, w_r, flags

    def _shifted(self, k, tau, gval, release):
        """``direction * (guard - offset)`` of guard ``k`` at ``tau`` (the offset
        dropped from the grid instant ``release[k]`` on)."""
        off = self.offsets[k]
        if k in release and tau >= release[k]:
            off = 0.0
        return self.dirs[k] * (gval - off)

    @staticmethod
    def _hermite_max(a, b, da, db):
        """Largest value of the cubic Hermite interpolants on [0, 1] (8 samples)."""
        s = np.linspace(0.0, 1.0, 9)[:, None]
        s2, s3 = s * s, s * s * s
        val = ((2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * da
               + (-2 * s3 + 3 * s2) * b + (s3 - s2) * db)
        return val.max(axis=0)

    def _bisect(self, k, tau_l, w_l, tau_r, h, ladder, release, rate_mode=False):
        """Bisection on the closed form inside ``[tau_l, tau_r]`` (``tau_r - tau_l <= h``).

        Finds the first instant where guard ``k`` (shifted) is on its firing side
        (or, with ``rate_mode``, where its rate in the firing direction turns
        negative: the maximum).  Midpoints are ``tau_l + h / 2^m`` so that the
        propagators of the ladder apply.  Returns ``(tau, w)`` of the right end of
        the final bracket.
        """
        if not rate_mode:
            return self._section(k, tau_l, w_l, tau_r, h, ladder, release)
        w_r = None
        for m in range(1, LADDER + 1):
            step = h / 2.0 ** m
            mid = tau_l + step
            if mid >= tau_r:
                continue
            if step <= 2.0 ** -53 * abs(self.t0 + tau_l):
                break       # below the resolution of the instant
            if not rate_mode and step <= self._taylor_span:
                return self._falsi(k, tau_l, w_l, tau_r, release)
            w_mid = w_l + ladder[m] @ w_l
            g, r = self._point(mid, w_mid, rate=rate_mode)
            if rate_mode:
                on = self.dirs[k] * r[k] <= 0
            else:
                on = self._shifted(k, mid, g[k], release) > 0
            if on:
                tau_r, w_r = mid, w_mid
            else:
                tau_l, w_l = mid, w_mid
        if w_r is None:
            w_r = self._advance(w_l, tau_r - tau_l, h, ladder)[0]
        return tau_r, w_r

    def _span(self, tau):
        """Brackets up to this length are exact for the degree-4 Taylor polynomials."""
        rho = 1e-4 / self._taylor_span if math.isfinite(self._taylor_span) else 0.0
        for ex, ez, al, be, *_ in self.sweeps:
            rho = max(rho, abs(be + 2 * al * tau), math.sqrt(abs(2 * al)))
        return 1e-4 / rho if rho > 0 else math.inf

    def _sigma0(self):
        """:meth:`_sigma` at ``tau = 0``, its first four terms, in real arithmetic
        (the imaginary parts of the same complex products)."""
        out = []
        for ex, ez, al, be, ph, *_ in self.sweeps:
            d1, d2 = be, 2 * al
            c, s = math.cos(ph), math.sin(ph)
            out.append((s, d1 * c, (-(d1 * d1)) * s + d2 * c,
                        (-3 * d1 * d2) * s + (-(d1 ** 3)) * c))
        return out

    def _sigma(self, tau):
        """Per sweep: ``sin theta`` and its first four derivatives at ``tau``."""
        out = []
        for ex, ez, al, be, ph, *_ in self.sweeps:
            th, d1, d2 = al * tau * tau + be * tau + ph, 2 * al * tau + be, 2 * al
            e = complex(math.cos(th), math.sin(th))
            ders = [e, 1j * d1 * e, (1j * d2 - d1 * d1) * e,
                    (-3 * d1 * d2 - 1j * d1 ** 3) * e,
                    (-3 * d2 * d2 + d1 ** 4 - 6j * d1 * d1 * d2) * e]
            out.append([z.imag for z in ders])
        return out

    def _sweep_taylor(self, tau_l):
        """Taylor terms (degree 4, by ``d^j``) of the sweeps' response at ``tau_l``:
        ``x_sw^(j+1) = A x_sw^(j) + sum e_x sigma^(j)``."""
        xs, _ = self._sweep(np.array([tau_l]))
        sig = self._sigma(tau_l)
        ders = [xs[0]]
        for j in range(4):
            nxt = self.red.A @ ders[-1]
            for (ex, *_), sg in zip(self.sweeps, sig):
                nxt = nxt + ex * sg[j]
            ders.append(nxt)
        return np.array([d / math.factorial(j) for j, d in enumerate(ders)])

    def _point_sweep(self, tau, w, xsw):
        """Guard values from the augmented state and a given sweep response ``xsw``."""
        sig = self._sigma(tau)
        xp = self.red.A @ xsw
        y = self.Cy @ w + self.Ey @ xsw
        for (ex, ez, *_), sg in zip(self.sweeps, sig):
            xp = xp + ex * sg[0]
        yp = self.Cyp @ w + self.Ey @ xp
        alg = self.red.alg
        for (ex, ez, *_), sg in zip(self.sweeps, sig):
            y[alg] += ez * sg[0]
            yp[alg] += ez * sg[1]
        g = np.zeros(self.m)
        self.mode.guard_fn(self.t0 + tau, y, yp, self.p, g)
        self.nres += 1
        return g

    def _section(self, k, tau_l, w_l, tau_r, h, ladder, release):
        """Root of guard ``k`` in ``[tau_l, tau_r]`` (``<= h``): rounds of 63 points
        evaluated at once (``expm(Aug h j / 64^r)`` from the tables) shrink the
        bracket 64-fold each, down to the span where :meth:`_falsi` is exact."""
        tables = self._tables(h, ladder)
        j = np.arange(1, 64)
        for r, table in enumerate(tables):
            if tau_r - tau_l <= self._span(tau_r) or r == len(tables) - 1:
                break
            step = h / 64.0 ** (r + 1)
            taus = tau_l + step * j
            inside = taus < tau_r
            if not np.any(inside):
                continue
            taus = taus[inside]
            W = np.einsum("kij,j->ki", table[j[inside]], w_l)
            if self.fast:
                g = W @ self.gw[k] + self.gc[k]
            else:
                Y, YP = self._ys(taus, W)
                g = self.garr(self.t0 + taus, Y.T, YP.T, self.p)[k]
            self.nres += taus.size
            off = np.where(taus >= release.get(k, math.inf), 0.0, self.offsets[k])
            on = np.flatnonzero(self.dirs[k] * (g - off) > 0)
            if on.size:
                i = int(on[0])
                tau_r = taus[i]
                if i > 0:
                    tau_l, w_l = taus[i - 1], W[i - 1]
            else:
                tau_l, w_l = taus[-1], W[-1]
        return self._falsi(k, tau_l, w_l, tau_r, release)

    def _falsi(self, k, tau_l, w_l, tau_r, release):
        """Illinois regula falsi on a bracket short enough (``rho (tau_r - tau_l) <=
        1e-4``, ``rho`` the largest rate of the mode and forcing) that the Taylor
        polynomial of degree 4 of ``expm(Aug d) w_l`` is exact to rounding."""
        terms = [w_l]
        for j in range(1, 5):
            terms.append(self.aug @ terms[-1] / j)
        terms = np.array(terms)
        sweep_terms = self._sweep_taylor(tau_l) if self.sweeps else None

        def state(d):
            return terms.T @ (d ** np.arange(5))

        def value(tau):
            d = tau - tau_l
            if self.fast:
                gk = float(self.gw[k] @ state(d) + self.gc[k])
                return self._shifted(k, tau, gk, release)
            if sweep_terms is None:
                g, _ = self._point(tau, state(d))
            else:
                g = self._point_sweep(tau, state(d), sweep_terms.T @ (d ** np.arange(5)))
            return self._shifted(k, tau, g[k], release)

        a, b = tau_l, tau_r
        fa, fb = value(a), value(b)
        if not fb > 0:
            return tau_r, state(tau_r - tau_l)
        side = 0
        for _ in range(60):
            if b - a <= 2.0 ** -52 * abs(self.t0 + b):
                break
            c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            if not a < c < b:
                c = 0.5 * (a + b)
            fc = value(c)
            if fc > 0:
                b, fb = c, fc
                if side == +1:
                    fa *= 0.5
                side = +1
            else:
                a, fa = c, fc
                if side == -1:
                    fb *= 0.5
                side = -1
        while b - a > 2.0 ** -52 * abs(self.t0 + b):
            # Illinois did not close the bracket in 60 steps: bisect, never stop early
            c = 0.5 * (a + b)
            if not a < c < b:
                break
            if value(c) > 0:
                b = c
            else:
                a = c
        return b, state(b - tau_l)

    def interpolate_many(self, times):
        """``(y, y')`` at instants inside the current segment (points by unknowns):
        each from the grid point at or before it, all at once per grid step."""
        taus = np.asarray(times, float) - self.t0
        hist = self.history
        if hist[-1][4] is not None:
            return self._ys_taylor(taus)
        h = hist[-1][2]
        if len(hist) == 1:
            tg, W = hist[0][0], hist[0][1]
        elif all(w[2] == h for w in hist):
            tg = np.concatenate([w[0] for w in hist])
            W = np.concatenate([w[1] for w in hist])
        else:      # the grid step changed (sweeps): window by window
            out_W = np.empty((taus.size, self.N))
            for sel, entry in self._by_window(taus):
                tg, W, hj, ladder = entry[:4]
                i = np.maximum(np.searchsorted(tg, taus[sel], side="right") - 1, 0)
                out_W[sel] = self._from_grid(W[i], np.maximum(taus[sel] - tg[i], 0.0), hj,
                                             ladder)
            Y, YP = self._ys(taus, out_W)
            return Y, YP
        # the later of equal grid instants (a window's end and the next one's start)
        i = np.maximum(np.searchsorted(tg, taus, side="right") - 1, 0)
        out_W = self._from_grid(W[i], np.maximum(taus - tg[i], 0.0), h, hist[-1][3])
        Y, YP = self._ys(taus, out_W)
        return Y, YP

    def interpolate(self, t):
        Y, YP = self.interpolate_many([float(t)])
        return StepResult(float(t), Y[0], YP[0], SUCCESS)


register("exact", ExactSolver)
