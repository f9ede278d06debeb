"""Exact reference solutions for the hybrid tests (no vibrolib, no numerical ODE solver).

:func:`damped` is the closed-form free response of ``m x'' + c x' + k x = 0``
for any damping (none, under-, critically and over-damped).

:class:`SceneAExact` is an event-driven solution of the scene-A model of
SCENES.md (bit m on the Prandtl medium k, D with a parallel dashpot c, static
thrust W, impulses and piecewise-constant force), built from the closed forms
of each mode::

    open      m x'' + c x' = F                         (psi = x - x4 < 0)
    stuck     m x'' + c x' + k (x - x4) = F,  x4' = 0  (0 <= k psi < D)
    slipping  m x'' + c x' = F - D,           x4' = x' (k psi = D)

with F = W + the force of the pulses.  Switching instants are the roots of the
closed forms, located by a fine sign scan and Brent's method to ~1e-16 s; an
impulse I is a jump of x' by I / m.  The result is exact to rounding, so the
tests can compare vibrolib against it at the tolerance of the solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


def damped(p0, q0, m, k, c):
    """Free response of ``m x'' + c x' + k x = 0`` from ``x(0) = p0``, ``x'(0) = q0``.

    Returns vectorised ``(x(s), v(s))``.
    """
    a = c / (2.0 * m)
    w2 = k / m
    w = math.sqrt(w2)
    if abs(a - w) <= 1e-9 * w:                       # critical damping
        def x(s):
            s = np.asarray(s, float)
            return (p0 + (q0 + a * p0) * s) * np.exp(-a * s)

        def v(s):
            s = np.asarray(s, float)
            return (q0 - a * (q0 + a * p0) * s) * np.exp(-a * s)
    elif a < w:                                      # under-damped (or undamped)
        wd = math.sqrt(w2 - a * a)
        B = (q0 + a * p0) / wd
        C = (w2 * p0 + a * q0) / wd

        def x(s):
            s = np.asarray(s, float)
            return np.exp(-a * s) * (p0 * np.cos(wd * s) + B * np.sin(wd * s))

        def v(s):
            s = np.asarray(s, float)
            return np.exp(-a * s) * (q0 * np.cos(wd * s) - C * np.sin(wd * s))
    else:                                            # over-damped
        root = math.sqrt(a * a - w2)
        r1, r2 = -a + root, -a - root
        A = (q0 - r2 * p0) / (r1 - r2)
        Bc = (r1 * p0 - q0) / (r1 - r2)

        def x(s):
            s = np.asarray(s, float)
            return A * np.exp(r1 * s) + Bc * np.exp(r2 * s)

        def v(s):
            s = np.asarray(s, float)
            return A * r1 * np.exp(r1 * s) + Bc * r2 * np.exp(r2 * s)
    return x, v


def viscous(x0, v0, m, c, F):
    """Response of ``m x'' + c x' = F`` (constant F) from ``(x0, v0)``: ``(x(s), v(s))``."""
    if c == 0.0:
        def x(s):
            s = np.asarray(s, float)
            return x0 + v0 * s + F * s * s / (2 * m)

        def v(s):
            s = np.asarray(s, float)
            return v0 + F * s / m
        return x, v
    lam = c / m
    v_inf = F / c

    def x(s):
        s = np.asarray(s, float)
        return x0 + v_inf * s + (v0 - v_inf) * (-np.expm1(-lam * s)) / lam

    def v(s):
        s = np.asarray(s, float)
        return v_inf + (v0 - v_inf) * np.exp(-lam * s)
    return x, v


def first_crossing(g, direction, horizon, n=4000, dt_max=None):
    """First ``s`` in ``(0, horizon]`` where ``g`` crosses zero in ``direction``
    (+1 rising, -1 falling), or ``None``: a sign scan, then Brent's method.

    A guard exactly at zero at ``s = 0`` counts as not yet fired (it was born
    there by the previous switch); it fires once it really crosses.
    """
    if horizon <= 0:
        return None
    steps = n if dt_max is None else max(n, int(math.ceil(horizon / dt_max)))
    s = np.linspace(0.0, horizon, steps + 1)
    gs = direction * np.asarray(g(s), float)
    gs[0] = min(gs[0], 0.0)
    idx = np.flatnonzero((gs[1:] > 0) & (gs[:-1] <= 0))
    if idx.size == 0:
        return None
    i = int(idx[0])
    lo, hi = s[i], s[i + 1]
    f = lambda u: direction * float(g(u))
    if f(lo) >= 0:           # only possible for i == 0: at zero and moving on
        return float(lo)
    return brentq(f, lo, hi, xtol=1e-17, rtol=4 * np.finfo(float).eps, maxiter=200)


@dataclass
class Piece:
    t0: float
    t1: float
    mode: str
    x0: float
    v0: float
    x4: float
    F: float


class SceneAExact:
    """Event-driven exact solution of scene A (see the module docstring).

    Parameters: bit mass ``m`` [kg], medium stiffness ``k`` [N/m], plug
    threshold ``D`` [N], dashpot ``c`` [N s/m], static thrust ``W`` [N].
    """

    def __init__(self, m, k, D, c, W=0.0):
        self.m, self.k, self.D, self.c, self.W = float(m), float(k), float(D), float(c), float(W)
        self.w = math.sqrt(self.k / self.m)

    # -- closed forms of one mode from (x0, v0) with force F ------------------------------
    def _motion(self, mode, x0, v0, x4, F):
        m, k, c, D = self.m, self.k, self.c, self.D
        if mode == "stuck":
            psi, dpsi = damped(x0 - x4 - F / k, v0, m, k, c)
            return (lambda s: x4 + F / k + psi(s)), dpsi
        if mode == "slipping":
            return viscous(x0, v0, m, c, F - D)
        return viscous(x0, v0, m, c, F)

    def _select(self, mode, x, v, x4, F, t=None):
        """Mode fixed point at an instant (after an impulse, a force edge or a switch);
        the switches it makes are logged at ``t`` (if given)."""
        start = mode
        mode = self._fixed_point(mode, x, v, x4, F)
        if t is not None and mode != start:
            path = {("open", "stuck"): ["touch"], ("open", "slipping"): ["touch", "yield"],
                    ("stuck", "slipping"): ["yield"], ("stuck", "open"): ["separate"],
                    ("slipping", "stuck"): ["arrest"], ("slipping", "open"): ["arrest",
                                                                               "separate"]}
            for name in path[(start, mode)]:
                self.events.append((t, name))
        return mode

    def _fixed_point(self, mode, x, v, x4, F):
        k, D, c, m = self.k, self.D, self.c, self.m
        tol = 1e-12 * D
        eps = 1e-14 * max(abs(x), abs(x4), D / k)     # rounding of psi = x - x4
        for _ in range(5):
            psi = x - x4
            if mode == "open" and (psi > eps or (psi >= -eps and v > 0)):
                mode = "stuck"
                continue
            if mode == "stuck":
                acc = (F - c * v - k * psi) / m
                if k * psi >= D - tol and (v > 0 or (v == 0 and acc > 0)):
                    mode = "slipping"
                    continue
                if psi <= eps and v < 0:
                    mode = "open"
                    continue
            if mode == "slipping":
                acc = (F - D - c * v) / m
                if v < 0 or (v == 0 and acc < 0):
                    mode = "stuck"
                    continue
            return mode
        raise RuntimeError("reference mode selection does not settle")

    def run(self, t_end, x0=0.0, v0=0.0, x4=0.0, impulses=(), force_edges=(), mode=None):
        """Solve from t = 0 to ``t_end``.

        ``impulses``: (time, I [N s]); ``force_edges``: (time, force added to W
        from that time on).  Instants at ``t_end`` are not applied (left limit).
        Returns self, with ``events`` (time, name) and ``pieces``.
        """
        k, D, m = self.k, self.D, self.m
        instants = sorted({float(t) for t, _ in impulses} | {float(t) for t, _ in force_edges})
        instants = [t for t in instants if 0.0 <= t < t_end]
        imp = {}
        for t, I in impulses:
            imp[float(t)] = imp.get(float(t), 0.0) + float(I)
        edges = {float(t): float(F) for t, F in force_edges}
        F_extra = 0.0
        t, x, v = 0.0, float(x0), float(v0)
        if mode is None:
            psi = x - x4
            mode = "open" if psi < 0 or (psi == 0 and v <= 0) else "stuck"
            mode = self._select(mode, x, v, x4, self.W)
        self.events, self.pieces = [], []
        k_inst = 0
        guard_table = {
            "open": [("touch", +1, "stuck")],
            "stuck": [("yield", +1, "slipping"), ("separate", -1, "open")],
            "slipping": [("arrest", -1, "stuck")],
        }
        while True:
            while k_inst < len(instants) and instants[k_inst] <= t:
                ti = instants[k_inst]
                if ti in edges:
                    F_extra = edges[ti]
                if ti in imp:
                    v += imp[ti] / m
                    self.events.append((ti, "impulse"))
                mode = self._select(mode, x, v, x4, self.W + F_extra, ti)
                k_inst += 1
            t_next = instants[k_inst] if k_inst < len(instants) else t_end
            F = self.W + F_extra
            X, V = self._motion(mode, x, v, x4, F)
            horizon = t_next - t
            best = None
            for name, direction, target in guard_table[mode]:
                if name == "touch":
                    g = lambda s: X(s) - x4
                elif name == "yield":
                    g = lambda s: k * (X(s) - x4) - D
                elif name == "separate":
                    g = lambda s: X(s) - x4
                else:
                    g = V
                s = first_crossing(g, direction, horizon, dt_max=0.02 / self.w)
                if s is not None and (best is None or s < best[0]):
                    best = (s, name, target)
            if best is None:
                self.pieces.append(Piece(t, t_next, mode, x, v, x4, F))
                x, v = float(X(horizon)), float(V(horizon))
                if mode == "slipping":
                    x4 = x - D / k
                t = t_next
                if t >= t_end:
                    break
                continue
            s, name, target = best
            self.pieces.append(Piece(t, t + s, mode, x, v, x4, F))
            x, v = float(X(s)), float(V(s))
            if mode == "slipping":
                x4 = x - D / k
            if name == "arrest":
                v = 0.0
            t = t + s
            self.events.append((t, name))
            mode = self._select(target, x, v, x4, F, t)
        self.final = dict(x=x, v=v, x4=x4, mode=mode)
        return self

    def times(self, name):
        return np.array([t for t, n in self.events if n == name])

    def evaluate(self, times, left=None):
        """Exact ``x``, ``v``, ``x4`` at ``times``.

        Values are right limits; where the boolean mask ``left`` is true, left
        limits (the value just before an impulse at that instant).
        """
        times = np.asarray(times, float)
        left = np.zeros(times.shape, bool) if left is None else np.asarray(left, bool)
        X = np.empty_like(times)
        V = np.empty_like(times)
        X4 = np.empty_like(times)
        starts = np.array([p.t0 for p in self.pieces])
        idx = np.searchsorted(starts, times, side="right") - 1
        idx_left = np.searchsorted(starts, times, side="left") - 1
        idx = np.where(left, idx_left, idx)
        idx = np.clip(idx, 0, len(self.pieces) - 1)
        for j in np.unique(idx):
            p = self.pieces[j]
            sel = idx == j
            s = times[sel] - p.t0
            Xf, Vf = self._motion(p.mode, p.x0, p.v0, p.x4, p.F)
            X[sel] = Xf(s)
            V[sel] = Vf(s)
            X4[sel] = X[sel] - self.D / self.k if p.mode == "slipping" else p.x4
        return X, V, X4


def left_mask(t):
    """True at the first of each repeated instant of a result's time axis (the value
    before the event)."""
    t = np.asarray(t, float)
    return np.r_[t[1:] == t[:-1], False]


def single_impulse(m, k, D, c, I):
    """Closed form of scene A hit once at s = 0 from rest (the lead's a.py).

    Slip starts at ``t1`` where ``k x(t1) = D`` on the free response, with
    velocity ``v1``; it ends at ``t2 = t1 + (m/c) ln(1 + c v1 / D)``; the plug
    moves by ``(m/c) v1 - (D/c)(t2 - t1)`` (``c = 0``: ``t2 = t1 + m v1 / D``
    and ``m v1^2 / (2 D)``).  Returns ``(t1, t2, dx4, v1)`` or ``None`` if the
    force never reaches ``D``.
    """
    x, v = damped(0.0, I / m, m, k, c)
    w = math.sqrt(k / m)
    t1 = first_crossing(lambda s: k * x(s) - D, +1, 20.0 / w, dt_max=0.01 / w)
    if t1 is None:
        return None
    v1 = float(v(t1))
    if c > 0:
        t2 = t1 + m / c * math.log1p(c * v1 / D)
        dx4 = m / c * v1 - D / c * (t2 - t1)
    else:
        t2 = t1 + m * v1 / D
        dx4 = m * v1 * v1 / (2 * D)
    return t1, t2, dx4, v1
