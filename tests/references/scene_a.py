"""Independent references of scene A (no vibrolib inside), in one place.

Two solvers of the same equations of SCENES.md (bit m on the Prandtl medium k,
D with a parallel dashpot c, static thrust W)::

    open      m x'' + c x' = F                         (psi = x - x4 < 0)
    stuck     m x'' + c x' + k (x - x4) = F,  x4' = 0  (0 <= k psi < D)
    slipping  m x'' + c x' = F - D,           x4' = x' (k psi = D)

* :class:`SceneAExact`, for impulses and piecewise-constant forces: built from
  the closed forms of each mode (:func:`damped`, :func:`viscous`), every
  switching instant a root of a closed form, located by a fine sign scan and
  Brent's method to ~1e-16 s; an impulse I is a jump of x' by I / m.  Exact to
  rounding: the tests compare vibrolib against it at the solver's tolerance.
  :func:`single_impulse` is the closed form of one blow (slip start, end and
  plug step).
* :class:`SceneA`, for any force ``F(t)`` (sines and sweeps, which have no
  closed form): the equations integrated by scipy's DOP853 at rtol 1e-12 with
  event location on the dense output; impulses are jumps of x3' by I / m1,
  pulse edges breakpoints.  The closed forms of the linear oscillator (plug
  stuck, bit in contact: :func:`amplification`, :func:`slip_band`,
  :func:`pulse_peak_force`) serve the claims tests.

Neither shares code with vibrolib (not even the mode logic), so agreement is
evidence for both the scenes' wiring and the library's hybrid solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


# ============================================================================ closed forms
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
                if psi <= eps and v < 0 and not self._dips_within(psi, v, F, eps):
                    mode = "open"
                    continue
            if mode == "slipping":
                acc = (F - D - c * v) / m
                if v < 0 or (v == 0 and acc < 0):
                    mode = "stuck"
                    continue
            return mode
        raise RuntimeError("reference mode selection does not settle")

    def _dips_within(self, psi, v, F, eps):
        """Whether a bit at the medium's surface (``psi <= eps``) moving out at ``v <
        0`` is turned back by the force ``F`` within the rounding ``eps`` of psi: the
        dip of the free motion, ``v^2 / (2 a)`` with ``a = (F - c v) / m > 0``, is
        then no separation.  (A bit resting at psi = 0+ with v ~ -1e-17 m/s when a
        pulse starts dips by ~1e-34 m: taken as a separation, it was followed by a
        touch at the same instant, and so on without end; crosscheck --seed 11,
        pulse case 194.)"""
        a = (F - self.c * v) / self.m
        return a > 0 and psi - v * v / (2 * a) >= -eps

    def run(self, t_end, x0=0.0, v0=0.0, x4=0.0, impulses=(), force_edges=(), mode=None,
            max_events=None):
        """Solve from t = 0 to ``t_end``.

        ``impulses``: (time, I [N s]); ``force_edges``: (time, force added to W
        from that time on).  Instants at ``t_end`` are not applied (left limit).
        ``max_events``: raise RuntimeError once more events than that are logged
        (a test's budget against a reference that would chatter without end).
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
            if max_events is not None and len(self.events) > max_events:
                raise RuntimeError(f"reference: more than {max_events} events by t = {t!r} s")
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


# ============================================================================ ODE reference
RTOL, ATOL = 1e-12, 1e-15


class SceneA:
    """Event-driven reference of scene A.

    Parameters: ``m1`` [kg], ``k3`` [N/m], ``D`` [N], ``zeta`` [-], ``W`` [N];
    ``force(t)`` [N] the smooth part of the excitation between breakpoints.
    """

    def __init__(self, m1, k3, D, zeta, W=0.0, force=None):
        self.m, self.k, self.D, self.W = float(m1), float(k3), float(D), float(W)
        self.c = 2.0 * zeta * math.sqrt(self.k * self.m)
        self.force = force or (lambda t: 0.0)
        self.extra = 0.0        # piecewise-constant force (pulses)

    # -- the three modes --------------------------------------------------------------
    def _rhs(self, mode, x4):
        m, k, c, D, W = self.m, self.k, self.c, self.D, self.W

        def rhs(t, y):
            x, v = y
            F = self.force(t) + self.extra + W - c * v
            if mode == "stuck":
                F -= k * (x - x4)
            elif mode == "slipping":
                F -= D
            return [v, F / m]
        return rhs

    def _events(self, mode, x4):
        # each guard is shifted by a hair (1e-15 m, 1e-12 D, 1e-10 m/s) to the side
        # where it does not fire: a state that rests exactly on a switching surface
        # (the bit just touching the medium at W = 0) must not switch back and forth
        k, D = self.k, self.D
        h = 1e-15
        if mode == "open":
            touch = lambda t, y: y[0] - x4 - h                 # noqa: E731
            touch.direction, touch.terminal = 1, True
            return [("touch", touch)]
        if mode == "stuck":
            yld = lambda t, y: k * (y[0] - x4) - D * (1 + 1e-12)  # noqa: E731
            yld.direction, yld.terminal = 1, True
            sep = lambda t, y: y[0] - x4 + h                   # noqa: E731
            sep.direction, sep.terminal = -1, True
            return [("yield", yld), ("separate", sep)]
        arrest = lambda t, y: y[1] + 1e-10                     # noqa: E731
        arrest.direction, arrest.terminal = -1, True
        return [("arrest", arrest)]

    def _select(self, mode, t, x, v, x4):
        """The mode that holds just after ``t`` (a fixed point of the switching rules)."""
        k, D, c, m = self.k, self.D, self.c, self.m
        eps = 1e-13
        for _ in range(6):
            psi = x - x4
            F = self.force(t) + self.extra + self.W - c * v
            if mode == "open" and (psi > eps or (psi > -eps and v > 0)):
                mode = "stuck"
                continue
            if mode == "stuck":
                if k * psi >= D * (1 - 1e-12) and (v > 0 or (v == 0 and F - k * psi > 0)):
                    mode = "slipping"
                    continue
                if psi < eps and (v < 0 or (v == 0 and F < 0)):
                    mode = "open"
                    continue
            if mode == "slipping" and (v < 0 or (v == 0 and F - D <= 0)):
                mode = "stuck"
                continue
            return mode
        raise RuntimeError("reference mode selection does not settle")

    # -- the run ------------------------------------------------------------------------
    def run(self, t_end, x0=None, impulses=(), edges=(), t_eval=None):
        """From rest (``x0``: default the static equilibrium) to ``t_end``.

        ``impulses``: [(t, I [N s])]; ``edges``: [(t, force from then on [N])];
        instants at ``t_end`` are not applied (left limit).  Returns self with
        ``events`` [(t, name)], ``final`` = (x3, v3, x4) and, for ``t_eval``,
        ``samples`` = (t, x3, v3, x4).
        """
        x = min(self.W, self.D) / self.k if x0 is None else float(x0)
        v, x4, t = 0.0, 0.0, 0.0
        mode = self._select("open" if x <= 0 else "stuck", t, x, v, x4)
        instants = sorted({ti for ti, _ in impulses} | {ti for ti, _ in edges})
        instants = [ti for ti in instants if 0 < ti < t_end] + [t_end]
        kicks = {}
        for ti, I in impulses:
            kicks[ti] = kicks.get(ti, 0.0) + I
        levels = dict(edges)
        t_eval = None if t_eval is None else np.asarray(t_eval, float)
        samples = []
        self.events = []
        for stop in instants:
            while t < stop:
                ev = self._events(mode, x4)
                sol = solve_ivp(self._rhs(mode, x4), (t, stop), [x, v], method="DOP853",
                                rtol=RTOL, atol=ATOL, events=[e for _, e in ev],
                                dense_output=t_eval is not None)
                t_new = sol.t[-1]
                if t_eval is not None:
                    sel = (t_eval >= t) & (t_eval < t_new)
                    if np.any(sel):
                        yy = sol.sol(t_eval[sel])
                        x4s = yy[0] - self.D / self.k if mode == "slipping" \
                            else np.full(yy.shape[1], x4)
                        samples.append(np.vstack([t_eval[sel], yy[0], yy[1], x4s]))
                x, v = sol.y[0, -1], sol.y[1, -1]
                if mode == "slipping":
                    x4 = x - self.D / self.k
                t = t_new
                if sol.status == 1:
                    name = next(n for (n, _), te in zip(ev, sol.t_events) if te.size)
                    if name == "arrest":
                        v = 0.0
                    self.events.append((t, name))
                    target = {"touch": "stuck", "yield": "slipping", "separate": "open",
                              "arrest": "stuck"}[name]
                    mode = self._select(target, t, x, v, x4)
                else:
                    t = stop
            if stop >= t_end:
                break
            if stop in levels:
                self.extra = levels[stop]
            if stop in kicks:
                v += kicks[stop] / self.m
                self.events.append((stop, "impulse"))
            mode = self._select(mode, t, x, v, x4)
        self.final = (x, v, x4)
        if t_eval is not None:
            self.samples = np.hstack(samples) if samples else np.zeros((4, 0))
        return self

    def times(self, name):
        return np.array([t for t, n in self.events if n == name])


def impulse_train(I, f, t_end, phase=0.0):
    """The instants n/f + phase (n = 1, 2, ...) before ``t_end`` with impulse ``I``."""
    n = np.arange(1, int(math.floor((t_end - phase) * f)) + 2)
    times = n / f + phase
    return [(float(ti), float(I)) for ti in times if ti < t_end * (1 - 1e-12)]


def pulse_edges(F0, tau, f, t_end):
    """Rising and falling edges of rectangular pulses ``F0`` of width ``tau`` at n / f."""
    out = []
    for ti, _ in impulse_train(1.0, f, t_end):
        out.append((ti, float(F0)))
        out.append((ti + tau, 0.0))
    return [(ti, F) for ti, F in out if ti < t_end]


def amplification(r, zeta):
    """Steady-state amplification of the linear oscillator at frequency ratio ``r``."""
    return 1.0 / np.sqrt((1 - r ** 2) ** 2 + (2 * zeta * r) ** 2)


def slip_band(m1, k3, zeta, W, F0, D):
    """Frequencies [Hz] between which the linear steady-state medium force
    ``W + F0 A(f)`` exceeds ``D`` (the band where a slow sweep makes the plug slip)."""
    f_n = math.sqrt(k3 / m1) / (2 * math.pi)
    need = (D - W) / F0
    g = lambda r: amplification(r, zeta) - need          # noqa: E731
    r_peak = math.sqrt(max(1 - 2 * zeta ** 2, 1e-9))
    lo = brentq(g, 1e-6, r_peak)
    hi = brentq(g, r_peak, 50.0)
    return lo * f_n, hi * f_n


def pulse_peak_force(m1, k3, zeta, F0, tau, W=0.0, dt=2e-7):
    """Largest medium force N under one rectangular pulse ``F0`` of width ``tau``
    from static equilibrium when the plug cannot slip (``D`` infinite): the
    onset force of slip, sampled every ``dt`` on the reference's dense output."""
    t_end = tau + 4.0 * math.pi * math.sqrt(m1 / k3)
    ref = SceneA(m1, k3, 1e300, zeta, W).run(t_end, edges=[(1e-9, F0), (1e-9 + tau, 0.0)],
                                             t_eval=np.arange(0.0, t_end, dt))
    _, x, _, x4 = ref.samples
    return float(np.max(k3 * np.maximum(x - x4, 0.0)))
