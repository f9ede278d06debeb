"""Independent reference solutions for the scene tests (no vibrolib inside).

``SceneA`` integrates SCENES.md's equations of scene A written out by hand::

    m1 x3'' + c3 x3' = -N + F(t) + W,   c3 = 2 zeta sqrt(k3 m1)
    N = k3 (x3 - x4) stuck (x4' = 0); N = D slipping (x4 = x3 - D / k3); N = 0 open

with scipy's explicit Runge-Kutta DOP853 (rtol 1e-12) and its event location
(Brent's method on the dense output) for the switches; impulses are jumps of
x3' by I / m1, pulse edges are breakpoints of the integration.  It shares no
code with vibrolib (not even the mode logic), so agreement is evidence for
both the scenes' wiring and the library's hybrid solver.

``linear_amplitude`` and ``pulse_peak_force`` are the closed forms of the
linear oscillator (plug stuck, bit in contact) used by the claims tests.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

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
