"""Mode selection: the initial modes of a run, and the fixed point after an event.

At an event the guards that fired switch their components' modes; resets and
impulses change the state; the new mode's algebraic unknowns and derivatives
are solved with the differential variables held.  The new state may put other
guards across their surfaces (a bit that separates from the medium releases
the plug), so selection repeats until no guard of the current mode is on its
firing side: a fixed point, or a chattering error if none is reached.
"""

from __future__ import annotations

import itertools
import math
import time as _time

import numpy as np

from ..errors import (BudgetExceededError, ChatteringError, InitializationError,
                      ParameterError, SimulationError, StructuralError)
from ..assembly.codegen import _ArrayPrinter, compile_source
from ..symbols import InputSym, ParamSym, path_of
from .initialization import initial_values
from .result import EventRecord, StateValues


def _stores(mode, syms, missing, where):
    """``f(t, y, yp, p, out)`` storing the values of flat symbols ``syms`` in
    ``mode`` at ``out[where]``: the expressions of ``mode.evaluator(syms, missing)``,
    printed alike (numpy scalar arithmetic on the entries of ``y``, so the same
    numbers), without the array evaluator's broadcasting of each value (which costs
    more than the arithmetic at one instant)."""
    exprs = [mode.to_mode_expr(s, path_of(s) if hasattr(s, "local") else str(s), missing)
             for s in syms]
    printer = _ArrayPrinter(mode.refs)
    lines = [f"    out[{int(i)}] = {printer.doprint(e)}" for i, e in zip(where, exprs)]
    return compile_source("def transfer(t, y, yp, p, out):\n" + "\n".join(lines) + "\n",
                          "transfer")


class ModeSelection:
    """Chooses and enters modes for one run (see the module docstring)."""

    def __init__(self, run):
        self.model = run.model
        self.p = run.p
        self.zeros = run.zeros
        self.integrator = run.integrator
        self.tol = run.tol
        self.guards = run.guards
        self.restart = run.restart
        self.chatter = run.chatter
        self.scales = run.scales
        self.result = run.result
        # an integrator whose roots are exact (the closed form at the root instant,
        # to adjacent floating-point instants) returns the true state there: moving
        # it onto the surface would only add an error, up to a guard's band where a
        # root is found on a shifted guard (scene A: 3e-13 with, 3e-14 without)
        self.project_roots = getattr(run.integrator, "needs_projection", True)
        self._resets: dict = {}         # (mode key, guard index) -> [(symbol, evaluator)]

    def transfer(self, old, new, t, y, yp):
        """Values of the new mode's unknowns from the state of the old mode.

        Differential variables must be known in the old mode (they are held);
        algebraic ones and all derivatives are only guesses for re-initialisation.
        """
        if old is new:
            return np.array(y, dtype=float), np.array(yp, dtype=float)
        y, yp = np.asarray(y, dtype=float), np.asarray(yp, dtype=float)
        # cached on the compiled mode: a plan depends on the two modes only, so the
        # runs of a sweep compile it once (not once per run)
        plans = old.__dict__.setdefault("_transfer_plans", {})
        plan = plans.get(new.key)
        if plan is None:
            plan = plans[new.key] = self._transfer_plan(old, new)
        y_new = yp_new = None
        for target, where, source in plan:
            if where is None:                   # every unknown a state, all held:
                y_new = y[source]               # one gather makes the new y
                continue
            if target == "y":
                if y_new is None:
                    y_new = np.zeros(new.n)
                out = y_new
            else:
                if yp_new is None:
                    yp_new = np.zeros(new.n)
                out = yp_new
            if isinstance(source, np.ndarray):  # unknowns of the old mode: copied
                out[where] = y[source]
            else:                               # expressions: evaluated into place
                source(t, y, yp, self.p, out)
        return (np.zeros(new.n) if y_new is None else y_new,
                np.zeros(new.n) if yp_new is None else yp_new)

    @staticmethod
    def _transfer_plan(old, new):
        """How :meth:`transfer` fills each part of the new mode's ``(y, y')`` from the
        old mode's: unknowns of the old mode by index (most switches keep the
        states), everything else by the old mode's evaluator."""
        plan = []
        dif = [s for i, s in enumerate(new.y_syms) if new.differential[i]]
        alg = [s for i, s in enumerate(new.y_syms) if not new.differential[i]]
        dsyms = list(new.yp_role)
        parts = [("y", new.differential, dif, None), ("y", ~new.differential, alg, 0.0),
                 ("yp", [new.yp_role[d] for d in dsyms], dsyms, 0.0)]
        for target, where, syms, missing in parts:
            if not syms:
                continue
            # (derivatives always from the old mode's expressions: der(s) = v of the
            # projected state, not the integrator's y' from before the projection)
            # (index arrays, not lists or masks: numpy converts those at every use)
            where = np.flatnonzero(where) if target == "y" else np.array(where, dtype=np.intp)
            if target == "y" and all(s in old.y_index for s in syms):
                source = np.array([old.y_index[s] for s in syms], dtype=np.intp)
                # (None: the states fill the whole new y, in order)
                full = where.size == new.n and bool(np.all(where == np.arange(new.n)))
                plan.append((target, None if full else where, source))
            else:
                plan.append((target, where, _stores(old, syms, missing, where)))
        return plan

    def settle(self, mode, t, y, yp, fired, impulses, kind_info):
        """Apply transitions, resets and impulses at ``t``; re-initialise; fixed point.

        Returns ``(mode, y, yp, offsets, log)``: the mode reached, its consistent
        state, the restart shifts of its guards and the event records."""
        model = self.model
        log = []
        assignment = dict(mode.assignment)
        pending = list(fired)   # (GuardInfo) of the current mode
        y_cur, yp_cur, cur = np.array(y), np.array(yp), mode
        # (the records' {name: value} dicts are built when first read: most never are)
        at_root = StateValues(cur, y_cur)
        if fired and self.project_roots:
            y_cur = self.guards.project(cur, t, y_cur, yp_cur, fired)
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
                if gi.guard.reset:
                    for sym, fn in self._reset_functions(cur, gi):
                        reset_values[sym] = float(fn(t, y_cur, yp_cur, self.p)[0])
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
            before = at_root if first else StateValues(cur, y_cur)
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
                                                             self.tol.rtol, self.tol.atol)
            except InitializationError:
                self.result.events.extend(log)
                raise
            after = StateValues(new, y_new)
            mg = self.guards.plan(cur)
            for gi in changed:
                log.append(EventRecord(t, mg.paths[gi.index], gi.guard.name,
                                       cur.assignment[gi.component],
                                       new.assignment[gi.component], before, after))
                try:
                    self.chatter.switched(t, mg.labels[gi.index])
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
            at = self.guards.at(cur, t, y_cur, yp_cur)
            # (Python floats: the same products as numpy's dirs * g, a few per mode)
            g, band = at.g.tolist(), at.band_list
            side = [d * gk for d, gk in zip(self.guards.plan(cur).dirs_list, g)]
            pending = [gi for gi, s, b in zip(cur.guards, side, band) if s > b]
            pending += self.restart.leaving_now(cur, t, y_cur, yp_cur, side, band, at)
            if not pending:
                return cur, y_cur, yp_cur, self.guards.restart_offsets(cur, g, band), log
            iteration += 1
            if iteration > 10 * max(1, len(model.hybrid)):
                self.result.events.extend(log)
                labels = ", ".join(gi.label for gi in pending)
                raise ChatteringError(
                    f"mode selection at t = {t:.12g} s does not settle: the guards {labels} "
                    "keep switching each other. The modes' guards contradict each other for "
                    "this state; check the components' thresholds", self.result)

    def _reset_functions(self, mode, gi):
        """``[(symbol, evaluator)]`` of the reset map of guard ``gi`` in ``mode`` (the
        evaluators looked up once per mode and guard, not at every switch)."""
        key = (mode.key, gi.index)
        fns = self._resets.get(key)
        if fns is None:
            fns = self._resets[key] = [(sym, mode.expression_evaluator([expr]))
                                       for sym, expr in gi.guard.reset.items()]
        return fns

    # -- the start ------------------------------------------------------------------------
    def initialize(self, t0, init, max_wall_time):
        """The first mode, its consistent state and its guards' restart offsets, from
        the user's initial values ``init`` ({name: value}) at ``t0``."""
        model = self.model
        fixes = {}
        for name, value in init.items():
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
        mode, y, yp = self._first_consistent(t0, fixes, start, max_wall_time)
        if not model.hybrid:
            return mode, y, yp, np.zeros(0)
        # initial modes chosen by the components from this state
        rtol, atol = self.tol.rtol, self.tol.atol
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
                y, yp = initial_values(candidate, t0, self.p, fixes, guess, rtol, atol)
            except InitializationError:
                # the user's values hold in the modes found first but not in the ones
                # the components would pick (a bit just touching a medium with its
                # acceleration fixed): keep the consistent ones; the guards decide next
                break
            mode = candidate
        mode, y, yp, offsets, log = self.settle(mode, t0, y, yp, [], {}, {})
        self.result.events.extend(log)
        return mode, y, yp, offsets

    def _first_consistent(self, t0, fixes, start, max_wall_time):
        """Initial values in the default modes or, if they cannot satisfy the user's
        values (a static thrust pressing an initially open contact), in the
        combination of modes closest to the default that can."""
        model = self.model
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
            if max_wall_time is not None and _time.perf_counter() - wall0 > max_wall_time:
                break
            try:
                mode = model.mode(key, self.zeros)
                y, yp = initial_values(mode, t0, self.p, fixes, start, self.tol.rtol,
                                       self.tol.atol)
                return mode, y, yp
            except (InitializationError, StructuralError) as exc:
                if first_error is None:
                    first_error = exc
        if first_error is None:
            raise BudgetExceededError(
                f"wall-clock budget of {max_wall_time:g} s used up while looking for "
                "consistent initial values (before the first step)", self.result)
        raise first_error
