"""The assembled model: stages 1-5 in order, and one compiled DAE per mode.

:func:`assemble` flattens the network once and compiles the DAE of the initial
modes; the DAE of any other combination of component modes is compiled the
first time the simulation enters it, and cached.  Parameters stay symbols: the
numeric functions take them as the vector ``p``.
"""

from __future__ import annotations

import gc
import time as _time
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ..errors import ParameterError, StructuralError, did_you_mean
from ..symbols import DerSym, ParamSym, VarSym, der, fast_diff, path_of, t
from .codegen import Program, array_function
from .eliminate import (eliminate, eliminate_algebraic, linear_form, safe_coefficient,
                        substitute)
from .flatten import FlatModel
from .index import reduce_index
from .structure import bipartite_matching, check_structure


@dataclass
class GuardInfo:
    component: object
    guard: object
    index: int

    @property
    def label(self) -> str:
        return f"{self.component.path}.{self.guard.name}"


class CompiledMode:
    """The index-1 DAE of one combination of component modes, ready for IDA."""

    def __init__(self, model: "Model", key: tuple, zeros: frozenset = frozenset()):
        t0 = _time.perf_counter()
        self.model = model
        self.key = key
        self.zeros = zeros
        flat = model.flat
        self.assignment = dict(zip(flat.hybrid, key))
        context = model.mode_label(key) if model.hybrid else ""
        eqs = flat.mode_equations(self.assignment, zeros)
        self.nonzero = frozenset(model.coefficient_params) - zeros
        elim = eliminate(eqs, flat.variables, context, self.nonzero)
        check_structure(elim.equations, elim.unknowns, context)
        dae = reduce_index(elim.equations, elim.unknowns, context)
        self.resolved = elim.resolve_all()
        self.n_eliminated = len(self.resolved)
        self.n_differentiated = dae.differentiated
        self._layout(dae)
        self._generate(dae)
        self.compile_time = _time.perf_counter() - t0

    # -- layout -----------------------------------------------------------------
    def _layout(self, dae):
        derivative_syms = set(dae.yp_index) | set(dae.link_syms)
        equations, y_syms, differential, solved = eliminate_algebraic(
            dae.equations, dae.y_syms, dae.differential, derivative_syms, self.nonzero)
        self.n_eliminated += len(solved)
        # eliminated algebraic unknowns join the resolved map (outputs, guards)
        # (plain replacement: a derivative of an eliminated algebraic unknown that
        # is still present is an unknown of its own, a dummy derivative)
        later = {}
        for x in reversed(list(solved)):
            later[x] = solved[x].xreplace(later)
        self.resolved = {k: v.xreplace(later) for k, v in self.resolved.items()}
        self.resolved.update(later)
        eq_exprs = [eq.expr for eq in equations]
        self.origins = [eq for eq in equations]
        y_idx = {s: i for i, s in enumerate(y_syms)}
        old_sym = dae.y_syms
        yp_role = {d: y_idx[old_sym[i]] for d, i in dae.yp_index.items() if d not in y_idx}
        links = {lk: y_idx[old_sym[i]] for lk, i in dae.link_syms.items()}
        # structural pattern for ordering
        rows, cols = [], []
        adj = []
        for e, expr in enumerate(eq_exprs):
            row = set()
            for s in expr.free_symbols:
                if s in y_idx:
                    row.add(y_idx[s])
                elif s in yp_role:
                    row.add(yp_role[s])
                elif s in links:
                    row.add(links[s])
            adj.append(sorted(row))
        match_eq, match_var = bipartite_matching(adj, len(y_syms))
        if -1 in match_eq:
            bad = [self.origins[e].describe() for e, v in enumerate(match_eq) if v == -1]
            raise StructuralError(f"{self.model.mode_label(self.key)}: the reduced DAE is "
                                  "singular; equations without an unknown: " + "; ".join(bad))
        n = len(y_syms)
        if n:
            for e, row in enumerate(adj):
                for v in row:
                    rows.append(match_eq[e])   # place equation e at the row of its variable
                    cols.append(v)
            pattern = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
            perm = reverse_cuthill_mckee((pattern + pattern.T).tocsr(), symmetric_mode=True)
        else:
            perm = np.arange(0)
        perm = [int(i) for i in perm]
        new_of_old = {old: new for new, old in enumerate(perm)}
        self.y_syms = [y_syms[i] for i in perm]
        eq_for_var = {match_eq[e]: e for e in range(len(eq_exprs))}
        self.equations = [eq_exprs[eq_for_var[old]] for old in perm]
        self.origins = [self.origins[eq_for_var[old]] for old in perm]
        self.y_index = {s: i for i, s in enumerate(self.y_syms)}
        self.yp_role = {d: new_of_old[i] for d, i in yp_role.items()}
        self.links = {lk: new_of_old[i] for lk, i in links.items()}
        self.differential = np.zeros(n, dtype=bool)
        for i, d in enumerate(differential):
            if d:
                self.differential[new_of_old[i]] = True
        self.n = n
        self.names = [path_of(s) for s in self.y_syms]

    # -- code -----------------------------------------------------------------------
    def _refs(self):
        refs = {t: "t"}
        for s, i in self.y_index.items():
            refs[s] = f"y[{i}]"
        for d, i in self.yp_role.items():
            refs[d] = f"yp[{i}]"
        for lk, i in self.links.items():
            refs[lk] = f"yp[{i}]"
        for s, k in self.model.p_index.items():
            refs[s] = f"p[{k}]"
        return refs

    def _generate(self, dae):
        refs = self._refs()
        self.refs = refs
        entries = {}
        for i, expr in enumerate(self.equations):
            for s in expr.free_symbols:
                if s in self.y_index:
                    entries.setdefault((i, self.y_index[s]), [0, 0])[0] = fast_diff(expr, s)
                elif s in self.yp_role or s in self.links:
                    j = self.yp_role.get(s, self.links.get(s))
                    entries.setdefault((i, j), [0, 0])[1] = fast_diff(expr, s)
        keys = sorted(entries, key=lambda rc: (rc[1], rc[0]))   # CSC order
        self.jac_rows = np.array([r for r, _ in keys], dtype=np.int64)
        self.jac_cols = np.array([c for _, c in keys], dtype=np.int64)
        jy = [sp.sympify(entries[k][0]) for k in keys]
        jyp = [sp.sympify(entries[k][1]) for k in keys]
        prog = Program(refs)
        self.residual, self.jacobian, self.jacobian_parts = prog.residual_and_jacobian(
            self.equations, jy, jyp)
        self.residual_plan = prog.residual_plan   # the CSE, for the C callbacks
        self.nnz = len(keys)
        # linear mode: F = dF/dy y + dF/dy' y' + c(t, p), the Jacobian free of y, y', t
        unknown = set(self.y_index) | set(self.yp_role) | set(self.links) | {t}
        self.linear = all(not (e.free_symbols & unknown) for e in jy + jyp)
        if self.linear:
            zero = {s: sp.S.Zero for s in unknown if s is not t}
            offsets = [e.xreplace(zero) for e in self.equations]
            self.offset_index = np.array([i for i, e in enumerate(offsets) if e != 0],
                                         dtype=np.int64)
            self.offset_fn = prog.vector_function(
                "residual_offset", [offsets[i] for i in self.offset_index])
            self.offset_varies = any(offsets[i].has(t) for i in self.offset_index)
        self.dFdt = prog.vector_function("dFdt", [sp.diff(e, t) if e.has(t) else sp.S.Zero
                                                   for e in self.equations])
        if self.n:
            lower = self.jac_rows - self.jac_cols
            self.lband = int(max(0, lower.max()))
            self.uband = int(max(0, (-lower).max()))
        else:
            self.lband = self.uband = 0
        self._explicit_yp = self._explicit_derivatives()
        # states held by der(x) = 0 in this mode (a stuck plug): never moved by projection
        self.pinned = np.zeros(self.n, dtype=bool)
        for d, i in self.yp_role.items():
            if self._explicit_yp.get(d) == 0:
                self.pinned[i] = True
        # guards
        self.guards = [GuardInfo(c, g, k) for k, (c, g) in
                       enumerate(self.model.flat.guards(self.assignment))]
        gexprs = [self.to_mode_expr(gi.guard.expr, f"guard {gi.label}")   # folds zeros
                  for gi in self.guards]
        self.guard_exprs = gexprs
        self.directions = [gi.guard.direction for gi in self.guards]
        self.guard_fn = prog.vector_function("guards", gexprs)
        # rates of the guards, for the extremum roots (see solvers/hybrid.py): a
        # guard that crosses zero and comes back within one step has an extremum
        # on its firing side
        yp_refs = {}
        rates, self.rate_index = [], []
        for k, g in enumerate(gexprs):
            if any(s in self.yp_role or s in self.links for s in g.free_symbols):
                continue   # would need second derivatives
            rate = sp.diff(g, t) if g.has(t) else sp.S.Zero
            for s in g.free_symbols:
                if s in self.y_index and self.differential[self.y_index[s]]:
                    j = self.y_index[s]
                    if j not in yp_refs:
                        yp_refs[j] = sp.Dummy(f"rate_yp{j}")
                        refs[yp_refs[j]] = f"yp[{j}]"
                    rate += fast_diff(g, s) * yp_refs[j]
                elif s in self.y_index:
                    rate = None   # depends on an algebraic unknown: no exact rate
                    break
            if rate is None or rate == 0:
                continue
            rates.append(rate)
            self.rate_index.append(k)
        self.rate_exprs = rates
        self.rate_fn = prog.vector_function("guard_rates", rates)
        # both at once, with shared subexpressions: the integrator's root functions,
        # evaluated at every step
        self.events_fn = prog.vector_function("events", list(gexprs) + rates)
        grads = []
        self.guard_grad_index = []
        for k, g in enumerate(gexprs):
            for s in g.free_symbols:
                if s in self.y_index:
                    self.guard_grad_index.append((k, self.y_index[s]))
                    grads.append(fast_diff(g, s))
        self.guard_grad_fn = prog.vector_function("guard_gradient", grads)
        # impulse columns dF/du for every impulsive input
        self.impulse_fns = {}
        for u in self.model.impulse_inputs:
            col = [fast_diff(e, u) for e in self.equations]
            self.impulse_fns[u] = prog.vector_function("impulse_column", col)
        self._evaluators = {}

    def _explicit_derivatives(self):
        """``y'`` entries given explicitly by a row ``der(x) = g(y)`` (for outputs)."""
        out = {}
        yp_syms = set(self.yp_role)
        for expr in self.equations:
            present = [s for s in expr.free_symbols if s in yp_syms]
            if len(present) != 1:
                continue
            form = linear_form(expr, {present[0]})
            if form is None:
                continue
            coeffs, rest = form
            c = coeffs[present[0]]
            if safe_coefficient(c, self.nonzero) and not any(s in yp_syms
                                                              for s in rest.free_symbols):
                out[present[0]] = -rest / c
        return out

    # -- expressions of this mode -----------------------------------------------------
    def to_mode_expr(self, expr, what="expression", missing=None):
        """Rewrite an expression of flat symbols in this mode's ``y``, ``y'`` and ``p``."""
        expr = sp.sympify(expr)
        if self.zeros:
            expr = expr.xreplace({z: sp.S.Zero for z in self.zeros})
        expr = substitute(expr, self.resolved)
        for _ in range(4):
            repl = {}
            for s in expr.free_symbols:
                if s in self.y_index or s is t or s in self.model.p_index:
                    continue
                if s in self._explicit_yp:
                    repl[s] = self._explicit_yp[s]
                elif s in self.yp_role:
                    continue
                elif isinstance(s, DerSym):
                    lower = s.base if s.order == 1 else der(s.base, s.order - 1)
                    if lower in self.y_index:
                        # derivative of an algebraic unknown: IDA's y' estimate
                        placeholder = sp.Dummy(f"ypest_{path_of(lower)}")
                        self.refs[placeholder] = f"yp[{self.y_index[lower]}]"
                        repl[s] = placeholder
                    elif missing is not None:
                        repl[s] = sp.Float(missing)
                    elif lower in self.yp_role or lower in self._explicit_yp:
                        raise ParameterError(
                            f"{what} uses {path_of(s)}, a second derivative that "
                            f"{self.model.mode_label(self.key)} does not compute")
                    else:
                        raise ParameterError(f"{what} uses {path_of(s)}, which "
                                             f"{self.model.mode_label(self.key)} does not know")
                elif isinstance(s, VarSym):
                    raise ParameterError(f"{what} uses {path_of(s)}, which is not part of "
                                         "the model")
            if not repl:
                break
            expr = expr.xreplace(repl)
        return expr

    def evaluator(self, symbols, missing=None):
        """Vectorised evaluation of flat symbols: ``f(t, y, yp, p) -> array``.

        With ``missing`` a number, derivatives this mode does not compute evaluate
        to it (used for guesses of algebraic unknowns that are re-solved anyway).
        """
        key = (tuple(symbols), missing)
        fn = self._evaluators.get(key)
        if fn is None:
            exprs = [self.to_mode_expr(s, path_of(s) if hasattr(s, "local") else str(s),
                                       missing)
                     for s in symbols]
            fn = array_function(self.refs, exprs)
            self._evaluators[key] = fn
        return fn

    def expression_evaluator(self, exprs):
        """Vectorised evaluation of expressions of flat symbols (cached per expression)."""
        key = ("expr", tuple(sp.sympify(e) for e in exprs))
        fn = self._evaluators.get(key)
        if fn is None:
            fn = array_function(self.refs, [self.to_mode_expr(e) for e in key[1]])
            self._evaluators[key] = fn
        return fn

    def exact_value(self, expr, t_value, y, yp, p):
        """``expr`` (of this mode's symbols) evaluated symbolically at a state, for
        diagnostics: which equation or guard cannot be evaluated there (a complex
        power, a domain error) without the compiled code's own exceptions."""
        values = {t: t_value}
        for s, i in self.y_index.items():
            values[s] = float(y[i])
        for d, i in self.yp_role.items():
            values[d] = float(yp[i])
        for s, k in self.model.p_index.items():
            values[s] = float(p[k])
        for s in expr.free_symbols:
            if s not in values and s in self.refs:
                ref = self.refs[s]
                if ref.startswith("yp["):
                    values[s] = float(yp[int(ref[3:-1])])
        # (an expression that is one symbol becomes a Python float)
        return sp.sympify(expr.xreplace(values)).evalf()

    def describe_equation(self, i: int) -> str:
        return self.origins[i].describe()


class Model:
    """An assembled network: flattened once, compiled per mode on demand."""

    def __init__(self, system, precheck: bool = True):
        t0 = _time.perf_counter()
        self.system = system
        self.flat = FlatModel(system)
        flat = self.flat
        self.params = list(flat.params)
        self.inputs = list(flat.inputs)
        self.p_index = {s: i for i, s in enumerate(self.params + self.inputs)}
        self.defaults = np.array([flat.params[s] for s in self.params]
                                 + [float(s.initial) for s in self.inputs], dtype=float)
        self.impulse_inputs = []
        for comp, ev in flat.time_events:
            for u in ev.impulse:
                if u not in self.impulse_inputs:
                    self.impulse_inputs.append(u)
        self._event_numbers = self._compile_time_events()
        self.hybrid = flat.hybrid
        self._modes: dict[tuple, CompiledMode] = {}
        self.default_key = tuple(c.default_mode_name() for c in self.hybrid)
        self.coefficient_params = self._coefficient_params()
        self.default_zeros = self.zero_set(self.defaults)
        if precheck and self.hybrid:
            self._precheck()
        try:
            self.mode(self.default_key, self.default_zeros)
        except StructuralError as exc:
            raise self._with_hints(exc, self.default_key) from None
        self.assembly_time = _time.perf_counter() - t0

    def _compile_time_events(self):
        """Start, period and impulse magnitudes of every time event as numeric
        functions of the parameter vector (the event loop then needs no sympy)."""
        refs = {sym: f"p[{k}]" for sym, k in self.p_index.items()}
        out = []
        for comp, ev in self.flat.time_events:
            exprs = [sp.sympify(ev.start), sp.sympify(0 if ev.period is None else ev.period)]
            exprs += [sp.sympify(mag) for mag in ev.impulse.values()]
            out.append(array_function(refs, exprs, name="time_event"))
        return out

    def time_event_numbers(self, i: int, p) -> tuple:
        """``(start, period or None, {input: impulse})`` of time event ``i`` at ``p``."""
        comp, ev = self.flat.time_events[i]
        values = self._event_numbers[i](0.0, np.zeros(0), np.zeros(0), np.asarray(p, float))
        values = [float(v) for v in np.ravel(values)]
        period = None if ev.period is None else values[1]
        return values[0], period, dict(zip(ev.impulse, values[2:]))

    def mode_label(self, key) -> str:
        if not self.hybrid:
            return "the model"
        return "mode " + ", ".join(f"{c.path}={m}" for c, m in zip(self.hybrid, key))

    def mode(self, key: tuple, zeros: frozenset | None = None) -> CompiledMode:
        """The compiled DAE of a mode combination (compiled on first use, cached)."""
        zeros = self.default_zeros if zeros is None else zeros
        cm = self._modes.get((key, zeros))
        if cm is None:
            cm = CompiledMode(self, key, zeros)
            self._modes[(key, zeros)] = cm
        return cm

    def _coefficient_params(self) -> set:
        """Parameters that multiply an unknown somewhere (structural when zero).

        A dashpot with ``c = 0`` is no dashpot: the variable it differentiates may
        stop being a state.  Such parameters, when exactly zero in a run, are
        folded into the equations before the structural stages (the mode is then
        compiled for that pattern of zeros); every other parameter change reuses
        the compiled code.
        """
        out = set()
        params = set(self.params)
        exprs = [eq.expr for eq in self.flat.static]
        for modes in self.flat.mode_tables.values():
            for mode in modes.values():
                exprs.extend(sp.sympify(e) for e in mode.equations)
        unknown = (VarSym, DerSym)

        def walk(e):
            if e.is_Atom:
                return
            if e.is_Mul:
                inner = [a for a in e.args if any(isinstance(s, unknown)
                                                   for s in a.free_symbols)]
                if inner:
                    for a in e.args:
                        if a not in inner:
                            out.update(s for s in a.free_symbols if s in params)
            for a in e.args:
                walk(a)

        for e in exprs:
            walk(e)
        return out

    def zero_set(self, p) -> frozenset:
        """The coefficient parameters that are exactly zero in ``p``."""
        return frozenset(s for s in self.coefficient_params if p[self.p_index[s]] == 0.0)

    def key_of(self, assignment: dict) -> tuple:
        return tuple(assignment[c] for c in self.hybrid)

    def _precheck(self):
        """Structural check of every mode of every hybrid component (others at default).

        Catches networks that become singular only in a mode the run may reach,
        such as a drive pulling straight on a friction element that sticks.
        Combinations whose equations contradict each other numerically (an open
        contact in series with a slipping plug) cannot occur and are skipped.
        """
        for i, comp in enumerate(self.hybrid):
            for mname in self.flat.mode_tables[comp]:
                key = list(self.default_key)
                key[i] = mname
                key = tuple(key)
                assignment = dict(zip(self.hybrid, key))
                eqs = self.flat.mode_equations(assignment, self.default_zeros)
                context = self.mode_label(key) if self.hybrid else ""
                try:
                    elim = eliminate(eqs, self.flat.variables, context,
                                     frozenset(self.coefficient_params) - self.default_zeros)
                    check_structure(elim.equations, elim.unknowns, context)
                except StructuralError as exc:
                    if len(self._modal_components(exc)) >= 2:
                        # the modes of two components contradict each other (an open
                        # contact in series with a slipping plug): never reached
                        continue
                    raise self._with_hints(exc, key) from None

    def _modal_components(self, exc) -> set:
        """Hybrid components whose mode equations an elimination error was built from."""
        return {o.component for o in getattr(exc, "origins", ())
                if o.component in self.flat.mode_tables and o.kind == "mode"}

    def _with_hints(self, exc, key):
        """The error with the hints of the hybrid components it involves prepended."""
        involved = self._modal_components(exc) or {
            c for c in self.hybrid if c.path and c.path in str(exc)}
        lines = []
        for comp, mname in zip(self.hybrid, key):
            hint = getattr(comp, "singular_hint", None)
            if comp in involved and hint:
                lines.append(f"{comp.describe()} in mode '{mname}': {hint(mname)}")
        new = type(exc)("\n".join(lines + [str(exc)]))
        new.origins = getattr(exc, "origins", ())
        return new

    # -- parameters -----------------------------------------------------------------
    def parameter_vector(self, overrides=None) -> np.ndarray:
        """Defaults with ``{name: value}`` overrides applied (validated)."""
        p = self.defaults.copy()
        for name, value in (overrides or {}).items():
            sym = self.flat.names.get(name)
            if not isinstance(sym, ParamSym):
                valid = [n for n, s in self.flat.names.items() if isinstance(s, ParamSym)]
                raise ParameterError(f"unknown parameter '{name}'{did_you_mean(name, valid)}; "
                                     "valid parameters: " + ", ".join(sorted(valid)))
            decl = sym.decl
            p[self.p_index[sym]] = decl.check(value, f"{sym.owner.describe()}: parameter "
                                                     f"{sym.local}")
        self._validate_components(p)
        return p

    def _validate_components(self, p):
        def sym_value(sym):
            return float(p[self.p_index[sym]])
        for comp in self.flat.composites + self.flat.leaves:
            comp.validate(comp.value_getter(sym_value))

    def variable_names(self) -> list[str]:
        """Hierarchical names of every variable of the network, in a fixed order
        (the order of an ``atol`` array)."""
        return [path_of(v) for v in self.flat.variables]

    def parameter_names(self):
        return {path_of(s): s for s in self.params}

    def parameter_value(self, p, name):
        return float(p[self.p_index[self.flat.lookup(name)]])

    def __repr__(self):
        return (f"<Model {self.system.name}: {len(self.flat.variables)} variables, "
                f"{len(self.params)} parameters, {len(self.hybrid)} hybrid components>")


def assemble(system, precheck: bool = True) -> Model:
    """Flatten, check and compile ``system``; see :class:`Model`."""
    # symbolic work creates many short-lived objects and no cycles worth collecting:
    # the cyclic garbage collector alone costs 10-15 % of a large assembly
    enabled = gc.isenabled()
    gc.disable()
    try:
        return Model(system, precheck=precheck)
    finally:
        if enabled:
            gc.enable()
