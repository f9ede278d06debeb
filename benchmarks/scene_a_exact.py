"""Closed-form, event-driven reference solution of scene A (no vibrolib inside).

SCENES.md "Scene A", Eqs. 1-3 of the paper, written out by hand::

    m1 x3'' + c3 x3' = -N + F(t) + W,      c3 = 2 zeta sqrt(k3 m1)
    psi = x3 - x4
    stuck     N = k3 psi, x4' = 0          (while 0 <= k3 psi < D)
    slipping  N = D, x4 = x3 - D / k3      (while x3' > 0)
    open      N = 0                         (while psi < 0)

Between events every mode is the linear ODE ``m x'' + c x' + kappa x = Fc``
with constant coefficients (``kappa = k3`` stuck, 0 otherwise) and a constant
right-hand side (impulses are velocity jumps ``I / m1`` at ``t = n / f``;
pulses are constant ``F0`` on ``n / f <= t < n / f + tau``), so its solution
is written in closed form: about the equilibrium, with ``a = c / 2m`` and
``wd = sqrt(|kappa/m - a^2|)``,

    u(t) = exp(-a t) (u0 C(t) + (v0 + a u0) S(t)),   S = sin(wd t)/wd | t | sinh(wd t)/wd

which is continuous through critical damping (``wd -> 0``: ``S -> t``), so
``zeta = 1`` needs no special case and loses no digits.  Open and slipping
modes (``kappa = 0``) use ``expm1``.

Switches are roots of guard functions ``g`` on this trajectory, each written
so that it fires when ``g`` falls below zero.  They are found by a search that
cannot miss a crossing: the segment is cut on a grid finer than an eighth of
the damped half-period ``pi / wd``, so that ``g'`` (itself a closed form) has
at most one root per cell; each cell is split at that root (``brentq`` on
``g'``) into pieces on which ``g`` is monotone, and a piece contains a root of
``g`` exactly when ``g`` changes sign over it; the root is refined by
``brentq`` to ``4 eps`` relative.  A graze by less than ``GRAZE`` of the
guard's scale (1e-14 of ``D / k3`` for positions) counts as no crossing.

Usage::

    ref = SceneAExact(m1=10, k3=5e6, D=1.4e5, zeta=0.5, excitation="impulse",
                      I=600, f=15).solve(2.0)
    ref.final            # (x3, v3, x4) at t_end (left limit)
    ref.events           # [(t, kind)], kind in touch, separate, yield, arrest
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

EPS = np.finfo(float).eps
GRAZE = 1e-14          # a guard must go this far (relative to its scale) below 0 to fire
CELLS_PER_HALF_PERIOD = 8
CHUNK = 65536          # grid cells evaluated at once


class Mode:
    """``m x'' + c x' + kappa x = Fc`` in closed form, from ``(x0, v0)`` at local time 0."""

    def __init__(self, m, c, kappa, Fc):
        self.m, self.c, self.kappa, self.Fc = m, c, kappa, Fc
        self.a = c / (2.0 * m)
        if kappa > 0:
            w02 = kappa / m
            disc = self.a * self.a - w02
            self.sign = 1.0 if disc > 0 else -1.0        # over- / underdamped
            self.wd = math.sqrt(abs(disc))
            self.xe = Fc / kappa
            # r1 = -a + wd without cancellation (overdamped)
            self.r1 = -w02 / (self.a + self.wd) if disc > 0 else None
        else:
            self.b = c / m

    def state(self, x0, v0, tau):
        """``(x, v)`` at local times ``tau`` (arrays) [m, m/s]."""
        tau = np.asarray(tau, dtype=float)
        if self.kappa > 0:
            a, wd = self.a, self.wd
            u0 = x0 - self.xe
            q = v0 + a * u0
            if self.sign < 0:                                     # underdamped (and critical)
                e = np.exp(-a * tau)
                cw, sw = np.cos(wd * tau), np.sin(wd * tau)
                S = sw / wd if wd > 0 else tau                    # critical: wd = 0
                C, dC = cw, -wd * sw
            else:                                                 # overdamped
                S, C, dC, e = self._hyperbolic(tau)
            u = e * (u0 * C + q * S)
            du = -a * u + e * (u0 * dC + q * C)
            return self.xe + u, du
        b, Fm = self.b, self.Fc / self.m
        bt = b * tau
        if b > 0:
            E1 = -np.expm1(-bt) / b
            small = bt < 1e-2
            E2 = np.where(small, tau * tau * (0.5 - bt / 6 + bt ** 2 / 24 - bt ** 3 / 120
                                              + bt ** 4 / 720),
                          (bt + np.expm1(-bt)) / (b * b) if b > 0 else 0.0)
            ev = np.exp(-bt)
        else:
            E1, E2, ev = tau, tau * tau / 2, np.ones_like(tau)
        return x0 + v0 * E1 + Fm * E2, v0 * ev + Fm * E1

    def _hyperbolic(self, tau):
        """``S, C, C', exp(-a tau)`` of the overdamped case, with the exponentials
        combined where ``wd tau`` is large (no overflow of cosh, no 0 * inf)."""
        a, wd, r1 = self.a, self.wd, self.r1
        x = wd * tau
        big = x > 1.0
        xs = np.where(big, 0.0, x)
        e_small = np.exp(-a * np.where(big, 0.0, tau))
        # small wd tau: exp(-a tau) * (cosh, sinh/wd, wd sinh)
        S_s, C_s, dC_s = np.sinh(xs) / wd, np.cosh(xs), wd * np.sinh(xs)
        # large: factor exp(r1 tau) out; exp(-a tau) cosh = (exp(r1 tau) + exp(r2 tau)) / 2
        tb = np.where(big, tau, 0.0)
        e_big = np.exp(r1 * tb)
        rest = np.exp(-2.0 * wd * tb)
        S_b, C_b, dC_b = (1 - rest) / (2 * wd), (1 + rest) / 2, wd * (1 - rest) / 2
        S = np.where(big, S_b, S_s)
        C = np.where(big, C_b, C_s)
        dC = np.where(big, dC_b, dC_s)
        e = np.where(big, e_big, e_small)
        return S, C, dC, e

    def accel(self, x, v):
        return (self.Fc - self.c * v - self.kappa * x) / self.m

    def half_period(self):
        """``pi / wd`` for an underdamped mode, else None (g' then has at most one root)."""
        if self.kappa > 0 and self.sign < 0 and self.wd > 0:
            return math.pi / self.wd
        return None

    def settle_time(self, x0, v0, scale):
        """Local time after which the motion about the equilibrium is below 1e-18 scale
        (the guards are then constant); inf without damping."""
        if self.a <= 0 or (self.kappa == 0 and self.Fc != 0):
            return math.inf                 # undamped, or drifting at Fc / c
        amp = abs(x0 - self.xe) + abs(v0) * (1 / self.a + 1 / max(self.wd, self.a)) \
            if self.kappa > 0 else abs(v0) / self.b + abs(self.Fc) / (self.m * self.b ** 2)
        if amp == 0:
            return 0.0
        rate = self.a if self.kappa > 0 and self.sign < 0 else \
            (-self.r1 if self.kappa > 0 else self.b)
        return max(0.0, math.log(amp / (1e-18 * scale) + 1.0) / rate) * 1.5 + 1e-12


@dataclass
class Solution:
    """The reference trajectory: events, pieces and the final state."""

    events: list = field(default_factory=list)      # (t, kind)
    pieces: list = field(default_factory=list)      # (t0, t1, Mode, x0, v0, x4)
    final: tuple = (0.0, 0.0, 0.0)                  # x3, v3, x4 at t_end (left limit)
    work_in: float = 0.0                            # work of F and W [J]

    def sample(self, t):
        """``(x3, v3, x4)`` at the times ``t`` (each in the piece that ends there or after)."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((3, t.size))
        starts = np.array([p[0] for p in self.pieces])
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        for i in np.unique(idx):
            t0, _, mode, x0, v0, x4 = self.pieces[i]
            sel = idx == i
            x, v = mode.state(x0, v0, t[sel] - t0)
            out[0, sel], out[1, sel] = x, v
            out[2, sel] = x - mode.slip_offset if mode.slip_offset is not None else x4
        return out

    def times(self, kinds=("yield", "arrest")):
        return np.array([t for t, k in self.events if k in kinds])


class SceneAExact:
    """Scene A under an impulse or a rectangular pulse train, solved exactly.

    Parameters (SI): ``m1`` [kg], ``k3`` [N/m], ``D`` [N], ``zeta`` [-], ``W`` [N];
    ``excitation`` "impulse" (``I`` [N s], ``f`` [Hz]) or "pulse" (``F0`` [N],
    ``tau`` [s], ``f`` [Hz]); optionally ``x0, v0, x40`` the initial state
    (default: rest at the static equilibrium ``x3 = min(W, D) / k3``).
    """

    def __init__(self, m1=10.0, k3=5e6, D=1e5, zeta=0.5, W=0.0, excitation="impulse",
                 I=600.0, f=10.0, F0=3e5, tau=0.002, x0=None, v0=0.0, x40=0.0,
                 max_events=10_000_000):
        self.m, self.k, self.D, self.W = float(m1), float(k3), float(D), float(W)
        self.c = 2.0 * zeta * math.sqrt(self.k * self.m)
        self.excitation, self.I, self.f = excitation, float(I), float(f)
        self.F0, self.tau = float(F0), float(tau)
        self.x0 = min(self.W, self.D) / self.k if x0 is None else float(x0)
        self.v0, self.x40 = float(v0), float(x40)
        self.max_events = max_events
        self.pos_scale = self.D / self.k

    # -- time events ------------------------------------------------------------------
    def _time_events(self, t_end):
        """Sorted ``(t, kind, value)``: kind "impulse" (I) or "force" (F after t)."""
        T = 1.0 / self.f
        n = int(math.floor(t_end * self.f)) + 1
        out = []
        for j in range(1, n + 1):
            t = T + (j - 1) * T           # as vibrolib's schedule: start + k period
            # events at t_end itself are not applied: the final state is the left limit
            if self.excitation == "impulse":
                if t < t_end:
                    out.append((t, "impulse", self.I))
            else:
                if t < t_end:
                    out.append((t, "force", self.F0))
                if t + self.tau < t_end:
                    out.append((t + self.tau, "force", 0.0))
        return out

    # -- modes --------------------------------------------------------------------------
    def _mode(self, name, x4, F):
        Ft = F + self.W
        if name == "stuck":
            mode = Mode(self.m, self.c, self.k, Ft + self.k * x4)
        elif name == "slipping":
            mode = Mode(self.m, self.c, 0.0, Ft - self.D)
        else:
            mode = Mode(self.m, self.c, 0.0, Ft)
        mode.name = name
        mode.slip_offset = self.D / self.k if name == "slipping" else None
        return mode

    def _select(self, name, x, v, x4, F):
        """The mode the state ``(x, v, x4)`` under the force ``F`` is in (after a jump)."""
        Ft = F + self.W
        psi = x - x4
        if name == "slipping":
            return "slipping" if v > 0 or (v == 0 and Ft > self.D) else "stuck"
        if psi < 0 or (psi == 0 and v < 0):
            return "open"
        if self.k * psi >= self.D * (1 - 1e-12) and (v > 0 or (v == 0 and Ft > self.D)):
            return "slipping"
        return "stuck"

    def _guards(self, mode, x4):
        """``[(kind, g(x, v), g'(x, v), scale)]`` of a mode; a guard fires when g < 0."""
        D, k = self.D, self.k
        if mode.name == "stuck":
            return [("separate", lambda x, v: x - x4, lambda x, v: v, self.pos_scale),
                    ("yield", lambda x, v: D / k - (x - x4), lambda x, v: -v, self.pos_scale)]
        if mode.name == "slipping":
            return [("arrest", lambda x, v: v, lambda x, v: mode.accel(x, v),
                     self.vel_scale)]
        return [("touch", lambda x, v: x4 - x, lambda x, v: -v, self.pos_scale)]

    def _first_root(self, mode, x0, v0, x4, horizon):
        """Earliest ``(tau, kind)`` with a guard crossing in ``(0, horizon]``, or None."""
        guards = self._guards(mode, x4)
        h = mode.half_period()
        span = min(horizon, mode.settle_time(x0, v0, self.pos_scale))
        n_cells = 8 if h is None else max(8, int(math.ceil(span / (h / CELLS_PER_HALF_PERIOD))))
        best = None
        # positions carry the rounding of x3 - x4 (a few ulps of |x|), which for a
        # small D / k3 exceeds GRAZE * scale
        round_x = 8 * EPS * max(abs(x0), abs(x4))
        for kind, g, dg, scale in guards:
            tol = GRAZE * scale + (round_x if kind != "arrest" else 8 * EPS * abs(v0))

            def gt(tau, g=g):
                return float(g(*mode.state(x0, v0, np.array([tau])))[0])

            def dgt(tau, dg=dg):
                x, v = mode.state(x0, v0, np.array([tau]))
                return float(dg(x, v)[0])

            limit = span if best is None else min(span, best[0])
            root = self._scan(mode, x0, v0, g, dg, gt, dgt, tol, limit, n_cells, span)
            if root is not None and (best is None or root < best[0]):
                best = (root, kind)
        if best is None and span < horizon:
            # after settling every guard is constant; check it at the horizon
            for kind, g, dg, scale in guards:
                if float(g(*mode.state(x0, v0, np.array([horizon])))[0]) < -GRAZE * scale:
                    raise RuntimeError(f"guard {kind} negative after settling")
        return best

    def _scan(self, mode, x0, v0, g, dg, gt, dgt, tol, limit, n_cells, span):
        for c0 in range(0, n_cells, CHUNK):
            edges = span * (np.arange(c0, min(c0 + CHUNK, n_cells) + 1) / n_cells)
            if edges[0] >= limit:
                return None
            x, v = mode.state(x0, v0, edges)
            G, dG = g(x, v), dg(x, v)
            if c0 == 0:
                G = G.copy()
                if G[0] < -tol:
                    return 0.0            # fires at once (the mode selection disagrees)
                G[0] = max(G[0], 0.0)
            for i in self._candidate_cells(G, dG, tol):
                lo, hi = edges[i], edges[i + 1]
                pieces = [(lo, G[i]), (hi, G[i + 1])]
                if dG[i] * dG[i + 1] < 0:
                    tm = brentq(dgt, lo, hi, xtol=1e-300, rtol=4 * EPS)
                    pieces.insert(1, (tm, gt(tm)))
                for (a, ga), (b, gb) in zip(pieces, pieces[1:]):
                    if gb < -tol:
                        if ga <= 0:
                            return a
                        return brentq(gt, a, b, xtol=1e-300, rtol=4 * EPS)
        return None

    @staticmethod
    def _candidate_cells(G, dG, tol):
        """Cells that may hold a crossing: g ends below -tol, or g' changes sign there
        with an interior minimum that may dip below -tol."""
        ends_low = G[1:] < -tol
        turns = (dG[:-1] * dG[1:] < 0) & (dG[:-1] < 0)
        return np.flatnonzero(ends_low | turns)

    # -- the event loop -----------------------------------------------------------------
    def solve(self, t_end):
        """Integrate from 0 to ``t_end`` [s]; returns a :class:`Solution`."""
        self.vel_scale = max(self.I / self.m, self.F0 * self.tau / self.m,
                             self.D / math.sqrt(self.k * self.m))
        sol = Solution()
        t, x, v, x4, F = 0.0, self.x0, self.v0, self.x40, 0.0
        name = self._select("stuck", x, v, x4, F)
        schedule = self._time_events(t_end) + [(t_end, "end", None)]
        k_ev = 0
        work = 0.0
        pulse_x = None
        count = zero_length = 0
        while True:
            t_next, kind_next, value = schedule[k_ev]
            mode = self._mode(name, x4, F)
            root = self._first_root(mode, x, v, x4, t_next - t)
            tau = t_next - t if root is None else root[0]
            t1 = t_next if root is None else t + tau
            sol.pieces.append((t, t1, mode, x, v, x4))
            xe, ve = (float(q[0]) for q in mode.state(x, v, np.array([tau])))
            if name == "slipping":
                x4 = xe - self.D / self.k
            zero_length = zero_length + 1 if tau == 0 else 0
            if zero_length > 10:
                raise RuntimeError(f"reference: switches without progress at t = {t1!r}")
            t, x, v = t1, xe, ve
            count += 1
            if count > self.max_events:
                raise RuntimeError(f"more than {self.max_events} events")
            if root is not None:
                kind = root[1]
                sol.events.append((t, kind))
                if kind == "touch":
                    x = x4                     # exactly on the surface
                    name = self._select("stuck", x, v, x4, F)
                elif kind == "separate":
                    x, name = x4, "open"
                elif kind == "yield":
                    x4 = x - self.D / self.k
                    name = "slipping"
                elif kind == "arrest":
                    v, name = 0.0, "stuck"
                continue
            # a time event (or the end)
            if kind_next == "end":
                break
            k_ev += 1
            if kind_next == "impulse":
                dv = value / self.m
                work += value * (v + dv / 2)          # I times the mean of v- and v+
                v += dv
            else:
                if value > 0:
                    pulse_x = x
                else:
                    work += F * (x - pulse_x)
                    pulse_x = None
                F = value
            name = self._select(name, x, v, x4, F)
        if pulse_x is not None:
            work += F * (x - pulse_x)
        work += self.W * (x - self.x0)
        sol.final = (x, v, x4)
        sol.work_in = work
        return sol

    def peak_force_single_impulse(self, t_max):
        """Largest ``k3 psi`` after one impulse at t = 1/f from rest, plug held [N]:
        used to place a yield threshold just above or below it (near-grazing)."""
        mode = Mode(self.m, self.c, self.k, self.W)
        v0 = self.I / self.m
        h = mode.half_period()
        n = 4096
        tau = np.linspace(0, t_max if h is None else min(t_max, 2 * h), n)
        x, v = mode.state(self.x0, v0, tau)
        i = int(np.argmax(x))
        if 0 < i < n - 1:
            tm = brentq(lambda s: float(mode.state(self.x0, v0, np.array([s]))[1][0]),
                        tau[i - 1], tau[i + 1], xtol=1e-300, rtol=4 * EPS)
            return self.k * float(mode.state(self.x0, v0, np.array([tm]))[0][0])
        return self.k * float(x[i])
