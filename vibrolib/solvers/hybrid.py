"""The hybrid simulation loop.

It knows only the assembled model's modes, guards, time events and compiled
functions::

    initialise (user values, initial modes, mode fixed point)
    repeat:
        IDA steps until a root of a guard, a time event (tstop) or t_end
        apply the transitions of the guards that fired and the time events
        (inputs, impulses), then the resets; re-initialise consistently
        (differential variables held, algebraic variables and y' re-solved in
        the new mode); iterate mode selection to a fixed point; restart IDA

A guard found within its tolerance of zero on the side where it would fire is
shifted so that IDA sees it just on the other side: it then fires as soon as
it really moves on, and never fires again for the instant it was born at
(SUNDIALS masks roots that are exactly zero at a restart, which would lose
such a crossing).  Every event goes to the event log whatever the output grid.
"""

from __future__ import annotations

import itertools
import math
import time as _time
import warnings
from collections import Counter, deque

import numpy as np

from ..symbols import InputSym, ParamSym, path_of
from ..errors import (BudgetExceededError, ChatteringError, InitializationError,
                      ParameterError, PrecisionWarning, SimulationError, SimulationInterrupted,
                      StructuralError)
from . import integrator as integrators
from .ida import IDASolver  # noqa: F401 (registers "ida")
from .integrator import ROOT_RETURN as IDA_ROOT_RETURN
from .initialization import initial_values
from .result import EventRecord, Result, Segment, state_dict
from .timescales import TimeScales

ADVANCE_STEPS = 500
"""Internal steps an integrator may take per return in IDA's normal mode."""

STALL_STEPS = 2000
"""Steps that must advance more than a negligible time (else: step-size collapse)."""


class _Schedule:
    """Instants ``start + k * period`` of one time event."""

    def __init__(self, index, p, model, t_start):
        self.index = index
        self.comp, self.event = model.flat.time_events[index]
        comp, event = self.comp, self.event
        self.start, self.period, _ = model.time_event_numbers(index, p)
        if self.period is not None and not self.period > 0:
            raise ParameterError(f"{comp.describe()}: time event '{event.name}' has period "
                                 f"{self.period:g} s; it must be > 0")
        self.k = 0
        if self.period is not None and self.start < t_start:
            self.k = int(math.ceil((t_start - self.start) / self.period - 1e-12))
        self.count = event.count

    def next_time(self):
        if self.count is not None and self.k >= self.count:
            return math.inf
        if self.period is None:
            return self.start if self.k == 0 else math.inf
        return self.start + self.k * self.period

    def advance(self):
        self.k += 1


def _number(name, value, positive=False, nonnegative=False, what=None) -> float:
    """``value`` as a finite float, or a ParameterError naming the argument."""
    need = what or ("a finite number > 0" if positive else "a finite number")
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{name} = {value!r} must be {need}")
    value = float(value)
    if not math.isfinite(value) or (positive and not value > 0):
        raise ParameterError(f"{name} = {value!r} must be {need}")
    if nonnegative and value < 0:
        raise ParameterError(f"{name} = {value:g} must be >= 0")
    return value


def _absolute_tolerances(model, atol):
    """``atol`` as (default, {symbol: value}).

    A number applies to every unknown; a dict maps variable names to their own
    tolerance (the others get 1e-10); an array is aligned with
    ``model.variable_names()``.
    """
    default = 1e-10
    if isinstance(atol, dict):
        out = {}
        for name, value in atol.items():
            try:
                sym = model.flat.lookup(name)
            except ParameterError as exc:
                raise ParameterError(f"atol: {exc}") from None
            out[sym] = _number(f"atol['{name}']", value, positive=True,
                               what="a positive number")
        return default, out
    if isinstance(atol, (list, tuple, np.ndarray)):
        arr = np.asarray(atol, dtype=float)
        names = model.variable_names()
        if arr.shape != (len(names),):
            raise ParameterError(f"atol as an array needs one value per variable of "
                                 f"model.variable_names() ({len(names)}), got shape "
                                 f"{arr.shape}; or give a dict {{name: atol}}")
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise ParameterError("atol: every entry must be a positive number")
        return default, {model.flat.lookup(n): float(v) for n, v in zip(names, arr)}
    return _number("atol", atol, positive=True, what="a positive number, a dict "
                   "{name: atol} or an array aligned with model.variable_names()"), {}


def _integer(name, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(f"{name} = {value!r} must be a whole number >= 1")
    return int(value)


class _InterruptFlag:
    """Ctrl-C (and a handled SIGTERM) during a run as a flag that the loop checks
    after every return of the integrator, instead of a KeyboardInterrupt raised
    wherever Python happens to be (inside a callback of IDA, a compile, a
    finaliser, where it would be swallowed as "Exception ignored").  The run then
    stops at a clean point with everything computed so far; a second signal
    raises at once.  A handler the program installed itself (the command line's)
    is still told of the signal; a KeyboardInterrupt it raises is replaced by the
    clean stop.  Installed only in the main thread; SIGTERM only where the
    program handles it (otherwise it ends the process, as usual)."""

    def __init__(self):
        self.set = False
        self._saved = {}

    def __enter__(self):
        import signal
        import threading
        if threading.current_thread() is not threading.main_thread():
            return self
        for sig in (signal.SIGINT, signal.SIGTERM):
            prev = signal.getsignal(sig)
            if sig == signal.SIGINT and prev is signal.SIG_IGN:
                continue
            if sig == signal.SIGTERM and not callable(prev):
                continue
            self._saved[sig] = signal.signal(sig, self._handler)
        return self

    def _handler(self, signum, frame):
        import signal
        if self.set:
            raise KeyboardInterrupt
        self.set = True
        prev = self._saved.get(signum)
        if callable(prev) and prev is not signal.default_int_handler:
            try:
                prev(signum, frame)
            except KeyboardInterrupt:
                pass      # the loop stops at its next clean point instead

    def __exit__(self, *exc):
        import signal
        for sig, prev in self._saved.items():
            signal.signal(sig, prev)
        self._saved = {}
        return False


class _Run:
    def __init__(self, model, t_end, t_start, params, init, rtol, atol, t_eval, max_step,
                 linear_solver, chatter, max_steps, max_wall_time, progress,
                 integrator=IDASolver):
        from ..assembly.model import Model
        if not isinstance(model, Model):
            hint = " (assemble it first: model = vibrolib.assemble(system))" \
                if hasattr(model, "children") else ""
            raise ParameterError(f"simulate() needs an assembled Model, got {model!r}{hint}")
        t_start = _number("t_start", t_start)
        if not (isinstance(t_end, (int, float, np.floating, np.integer))
                and not isinstance(t_end, bool) and math.isfinite(t_end) and t_end > t_start):
            raise ParameterError(f"t_end = {t_end!r} must be a finite time after t_start = "
                                 f"{t_start:g} s")
        t_end = float(t_end)
        rtol = _number("rtol", rtol, positive=True, what="a positive number")
        atol_default, self.atol_map = _absolute_tolerances(model, atol)
        if rtol < 1e-14 or rtol > 1e-1:
            raise ParameterError(f"rtol = {rtol:g} is outside the useful range [1e-14, 0.1]")
        if params is not None and not isinstance(params, dict):
            raise ParameterError(f"params must be a dict {{name: value}}, got {params!r}")
        if init is not None and not isinstance(init, dict):
            raise ParameterError(f"init must be a dict {{name: value}}, got {init!r}")
        self.model = model
        self.t_end, self.t_start = t_end, t_start
        self.p = model.parameter_vector(params)
        self.zeros = model.zero_set(self.p)
        self.init = dict(init or {})
        self.rtol = rtol
        # the scalar: the default for unknowns without their own atol; Newton's
        # iterations use the smallest of all
        self.atol = min([atol_default, *self.atol_map.values()])
        self.atol_default = atol_default
        self._atol_vectors: dict = {}
        if t_eval is None:
            self.t_eval = None
        else:
            try:
                self.t_eval = np.asarray(t_eval, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(f"t_eval must be an array of times, got {t_eval!r}") \
                    from None
            if self.t_eval.ndim != 1 or not np.all(np.isfinite(self.t_eval)) \
                    or np.any(np.diff(self.t_eval) < 0):
                raise ParameterError("t_eval must be a 1-D increasing array of finite times")
            same = np.flatnonzero(np.diff(self.t_eval) == 0)
            if same.size:
                raise ParameterError(
                    f"t_eval lists {self.t_eval[same[0]]:.17g} s more than once ({same.size} "
                    "duplicate instant(s)); give each output instant once, e.g. "
                    "numpy.unique(t_eval)")
            if self.t_eval.size and (self.t_eval[0] < t_start or self.t_eval[-1] > t_end):
                raise ParameterError(f"t_eval must lie within [{t_start:g}, {t_end:g}] s")
        self.max_step = _number("max_step", max_step, nonnegative=True)
        if linear_solver not in ("auto", "dense", "band", "sparse"):
            raise ParameterError(f"linear_solver = {linear_solver!r} is not valid; choose one "
                                 "of 'auto', 'dense', 'band', 'sparse'")
        self.linear_solver = linear_solver
        if not (isinstance(chatter, (tuple, list)) and len(chatter) == 2):
            raise ParameterError(f"chatter = {chatter!r} must be a pair (max_events, window "
                                 "[s] or None)")
        self.chatter_max = _integer("chatter[0] (max_events)", chatter[0])
        window = chatter[1]
        # None: ten of the system's fastest time scales (see timescales.py), known
        # once the modes are entered; never a fraction of the horizon
        self.chatter_window = None if window is None else \
            _number("chatter[1] (window)", window, positive=True)
        self.max_steps = None if max_steps is None else _integer("max_steps", max_steps)
        self.max_wall_time = None if max_wall_time is None else \
            _number("max_wall_time", max_wall_time, positive=True)
        if progress is not None and not callable(progress):
            raise ParameterError(f"progress must be a callable progress(t, t_end), got "
                                 f"{progress!r}")
        self.progress = progress
        self.integrator = integrator
        self.interrupt = _InterruptFlag()
        integrator.check_model(model)
        self.solvers: dict = {}
        self.aux_solvers: dict = {}     # for output instants behind a root
        self.result = Result(model, self.p, self.t_start, self.t_end)
        self.recent = deque()
        self.schedules = [_Schedule(i, self.p, model, self.t_start)
                          for i in range(len(model.flat.time_events))]
        self.input_k = {s: model.p_index[s] for s in model.inputs}
        self.magnitude: dict = {}
        self.within_band: dict = {}
        self.scales = TimeScales(self.schedules)
        self.t_restart = self.t_start     # the instant of the last (re)start
        self.rearmed: set = set()          # creeping guards re-armed since then

    # -- helpers ------------------------------------------------------------------
    def new_solver(self, mode, first_step=0.0):
        """An integrator for ``mode`` with this run's tolerances and options."""
        return self.integrator(mode, self.p, self.rtol, self.atol_vector(mode),
                               self.linear_solver, self.max_step, first_step=first_step)

    def solver(self, mode):
        """The IDA instance of ``mode`` for this run (created once)."""
        s = self.solvers.get(mode.key)
        if s is None:
            s = self.solvers[mode.key] = self.new_solver(mode)
        return s

    def atol_vector(self, mode) -> np.ndarray:
        """The absolute tolerance of each unknown of ``mode``."""
        vec = self._atol_vectors.get(mode.key)
        if vec is None:
            vec = np.array([self.atol_map.get(s, self.atol_default) for s in mode.y_syms])
            self._atol_vectors[mode.key] = vec
        return vec

    def scale_of(self, mode) -> np.ndarray:
        """The largest |value| seen so far of each unknown of ``mode``."""
        return np.array([self.magnitude.get(s, 0.0) for s in mode.y_syms])

    def mode_names(self, mode) -> str:
        return ", ".join(f"{c.path}={m}" for c, m in zip(self.model.hybrid, mode.key)) \
            or "no hybrid components"

    def bands(self, mode, t, y, yp):
        """Tolerance of each guard: what its value may be off by.

        The variables' errors are taken as IDA's, ``rtol * |y| + atol``, with
        ``|y|`` the largest magnitude seen so far in the run (a velocity found
        at a root is off by the tolerance of the velocity's scale, not of zero).
        """
        ng = len(mode.guards)
        band = np.zeros(ng)
        if not ng:
            return band
        grads = np.zeros(len(mode.guard_grad_index))
        mode.guard_grad_fn(t, y, yp, self.p, grads)
        atol = self.atol_vector(mode)
        for (k, j), gval in zip(mode.guard_grad_index, grads):
            scale = max(abs(y[j]), self.magnitude.get(mode.y_syms[j], 0.0))
            band[k] += abs(gval) * (self.rtol * scale + atol[j])
        return 10.0 * band

    def project(self, mode, t, y, yp, fired):
        """Put the state exactly on the switching surfaces of the guards that fired.

        Root location leaves a guard off zero by about the tolerance (a sticking
        velocity of 1e-10 m/s instead of 0).  The differential variables are moved
        by the least change, weighted by their tolerances, that makes each fired
        guard zero; algebraic variables are re-solved afterwards anyway.
        """
        dif = mode.differential & ~mode.pinned
        atol = self.atol_vector(mode)
        weights = np.array([self.rtol * max(abs(y[j]), self.magnitude.get(s, 0.0)) + atol[j]
                            for j, s in enumerate(mode.y_syms)])
        for _ in range(2):
            g = self.guard_values(mode, t, y, yp)
            grads = np.zeros(len(mode.guard_grad_index))
            mode.guard_grad_fn(t, y, yp, self.p, grads)
            for gi in fired:
                row = np.zeros(mode.n)
                for (k, j), gval in zip(mode.guard_grad_index, grads):
                    if k == gi.index and dif[j]:
                        row[j] += gval
                w2 = (weights * row) ** 2
                denom = float(np.sum(w2))
                if denom > 0 and np.all(np.abs(g[gi.index] * weights ** 2 * row / denom)
                                        <= 100 * weights):
                    y = y - g[gi.index] * weights ** 2 * row / denom
        return y

    def remember_magnitudes(self, seg):
        """Largest |value| of every unknown of a finished segment."""
        if not seg.y:
            return
        peak = np.max(np.abs(np.array(seg.y)), axis=0)
        for sym, value in zip(seg.mode.y_syms, peak):
            if value > self.magnitude.get(sym, 0.0):
                self.magnitude[sym] = float(value)

    def guard_values(self, mode, t, y, yp):
        g = np.zeros(len(mode.guards))
        if mode.guards:
            mode.guard_fn(t, y, yp, self.p, g)
        return g

    def transfer(self, old, new, t, y, yp):
        """Values of the new mode's unknowns from the state of the old mode.

        Differential variables must be known in the old mode (they are held);
        algebraic ones and all derivatives are only guesses for re-initialisation.
        """
        if old is new:
            return np.array(y, dtype=float), np.array(yp, dtype=float)
        y, yp = np.asarray(y, dtype=float), np.asarray(yp, dtype=float)
        dif = [s for i, s in enumerate(new.y_syms) if new.differential[i]]
        alg = [s for i, s in enumerate(new.y_syms) if not new.differential[i]]
        y_new = np.zeros(new.n)
        if dif:
            y_new[new.differential] = old.evaluator(dif)(t, y, yp, self.p).ravel()
        if alg:
            y_new[~new.differential] = old.evaluator(alg, missing=0.0)(t, y, yp, self.p).ravel()
        yp_new = np.zeros(new.n)
        if new.yp_role:
            dsyms = list(new.yp_role)
            idx = [new.yp_role[d] for d in dsyms]
            yp_new[idx] = old.evaluator(dsyms, missing=0.0)(t, y, yp, self.p).ravel()
        return y_new, yp_new

    def leaving_now(self, mode, t, y, yp, side, band):
        """Guards within their band that cross it to the firing side at once.

        A state resting on a switching surface when an impulse or a time event
        arrives (a bit at rest exactly on the medium, hit by the next blow) leaves
        the surface at a finite rate: the guard switches now, once, instead of
        being shifted off zero and found again a rounding error later (which the
        Zeno check would then count as a switch within the band).
        """
        if not mode.rate_index:
            return []
        rates = self.guard_rates(mode, t, y, yp)
        dt = self.instant(t)
        out = []
        for k, rate in rates.items():
            d = mode.directions[k]
            if abs(side[k]) <= band[k] and d * rate > 0 and \
                    side[k] + d * rate * dt > band[k]:
                out.append(mode.guards[k])
        return out

    def creeping(self, mode, solver, t, y, yp, fired):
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
                t - self.t_restart <= self.instant(t):
            # (at a restart a guard on its surface is the settling's business: an
            # integrator that isolates roots itself fires it at once, correctly)
            return []
        rates = self.guard_rates(mode, t, y, yp)
        band = self.bands(mode, t, y, yp)
        g = self.guard_values(mode, t, y, yp)
        out = []
        for gi in fired:
            k = gi.index
            # a tenth of the band: the integration's own tolerance (a shallow contact
            # of a few bands, 1.5e-8 m at a band of 1.2e-8 m, is a real one)
            tol = 0.1 * band[k]
            if (mode.key, k) in self.rearmed:
                # it fired again after moving that much further: a slow but real
                # crossing (a preload spring compressed by a force ramped over 100 s)
                continue
            if k in rates and abs(rates[k]) * fastest < tol:
                self.rearmed.add((mode.key, k))
                d = mode.directions[k]
                solver.offsets[k] = g[k] + d * tol
                out.append(gi)
        return out

    def check_within_band(self, t, fired, solver, y, yp):
        """A guard firing again, a negligible time after the last restart and before it
        ever left its tolerance band, switches within tolerance: three times in a row
        is Zeno behaviour (a bouncing mass coming to rest) or sliding along the
        switching surface.  (A guard that starts on its surface and moves off at a
        finite pace, such as a bit at rest on the medium pushed by a pulse, crosses
        once, later than negligible: that is a real switch.)"""
        mode = solver.mode
        rates = self.guard_rates(mode, t, y, yp)
        band = self.bands(mode, t, y, yp)
        for gi in fired:
            # negligible: within 1e-6 of the system's fastest time scale, or within ten
            # times what the guard needs to cross its own band at its present rate
            # (a system without time scales of its own: a relay on a dashpot)
            limit = self.instant(t)
            k = gi.index
            if rates.get(k):
                limit = max(limit, 10.0 * band[k] / abs(rates[k]))
            quick = t - self.t_restart <= limit
            if solver.offsets[gi.index] != 0.0 and quick:
                n = self.within_band.get(gi.label, 0) + 1
                self.within_band[gi.label] = n
                if n >= 3:
                    raise ChatteringError(
                        f"chattering (Zeno behaviour) at t = {t:.12g} s: the guard {gi.label} "
                        f"of {gi.component.describe()} fired {n} times in a row without ever "
                        "leaving its tolerance band; the switches accumulate (e.g. a bouncing "
                        "mass coming to rest) or the motion slides along the switching "
                        "surface. Model the limit explicitly (e.g. a mode that stays in "
                        "contact) or stop the run before it", self.result)
            else:
                self.within_band[gi.label] = 0

    def window(self, t) -> float:
        """The chattering window [s]: the user's, or ten of the fastest time scales
        of the system (its modes' eigenvalues, its time events)."""
        if self.chatter_window is not None:
            return self.chatter_window
        fastest = self.scales.fastest
        return 10.0 * fastest if math.isfinite(fastest) else self._tol(t)

    def instant(self, t) -> float:
        """A duration that is negligible for this system: 1e-6 of its fastest time
        scale (rounding of ``t`` for a system without any)."""
        fastest = self.scales.fastest
        return max(1e-6 * fastest, self._tol(t)) if math.isfinite(fastest) else self._tol(t)

    def check_chatter(self, t, label):
        self.recent.append((t, label))
        window = self.window(t)
        while self.recent and self.recent[0][0] < t - window:
            self.recent.popleft()
        if len(self.recent) > self.chatter_max:
            counts = Counter(lbl for _, lbl in self.recent)
            worst, n = counts.most_common(1)[0]
            raise ChatteringError(
                f"chattering at t = {t:.12g} s: {len(self.recent)} mode switches within "
                f"{window:.3g} s (ten of the system's fastest time scales), most by {worst} "
                f"({n} times). The model "
                "switches faster than it can move (Zeno behaviour or a guard that holds on "
                "both sides); check that guard, or raise chatter=(max_events, window)")

    # -- events ---------------------------------------------------------------------
    def settle(self, mode, t, y, yp, fired, impulses, kind_info):
        """Apply transitions, resets and impulses at ``t``; re-initialise; fixed point."""
        model = self.model
        log = []
        assignment = dict(mode.assignment)
        pending = list(fired)   # (GuardInfo) of the current mode
        y_cur, yp_cur, cur = np.array(y), np.array(yp), mode
        at_root = state_dict(cur, y_cur)
        if fired:
            y_cur = self.project(cur, t, y_cur, yp_cur, fired)
        reset_values = {}   # filled by the guards that fire (their reset maps)
        iteration = 0
        first = True
        while True:
            changed = []
            for gi in pending:
                comp = gi.component
                if assignment[comp] != cur.assignment[comp]:
                    continue   # another guard of this component already switched it
                assignment[comp] = gi.guard.target
                changed.append(gi)
                for sym, expr in gi.guard.reset.items():
                    reset_values[sym] = float(cur.expression_evaluator([expr])(
                        t, y_cur, yp_cur, self.p)[0])
            if first:
                for comp, target in kind_info.get("targets", {}).items():
                    assignment[comp] = target
            try:
                new = model.mode(model.key_of(assignment), self.zeros)
            except StructuralError as exc:
                self.result.events.extend(log)
                raise SimulationError(
                    f"at t = {t:.12g} s the run reaches "
                    f"{model.mode_label(model.key_of(assignment))}, whose equations are "
                    f"singular:\n{model._with_hints(exc, model.key_of(assignment))}",
                    self.result) from None
            before = at_root if first else state_dict(cur, y_cur)
            y_new, yp_new = self.transfer(cur, new, t, y_cur, yp_cur)
            for sym, value in reset_values.items():
                if sym not in new.y_index or not new.differential[new.y_index[sym]]:
                    raise SimulationError(f"reset of {path_of(sym)} at t = {t:g} s: it is not "
                                          f"a state in {model.mode_label(new.key)}",
                                          self.result)
                y_new[new.y_index[sym]] = value
            reset_values = {}
            try:
                if first and impulses:
                    y_new = y_new + self.integrator.impulse_jump(new, t, y_new, yp_new,
                                                                 self.p, impulses)
                y_new, yp_new = self.integrator.reinitialize(new, t, y_new, yp_new, self.p,
                                                             self.rtol, self.atol)
            except InitializationError:
                self.result.events.extend(log)
                raise
            after = state_dict(new, y_new)
            for gi in changed:
                log.append(EventRecord(t, gi.component.path, gi.guard.name,
                                       cur.assignment[gi.component],
                                       new.assignment[gi.component], before, after))
                try:
                    self.check_chatter(t, gi.label)
                except ChatteringError:
                    self.result.events.extend(log)   # the switch that tripped it is kept
                    raise
            if first and kind_info.get("time"):
                for comp, ev in kind_info["time"]:
                    mb = cur.assignment.get(comp, "")
                    ma = new.assignment.get(comp, "")
                    log.append(EventRecord(t, comp.path, ev.name, mb, ma, before, after,
                                           kind="time"))
            first = False
            cur, y_cur, yp_cur = new, y_new, yp_new
            self.scales.enter(cur, t, y_cur, yp_cur, self.p)
            g = self.guard_values(cur, t, y_cur, yp_cur)
            band = self.bands(cur, t, y_cur, yp_cur)
            side = np.array(cur.directions) * g
            pending = [gi for gi, s, b in zip(cur.guards, side, band) if s > b]
            pending += self.leaving_now(cur, t, y_cur, yp_cur, side, band)
            if not pending:
                offsets = np.zeros(len(cur.guards))
                near = (side >= 0) & (side <= band)
                dirs = np.array(cur.directions, dtype=float)
                offsets[near] = g[near] + dirs[near] * np.maximum(band[near], 1e-300)
                return cur, y_cur, yp_cur, offsets, log
            iteration += 1
            if iteration > 10 * max(1, len(model.hybrid)):
                self.result.events.extend(log)
                labels = ", ".join(gi.label for gi in pending)
                raise ChatteringError(
                    f"mode selection at t = {t:.12g} s does not settle: the guards {labels} "
                    "keep switching each other. The modes' guards contradict each other for "
                    "this state; check the components' thresholds", self.result)

    # -- main loop --------------------------------------------------------------------
    def run(self):
        wall0 = _time.perf_counter()
        model, res = self.model, self.result
        compiled0 = len(model._modes)
        compile0 = sum(m.compile_time for m in model._modes.values())
        try:
            with _InterruptFlag() as flag:
                self.interrupt = flag
                mode, y, yp = self.initialize()
                self.loop(mode, y, yp, wall0)
        except KeyboardInterrupt:
            res.success, res.status = False, "interrupted"
            res.message = "interrupted by the user (Ctrl-C)"
            res.error = SimulationInterrupted(res.message, res)
        except SimulationError as exc:
            res.success, res.status = False, "failed"
            res.message = str(exc)
            exc.result = res
            res.error = exc
        finally:
            st = res.stats
            for s in self.solvers.values():
                st.residual_evals += s.nres
                st.jacobian_evals += s.njac
            st.events = len(res.events)
            st.modes_compiled = len(model._modes) - compiled0
            st.compile_time_s = sum(m.compile_time for m in model._modes.values()) - compile0
            st.runtime_s = _time.perf_counter() - wall0
            self.report_tolerance_floors()
            self.report_unresolved_motion()
        return res

    def report_unresolved_motion(self):
        """Warn where a state never got above 100 times its absolute tolerance: its
        motion is not resolved (impulses of 1e-6 N s with atol 1e-10 m missed 18 of
        27 contacts; atol = 1 m reported a plug advance of 0 for 0.27 m)."""
        if self.result.segments:
            self.remember_magnitudes(self.result.segments[-1])
        small = []
        for seg_mode in {id(s.mode): s.mode for s in self.result.segments}.values():
            atol = self.atol_vector(seg_mode)
            for j, sym in enumerate(seg_mode.y_syms):
                if not seg_mode.differential[j]:
                    continue
                peak = self.magnitude.get(sym, 0.0)
                # (below 1e-6 atol it is rounding noise of a state at rest)
                if 1e-6 * atol[j] < peak < 100.0 * atol[j]:
                    small.append((seg_mode.names[j], peak, atol[j]))
        if not small:
            return
        seen = {}
        for name, peak, atol in small:
            seen[name] = (peak, atol)
        text = ("the motion is below the absolute tolerance: " + ", ".join(
            f"{n} reaches only {pk:.3g} with atol {a:.3g}" for n, (pk, a) in sorted(seen.items()))
            + "; its values and the switches it causes are not resolved. Give these "
            "variables a smaller absolute tolerance (atol={name: value}, about 1e-6 of "
            "their scale)")
        self.result.warnings.append(text)
        warnings.warn(text, PrecisionWarning, stacklevel=4)

    def report_tolerance_floors(self):
        """Say where the rounding floor raised the user's atol (a limit, not a fault)."""
        raised = {}
        for s in self.solvers.values():
            for i, (user, floor) in getattr(s, "raised", {}).items():
                name = s.mode.names[i]
                if floor > raised.get(name, (0.0, 0.0))[1]:
                    raised[name] = (user, floor)
        if not raised:
            return
        text = ("atol below the rounding floor of double precision was raised: "
                + ", ".join(f"{n} from {u:.3g} to {f:.3g}" for n, (u, f) in sorted(raised.items()))
                + " (100 ulps of the largest value of each; IDA's error test cannot pass "
                "below it)")
        self.result.warnings.append(text)
        warnings.warn(text, PrecisionWarning, stacklevel=4)

    def initialize(self):
        model = self.model
        fixes = {}
        for name, value in self.init.items():
            try:
                sym = model.flat.lookup(name)
            except ParameterError as exc:
                raise InitializationError(f"initial value for '{name}': {exc}") from None
            if isinstance(sym, (ParamSym, InputSym)):
                raise InitializationError(
                    f"initial value for '{name}': {name} is a parameter, not a variable; "
                    f"give its value with params={{'{name}': {value!r}}}")
            try:
                fixes[sym] = float(value)
            except (TypeError, ValueError):
                raise InitializationError(f"initial value for '{name}' = {value!r} is not a "
                                          "number") from None
            if not math.isfinite(fixes[sym]):
                raise InitializationError(f"initial value for '{name}' = {value!r} is not "
                                          "finite")
        start = {v: float(getattr(v, "start", 0.0)) for v in model.flat.variables}
        t0 = self.t_start
        mode, y, yp = self.first_consistent(fixes, start)
        # initial modes chosen by the components from this state
        if model.hybrid:
            for _ in range(3):
                def value(expr, mode=mode, y=y, yp=yp):
                    return float(mode.expression_evaluator([expr])(t0, y, yp, self.p)[0])
                chosen = {c: c.initial_mode(value) for c in model.hybrid}
                for c, m in chosen.items():
                    if m not in model.flat.mode_tables[c]:
                        raise ParameterError(f"{c.describe()}: initial_mode() returned "
                                             f"unknown mode '{m}'")
                new_key = model.key_of(chosen)
                if new_key == mode.key:
                    break
                candidate = model.mode(new_key, self.zeros)
                guess = {**start, **{s: float(v) for s, v in zip(
                    candidate.y_syms, self.transfer(mode, candidate, t0, y, yp)[0])}}
                try:
                    y, yp = initial_values(candidate, t0, self.p, fixes, guess, self.rtol,
                                           self.atol)
                except InitializationError:
                    # the user's values hold in the modes found first but not in the ones
                    # the components would pick (a bit just touching a medium with its
                    # acceleration fixed): keep the consistent ones; the guards decide next
                    break
                mode = candidate
            mode, y, yp, offsets, log = self.settle(mode, t0, y, yp, [], {}, {})
            self.result.events.extend(log)
        else:
            offsets = np.zeros(0)
        self.offsets0 = offsets
        return mode, y, yp

    def first_consistent(self, fixes, start):
        """Initial values in the default modes or, if they cannot satisfy the user's
        values (a static thrust pressing an initially open contact), in the
        combination of modes closest to the default that can."""
        model = self.model
        t0 = self.t_start
        candidates = [model.default_key]
        tables = [list(model.flat.mode_tables[c]) for c in model.hybrid]
        # the closest combinations first: one component changed, then two
        for changes in (1, 2):
            for idx in itertools.combinations(range(len(tables)), changes):
                for alt in itertools.product(*[[m for m in tables[i] if m != model.default_key[i]]
                                               for i in idx]):
                    key = list(model.default_key)
                    for i, m in zip(idx, alt):
                        key[i] = m
                    candidates.append(tuple(key))
        candidates = candidates[:64]
        first_error = None
        wall0 = _time.perf_counter()
        for key in candidates:
            if self.max_wall_time is not None and \
                    _time.perf_counter() - wall0 > self.max_wall_time:
                break
            try:
                mode = model.mode(key, self.zeros)
                y, yp = initial_values(mode, t0, self.p, fixes, start, self.rtol, self.atol)
                return mode, y, yp
            except (InitializationError, StructuralError) as exc:
                if first_error is None:
                    first_error = exc
        if first_error is None:
            raise BudgetExceededError(
                f"wall-clock budget of {self.max_wall_time:g} s used up while looking for "
                "consistent initial values (before the first step)", self.result)
        raise first_error

    def loop(self, mode, y, yp, wall0):
        """Integrate from the initial state to t_end, handling every event.

        Output instants (``t_eval``) inside a step are taken from IDA's
        interpolant, except those before a root that IDA has just returned: IDA
        cannot interpolate behind its last return (it reports the root again), so
        those are recomputed by a short integration from the step's start with
        stops at them (:meth:`_outputs_by_integration`).
        """
        res = self.result
        t = self.t_start
        if mode.n == 0:
            return self.loop_without_unknowns(mode)
        seg = Segment(mode, self.p)
        res.segments.append(seg)
        seg.add(t, y, yp)
        eval_k = 0
        if self.t_eval is not None:
            while eval_k < self.t_eval.size and self.t_eval[eval_k] <= t:
                eval_k += 1
        solver = self.start_solver(mode, t, y, yp, self.offsets0)
        last_progress = _time.perf_counter()
        h_last = 0.0
        stall = deque()
        self.scales.enter(mode, t, y, yp, self.p)
        self.check_time_scale(mode)
        offsets_live = bool(np.any(solver.offsets))
        forced = math.inf           # a stop imposed to resolve a shallow crossing
        retries = 0
        steps_since_start = 0
        pending_start = self._due(t)
        if pending_start:
            mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, [], pending_start)
            offsets_live = bool(np.any(solver.offsets))
        while True:
            t_next = min(s.next_time() for s in self.schedules) if self.schedules \
                else math.inf
            if t_next >= self.t_end - self._tol(self.t_end):
                t_next = math.inf       # an instant within rounding of t_end is t_end
            if self.t_eval is not None:       # output instants already passed
                while eval_k < self.t_eval.size and self.t_eval[eval_k] <= t + self._tol(t):
                    eval_k += 1
            if forced <= t + self._tol(t):
                forced = math.inf
            t_stop = min(t_next, self.t_end, forced)
            t_before, y_before, yp_before = t, y, yp
            # With an output grid, IDA integrates in its normal mode up to the next
            # output instant or stop (no return to Python per step); right after a
            # restart, while guards are shifted off their surfaces, step by step so
            # that each shift is released as soon as the guard leaves its band.
            advancing = self.t_eval is not None and not offsets_live and \
                getattr(solver, "advances", False)
            try:
                if advancing:
                    tout = t_stop if eval_k >= self.t_eval.size else \
                        min(t_stop, float(self.t_eval[eval_k]))
                    r = solver.advance(tout, t_stop, self._allowance())
                else:
                    r = solver.step(t_stop)
            except KeyboardInterrupt:
                raise
            except (ArithmeticError, ValueError, TypeError) as exc:
                raise SimulationError(self._diagnose(
                    mode, t, y, yp, f"a numeric error in the model's functions ({exc})",
                    h_last, numeric_error=True), res)
            except KeyError as exc:      # scikit-sundae has no message for some flags
                raise SimulationError(self._diagnose(
                    mode, t, y, yp, f"IDA returned the undocumented flag {exc}", h_last), res)
            steps = solver.steps
            res.stats.steps += steps - solver.counted_steps
            solver.counted_steps = steps
            if r.status < 0:
                if steps_since_start == 0 and solver.first_step_retries < 3:
                    # IDA's first step after a (re)start is chosen from the distance to
                    # the stop time; too large for fast dynamics, it fails the error test
                    # ten times: retry from the same state with a small first step
                    solver = self.start_solver(mode, t, y, yp, solver.offsets,
                                               smaller_first_step=min(
                                                   t_stop - t, self.scales.fastest))
                    continue
                raise SimulationError(self._diagnose(
                    mode, float(r.t), r.y, r.yp,
                    solver.describe_status(r.status, r.message), h_last,
                    precision=self._precision_hint(mode, solver, r)), res)
            steps_since_start += 1
            t_new = float(r.t)
            if t_new > t:
                h_last = t_new - t
            y, yp, t = r.y, r.yp, t_new
            if self.t_eval is None:
                if not (seg.t and seg.t[-1] == t_new and r.status != IDA_ROOT_RETURN):
                    seg.add(t_new, y, yp)
            else:
                pending = []
                while eval_k < self.t_eval.size and self.t_eval[eval_k] <= t_new:
                    pending.append(self.t_eval[eval_k])
                    eval_k += 1
                inside = [te for te in pending if te < t_new]
                if inside:
                    for te, yo, ypo in self._outputs_inside(
                            mode, solver, (t_before, y_before, yp_before), inside):
                        seg.add(te, yo, ypo)
                # the grid, plus the instants of events (stored below) and of t_end
                if (pending and pending[-1] == t_new or t_new >= t_stop) and \
                        r.status != IDA_ROOT_RETURN:
                    if not (seg.t and seg.t[-1] == t_new):
                        seg.add(t_new, y, yp)
            if t_new >= forced:
                forced = math.inf
            if y.size and not np.abs(y).max() <= 1e150:      # also catches NaN
                raise SimulationError(self._diagnose(mode, t, y, yp, "the solution diverges "
                                                     "(it is not finite or beyond 1e150)"), res)
            # the last STALL_STEPS steps (counted by the integrator, several per
            # return in IDA's normal mode) must advance more than a negligible time
            stall.append((res.stats.steps, t))
            while len(stall) > 1 and res.stats.steps - stall[1][0] >= STALL_STEPS:
                stall.popleft()
            if res.stats.steps - stall[0][0] >= STALL_STEPS and \
                    t - stall[0][1] < self.instant(t):
                raise SimulationError(self._diagnose(
                    mode, t, y, yp, f"the step size has collapsed "
                    f"({res.stats.steps - stall[0][0]} steps advanced only "
                    f"{t - stall[0][1]:.3g} s): the solution blows up, or a "
                    "discontinuity is not resolved by an event", h_last), res)
            if offsets_live:
                offsets_live = self._release_offsets(mode, solver, t, y, yp)
            if solver.nonfinite_guard_t is not None:
                self._nonfinite_guards(mode, t, y, yp)
            if self.progress is not None and _time.perf_counter() - last_progress > 0.2:
                self.call_progress(t)
                last_progress = _time.perf_counter()
            self._budgets(wall0, t)
            if r.status == IDA_ROOT_RETURN:
                roots = solver.root_flags(r)
                m = len(mode.guards)
                fired = [gi for gi, flag in zip(mode.guards, roots[:m]) if flag != 0]
                if not fired:
                    # only extremum roots: did a guard cross and come back in one step?
                    if advancing:
                        # (the step is IDA's last internal one, not the whole advance)
                        t_before, y_before, yp_before = solver.last_step_start(
                            t_before, y_before, yp_before)
                    t_cross = self._missed_crossing(
                        mode, solver, (t_before, y_before, yp_before), (t, y, yp),
                        [mode.rate_index[i] for i, flag in enumerate(roots[m:]) if flag != 0])
                    if t_cross is not None and retries < 3:
                        # rewind to the start of the step and make IDA stop near the
                        # crossing: its own root finding then locates it
                        retries += 1
                        while seg.t and seg.t[-1] > t_before:
                            seg.t.pop(), seg.y.pop(), seg.yp.pop()
                        if self.t_eval is not None:
                            while eval_k > 0 and self.t_eval[eval_k - 1] > t_before:
                                eval_k -= 1
                        t, y, yp = t_before, y_before, yp_before
                        solver.start(t, y, yp, self.scale_of(mode))
                        steps_since_start = 0
                        forced = t_cross
                        continue
                    if self.t_end - t <= self._tol(self.t_end):
                        break
                    continue
                retries = 0
                creeping = self.creeping(mode, solver, t, y, yp, fired)
                if creeping:
                    fired = [gi for gi in fired if gi not in creeping]
                    if not fired:
                        # re-armed a band further on; the state goes on unchanged
                        solver.start(t, y, yp, self.scale_of(mode))
                        offsets_live = True
                        steps_since_start = 0
                        continue
                self.check_within_band(t, fired, solver, y, yp)
                if not (seg.t and seg.t[-1] == t):
                    seg.add(t, y, yp)               # the instant of the event, before it
                if self.t_end - t <= self._tol(self.t_end):
                    break
                due = self._due(t)
                mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, fired, due)
                offsets_live = bool(np.any(solver.offsets))
                steps_since_start = 0
                forced = math.inf
                continue
            if self.t_end - t <= self._tol(self.t_end):
                break
            if t >= t_stop:
                due = self._due(t)
                if due:
                    mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, [], due)
                    offsets_live = bool(np.any(solver.offsets))
                    steps_since_start = 0
        if self.progress is not None:
            self.call_progress(self.t_end)

    def _outputs_inside(self, mode, solver, before, times):
        """Output instants inside the last advance of ``solver`` (before its return).

        Taken from the integrator's interpolant where it has one that is valid
        anywhere in the last step (IDA through IDAGetDky, the exact solver): the
        state stored under an instant is always the state *at* that instant.
        Otherwise (:meth:`_outputs_by_integration`) a second instance integrates
        from the step's start with stops at the instants.
        """
        if getattr(solver, "interpolates_behind_root", False):
            ys, yps = solver.interpolate_many(times)
            return list(zip(times, ys, yps))
        if getattr(solver, "dense_output", False):
            out = []
            for te in times:
                ri = solver.interpolate(te)
                if ri is None:
                    return out + self._outputs_by_integration(mode, solver, before,
                                                              times[len(out):])
                out.append((te, ri.y, ri.yp))
            return out
        return self._outputs_by_integration(mode, solver, before, times)

    def _outputs_by_integration(self, mode, solver, before, times):
        """Output instants by a fresh integration from the step's start (``before``),
        stopping at each instant (its own roots are ignored: the event is the
        caller's); the values agree with the main run to the tolerance.
        """
        t0, y0, yp0 = before
        aux = self.aux_solvers.get(mode.key)
        if aux is None:
            aux = self.aux_solvers[mode.key] = self.new_solver(mode)
        aux.offsets[:] = solver.offsets
        aux.start(t0, y0, yp0)
        out = []
        for te in times:
            for _ in range(100000):
                r = aux.step(te)
                if r.status < 0:
                    return out
                if float(r.t) >= te:
                    break
            out.append((te, r.y, r.yp))
        return out

    def start_solver(self, mode, t, y, yp, offsets, smaller_first_step=None):
        """The IDA instance of ``mode``, started at ``(t, y, yp)`` with guard offsets."""
        solver = self.solver(mode)
        if smaller_first_step is not None:
            retries = solver.first_step_retries + 1
            h0 = smaller_first_step * 10.0 ** (-3 * retries)
            solver = self.new_solver(mode, first_step=h0)
            solver.first_step_retries = retries
            self.solvers[mode.key] = solver
        solver.offsets[:] = offsets
        solver.start(t, y, yp, self.scale_of(mode))
        return solver

    def _allowance(self) -> int:
        """Internal steps per advance: a few hundred (interrupts and budgets are
        checked after each return), never beyond the step budget."""
        if self.max_steps is None:
            return ADVANCE_STEPS
        return max(1, min(ADVANCE_STEPS, self.max_steps - self.result.stats.steps))

    def _nonfinite_guards(self, mode, t, y, yp):
        """A NaN guard never changes sign: root finding would silently stop."""
        g = self.guard_values(mode, t, y, yp)
        if np.all(np.isfinite(g)):
            g = np.full(len(mode.guards), np.nan)   # it was not finite inside the step
        bad = [gi.label for gi, v in zip(mode.guards, g) if not math.isfinite(v)]
        raise SimulationError(self._diagnose(
            mode, t, y, yp, "the guard(s) " + ", ".join(bad) + " of component(s) "
            + ", ".join(sorted({gi.component.describe() for gi in mode.guards
                                if gi.label in bad}))
            + " are not finite; no switch could be detected"), self.result)

    def check_time_scale(self, mode):
        """Refuse a run whose fastest time scale is absurdly short for its length
        (k3 = 1e300 N/m: 1e-150 s against 0.2 s): it could only end in a step-size
        collapse; name the parameters with extreme values."""
        fastest = self.scales.fastest
        span = self.t_end - self.t_start
        if not (math.isfinite(fastest) and span / fastest > 1e13):
            return
        extreme = [f"{name} = {self.p[self.model.p_index[sym]]:g}"
                   for name, sym in self.model.parameter_names().items()
                   if not 1e-30 <= abs(self.p[self.model.p_index[sym]]) <= 1e30
                   and self.p[self.model.p_index[sym]] != 0]
        raise SimulationError(
            f"the fastest time scale of {self.model.mode_label(mode.key)} is {fastest:.3g} s "
            f"(from the eigenvalues of its linearisation): {span:g} s would take more than "
            f"{span / fastest:.1e} steps. "
            + ("Parameters at extreme values: " + ", ".join(extreme) + "; "
               if extreme else "")
            + "check the parameters (valid values give time scales far above 1e-13 of the "
            "run)", self.result)

    def call_progress(self, t):
        """The user's progress callback; if it raises, the run stops as failed with
        everything computed so far (not with the callback's exception and nothing)."""
        try:
            self.progress(t, self.t_end)
        except Exception as exc:  # noqa: BLE001 - any error of user code
            raise SimulationError(f"the progress callback raised {type(exc).__name__}: "
                                  f"{exc} (at t = {t:.6g} s); the run stopped there",
                                  self.result) from exc

    def _budgets(self, wall0, t):
        res = self.result
        if self.interrupt.set:
            raise KeyboardInterrupt
        if self.max_steps is not None and res.stats.steps >= self.max_steps:
            raise BudgetExceededError(f"step budget of {self.max_steps} steps used up at "
                                      f"t = {t:.6g} s (t_end = {self.t_end:g} s)", res)
        if self.max_wall_time is not None and \
                _time.perf_counter() - wall0 > self.max_wall_time:
            raise BudgetExceededError(f"wall-clock budget of {self.max_wall_time:g} s used "
                                      f"up at t = {t:.6g} s (t_end = {self.t_end:g} s)", res)

    def loop_without_unknowns(self, mode):
        """Everything is prescribed (e.g. a drive on a mass): evaluate on the output grid."""
        if mode.guards or self.schedules:
            raise SimulationError(f"{self.model.mode_label(mode.key)} has no "
                                  "unknowns left (every position is prescribed), but has guards "
                                  "or time events; give the network a degree of freedom",
                                  self.result)
        times = self.t_eval if self.t_eval is not None else \
            np.linspace(self.t_start, self.t_end, 201)
        seg = self.result.segments[-1] if self.result.segments else None
        if seg is None:
            seg = Segment(mode, self.p)
            self.result.segments.append(seg)
        for tt in times:
            seg.add(tt, np.zeros(0), np.zeros(0))

    def _release_offsets(self, mode, solver, t, y, yp) -> bool:
        """Drop the restart shift of guards that have left their band on the non-firing
        side (at a step end, so IDA's last guard value keeps its sign).  One band is
        enough: with two, a shallow contact that penetrates 1.5e-8 m at a band of
        1.2e-8 m never released its 'separate' guard and the separation was lost.  Returns whether
        any shift is left.  A guard shifted for good would fire late every time (a
        bouncing ball would fall a band below the floor and gain energy).  The shift's
        size is the guard's band at the restart, so the band need not be recomputed."""
        live = np.flatnonzero(solver.offsets)
        if live.size == 0:
            return False
        g = self.guard_values(mode, t, y, yp)
        for k in live:
            if mode.directions[k] * g[k] < -abs(solver.offsets[k]):
                solver.offsets[k] = 0.0
                # it left its band: the next firing is a new crossing, not Zeno
                self.within_band[mode.guards[k].label] = 0
        return bool(np.any(solver.offsets))

    @staticmethod
    def _tol(t):
        """Rounding tolerance of an instant: two instants closer than this are one."""
        return 1e-13 * max(1.0, abs(t))

    def _due(self, t):
        return [s for s in self.schedules if s.next_time() <= t + self._tol(t)]

    def _missed_crossing(self, mode, solver, before, after, candidates):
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
        g0 = self.guard_values(mode, t0, y0, yp0) - solver.offsets
        g1 = self.guard_values(mode, t1, y1, yp1) - solver.offsets
        r0, r1 = self.guard_rates(mode, t0, y0, yp0), self.guard_rates(mode, t1, y1, yp1)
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

    def guard_rates(self, mode, t, y, yp) -> dict:
        """Rates of the guards that have one (index -> value)."""
        if not mode.rate_index:
            return {}
        out = np.zeros(len(mode.rate_index))
        mode.rate_fn(t, y, yp, self.p, out)
        return dict(zip(mode.rate_index, out))

    def _event(self, mode, t, y, yp, seg, fired, due):
        self.remember_magnitudes(seg)
        if due:
            # an external event (a blow, a pulse edge) starts a new sequence: switches
            # that follow it are not an accumulation of the previous ones
            self.within_band.clear()
        impulses = {}
        targets = {}
        time_info = []
        for s in due:
            ev = s.event
            for u, value in ev.set_inputs.items():
                self.p[self.input_k[u]] = float(value)
            for u, mag in self.model.time_event_numbers(s.index, self.p)[2].items():
                impulses[u] = impulses.get(u, 0.0) + mag
            if ev.target is not None:
                targets[s.comp] = ev.target
            time_info.append((s.comp, ev))
            s.advance()
        try:
            mode, y, yp, offsets, log = self.settle(mode, t, y, yp, fired, impulses,
                                                    {"targets": targets, "time": time_info})
        except InitializationError as exc:
            raise SimulationError(f"at t = {t:.12g} s: {exc}", self.result)
        self.result.events.extend(log)
        self.result.stats.restarts += 1
        seg = Segment(mode, self.p)
        self.result.segments.append(seg)
        seg.add(t, y, yp)
        solver = self.solver(mode)
        solver.offsets[:] = offsets
        solver.start(t, y, yp, self.scale_of(mode))
        self.t_restart = t
        self.rearmed.clear()
        return mode, y, yp, solver, seg

    def _precision_hint(self, mode, solver, r):
        """For an error-test failure: the unknown whose local error failed, and whether
        the tolerances are at the limit of double precision."""
        native = getattr(solver, "native", None)
        if r.status not in (-3, -4) or native is None:
            return None
        errs = native.weighted_local_errors()
        if errs is None or not errs.size:
            return None
        i = int(np.argmax(errs))
        name = mode.names[i]
        scale = max(abs(float(r.y[i])), self.magnitude.get(mode.y_syms[i], 0.0))
        atol = float(solver.atol_now[i])
        tight = self.rtol <= 1e-11 or atol <= 1e3 * np.finfo(float).eps * scale
        lines = [f"  The local error of {name} failed IDA's error test ({errs[i]:.3g} times "
                 f"its weight; |{name}| up to {scale:.3g}, atol {atol:.3g})."]
        if tight:
            lines.append(f"  This is the precision limit: rtol = {self.rtol:g} with atol = "
                         f"{atol:.3g} asks for {name} to within a few hundred ulps of its "
                         f"largest value. Use rtol >= 1e-10, or give {name} a larger "
                         f"absolute tolerance (atol={{'{name}': {max(atol * 10, 1e3 * np.finfo(float).eps * scale):.1g}}}).")
        return "\n".join(lines)

    def _diagnose(self, mode, t, y, yp, what, h=None, numeric_error=False,
                  precision=None) -> str:
        lines = [f"IDA failed at t = {t:.12g} s: {what}."]
        lines.append(f"  Modes: {self.mode_names(mode)}.")
        lines.append(f"  Last step size: {h:.3g} s." if h else
                     "  Last step size: none (the failure is at the first step).")
        if numeric_error:
            # which function raised: the guards, or the residual at a trial point
            step = h if h else 1e-6 * max(1.0, abs(t))
            culprits = self._raising_guards(mode, t, y, yp, step)
            if culprits:
                lines.append("  The guard(s) " + ", ".join(culprits) + " cannot be evaluated "
                             "near this state.")
            trial = self._failing_equation(mode, t + step, np.asarray(y) + step *
                                           np.asarray(yp), yp)
            lines.append(f"  Equations undefined after a trial step of {step:.3g} s: {trial}.")
        try:
            y = np.asarray(y, float)
            yp = np.asarray(yp, float)
            res = np.zeros(mode.n)
            mode.residual(t, y, yp, self.p, res)
            bad = np.flatnonzero(~np.isfinite(res))
            if bad.size:
                lines.append("  Non-finite residual in: " + "; ".join(
                    mode.describe_equation(i) for i in bad[:5]) + ".")
            elif res.size:
                # one more step along y' shows which equation the step violates most
                step = h if h else 1e-6 * max(1.0, abs(t))
                trial = np.zeros(mode.n)
                mode.residual(t + step, y + step * yp, yp, self.p, trial)
                i = int(np.argmax(np.abs(trial)))
                if not np.all(np.isfinite(trial)):
                    i = int(np.flatnonzero(~np.isfinite(trial))[0])
                    lines.append(f"  A step of {step:.3g} s makes the residual non-finite in "
                                 f"{mode.describe_equation(i)}.")
                else:
                    lines.append(f"  Largest residual {trial[i]:.3g} (after a trial step of "
                                 f"{step:.3g} s) in {mode.describe_equation(i)}.")
            jac = np.zeros(mode.nnz)
            mode.jacobian(t, y, yp, self.p, 1.0 / (h if h else 1e-6), jac)
            badj = np.flatnonzero(~np.isfinite(jac))
            if badj.size:
                rows = sorted({int(mode.jac_rows[k]) for k in badj})
                lines.append("  Non-finite Jacobian entries in: " + "; ".join(
                    mode.describe_equation(i) for i in rows[:5]) + ".")
        except (ArithmeticError, ValueError) as exc:
            lines.append(f"  The residual cannot be evaluated there ({exc}); equations: "
                         + self._failing_equation(mode, t, y, yp))
        if not np.all(np.isfinite(y)):
            bad = [mode.names[i] for i in np.flatnonzero(~np.isfinite(np.asarray(y)))[:5]]
            lines.append("  Non-finite values of: " + ", ".join(bad) + ".")
        if precision:
            lines.append(precision)
        else:
            lines.append("  Try a smaller max_step or a looser rtol/atol, or check the "
                         "parameters of the components named above.")
        return "\n".join(lines)

    def _raising_guards(self, mode, t, y, yp, step):
        out = []
        for gi, expr in zip(mode.guards, mode.guard_exprs):
            for tau, yy in ((t, np.asarray(y)), (t + step, np.asarray(y) + step * np.asarray(yp))):
                try:
                    v = complex(self._numeric(mode, expr, tau, yy, yp))
                    if not (math.isfinite(v.real) and v.imag == 0):
                        raise ValueError
                except (TypeError, ValueError, ArithmeticError):
                    out.append(f"{gi.label} of {gi.component.describe()}")
                    break
        return out

    def _numeric(self, mode, expr, t, y, yp):
        return mode.exact_value(expr, t, y, yp, self.p)

    def _failing_equation(self, mode, t, y, yp) -> str:
        """Equations whose value is not a finite real number at (t, y, yp), by component."""
        out = []
        for i, expr in enumerate(mode.equations):
            try:
                v = complex(self._numeric(mode, expr, t, y, yp))
                ok = math.isfinite(v.real) and v.imag == 0
            except (TypeError, ValueError, ArithmeticError):
                ok = False
            if not ok:
                out.append(mode.describe_equation(i))
        return "; ".join(out[:5]) or "none found"


def simulate(model, t_end, *, t_start=0.0, params=None, init=None, rtol=1e-8, atol=1e-10,
             t_eval=None, max_step=0.0, linear_solver="auto", chatter=(100, None),
             max_steps=None, max_wall_time=None, on_failure="raise", progress=None,
             solver="ida"):
    """Simulate an assembled model from ``t_start`` to ``t_end`` [s].

    Parameters
    ----------
    model : Model
        From :func:`vibrolib.assemble`.
    params : dict, optional
        Parameter values by hierarchical name (``{"spring.k": 2e6}``).
    init : dict, optional
        Initial values by name (``{"bit.v": 1.0}``); the rest are solved, with the
        states left free held at their start values (0 unless declared).
    rtol : float
        IDA's relative tolerance.
    atol : float, dict or array
        Absolute tolerance: one number for every unknown, a dict by variable name
        (``{"bit.s": 1e-12, "bit.v": 1e-9}``; the others get 1e-10), or an array
        aligned with ``model.variable_names()``.  A value below the rounding floor
        of a variable (100 ulps of its largest value) is raised to it, and a
        state whose motion stays below 100 times its atol is reported
        (``result.warnings``, :class:`~vibrolib.PrecisionWarning`).
    t_eval : array, optional
        Output times; by default every internal step.  Event instants are always
        stored (twice: before and after).
    linear_solver : {"auto", "dense", "band", "sparse"}
    chatter : (int, float or None)
        More than ``chatter[0]`` mode switches within ``chatter[1]`` seconds
        (default ``1e-5 (t_end - t_start)``) stop the run.
    max_steps, max_wall_time : budgets (steps, seconds).
    on_failure : {"raise", "return"}
        On failure or interruption raise :class:`~vibrolib.errors.SimulationError`
        (its ``result`` holds the partial result) or return the partial result
        with ``success = False``.
    progress : callable ``progress(t, t_end)``, optional
    solver : {"ida", "exact"}
        The integrator: SUNDIALS IDA, or the closed-form solution of linear modes
        (:mod:`vibrolib.solvers.exact`; networks whose every mode is linear with
        constant coefficients, forced by constants, impulses, pulses, sines and
        linear sweeps; anything else is refused before the run).
    """
    if solver not in integrators.names():
        raise ParameterError(f"unknown solver {solver!r}; valid solvers: "
                             + ", ".join(integrators.names()))
    if on_failure not in ("raise", "return"):
        raise ParameterError(f"on_failure must be 'raise' or 'return', not {on_failure!r}")
    run = _Run(model, t_end, t_start, params, init, rtol, atol, t_eval, max_step,
               linear_solver, chatter, max_steps, max_wall_time, progress,
               integrators.integrator_class(solver))
    res = run.run()
    if not res.success and on_failure == "raise":
        raise res.error
    return res
