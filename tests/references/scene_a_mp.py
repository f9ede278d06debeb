"""Scene A under a sine force at 40 significant digits (mpmath): in closed form, and
for a linear sweep by a Taylor-series ODE solver.

The same equations as :class:`references.scene_a.SceneA` (SCENES.md; no vibrolib
inside; under a sine no ODE solver either)::

    open      m x'' + c x' = W + F0 sin(w t)                 (psi = x - x4 < 0)
    stuck     m x'' + c x' + k (x - x4) = W + F0 sin(w t)    (0 <= k psi < D)
    slipping  m x'' + c x' = W + F0 sin(w t) - D, x4 = x - D / k

Each mode is solved in closed form (homogeneous part from the characteristic
roots, particular part from the complex amplitude; critical damping by its own
formula), every switch is a root of a closed form: a sign scan of the guard and
of its rate on a grid of 64 points per period (of the forcing and of the mode),
a maximum between two points located on the rate, then the crossing refined by
bisection to 1e-30 s (a swept mode: the same on mpmath's Taylor-series solution,
see :class:`SceneASinePrecise`).  No guard is shifted: the switching rules are those of
the mathematics (a guard fires where it crosses zero).  Why it exists: the
DOP853 reference (rtol 1e-12, guards shifted by hairs of 1e-15 m and 1e-10 m/s
so that it cannot chatter) is accurate to ~1e-12 per switch; under a cascade of
flights that multiply every difference of a touch instant by ~2.5, its
deviation from the exact solver grows to 3e-10 of the motion's scale and says
nothing about which of the two is right.  This one is right to far below
double precision.
"""

from __future__ import annotations

import mpmath as mp

DPS = 40


class SceneASinePrecise:
    """Parameters in SI units as floats (taken exactly: the double values are the
    case); ``run(t_end)`` from ``x0`` at rest, ``x4 = 0``.

    ``rate`` [Hz/s] nonzero makes the force a linear sweep ``F0 sin(2 pi (f t +
    rate t^2 / 2))`` (the crosscheck's sweeps), which has no elementary closed form:
    each mode is then integrated by mpmath's Taylor-series solver
    (:func:`mpmath.odefun`, to the working precision, no step-size control to
    trust), 0.1-0.3 s of CPU per ms of motion (a crosscheck sweep of 0.3 s: 1.5 to
    7 min)."""

    def __init__(self, m1, k3, D, zeta, W, F0, f, rate=0.0):
        with mp.workdps(DPS):
            self.m, self.k, self.D = mp.mpf(m1), mp.mpf(k3), mp.mpf(D)
            # the dashpot as the scene computes it, in double: the case is its value
            import math
            self.c = mp.mpf(2.0 * zeta * math.sqrt(k3 * m1))
            self.W, self.F0 = mp.mpf(W), mp.mpf(F0)
            self.w = 2 * mp.pi * mp.mpf(f)
            self.f0, self.rate = mp.mpf(f), mp.mpf(rate)

    # -- one mode from (t0, x0, v0) -------------------------------------------------------
    def _piece(self, mode, t0, x0, v0, x4):
        """``(x(t), v(t), a(t))`` of ``mode`` from the state at ``t0`` (absolute time)."""
        if self.rate != 0:
            return self._swept_piece(mode, t0, x0, v0, x4)
        m, k, c, w = self.m, self.k, self.c, self.w
        F_const = self.W - (self.D if mode == "slipping" else 0)
        kk = k if mode == "stuck" else mp.mpf(0)
        # particular part: x_p = X0 + Re(Z exp(i w t)) / i-shifted: sin(w t) = Im exp(i w t)
        Z = self.F0 / (kk - m * w * w + 1j * c * w)          # x_p = Im(Z e^{i w t}) + xs
        if mode == "stuck":
            xs = x4 + F_const / k
            vs = mp.mpf(0)
        else:
            xs = None                                         # x_p = (F/c) t + Im(Z e^{i w t})
            vs = F_const / c

        def xp(t):
            e = mp.expj(w * t)
            base = xs if xs is not None else vs * t
            return base + mp.im(Z * e)

        def vp(t):
            return vs + mp.im(1j * w * Z * mp.expj(w * t))

        def ap(t):
            return mp.im(-w * w * Z * mp.expj(w * t))

        dx, dv = x0 - xp(t0), v0 - vp(t0)
        if mode == "stuck":
            disc = c * c - 4 * m * k
            if disc == 0:
                lam = -c / (2 * m)
                A, B = dx, dv - lam * dx                       # (A + B s) e^{lam s}

                def xh(s):
                    return (A + B * s) * mp.exp(lam * s)

                def vh(s):
                    return (B + lam * (A + B * s)) * mp.exp(lam * s)

                def ah(s):
                    return (2 * lam * B + lam * lam * (A + B * s)) * mp.exp(lam * s)
            else:
                r = mp.sqrt(mp.mpc(disc))
                l1, l2 = (-c + r) / (2 * m), (-c - r) / (2 * m)
                C1 = (dv - l2 * dx) / (l1 - l2)
                C2 = dx - C1

                def xh(s):
                    return mp.re(C1 * mp.exp(l1 * s) + C2 * mp.exp(l2 * s))

                def vh(s):
                    return mp.re(C1 * l1 * mp.exp(l1 * s) + C2 * l2 * mp.exp(l2 * s))

                def ah(s):
                    return mp.re(C1 * l1 ** 2 * mp.exp(l1 * s) + C2 * l2 ** 2 * mp.exp(l2 * s))
        else:
            # m v' + c v = F(t): v_h = dv e^{-c s / m}, x_h = dx + dv m / c (1 - e^{-c s / m})
            g = c / m

            def xh(s):
                return dx + dv / g * (1 - mp.exp(-g * s))

            def vh(s):
                return dv * mp.exp(-g * s)

            def ah(s):
                return -g * dv * mp.exp(-g * s)

        return ((lambda t: xp(t) + xh(t - t0)), (lambda t: vp(t) + vh(t - t0)),
                (lambda t: ap(t) + ah(t - t0)))

    def _swept_piece(self, mode, t0, x0, v0, x4):
        """The mode under the sweep by mpmath's Taylor-series ODE solver from ``t0``."""
        m, k, c, D, W, F0 = self.m, self.k, self.c, self.D, self.W, self.F0
        f0, rate = self.f0, self.rate

        def acc(t, x, v):
            F = W + F0 * mp.sin(2 * mp.pi * (f0 * t + rate * t * t / 2)) - c * v
            if mode == "stuck":
                F -= k * (x - x4)
            elif mode == "slipping":
                F -= D
            return F / m

        sol = mp.odefun(lambda t, y: [y[1], acc(t, y[0], y[1])], t0, [x0, v0])

        def X(t):
            return sol(t)[0]

        def V(t):
            return sol(t)[1]

        def A(t):
            x, v = sol(t)
            return acc(t, x, v)
        return X, V, A

    def _guards(self, mode, X, V, A, x4):
        """``[(name, g, g', direction, target)]`` of ``mode``."""
        k, D = self.k, self.D
        if mode == "open":
            return [("touch", lambda t: X(t) - x4, V, 1, "stuck")]
        if mode == "stuck":
            return [("yield", lambda t: k * (X(t) - x4) - D, lambda t: k * V(t), 1, "slipping"),
                    ("separate", lambda t: X(t) - x4, V, -1, "open")]
        return [("arrest", V, A, -1, "stuck")]

    def _period(self, mode, t_end):
        m, k, c = self.m, self.k, self.c
        T = 1 / (self.f0 + abs(self.rate) * t_end)     # the sweep's shortest period
        if mode == "stuck":
            T = min(T, 2 * mp.pi / mp.sqrt(k / m))
        return min(T, m / c) if c > 0 else T

    @staticmethod
    def _bisect(f, a, b, fa):
        """Root of ``f`` in ``[a, b]`` with ``f(a) = fa`` of the other sign than ``f(b)``,
        to 1e-30 s (returns the end on the firing side)."""
        while b - a > mp.mpf("1e-30"):
            x = (a + b) / 2
            fx = f(x)
            if (fx > 0) == (fa > 0):
                a, fa = x, fx
            else:
                b = x
        return b

    def _first_switch(self, mode, t0, t1, X, V, A, x4):
        """The first switch after ``t0`` (before ``t1``): ``(t, name, target)`` or None.
        All guards are scanned together, point by point, so that nothing past the
        first interval with a switch is evaluated (a swept piece is integrated only
        as far as it is looked at)."""
        n = int(mp.ceil((t1 - t0) / (self._period(mode, t1) / 64))) + 1
        guards = []
        for name, g, dg, d, target in self._guards(mode, X, V, A, x4):
            f = lambda t, g=g, d=d: d * g(t)                   # noqa: E731
            df = lambda t, dg=dg, d=d: d * dg(t)               # noqa: E731
            # (a guard born on its surface at the restart may round to either side
            # of zero: it fires only once it crosses, as in first_crossing)
            guards.append([name, target, f, df, min(f(t0), 0), df(t0)])
        ta = t0
        for i in range(1, n + 1):
            tb = t0 + (t1 - t0) * i / n
            best = None
            for gd in guards:
                name, target, f, df, fa, ra = gd
                fb, rb = f(tb), df(tb)
                hit = None
                if fa <= 0 < fb:
                    hit = self._bisect(f, ta, tb, fa)
                elif fa <= 0 and fb <= 0 and ra > 0 > rb:
                    # a maximum between the points: located on the rate
                    tm = self._bisect(df, ta, tb, ra)
                    if f(tm) > 0:
                        hit = self._bisect(f, ta, tm, fa)
                if hit is not None and (best is None or hit < best[0]):
                    best = (hit, name, target)
                gd[4], gd[5] = fb, rb
            if best is not None:
                return best
            ta = tb
        return None

    def run(self, t_end, x0):
        """Events ``[(t, name)]`` (floats) and ``pieces`` for :meth:`evaluate`."""
        with mp.workdps(DPS):
            t, x, v, x4 = mp.mpf(0), mp.mpf(x0), mp.mpf(0), mp.mpf(0)
            # (as SceneA and the scene: the bit at the surface, x0 = 0, starts open)
            mode = "open" if x <= 0 else ("stuck" if self.W < self.D else "slipping")
            self.events, self.pieces = [], []
            t_end = mp.mpf(t_end)
            while t < t_end:
                X, V, A = self._piece(mode, t, x, v, x4)
                hit = self._first_switch(mode, t, t_end, X, V, A, x4)
                t1 = hit[0] if hit is not None else t_end
                self.pieces.append((t, t1, mode, X, x4))
                x, v = X(t1), V(t1)
                if mode == "slipping":
                    x4 = x - self.D / self.k
                t = t1
                if hit is None:
                    break
                name = hit[1]
                if name == "arrest":
                    v = mp.mpf(0)
                self.events.append((float(t), name))
                mode = hit[2]
        return self

    def evaluate(self, times):
        """``(x3, x4)`` as floats at ``times`` (each in the piece that holds it; an
        instant on a switch belongs to the piece after it)."""
        x3, x4s = [], []
        with mp.workdps(DPS):
            for tf in times:
                t = mp.mpf(float(tf))
                piece = next((p for p in self.pieces if p[0] <= t < p[1]), self.pieces[-1])
                t0, t1, mode, X, x4 = piece
                xv = X(t)
                x3.append(float(xv))
                x4s.append(float(xv - self.D / self.k if mode == "slipping" else x4))
        return x3, x4s
