"""Stage 4: index reduction (Pantelides + dummy derivatives) and first-order form.

Pantelides' algorithm differentiates the minimal structurally singular subsets
of equations until every equation can be matched to a highest derivative or an
algebraic unknown.  The dummy-derivative method (Mattsson and Soderlind, SIAM J.
Sci. Comput. 14, 1993) then turns as many derivatives into algebraic unknowns
("dummies") as there are differentiated equations, chosen level by level so that
the Jacobian of the differentiated equations with respect to them is regular;
variables with a high state priority (a mass's position and velocity) are kept
as states.  The result is an index-1 DAE ``F(t, y, y') = 0``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..symbols import DerSym, VarSym, der, time_derivative
from ..errors import SingularError
from .flatten import Equation, Origin
from .structure import augment_path

MAX_DIFFERENTIATIONS = 8


def _syms(expr):
    return [s for s in expr.free_symbols if isinstance(s, (VarSym, DerSym))]


def _order(sym) -> int:
    return sym.order if isinstance(sym, DerSym) else 0


def _base(sym):
    return sym.base if isinstance(sym, DerSym) else sym


def _integral(sym):
    """One derivative order lower (``None`` for an undifferentiated variable)."""
    if isinstance(sym, DerSym):
        return sym.base if sym.order == 1 else der(sym.base, sym.order - 1)
    return None


@dataclass
class FirstOrderDAE:
    """An index-1 DAE with its variable layout.

    ``y_syms[i]`` is the symbol stored in ``y[i]``; ``yp_index[sym] = i`` when
    ``sym`` is the derivative of ``y[i]``.  ``differential[i]`` tells whether
    ``y'[i]`` enters the equations.
    """

    equations: list
    y_syms: list
    yp_index: dict
    differential: list
    dummies: set = field(default_factory=set)
    differentiated: int = 0
    link_syms: dict = field(default_factory=dict)   # placeholder of y'[i] -> i


def reduce_index(equations: list[Equation], unknowns, context: str = "") -> FirstOrderDAE:
    eqs = list(equations)
    # symbol table: every VarSym/DerSym present, with its derivative if present
    present = set()
    for eq in eqs:
        present.update(_syms(eq.expr))
    present.update(unknowns)
    syms: list = []
    sym_id: dict = {}

    def add_sym(s):
        if s not in sym_id:
            sym_id[s] = len(syms)
            syms.append(s)
        return sym_id[s]

    for s in sorted(present, key=lambda s: (_order(s), s.dummy_index)):
        add_sym(s)
        b = _base(s)
        for k in range(_order(s)):  # make the whole chain present
            add_sym(der(b, k) if k else b)
    has_der = {}
    for s in list(syms):
        d = der(s)
        if d in sym_id:
            has_der[sym_id[s]] = sym_id[d]

    adj = [sorted({sym_id[s] for s in _syms(eq.expr)}) for eq in eqs]
    diff_of: dict[int, int] = {}     # equation -> its derivative equation
    level = [0] * len(eqs)
    parent_eq: dict[int, int] = {}
    match_var = [-1] * len(syms)
    match_eq = [-1] * len(eqs)

    def highest(v):
        return v not in has_der

    # cheap start: greedy on highest derivatives
    for e in range(len(eqs)):
        for v in adj[e]:
            if highest(v) and match_var[v] == -1:
                match_eq[e], match_var[v] = v, e
                break
    stamp = [0]
    seen = [0] * len(syms)
    n_orig = len(eqs)
    for e0 in range(n_orig):
        k = e0
        while k in diff_of:
            k = diff_of[k]
        while match_eq[k] == -1:
            stamp[0] += 1
            if len(seen) < len(syms):
                seen.extend([0] * (len(syms) - len(seen)))
            veq, vvar = set(), set()
            if augment_path(k, adj, match_eq, match_var, seen, stamp[0], allowed=highest,
                            visited_eqs=veq, visited_vars=vvar):
                break
            if level[k] >= MAX_DIFFERENTIATIONS:
                raise SingularError(
                    f"Index reduction failed{' (in ' + context + ')' if context else ''}: "
                    f"{eqs[k].describe()} was differentiated {level[k]} times without "
                    "becoming solvable; the network is structurally singular")
            for v in vvar:
                d = der(syms[v])
                dv = add_sym(d)
                match_var.append(-1) if dv >= len(match_var) else None
                has_der[v] = dv
            for e in sorted(veq):
                new = Equation(time_derivative(eqs[e].expr),
                               eqs[e].origins + (Origin(eqs[e].origins[0].component,
                                                        "(differentiated)"),))
                eqs.append(new)
                ne = len(eqs) - 1
                adj.append(sorted({add_sym(s) for s in _syms(new.expr)}))
                match_eq.append(-1)
                level.append(level[e] + 1)
                diff_of[e] = ne
                parent_eq[ne] = e
            while len(match_var) < len(syms):
                match_var.append(-1)
            for v in vvar:
                e = match_var[v]
                if e != -1 and e in diff_of:
                    dv = has_der[v]
                    match_var[dv] = diff_of[e]
                    match_eq[diff_of[e]] = dv
            # refresh has_der for symbols created while differentiating
            for s in list(syms):
                d = der(s)
                if d in sym_id:
                    has_der[sym_id[s]] = sym_id[d]
            k = diff_of[k]

    dummies = _dummy_derivatives(eqs, syms, sym_id, diff_of, parent_eq, level, context)
    return _first_order(eqs, syms, dummies, context, sum(1 for lv in level if lv > 0))


def _rank_sample(exprs, cols):
    """Numeric Jacobian of ``exprs`` w.r.t. ``cols`` at a random point."""
    rng = random.Random(12345)
    point = {}
    for e in exprs:
        for s in e.free_symbols:
            if s not in point:
                point[s] = rng.uniform(0.6, 1.7)
    J = np.zeros((len(exprs), len(cols)))
    for i, e in enumerate(exprs):
        for j, c in enumerate(cols):
            if c in e.free_symbols:
                J[i, j] = float(sp.diff(e, c).xreplace(point))
    return J


def _select_columns(J, cols, need, key):
    """Choose ``need`` columns of ``J`` that are linearly independent, by ``key`` order."""
    chosen = []
    for j in sorted(range(len(cols)), key=lambda j: key(cols[j])):
        trial = chosen + [j]
        if np.linalg.matrix_rank(J[:, trial], tol=1e-9) == len(trial):
            chosen = trial
            if len(chosen) == need:
                break
    return [cols[j] for j in chosen]


def _dummy_derivatives(eqs, syms, sym_id, diff_of, parent_eq, level, context):
    differentiated = [e for e in range(len(eqs)) if level[e] > 0]
    if not differentiated:
        return set()
    # highest version of every chain that was differentiated
    g = [e for e in range(len(eqs)) if level[e] > 0 and e not in diff_of]
    present = {s for e in range(len(eqs)) for s in _syms(eqs[e].expr)}
    z = [s for s in present if der(s) not in present]   # highest derivatives
    dummies: set = set()

    def key(s):  # preferred dummies first: low priority, high order
        return (_base(s).priority, -_order(s), _base(s).dummy_index)

    while g:
        exprs = [eqs[e].expr for e in g]
        cols = [s for s in z if isinstance(s, DerSym)
                and any(s in ex.free_symbols for ex in exprs)]
        J = _rank_sample(exprs, cols)
        chosen = _select_columns(J, cols, len(g), key)
        if len(chosen) < len(g):
            raise SingularError(
                f"Index reduction failed{' (in ' + context + ')' if context else ''}: no "
                "regular choice of dummy derivatives for the differentiated equations "
                + "; ".join(eqs[e].describe() for e in g[:4]))
        dummies.update(s for s in chosen if isinstance(s, DerSym))
        g = [e for e in (parent_eq[e] for e in g) if level[e] > 0]
        z = [_integral(s) for s in chosen if isinstance(s, DerSym)]
    return dummies


def _first_order(eqs, syms, dummies, context, n_diff) -> FirstOrderDAE:
    """Lay out ``y``: undifferentiated variables, dummies and derivative states.

    In a chain ``x, der(x), der(der(x))...`` a non-dummy derivative is ``y'`` of the
    entry below it; a non-dummy derivative that is itself differentiated also gets
    a ``y`` entry, tied to that ``y'`` by a link equation.
    """
    present = set()
    for eq in eqs:
        present.update(_syms(eq.expr))
    chains: dict = {}
    for s in present:
        chains.setdefault(_base(s), set()).add(_order(s))
    y_syms: list = []
    derivative_of: dict = {}          # derivative symbol -> symbol it differentiates
    for b in sorted(chains, key=lambda s: s.dummy_index):
        chain = [b] + [der(b, k) for k in range(1, max(chains[b]) + 1)]
        for j, c in enumerate(chain):
            nxt = chain[j + 1] if j + 1 < len(chain) else None
            true_next = nxt is not None and nxt not in dummies
            if j == 0 or c in dummies or true_next:
                y_syms.append(c)
            if true_next:
                derivative_of[nxt] = c
    y_index = {s: i for i, s in enumerate(y_syms)}
    yp_index = {d: y_index[c] for d, c in derivative_of.items()}
    equations = list(eqs)
    link_syms = {}
    for d, i in yp_index.items():
        if d in y_index:   # a derivative state: y[d] = y'[integral of d]
            link = sp.Dummy(f"linkyp{i}")
            link_syms[link] = i
            equations.append(Equation(d - link, (Origin(d.owner, "derivative state"),)))
    differential = [False] * len(y_syms)
    for i in yp_index.values():
        differential[i] = True
    if len(equations) != len(y_syms):
        raise SingularError(
            f"Index reduction produced {len(equations)} equations for {len(y_syms)} unknowns"
            f"{' (in ' + context + ')' if context else ''}; please report this network")
    return FirstOrderDAE(equations, y_syms, yp_index, differential, dummies, n_diff,
                         link_syms)
