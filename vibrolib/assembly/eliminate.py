"""Stage 2: alias and linear elimination.

Equations that are linear in one unknown with a safe coefficient and contain no
derivative are solved for that unknown, which is substituted everywhere, its
derivatives by the time derivative of its expression.  This covers the aliases
of the connection sets (``x = y``, ``x = -y``, ``x = constant``), the positions
fixed by ``Fixed`` or given by drives as functions of time, and the explicit
force laws of springs; it also reduces constraints that are linear in
positions (a lever between two masses, a drive on a mass) without index
reduction.  The eliminated variables are kept with their expressions, to be
computed on demand from the solution.

The unknown chosen in an equation is, in this order of preference, one whose
derivative appears nowhere (a force rather than a position), one with a numeric
coefficient, one of low state priority: masses keep their positions and
velocities as states, and no division by a parameter that may be zero.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import sympy as sp

from ..symbols import DerSym, ParamSym, VarSym, der, time_derivative
from ..errors import OverDeterminedError, SingularError
from .flatten import Equation


def _is_unknown_sym(s) -> bool:
    return isinstance(s, (VarSym, DerSym))


def linear_form(expr, unknowns):
    """``({x: coefficient}, rest)`` if ``expr`` is linear in the unknowns, else ``None``.

    Coefficients and rest are free of unknowns.  Products such as
    ``k*(s_b - s_a)`` are expanded first.
    """
    for attempt in (expr, None):
        if attempt is None:
            attempt = sp.expand(expr, power_base=False, power_exp=False, log=False,
                                multinomial=False, basic=False)
        out = _linear_terms(attempt, unknowns)
        if out is not None:
            return out
    return None


def _linear_terms(expr, unknowns):
    terms = expr.args if expr.is_Add else (expr,)
    coeffs: dict = {}
    rest = []
    for term in terms:
        unk = [s for s in term.free_symbols if s in unknowns]
        if not unk:
            rest.append(term)
            continue
        if len(unk) > 1:
            return None
        x = unk[0]
        if term is x:
            c = sp.S.One
        elif term.is_Mul and x in term.args:
            c = sp.Mul(*[a for a in term.args if a is not x])
            if x in c.free_symbols:
                return None
        else:
            return None
        coeffs[x] = coeffs.get(x, sp.S.Zero) + c
    return coeffs, sp.Add(*rest)


def safe_coefficient(c, nonzero=frozenset()) -> bool:
    """A coefficient we may divide by: a nonzero number, or a monomial of parameters
    that are declared strictly positive (a mass) or known nonzero (``nonzero``:
    inside a compiled mode every coefficient parameter that is not folded as a
    structural zero is nonzero)."""
    if c.is_number:
        return c != 0 and c.is_finite is not False
    for f in sp.Mul.make_args(c):
        base = f.base if f.is_Pow and f.exp.is_number else f
        if base.is_number:
            if base == 0:
                return False
            continue
        if not isinstance(base, ParamSym):
            return False
        if base in nonzero:
            continue
        decl = getattr(base, "decl", None)
        if decl is None or decl.min is None or decl.min < 0 or (decl.min == 0
                                                                and not decl.min_open):
            return False
    return True


@dataclass
class Elimination:
    """Result of :func:`eliminate`: remaining equations and the solved unknowns."""

    equations: list
    unknowns: list
    solved: dict = field(default_factory=dict)   # VarSym -> expression (may use later ones)
    order: list = field(default_factory=list)

    def resolve_all(self) -> dict:
        """Expressions of every eliminated variable in terms of the remaining unknowns."""
        resolved: dict = {}
        for x in reversed(self.order):
            expr = self.solved[x]
            resolved[x] = substitute(expr, resolved)
        return resolved


def substitute(expr, resolved: dict):
    """Replace eliminated variables (and their derivatives) in ``expr``."""
    repl = {}
    for s in expr.free_symbols:
        if s in resolved:
            repl[s] = resolved[s]
        elif isinstance(s, DerSym) and s.base in resolved:
            d = resolved[s.base]
            for _ in range(s.order):
                d = time_derivative(d)
            repl[s] = d
    return expr.xreplace(repl) if repl else expr


def eliminate(equations: list[Equation], unknowns, context: str = "",
              nonzero=frozenset()) -> Elimination:
    """Eliminate what can be solved explicitly; see the module docstring."""
    unknown_set = set(unknowns)
    eqs: list = list(equations)
    index: dict = {}
    for i, eq in enumerate(eqs):
        for s in eq.expr.free_symbols:
            if _is_unknown_sym(s):
                index.setdefault(s, set()).add(i)
    version = [0] * len(eqs)
    heap = []

    def push(i):
        eq = eqs[i]
        syms = [s for s in eq.expr.free_symbols if _is_unknown_sym(s)]
        if any(isinstance(s, DerSym) for s in syms):
            return
        heapq.heappush(heap, (len(syms), i, version[i]))

    for i in range(len(eqs)):
        push(i)
    result = Elimination([], [])
    while heap:
        _, i, ver = heapq.heappop(heap)
        if eqs[i] is None or ver != version[i]:
            continue
        expr = eqs[i].expr
        syms = {s for s in expr.free_symbols if s in unknown_set}
        if not syms:
            continue
        form = linear_form(expr, syms)
        if form is None:
            continue
        coeffs, rest = form
        candidates = [x for x, c in coeffs.items() if safe_coefficient(c, nonzero)]
        if not candidates:
            continue
        def preference(v):
            # algebraic unknowns before differentiated ones (keep states), numeric
            # coefficients before parameters, low state priority, few occurrences
            differentiated = any(index.get(der(v, k)) for k in (1, 2))
            return (differentiated, not coeffs[v].is_number, v.priority,
                    len(index.get(v, ())), v.dummy_index)

        x = min(candidates, key=preference)
        others = sp.Add(*[c * v for v, c in coeffs.items() if v is not x])
        value = -(others + rest) / coeffs[x]
        origins = eqs[i].origins
        result.solved[x] = value
        result.order.append(x)
        unknown_set.discard(x)
        repl = {x: value}
        touched = set(index.pop(x, ()))
        d_expr = value
        for order in range(1, 4):      # derivatives only where they appear
            dsym = der(x, order)
            if not any(der(x, o) in index for o in range(order, 4)):
                break
            d_expr = time_derivative(d_expr)
            if dsym in index:
                repl[dsym] = d_expr
                touched |= index.pop(dsym)
        eqs[i] = None
        touched.discard(i)
        for j in touched:
            if eqs[j] is None:
                continue
            old = eqs[j]
            new_expr = old.expr.xreplace(repl)
            merged = old.origins + tuple(o for o in origins if o not in old.origins)
            eqs[j] = Equation(new_expr, merged[:8])
            for s in new_expr.free_symbols:
                if _is_unknown_sym(s):
                    index.setdefault(s, set()).add(j)
            version[j] += 1
            push(j)
    where = f" (in {context})" if context else ""
    for eq in eqs:
        if eq is None:
            continue
        if not any(_is_unknown_sym(s) and (s in unknown_set or
                                           (isinstance(s, DerSym) and s.base in unknown_set))
                   for s in eq.expr.free_symbols):
            residual = sp.simplify(eq.expr)
            comps = []
            for o in eq.origins:
                c = o.component
                label = c.describe() if hasattr(c, "describe") else str(c)
                if label not in comps:
                    comps.append(label)
            free = [o for o in eq.origins if o.kind == "unconnected"]
            if free:
                names = ", ".join(sorted({o.flange.path for o in free}))
                raise SingularError(
                    f"Structurally singular network{where}: the force through "
                    f"{', '.join(comps)} is fixed twice (zero at the free flange(s) {names}, "
                    "and by the rest of the network) while the position of the free end is "
                    "left undetermined.\n"
                    f"  Built from: {eq.describe()}\n  Connect the free flange(s) {names} to a "
                    "Mass, a Fixed support or a source; a massless element needs something at "
                    "both ends.")
            if residual == 0:
                what = "is redundant (it holds identically once the others are solved)"
            else:
                what = f"contradicts the others (it reduces to {residual} = 0)"
            exc = OverDeterminedError(
                f"Over-determined network{where}: a constraint {what}.\n"
                f"  Built from: {eq.describe()}\n  Components involved: {', '.join(comps)}. "
                "Remove the redundant constraint (for example a second drive or Fixed on the "
                "same flange), or join the parts through a compliant element such as a Spring.")
            exc.contradiction = residual != 0
            exc.origins = eq.origins
            raise exc
        result.equations.append(eq)
    result.unknowns = [u for u in unknowns if u in unknown_set]
    return result


def _explicit_derivatives(equations, derivative_syms, states, nonzero):
    """Derivatives given by an equation ``c der(x) + g = 0`` with ``g`` a function of
    the differential ``states`` and time only (``der(s) = v``): the output
    evaluation computes them from ``y`` exactly, so an expression in them is as
    good as one in ``y``.  (``g`` in an algebraic unknown would not do: an
    acceleration sensor's ``a - der(v)`` does not make ``der(v)`` explicit.)"""
    out = set()
    for eq in equations:
        syms = [s for s in eq.expr.free_symbols if _is_unknown_sym(s)]
        present = [s for s in syms if s in derivative_syms]
        if len(present) != 1 or any(s not in states for s in syms if s is not present[0]):
            continue
        form = linear_form(eq.expr, {present[0]})
        if form is not None and safe_coefficient(form[0].get(present[0], sp.S.Zero),
                                                 nonzero):
            out.add(present[0])
    return out


def _solve_for(expr, x, unknowns):
    """``(coefficient, value)`` if ``expr`` is ``c x + g`` with ``c`` free of unknowns
    (``g`` may be nonlinear in the other unknowns), else ``None``."""
    form = linear_form(expr, {x})
    if form is None or x not in form[0]:
        return None
    c = form[0][x]
    if any(z in unknowns or _is_unknown_sym(z) for z in c.free_symbols):
        return None
    return c, -form[1] / c


def eliminate_algebraic(equations, y_syms, differential, derivative_syms,
                        nonzero=frozenset()):
    """Stage 4b: after index reduction, solve equations for algebraic unknowns.

    ``differential[i]`` marks the ``y`` entries whose derivative enters the DAE;
    the other ``y`` entries may be eliminated from an equation in which they
    appear linearly with a safe coefficient (the equation may contain
    derivatives).  Returns ``(equations, kept y_syms, kept differential,
    solved)`` where ``solved`` maps eliminated unknowns to their expressions
    (in elimination order; later ones may appear in earlier ones).

    Two passes.  The first solves an unknown only from an equation that gives it
    free of *implicit* derivatives (those the DAE solves for, such as a mass's
    acceleration), the equation may be nonlinear in the other unknowns: a
    friction force in slip is then taken from its law ``f = Fkin(v)``, not from
    the momentum balance ``f = F - m der(v)``.  Both are equivalent on the exact
    solution, but the output is evaluated from the integrator's ``y'``, which is
    less accurate than ``y`` (it is off the law by up to 3e-5 N at rtol 1e-10 in
    a table-law friction).  The second pass is the plain linear elimination (any
    derivative), with nonlinear laws only for outputs (a heat flow, a power).
    """
    algebraic = {s for s, d in zip(y_syms, differential) if not d}
    eqs = list(equations)
    index: dict = {}
    for i, eq in enumerate(eqs):
        for s in eq.expr.free_symbols:
            if s in algebraic:
                index.setdefault(s, set()).add(i)
    solved: dict = {}
    y_set = set(y_syms)
    states = {s for s, d in zip(y_syms, differential) if d}
    explicit = _explicit_derivatives(equations, derivative_syms, states, nonzero)
    # accelerations the DAE solves for: the y' of the other states, and the dummy
    # derivatives (algebraic unknowns such as der(v) of a mass tied to another one)
    implicit = (set(derivative_syms) - explicit) | {s for s in algebraic
                                                    if isinstance(s, DerSym)}
    order = sorted(range(len(eqs)), key=lambda i: len(eqs[i].expr.free_symbols))

    def substitute_solved(x, value, i):
        solved[x] = value
        source = eqs[i].origins
        eqs[i] = None
        touched = set()
        for j in index.pop(x, ()):
            if eqs[j] is None:
                continue
            new = eqs[j].expr.xreplace({x: value})
            # the equation now holds the law it was solved from: a failure in it
            # (log of a negative position in a force law) names both components
            old = eqs[j].origins
            eqs[j] = Equation(new, old + tuple(o for o in source if o not in old))
            touched.add(j)
            for s in new.free_symbols:
                if s in algebraic:
                    index.setdefault(s, set()).add(j)
        return touched

    # pass 1: expressions free of implicit derivatives, laws nonlinear in the others
    # (swept again over the equations a substitution changed, until none is left)
    todo = order
    while todo:
        touched = set()
        for i in todo:
            eq = eqs[i]
            if eq is None:
                continue
            present = {s for s in eq.expr.free_symbols if s in algebraic and s not in solved
                       and s not in implicit}
            if not present or eq.expr.free_symbols & implicit:
                continue
            unknowns = present | {s for s in eq.expr.free_symbols
                                  if s in derivative_syms or s in y_set}
            best = None
            for x in sorted(present, key=lambda v: (len(index.get(v, ())),
                                                   getattr(v, "dummy_index", 0))):
                got = _solve_for(eq.expr, x, unknowns)
                if got is not None and safe_coefficient(got[0], nonzero):
                    key = (not got[0].is_number, len(index.get(x, ())),
                           getattr(x, "dummy_index", 0))
                    if best is None or key < best[0]:
                        best = (key, x, got[1])
            if best is not None:
                touched |= substitute_solved(best[1], best[2], i)
        todo = [i for i in order if i in touched and eqs[i] is not None]
    # pass 2: linear elimination of the rest (any derivative)
    for i in order:
        eq = eqs[i]
        if eq is None:
            continue
        present = {s for s in eq.expr.free_symbols if s in algebraic and s not in solved}
        if not present:
            continue
        unknowns = present | {s for s in eq.expr.free_symbols
                              if s in derivative_syms or s in y_set}
        form = linear_form(eq.expr, unknowns)
        if form is None:
            # an output variable (a heat flow, a power) defined by a law nonlinear in
            # the other unknowns: solved for alone, so that it never enters the DAE
            # as an algebraic variable that is a function of derivatives
            outputs = [x for x in present if getattr(x, "output", False)]
            form = linear_form(eq.expr, set(outputs)) if len(outputs) == 1 else None
            if form is None or any(_is_unknown_sym(z) for c in form[0].values()
                                   for z in c.free_symbols):
                continue
        coeffs, rest = form
        cands = [x for x in present if x in coeffs and safe_coefficient(coeffs[x], nonzero)]
        if not cands:
            continue
        x = min(cands, key=lambda v: (not coeffs[v].is_number, len(index.get(v, ())),
                                      getattr(v, "dummy_index", 0)))
        value = -(sp.Add(*[c * v for v, c in coeffs.items() if v is not x]) + rest) / coeffs[x]
        substitute_solved(x, value, i)
    kept = [(s, d) for s, d in zip(y_syms, differential) if s not in solved]
    return ([e for e in eqs if e is not None], [s for s, _ in kept], [d for _, d in kept],
            solved)
