"""The hybrid simulation loop.

It knows only the assembled model's modes, guards, time events and compiled
functions::

    initialise (user values, initial modes, mode fixed point)      settle.py
    repeat:
        integrate until a root of a guard, a time event (tstop) or t_end
        apply the transitions of the guards that fired and the time events
        (inputs, impulses), then the resets; re-initialise consistently
        (differential variables held, algebraic variables and y' re-solved in
        the new mode); iterate mode selection to a fixed point; restart

The pieces, one file each, are held together here by :class:`_Run`:

=====================  ==============================================================
``options.py``         the arguments of :func:`simulate`, checked
``schedule.py``        the time events' instants
``tolerances.py``      rtol/atol per unknown, magnitudes seen, tolerance warnings
``guards.py``          guard values and bands, projection, restart shifts; the guard
                       state at a restart (leaving now, creeping, Zeno)
``settle.py``          initial modes, and the mode fixed point after an event
``chatter.py``         too many switches within ten of the fastest time scales
``timescales.py``      the fastest time scale (eigenvalues, event spacing)
``diagnostics.py``     what a failure says
``interrupt.py``       Ctrl-C as a flag checked at clean points
``integrator.py``      what an integrator must do; ``ida.py`` and ``exact.py`` do it
=====================  ==============================================================

A guard found within its tolerance of zero on the side where it would fire is
shifted so that the integrator sees it just on the other side: it then fires as
soon as it really moves on, and never fires again for the instant it was born at
(SUNDIALS masks roots that are exactly zero at a restart, which would lose such a
crossing).  Every event goes to the event log whatever the output grid.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections import deque

import numpy as np

from ..errors import (BudgetExceededError, InitializationError, ParameterError,
                      SimulationError, SimulationInterrupted)
from . import integrator as integrators
from .chatter import ChatterMonitor
from .diagnostics import Diagnostics
from .guards import GuardTools, RestartGuards
from .ida import IDASolver  # noqa: F401 (registers "ida")
from .integrator import ROOT_RETURN as IDA_ROOT_RETURN
from .interrupt import InterruptFlag
from .options import RunOptions
from .result import Result, Segment
from .schedule import due as due_events, next_stop, rounding, schedules_of
from .settle import ModeSelection
from .timescales import TimeScales
from .tolerances import Tolerances

ADVANCE_STEPS = 500
"""Internal steps an integrator may take per return in IDA's normal mode."""

STALL_STEPS = 2000
"""Steps that must advance more than a negligible time (else: step-size collapse)."""


class _Run:
    """One simulation: the checked options, the run's state, and the loop."""

    def __init__(self, model, options: RunOptions, integrator=IDASolver):
        o = options
        self.model = model
        self.t_end, self.t_start = o.t_end, o.t_start
        self.t_eval = o.t_eval
        self.max_step, self.linear_solver = o.max_step, o.linear_solver
        self.max_steps, self.max_wall_time, self.progress = \
            o.max_steps, o.max_wall_time, o.progress
        self.init = o.init
        self.p = model.parameter_vector(o.params)
        self.zeros = model.zero_set(self.p)
        self.integrator = integrator
        integrator.check_model(model)
        self.result = Result(model, self.p, self.t_start, self.t_end)
        self.interrupt = InterruptFlag()
        self.tol = Tolerances(o.rtol, o.atol_default, o.atol_map)
        self.schedules = schedules_of(model, self.p, self.t_start)
        self.input_k = {s: model.p_index[s] for s in model.inputs}
        self.scales = TimeScales(self.schedules)
        self.chatter = ChatterMonitor(o.chatter_max, o.chatter_window, self.scales)
        self.guards = GuardTools(self.p, self.tol)
        self.restart = RestartGuards(self.guards, self.scales, self.scales.negligible,
                                     self.result)
        self.restart.restarted(self.t_start)
        self.diag = Diagnostics(model, self.p, self.tol, integrator.label)
        self.select = ModeSelection(self)
        self.solvers: dict = {}
        self.aux_solvers: dict = {}     # for output instants behind a root
        self._impulses: dict = {}       # (time event, p) -> {input: impulse}

    # -- integrators ------------------------------------------------------------------
    def new_solver(self, mode, first_step=0.0):
        """An integrator for ``mode`` with this run's tolerances and options."""
        return self.integrator(mode, self.p, self.tol.rtol, self.tol.atol_vector(mode),
                               self.linear_solver, self.max_step, first_step=first_step)

    def solver(self, mode):
        """The integrator instance of ``mode`` for this run (created once)."""
        s = self.solvers.get(mode.key)
        if s is None:
            s = self.solvers[mode.key] = self.new_solver(mode)
        return s

    def start_solver(self, mode, t, y, yp, offsets, smaller_first_step=None):
        """The integrator of ``mode``, started at ``(t, y, yp)`` with guard offsets
        (a new one with a smaller first step when ``smaller_first_step`` is given)."""
        solver = self.solver(mode)
        if smaller_first_step is not None:
            retries = solver.first_step_retries + 1
            h0 = smaller_first_step * 10.0 ** (-3 * retries)
            solver = self.new_solver(mode, first_step=h0)
            solver.first_step_retries = retries
            self.solvers[mode.key] = solver
        solver.offsets[:] = offsets
        solver.start(t, y, yp, self._scale(solver, mode))
        return solver

    def _scale(self, solver, mode):
        """The largest |y| seen per unknown of ``mode``, for an integrator that sets
        tolerance floors from it (``uses_scale``), else ``None``."""
        return self.tol.scale_of(mode) if solver.uses_scale else None

    # -- the run ----------------------------------------------------------------------
    def run(self):
        wall0 = _time.perf_counter()
        model, res = self.model, self.result
        compiled0 = len(model._modes)
        compile0 = sum(m.compile_time for m in model._modes.values())
        try:
            with InterruptFlag() as flag:
                self.interrupt = flag
                mode, y, yp, self.offsets0 = self.select.initialize(
                    self.t_start, self.init, self.max_wall_time)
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
            kinds = {getattr(s, "callbacks", None) for s in self.solvers.values()} - {None}
            st.callbacks = "; ".join(sorted(kinds))
            st.modes_compiled = len(model._modes) - compiled0
            st.compile_time_s = sum(m.compile_time for m in model._modes.values()) - compile0
            st.runtime_s = _time.perf_counter() - wall0
            self.tol.report_floors(self.solvers.values(), res)
            self.tol.report_unresolved_motion(res)
        return res

    # -- the loop ---------------------------------------------------------------------
    def loop(self, mode, y, yp, wall0):
        """Integrate from the initial state to t_end, handling every event.

        With an output grid (``t_eval``) an integrator that ``advances`` (IDA in
        its normal mode) is asked for each output instant in turn and returns the
        state there, or at an earlier root or stop.  Without a grid an integrator
        that ``records_steps`` takes its steps in batches, keeping each step's end
        (IDA: up to 500 per return).  Stepping one step at a time (a restart shift
        still live and no return at its band's exit, or an integrator that does
        neither), output instants inside a step come from the integrator's
        interpolant (:meth:`_outputs_inside`).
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
        self.diag.check_time_scale(mode, self.scales.fastest, self.t_end - self.t_start, res)
        offsets_live = any(solver.offsets.tolist())
        forced = math.inf           # a stop imposed to resolve a shallow crossing
        retries = 0
        steps_since_start = 0
        pending_start = due_events(self.schedules, t)
        if pending_start:
            mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, [], pending_start)
            offsets_live = any(solver.offsets.tolist())
        while True:
            t_next = next_stop(self.schedules, self.t_end)
            if self.t_eval is not None:       # output instants already passed
                while eval_k < self.t_eval.size and self.t_eval[eval_k] <= t + rounding(t):
                    eval_k += 1
            if forced <= t + rounding(t):
                forced = math.inf
            t_stop = min(t_next, self.t_end, forced)
            t_before, y_before, yp_before = t, y, yp
            # With an output grid, IDA integrates in its normal mode up to the next
            # output instant or stop (no return to Python per step); right after a
            # restart, while guards are shifted off their surfaces, step by step so
            # that each shift is released as soon as the guard leaves its band,
            # unless the integrator returns at that exit itself (reports_release).
            batch = (not offsets_live or solver.reports_release)
            advancing = batch and self.t_eval is not None and solver.advances
            # every step stored: the integrator keeps each step of a batch itself
            recording = batch and self.t_eval is None and solver.records_steps
            try:
                if advancing:
                    tout = t_stop if eval_k >= self.t_eval.size else \
                        min(t_stop, float(self.t_eval[eval_k]))
                    r = solver.advance(tout, t_stop, self._allowance())
                elif recording:
                    T, Y, YP, r, exc = solver.record(t_stop, self._allowance(), self.t_end)
                    # (counted here: a batch that fails has taken its steps too)
                    steps = solver.steps
                    res.stats.steps += steps - solver.counted_steps
                    solver.counted_steps = steps
                    if T.size:
                        # the steps before the last: stored (a step that did not
                        # advance, as in a step-size collapse, is not: one state per
                        # instant, as below); the last is ``r``, handled below as a
                        # single step's (its start is the last row)
                        self._check_finite(mode, T, Y, YP)
                        h = np.diff(T, prepend=t)
                        moved = h != 0
                        if seg.t:
                            moved[0] = T[0] != seg.t[-1]
                        if moved.all():
                            seg.add_many(T, Y, YP)
                        else:
                            seg.add_many(T[moved], Y[moved], YP[moved])
                        h = h[moved]
                        if h.size:
                            h_last = float(h[-1])     # the last step that advanced
                        t_before, y_before, yp_before = float(T[-1]), Y[-1], YP[-1]
                        t, y, yp = t_before, y_before, yp_before
                        steps_since_start += 1
                    if exc is not None:
                        raise exc
                else:
                    r = solver.step(t_stop)
            except KeyboardInterrupt:
                raise
            except (ArithmeticError, ValueError, TypeError) as exc:
                raise SimulationError(self.diag.diagnose(
                    mode, t, y, yp, f"a numeric error in the model's functions ({exc})",
                    h_last, numeric_error=True), res)
            except KeyError as exc:      # scikit-sundae has no message for some flags
                raise SimulationError(self.diag.diagnose(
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
                raise SimulationError(self.diag.diagnose(
                    mode, float(r.t), r.y, r.yp,
                    solver.describe_status(r.status, r.message), h_last,
                    precision=self.diag.precision_hint(mode, solver, r)), res)
            steps_since_start += 1
            t_new = float(r.t)
            if t_new > t:
                h_last = t_new - t
            y, yp, t = r.y, r.yp, t_new
            if self.t_eval is None:
                if not (seg.t and seg.t[-1] == t_new and r.status != IDA_ROOT_RETURN):
                    seg.add(t_new, y, yp)
            else:
                # the output instants passed (t_eval is strictly increasing)
                k_new = eval_k
                if eval_k < self.t_eval.size and self.t_eval[eval_k] <= t_new:
                    k_new = int(self.t_eval.searchsorted(t_new, side="right"))
                pending = self.t_eval[eval_k:k_new]
                eval_k = k_new
                at_new = pending.size > 0 and pending[-1] == t_new
                inside = pending[:-1] if at_new else pending
                if inside.size:
                    seg.add_many(*self._outputs_inside(
                        mode, solver, (t_before, y_before, yp_before), inside))
                # the grid, plus the instants of events (stored below) and of t_end;
                # an output instant where a root returns is stored here too (a root
                # that fires no guard -- an extremum, a band exit -- stores nothing)
                if at_new or (t_new >= t_stop and r.status != IDA_ROOT_RETURN):
                    if not (seg.t and seg.t[-1] == t_new):
                        seg.add(t_new, y, yp)
            if t_new >= forced:
                forced = math.inf
            if y.size and not np.abs(y).max() <= 1e150:      # also catches NaN
                self._diverged(mode, t, y, yp)
            # the last STALL_STEPS steps (counted by the integrator, several per
            # return in IDA's normal mode) must advance more than a negligible time
            stall.append((res.stats.steps, t))
            while len(stall) > 1 and res.stats.steps - stall[1][0] >= STALL_STEPS:
                stall.popleft()
            if res.stats.steps - stall[0][0] >= STALL_STEPS and \
                    t - stall[0][1] < self.scales.negligible(t):
                raise SimulationError(self.diag.diagnose(
                    mode, t, y, yp, f"the step size has collapsed "
                    f"({res.stats.steps - stall[0][0]} steps advanced only "
                    f"{t - stall[0][1]:.3g} s): the solution blows up, or a "
                    "discontinuity is not resolved by an event", h_last), res)
            if offsets_live:
                offsets_live = self.restart.release(mode, solver, t, y, yp)
            if solver.nonfinite_guard_t is not None:
                try:
                    g = self.guards.values(mode, t, y, yp)
                except (ArithmeticError, ValueError, TypeError):
                    # (compiled guards give NaN where Python's math raises)
                    g = np.full(len(mode.guards), np.nan)
                self.diag.nonfinite_guards(mode, g, t, y, yp, res)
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
                    t_cross = self.guards.missed_crossing(
                        mode, solver.offsets, (t_before, y_before, yp_before), (t, y, yp),
                        [mode.rate_index[i] for i, flag in enumerate(roots[m:]) if flag != 0])
                    if t_cross is not None and retries < 3:
                        # rewind to the start of the step and make IDA stop near the
                        # crossing: its own root finding then locates it
                        retries += 1
                        seg.drop_after(t_before)
                        if self.t_eval is not None:
                            while eval_k > 0 and self.t_eval[eval_k - 1] > t_before:
                                eval_k -= 1
                        t, y, yp = t_before, y_before, yp_before
                        solver.start(t, y, yp, self._scale(solver, mode))
                        steps_since_start = 0
                        forced = t_cross
                        continue
                    if self.t_end - t <= rounding(self.t_end):
                        break
                    continue
                retries = 0
                at = self.guards.at(mode, t, y, yp)     # (asked by both checks below)
                creeping = self.restart.creeping(mode, solver, t, y, yp, fired, at)
                if creeping:
                    fired = [gi for gi in fired if gi not in creeping]
                    if not fired:
                        # re-armed a band further on; the state goes on unchanged
                        solver.start(t, y, yp, self._scale(solver, mode))
                        offsets_live = True
                        steps_since_start = 0
                        continue
                self.restart.check_zeno(t, fired, solver, y, yp, at)
                if not (seg.t and seg.t[-1] == t):
                    seg.add(t, y, yp)               # the instant of the event, before it
                if self.t_end - t <= rounding(self.t_end):
                    break
                due = due_events(self.schedules, t)
                mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, fired, due)
                offsets_live = any(solver.offsets.tolist())
                steps_since_start = 0
                forced = math.inf
                continue
            if self.t_end - t <= rounding(self.t_end):
                break
            if t >= t_stop:
                due = due_events(self.schedules, t)
                if due:
                    mode, y, yp, solver, seg = self._event(mode, t, y, yp, seg, [], due)
                    offsets_live = any(solver.offsets.tolist())
                    steps_since_start = 0
        if self.progress is not None:
            self.call_progress(self.t_end)

    def _diverged(self, mode, t, y, yp):
        raise SimulationError(self.diag.diagnose(mode, t, y, yp, "the solution diverges "
                                                 "(it is not finite or beyond 1e150)"),
                              self.result)

    def _check_finite(self, mode, T, Y, YP):
        """Recorded steps (rows) must be finite and below 1e150, as every state is;
        the first that is not stops the run (stored with the steps before it, as a
        single step's state is)."""
        if Y.size and not np.abs(Y).max() <= 1e150:
            bad = int(np.flatnonzero(~(np.abs(Y).max(axis=1) <= 1e150))[0])
            self.result.segments[-1].add_many(T[:bad + 1], Y[:bad + 1], YP[:bad + 1])
            self._diverged(mode, float(T[bad]), Y[bad], YP[bad])

    def _outputs_inside(self, mode, solver, before, times):
        """Output instants inside the last advance of ``solver`` (before its return),
        as ``(times, ys, yps)`` (rows by instant).

        Taken from the integrator's interpolant where it has one that is valid
        anywhere in the last step (IDA through IDAGetDky, the exact solver): the
        state stored under an instant is always the state *at* that instant.
        Otherwise (:meth:`_outputs_by_integration`) a second instance integrates
        from the step's start with stops at the instants.
        """
        if getattr(solver, "interpolates_behind_root", False):
            ys, yps = solver.interpolate_many(times)
            return times, ys, yps
        if getattr(solver, "dense_output", False):
            out = []
            for te in times:
                ri = solver.interpolate(te)
                if ri is None:
                    out += self._outputs_by_integration(mode, solver, before,
                                                        times[len(out):])
                    break
                out.append((te, ri.y, ri.yp))
        else:
            out = self._outputs_by_integration(mode, solver, before, times)
        return [o[0] for o in out], [o[1] for o in out], [o[2] for o in out]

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
        for k, te in enumerate(times):
            r = None
            for _ in range(100000):
                r = aux.step(te)
                if r.status < 0 or float(r.t) >= te:
                    break
            if r.status < 0 or float(r.t) < te:
                # never a state stored under another instant, never a silent gap
                self._outputs_lost(times[k:], r, aux)
                return out
            out.append((te, r.y, r.yp))
        return out

    def _outputs_lost(self, times, r, aux):
        """Report output instants the re-integration could not reach (they are missing
        from the result; the main run goes on, its own states are right)."""
        why = (f"{aux.label} failed there (flag {r.status})" if r.status < 0 else
               f"{aux.label} stopped at t = {float(r.t):.17g} s after 100000 steps")
        text = (f"{len(times)} output instant(s) from t = {float(times[0]):.17g} s to "
                f"{float(times[-1]):.17g} s are missing from the result: they lie behind a "
                f"root the integrator returned, the re-integration that computes them "
                f"from the step's start did not reach them ({why}). The states at events "
                "and at the other instants are unaffected; a smaller max_step gives "
                "shorter steps to re-integrate")
        self.result.warnings.append(text)
        warnings.warn(text, RuntimeWarning, stacklevel=4)

    def _allowance(self) -> int:
        """Internal steps per advance: a few hundred (interrupts and budgets are
        checked after each return), never beyond the step budget."""
        if self.max_steps is None:
            return ADVANCE_STEPS
        return max(1, min(ADVANCE_STEPS, self.max_steps - self.result.stats.steps))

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

    # -- events ---------------------------------------------------------------------
    def _impulses_of(self, index):
        """``{input: impulse}`` of time event ``index`` at the present parameters
        (inputs set by time events are parameters: keyed by the whole vector)."""
        key = (index, self.p.tobytes())
        out = self._impulses.get(key)
        if out is None:
            if len(self._impulses) > 256:      # inputs that never repeat: keep it small
                self._impulses.clear()
            out = self._impulses[key] = self.model.time_event_numbers(index, self.p)[2]
        return out

    def _event(self, mode, t, y, yp, seg, fired, due):
        self.tol.remember(seg)
        if due:
            # an external event (a blow, a pulse edge) starts a new sequence: switches
            # that follow it are not an accumulation of the previous ones
            self.restart.time_event()
        impulses = {}
        targets = {}
        time_info = []
        for s in due:
            ev = s.event
            for u, value in ev.set_inputs.items():
                self.p[self.input_k[u]] = float(value)
            for u, mag in self._impulses_of(s.index).items():
                impulses[u] = impulses.get(u, 0.0) + mag
            if ev.target is not None:
                targets[s.comp] = ev.target
            time_info.append((s.comp, ev))
            s.advance()
        try:
            mode, y, yp, offsets, log = self.select.settle(mode, t, y, yp, fired, impulses,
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
        solver.start(t, y, yp, self._scale(solver, mode))
        self.restart.restarted(t)
        return mode, y, yp, solver, seg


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
        stop the run (``None``: ten of the system's fastest time scales, from its
        modes' eigenvalues and its time events).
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
    options = RunOptions.check(model, t_end, t_start, params, init, rtol, atol, t_eval,
                               max_step, linear_solver, chatter, max_steps, max_wall_time,
                               progress)
    run = _Run(model, options, integrators.integrator_class(solver))
    res = run.run()
    if not res.success and on_failure == "raise":
        raise res.error
    return res
