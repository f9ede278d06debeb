"""Guards during a run: their values, tolerance bands, projection, and their state
at a restart.

A guard is a component's switching function (a contact's gap, a plug's force
excess over its threshold); it fires when it crosses zero in its direction.
Root location leaves it off zero by about the integration tolerance, and a
restart on its surface must neither lose a crossing nor find the same one again
a rounding error later.  :class:`GuardTools` evaluates guards and handles the
tolerance geometry; :class:`RestartGuards` owns what is decided about each guard
at a restart (released shifts, re-armed creeping guards, the Zeno count).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ChatteringError

SCALAR_MAX = 32
"""Up to this many guard-gradient entries (or guards) the per-event guard arithmetic
runs on Python floats instead of numpy calls on tiny arrays."""


def _gradient_index(mode):
    """``mode.guard_grad_index`` as two index arrays (guard, unknown), once per mode."""
    idx = mode.__dict__.get("_grad_arrays")
    if idx is None:
        pairs = np.array(mode.guard_grad_index, dtype=int).reshape(-1, 2)
        idx = mode._grad_arrays = (pairs[:, 0].copy(), pairs[:, 1].copy())
    return idx


class _ModeGuards:
    """What the guard questions of one mode need that depends on the mode and the
    run's tolerances only (built once per mode and run, not at every event)."""

    __slots__ = ("m", "gk", "gj", "dirs", "dirs_list", "atol_gj", "slots_gj", "movable",
                 "rows", "grads", "small", "entries", "atol", "slots", "rows_list",
                 "scalar_projection", "labels", "paths")

    def __init__(self, mode, tol):
        self.m = len(mode.guards)
        # (a label is built from the component tree at every use)
        self.labels = [gi.label for gi in mode.guards]
        self.paths = [gi.component.path for gi in mode.guards]
        self.gk, self.gj = _gradient_index(mode)
        self.dirs = np.array(mode.directions, dtype=float)
        self.dirs_list = list(mode.directions)
        self.atol_gj = tol.atol_vector(mode)[self.gj]
        self.slots_gj = tol.slots(mode)[self.gj]
        self.movable = mode.differential & ~mode.pinned
        # per guard: which gradient entries move which unknowns in a projection
        # (differential, not pinned); a guard names an unknown once, so a plain
        # indexed store builds its gradient row
        self.rows = {}
        for k in range(self.m):
            sel = np.flatnonzero((self.gk == k) & self.movable[self.gj])
            self.rows[k] = (sel, self.gj[sel])
        self.grads = np.zeros(self.gk.size)
        # the same numbers as Python lists, for the scalar paths below: for a few
        # entries, Python floats take a fraction of the time of numpy calls on tiny
        # arrays, with the same IEEE operations in the same order (so the same bits)
        self.small = self.gk.size <= SCALAR_MAX
        self.entries = list(zip(self.gk.tolist(), self.gj.tolist(), self.atol_gj.tolist(),
                                self.slots_gj.tolist()))
        self.atol = tol.atol_vector(mode).tolist()
        self.slots = tol.slots(mode)
        self.rows_list = {k: list(zip(sel.tolist(), cols.tolist()))
                          for k, (sel, cols) in self.rows.items()}
        # numpy sums fewer than 8 numbers one after the other from 0 (as a Python
        # loop does); from 8 on it sums pairwise, so the scalar projection must then
        # have at most two nonzero terms per guard (their sum has no order)
        self.scalar_projection = mode.n < 8 or all(len(r) <= 2
                                                   for r in self.rows_list.values())


class GuardState:
    """Values, rates and bands of one mode's guards at one state ``(t, y, y')``,
    each computed once when first asked for (several decisions at an event ask
    the same questions of the same state)."""

    __slots__ = ("tools", "mode", "t", "y", "yp", "_g", "_band", "_band_list", "_rates")

    def __init__(self, tools, mode, t, y, yp):
        self.tools, self.mode, self.t, self.y, self.yp = tools, mode, t, y, yp
        self._g = self._band = self._band_list = self._rates = None

    @property
    def g(self) -> np.ndarray:
        if self._g is None:
            self._g = self.tools.values(self.mode, self.t, self.y, self.yp)
        return self._g

    @property
    def band(self) -> np.ndarray:
        if self._band is None:
            self._band = np.array(self.band_list, dtype=float)
        return self._band

    @property
    def band_list(self) -> list:
        """:attr:`band` as Python floats (the decisions made of it are scalar)."""
        if self._band_list is None:
            self._band_list = self.tools.band_list(self.mode, self.t, self.y, self.yp)
        return self._band_list

    @property
    def rates(self) -> dict:
        if self._rates is None:
            self._rates = self.tools.rates(self.mode, self.t, self.y, self.yp)
        return self._rates


class GuardTools:
    """Guard values, rates, tolerance bands and the projection onto a surface."""

    def __init__(self, p, tolerances):
        self.p = p
        self.tol = tolerances
        self._modes: dict = {}          # mode key -> _ModeGuards

    def plan(self, mode) -> _ModeGuards:
        """The per-mode constants of the guard questions (once per mode)."""
        mg = self._modes.get(mode.key)
        if mg is None:
            mg = self._modes[mode.key] = _ModeGuards(mode, self.tol)
        return mg

    def at(self, mode, t, y, yp) -> GuardState:
        """The guards of ``mode`` at ``(t, y, y')``, computed on demand, once each."""
        return GuardState(self, mode, t, y, yp)

    def values(self, mode, t, y, yp) -> np.ndarray:
        g = np.zeros(len(mode.guards))
        if mode.guards:
            mode.guard_fn(t, y, yp, self.p, g)
        return g

    def rates(self, mode, t, y, yp) -> dict:
        """Rates of the guards that have one (index -> value, Python floats: the
        decisions made of them are a few scalar operations each)."""
        if not mode.rate_index:
            return {}
        out = np.zeros(len(mode.rate_index))
        mode.rate_fn(t, y, yp, self.p, out)
        return dict(zip(mode.rate_index, out.tolist()))

    def bands(self, mode, t, y, yp) -> np.ndarray:
        """Tolerance of each guard: what its value may be off by.

        The variables' errors are taken as IDA's, ``rtol * |y| + atol``, with
        ``|y|`` the largest magnitude seen so far in the run (a velocity found
        at a root is off by the tolerance of the velocity's scale, not of zero).
        """
        mg = self.plan(mode)
        if not mg.m:
            return np.zeros(0)
        grads = mg.grads
        mode.guard_grad_fn(t, y, yp, self.p, grads)
        if mg.small:
            return np.array(self._bands_scalar(mg, y, grads))
        scale = np.maximum(np.abs(np.asarray(y, float)[mg.gj]), self.tol._mag[mg.slots_gj])
        contrib = np.abs(grads) * (self.tol.rtol * scale + mg.atol_gj)
        band = np.bincount(mg.gk, weights=contrib, minlength=mg.m)
        return 10.0 * band

    def band_list(self, mode, t, y, yp) -> list:
        """:meth:`bands` as a list of Python floats."""
        mg = self.plan(mode)
        if mg.small and mg.m:
            mode.guard_grad_fn(t, y, yp, self.p, mg.grads)
            return self._bands_scalar(mg, y, mg.grads)
        return self.bands(mode, t, y, yp).tolist()

    def _bands_scalar(self, mg, y, grads):
        """:meth:`bands` in Python floats, as a list (the same operations in the same
        order as numpy's: ``np.maximum`` propagating NaN, ``np.bincount`` summing in
        order)."""
        yl = np.asarray(y, float).tolist()
        mag = self.tol._mag.item
        rtol = self.tol.rtol
        band = [0.0] * mg.m
        for (k, j, atol, slot), gr in zip(mg.entries, grads.tolist()):
            a, b = abs(yl[j]), mag(slot)
            scale = a if (a > b or a != a) else b
            band[k] += abs(gr) * (rtol * scale + atol)
        return [10.0 * b for b in band]

    def project(self, mode, t, y, yp, fired):
        """Put the state exactly on the switching surfaces of the guards that fired.

        Root location leaves a guard off zero by about the tolerance (a sticking
        velocity of 1e-10 m/s instead of 0).  The differential variables are moved
        by the least change, weighted by their tolerances, that makes each fired
        guard zero; algebraic variables are re-solved afterwards anyway.  (Two
        passes, for curved guards; the second is skipped when the first moved
        nothing, as it would find the same.)
        """
        mg = self.plan(mode)
        if mg.scalar_projection:
            return self._project_scalar(mg, mode, t, y, yp, fired)
        weights = self.tol.weights(mode, y)
        w2 = weights ** 2
        limit = 100 * weights
        grads = np.zeros(mg.gk.size)
        for _ in range(2):
            g = self.values(mode, t, y, yp)
            mode.guard_grad_fn(t, y, yp, self.p, grads)
            moved = False
            for gi in fired:
                sel, cols = mg.rows[gi.index]
                if not sel.size:
                    continue            # nothing it may move (denominator 0)
                row = np.zeros(mode.n)
                row[cols] += grads[sel]
                denom = float(((weights * row) ** 2).sum())
                if denom > 0:
                    shift = g[gi.index] * w2 * row / denom
                    if (np.abs(shift) <= limit).all():
                        y = y - shift
                        moved = True
            if not moved:
                break
        return y

    def _project_scalar(self, mg, mode, t, y, yp, fired):
        """:meth:`project` in Python floats, operation for operation as its numpy
        form (so with the same result to the bit) at a fraction of its cost."""
        yl = np.asarray(y, float).tolist()
        rtol = self.tol.rtol
        w = []
        for yj, sj, aj in zip(yl, self.tol._mag[mg.slots].tolist(), mg.atol):
            a = abs(yj)
            w.append(rtol * (a if (a > sj or a != a) else sj) + aj)
        w2 = [wj * wj for wj in w]
        limit = [100 * wj for wj in w]
        n = mode.n
        grads = np.zeros(mg.gk.size)
        ya = np.array(yl)
        for _ in range(2):
            g = self.values(mode, t, ya, yp).tolist()
            mode.guard_grad_fn(t, ya, yp, self.p, grads)
            gr = grads.tolist()
            moved = False
            for gi in fired:
                entries = mg.rows_list[gi.index]
                if not entries:
                    continue
                row = [0.0] * n
                for si, c in entries:
                    row[c] = 0.0 + gr[si]
                denom = 0.0
                for wj, rj in zip(w, row):
                    q = wj * rj
                    denom += q * q
                if denom > 0:
                    gk = g[gi.index]
                    shift = [gk * w2j * rj / denom for w2j, rj in zip(w2, row)]
                    if all(abs(sj) <= lj for sj, lj in zip(shift, limit)):
                        yl = [yj - sj for yj, sj in zip(yl, shift)]
                        moved = True
            if not moved:
                break
            ya = np.array(yl)
        return ya

    def restart_offsets(self, mode, g, band) -> np.ndarray:
        """Shifts of the guards within their band on the firing side at a restart:
        each is moved one band to the other side, so that it fires as soon as it
        really moves on and never for the instant it was born at (SUNDIALS masks
        roots that are exactly zero at a restart, which would lose the crossing)."""
        mg = self.plan(mode)
        if mg.m <= SCALAR_MAX:
            out = [0.0] * mg.m
            if not isinstance(g, list):         # (the settling passes lists)
                g, band = g.tolist(), band.tolist()
            for k, (d, gk, b) in enumerate(zip(mg.dirs_list, g, band)):
                side = float(d) * gk
                if side >= 0 and side <= b:
                    out[k] = gk + d * (b if (b > 1e-300 or b != b) else 1e-300)
            return np.array(out)
        dirs = mg.dirs
        g, band = np.asarray(g, float), np.asarray(band, float)
        side = dirs * g
        offsets = np.zeros(len(mode.guards))
        near = (side >= 0) & (side <= band)
        if near.any():
            offsets[near] = g[near] + dirs[near] * np.maximum(band[near], 1e-300)
        return offsets

    def missed_crossing(self, mode, offsets, before, after, candidates):
        """A guard on its firing side at its extremum crossed zero inside the step.

        IDA checks signs only at step ends, so a shallow excursion (a grazing
        contact that penetrates for a fraction of a step) would be lost.  The
        crossing is estimated on the cubic Hermite interpolant of the guard over
        the step (its values and rates at both ends); the caller then re-runs the
        step with a stop there.  Returns the estimated instant, or ``None``.
        """
        (t0, y0, yp0), (t1, y1, yp1) = before, after
        if not t1 > t0:
            return None
        g0 = self.values(mode, t0, y0, yp0) - offsets
        g1 = self.values(mode, t1, y1, yp1) - offsets
        r0, r1 = self.rates(mode, t0, y0, yp0), self.rates(mode, t1, y1, yp1)
        band = self.bands(mode, t1, y1, yp1)
        best = None
        h = t1 - t0
        for k in candidates:
            d = mode.guards[k].guard.direction
            if d * g1[k] <= band[k] or d * g0[k] > 0:
                continue
            # Hermite basis on s in [0, 1]
            a, b, da, db = g0[k], g1[k], r0.get(k, 0.0) * h, r1.get(k, 0.0) * h
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                s2, s3 = mid * mid, mid * mid * mid
                val = ((2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + mid) * da
                       + (-2 * s3 + 3 * s2) * b + (s3 - s2) * db)
                if d * val > 0:
                    hi = mid
                else:
                    lo = mid
            tc = t0 + hi * h
            if best is None or tc < best:
                best = tc
        return best


class RestartGuards:
    """What is decided about each guard at and after a restart.

    Three mechanisms share one question, whether a guard that fires near a
    restart really switches:

    * :meth:`leaving_now`: a guard resting on its surface that the event makes
      leave at a finite rate switches at the event, once;
    * :meth:`creeping`: a guard that crosses at a rate too small to cross its
      band within the fastest time scale is re-armed once instead;
    * :meth:`check_zeno`: a guard that fires again a negligible time after the
      restart, without ever leaving its band, three times in a row, is Zeno.

    Their state (the instant of the last restart, the guards re-armed since,
    the Zeno counts) lives here; :meth:`restarted` and :meth:`time_event` reset
    it.  Restart shifts themselves are the integrator's ``offsets``, released by
    :meth:`release` once a guard has left its band.
    """

    def __init__(self, tools: GuardTools, scales, negligible, result):
        self.tools = tools
        self.scales = scales
        self.negligible = negligible        # negligible(t): a negligible duration [s]
        self.result = result
        self.t_restart = -math.inf
        self.rearmed: set = set()           # (mode key, guard index) re-armed since
        self.within_band: dict = {}         # guard label -> firings within its band

    def restarted(self, t) -> None:
        """The integration restarts at ``t`` (an event, or the start)."""
        self.t_restart = t
        self.rearmed.clear()

    def time_event(self) -> None:
        """An external event (a blow, a pulse edge) starts a new sequence: switches
        that follow it are not an accumulation of the previous ones."""
        self.within_band.clear()

    def leaving_now(self, mode, t, y, yp, side, band, at=None):
        """Guards within their band that cross it to the firing side at once.

        A state resting on a switching surface when an impulse or a time event
        arrives (a bit at rest exactly on the medium, hit by the next blow) leaves
        the surface at a finite rate: the guard switches now, once, instead of
        being shifted off zero and found again a rounding error later (which the
        Zeno check would then count as a switch within the band).
        """
        if not mode.rate_index:
            return []
        rates = at.rates if at is not None else self.tools.rates(mode, t, y, yp)
        dt = None
        out = []
        for k, rate in rates.items():
            d = mode.directions[k]
            if abs(side[k]) <= band[k] and d * rate > 0:
                if dt is None:          # (only for a guard resting on its surface)
                    dt = self.negligible(t)
                if side[k] + d * rate * dt > band[k]:
                    out.append(mode.guards[k])
        return out

    def creeping(self, mode, solver, t, y, yp, fired, at=None):
        """Fired guards that crossed zero creeping: at a rate so small that crossing
        their tolerance band takes longer than the system's fastest time scale.

        Such a crossing is not resolved by the tolerances (a bit at critical damping
        creeps back to the medium's surface, psi -> 0 from above, and "crosses" at
        psi ~ 1e-17 m by rounding).  The guard is re-armed instead, once: shifted by
        a tenth of its band (the integration's tolerance), so that it fires again
        only once it has really moved on to its firing side, and then switches
        (``solver.offsets``, released again when it moves back out of the band).
        """
        fastest = self.scales.fastest
        if not math.isfinite(fastest) or not mode.rate_index or \
                t - self.t_restart <= self.negligible(t):
            # (at a restart a guard on its surface is the settling's business: an
            # integrator that isolates roots itself fires it at once, correctly)
            return []
        if at is None:
            at = self.tools.at(mode, t, y, yp)
        rates = at.rates
        out = []
        for gi in fired:
            k = gi.index
            if (mode.key, k) in self.rearmed:
                # it fired again after moving that much further: a slow but real
                # crossing (a preload spring compressed by a force ramped over 100 s)
                continue
            if k not in rates:
                continue
            # a tenth of the band: the integration's own tolerance (a shallow contact
            # of a few bands, 1.5e-8 m at a band of 1.2e-8 m, is a real one)
            tol = 0.1 * at.band_list[k]
            if abs(rates[k]) * fastest < tol:
                self.rearmed.add((mode.key, k))
                d = mode.directions[k]
                solver.offsets[k] = at.g[k] + d * tol
                out.append(gi)
        return out

    def check_zeno(self, t, fired, solver, y, yp, at=None):
        """A guard firing again, a negligible time after the last restart and before it
        ever left its tolerance band, switches within tolerance: three times in a row
        is Zeno behaviour (a bouncing mass coming to rest) or sliding along the
        switching surface.  (A guard that starts on its surface and moves off at a
        finite pace, such as a bit at rest on the medium pushed by a pulse, crosses
        once, later than negligible: that is a real switch.)"""
        mode = solver.mode
        if at is None:
            at = self.tools.at(mode, t, y, yp)
        labels = self.tools.plan(mode).labels
        for gi in fired:
            # negligible: within 1e-6 of the system's fastest time scale, or within ten
            # times what the guard needs to cross its own band at its present rate
            # (a system without time scales of its own: a relay on a dashpot)
            k = gi.index
            # (the limit matters only for a shifted guard: the band is computed then)
            if solver.offsets[k] != 0.0:
                limit = self.negligible(t)
                rates = at.rates
                if rates.get(k):
                    limit = max(limit, 10.0 * at.band_list[k] / abs(rates[k]))
                quick = t - self.t_restart <= limit
            else:
                quick = False
            if quick:
                label = labels[k]
                n = self.within_band.get(label, 0) + 1
                self.within_band[label] = n
                if n >= 3:
                    raise ChatteringError(
                        f"chattering (Zeno behaviour) at t = {t:.12g} s: the guard {gi.label} "
                        f"of {gi.component.describe()} fired {n} times in a row without ever "
                        "leaving its tolerance band; the switches accumulate (e.g. a bouncing "
                        "mass coming to rest) or the motion slides along the switching "
                        "surface. Model the limit explicitly (e.g. a mode that stays in "
                        "contact) or stop the run before it", self.result)
            else:
                self.within_band[labels[k]] = 0

    def release(self, mode, solver, t, y, yp) -> bool:
        """Drop the restart shift of guards that have left their band on the non-firing
        side (at a step end, so IDA's last guard value keeps its sign).  One band is
        enough: with two, a shallow contact that penetrates 1.5e-8 m at a band of
        1.2e-8 m never released its 'separate' guard and the separation was lost.
        Returns whether any shift is left.  A guard shifted for good would fire late
        every time (a bouncing ball would fall a band below the floor and gain
        energy).  The shift's size is the guard's band at the restart, so the band
        need not be recomputed."""
        live = np.flatnonzero(solver.offsets)
        if live.size == 0:
            return False
        g = self.tools.values(mode, t, y, yp)
        for k in live:
            if mode.directions[k] * g[k] < -abs(solver.offsets[k]):
                solver.offsets[k] = 0.0
                # it left its band: the next firing is a new crossing, not Zeno
                self.within_band[self.tools.plan(mode).labels[k]] = 0
        return bool(np.any(solver.offsets))
