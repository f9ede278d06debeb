"""The system's own time scales, for diagnostics that must not depend on the horizon.

A chattering window, a step-size collapse or a "switch now" threshold measured
as a fraction of ``t_end`` turns a long healthy run into a failure (a 3e5 s run
of a 10 Hz hammer is not chattering because it switches 100 times in 3 s).
They are measured in units of the *fastest time scale* of the system instead:

* of each compiled mode, ``1 / max |lambda|`` over the finite eigenvalues of the
  linearisation ``Jyp dy' + Jy dy = 0`` (``det(Jy + lambda Jyp) = 0``; the
  algebraic constraints give the infinite ones, which are dropped);
* of the time events: the periods, and the spacing of distinct events (a pulse
  width).

For modes of more than :data:`DENSE_LIMIT` unknowns the largest eigenvalue is
estimated by a few power iterations on the regular pencil instead.
"""

from __future__ import annotations

import math

import numpy as np

from .schedule import rounding

DENSE_LIMIT = 200


def pencil_matrices(mode, t, y, yp, p):
    """Dense ``dF/dy`` and ``dF/dy'`` of a compiled mode at ``(t, y, yp)``."""
    jy, jyp = np.zeros(mode.nnz), np.zeros(mode.nnz)
    mode.jacobian_parts(t, np.asarray(y, float), np.asarray(yp, float), p, jy, jyp)
    Jy = np.zeros((mode.n, mode.n))
    Jyp = np.zeros((mode.n, mode.n))
    np.add.at(Jy, (mode.jac_rows, mode.jac_cols), jy)
    np.add.at(Jyp, (mode.jac_rows, mode.jac_cols), jyp)
    return Jy, Jyp


def fastest_rate(mode, t, y, yp, p) -> float:
    """``max |lambda|`` of the mode's linearisation [1/s] (0 if it has no dynamics)."""
    if mode.n == 0:
        return 0.0
    try:
        Jy, Jyp = pencil_matrices(mode, t, y, yp, p)
        if not (np.all(np.isfinite(Jy)) and np.all(np.isfinite(Jyp))):
            return 0.0
        if mode.n <= DENSE_LIMIT:
            lam = np.linalg.eigvals(_ode_matrix(mode, Jy, Jyp))
            lam = lam[np.isfinite(lam)]
            return float(np.max(np.abs(lam))) if lam.size else 0.0
        return _power_estimate(mode, Jy, Jyp)
    except (ValueError, np.linalg.LinAlgError, ArithmeticError):
        return 0.0


def _ode_matrix(mode, Jy, Jyp) -> np.ndarray:
    """The matrix of the differential part's ODE, ``x' = A x`` (index 1: the matrix
    ``[Jyp[:, dif], Jy[:, alg]]`` of the unknowns ``x', z`` is regular).  Taking
    the eigenvalues of this explicit form, not of the pencil ``(Jy, Jyp)``, keeps
    a stiff but finite eigenvalue finite (QZ returns inf for a dashpot of 3e150 N
    s/m on a 10 kg mass)."""
    dif = np.flatnonzero(mode.differential)
    alg = np.flatnonzero(~mode.differential)
    M = np.hstack([Jyp[:, dif], Jy[:, alg]])
    sol = np.linalg.solve(M, -Jy[:, dif])
    return sol[:dif.size]


def _power_estimate(mode, Jy, Jyp) -> float:
    """Spectral radius of ``M^-1 [Jy_dif]`` for the ODE of the differential part."""
    import scipy.sparse as sps
    import scipy.sparse.linalg as spla
    dif = np.flatnonzero(mode.differential)
    alg = np.flatnonzero(~mode.differential)
    M = sps.csc_matrix(np.hstack([Jyp[:, dif], Jy[:, alg]]))
    lu = spla.splu(M)
    x = np.random.default_rng(0).standard_normal(dif.size)
    rate = 0.0
    for _ in range(30):
        w = lu.solve(Jy[:, dif] @ x)[:dif.size]
        norm = float(np.linalg.norm(w))
        if norm == 0:
            return 0.0
        rate, x = norm / max(float(np.linalg.norm(x)), 1e-300), w / norm
    return rate


def event_time_scale(schedules) -> float:
    """The shortest period or spacing of the time events [s] (inf if none)."""
    best = math.inf
    firsts = []
    for s in schedules:
        if s.period is not None and s.period > 0:
            best = min(best, s.period)
            firsts.append(s.start % s.period)
    firsts.sort()
    for a, b in zip(firsts, firsts[1:]):
        if b - a > 0:
            best = min(best, b - a)
    return best


class TimeScales:
    """The fastest time scale seen in a run, updated as modes are entered."""

    def __init__(self, schedules):
        self.events = event_time_scale(schedules)
        self.dynamics = math.inf
        self._seen = set()

    def enter(self, mode, t, y, yp, p) -> None:
        """Include the time scale of ``mode`` (once per mode)."""
        if mode.key in self._seen:
            return
        self._seen.add(mode.key)
        rate = fastest_rate(mode, t, y, yp, p)
        if rate > 0:
            self.dynamics = min(self.dynamics, 1.0 / rate)

    @property
    def fastest(self) -> float:
        """The fastest time scale [s]; inf for a system without any."""
        return min(self.dynamics, self.events)

    def negligible(self, t) -> float:
        """A duration that is negligible for this system: 1e-6 of its fastest time
        scale (the rounding of ``t`` for a system without any)."""
        fastest = self.fastest
        return max(1e-6 * fastest, rounding(t)) if math.isfinite(fastest) else rounding(t)
