"""The symbol layer: time, the symbols of variables, parameters and inputs, ``der``.

It sits below both :mod:`vibrolib.components` (which declares equations with
these symbols) and :mod:`vibrolib.assembly` (which differentiates and compiles
them), so that neither has to import the other for it, and the solvers need
neither.
"""

from __future__ import annotations

import sympy as sp

t = sp.Symbol("t", real=True)
"""Time [s], the independent variable of every model."""


# ----------------------------------------------------------------------------
# Symbols
# ----------------------------------------------------------------------------
class VibSymbol(sp.Dummy):
    """A sympy symbol that knows its owner component and local name.

    Dummies are unique objects, so two springs both called ``spring`` inside two
    different composites never clash; the hierarchical name (``medium.spring.f``)
    is given by :func:`path_of` once the component sits in a network.
    """

    kind = "symbol"

    def __new__(cls, local: str, owner=None, unit: str = "", description: str = "", **kw):
        obj = super().__new__(cls, local, real=True)
        obj.local = local
        obj.owner = owner
        obj.unit = unit
        obj.description = description
        for key, value in kw.items():
            setattr(obj, key, value)
        return obj

    def _sympystr(self, printer):  # print hierarchical names
        return path_of(self)


class VarSym(VibSymbol):
    """An unknown function of time (a variable of a component)."""

    kind = "variable"
    start = 0.0
    priority = 0   # state-selection priority: higher is kept as a state
    flow = False


class ParamSym(VibSymbol):
    """A parameter: constant during a run, a run-time input of the compiled model."""

    kind = "parameter"


class InputSym(VibSymbol):
    """A piecewise-constant signal, changed only by time events."""

    kind = "input"


class DerSym(VibSymbol):
    """The ``order``-th time derivative of the variable ``base``."""

    kind = "derivative"


def der(x, order: int = 1):
    """Time derivative.

    For a variable this returns its derivative symbol (created once, cached);
    for any other expression, the total time derivative by the chain rule.
    """
    if order < 0:
        raise ValueError("derivative order must be >= 0")
    if order == 0:
        return x
    if order > 1:
        return der(der(x), order - 1)
    if isinstance(x, VarSym):
        return _derivative_symbol(x, 1)
    if isinstance(x, DerSym):
        return _derivative_symbol(x.base, x.order + 1)
    return time_derivative(sp.sympify(x))


def _derivative_symbol(base: VarSym, order: int) -> DerSym:
    cache = base.__dict__.setdefault("_ders", {})
    if order not in cache:
        name = base.local
        for _ in range(order):
            name = f"der({name})"
        d = DerSym(name, owner=base.owner, unit=_der_unit(base.unit, order))
        d.base = base
        d.order = order
        cache[order] = d
    return cache[order]


def _der_unit(unit: str, order: int) -> str:
    if not unit:
        return ""
    return f"{unit}/s" if order == 1 else f"{unit}/s{order}"


def time_derivative(expr: sp.Expr) -> sp.Expr:
    """Total time derivative of ``expr``: d/dt through t, variables and derivatives."""
    expr = sp.sympify(expr)
    out = sp.diff(expr, t) if expr.has(t) else sp.S.Zero
    for s in expr.free_symbols:
        if isinstance(s, (VarSym, DerSym)):
            out += fast_diff(expr, s) * der(s)
    return out


def fast_diff(expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """Partial derivative with fast paths for sums and products (linear networks).

    Falls back on ``sympy.diff`` for anything else; the result is the same.
    """
    if x not in expr.free_symbols:
        return sp.S.Zero
    if expr is x:
        return sp.S.One
    if expr.is_Add:
        return sp.Add(*[fast_diff(a, x) for a in expr.args if x in a.free_symbols])
    if expr.is_Mul:
        inside = [a for a in expr.args if x in a.free_symbols]
        if len(inside) == 1:
            rest = [a for a in expr.args if a is not inside[0]]
            return sp.Mul(*rest) * fast_diff(inside[0], x)
    return sp.diff(expr, x)


def path_of(sym: VibSymbol) -> str:
    """Hierarchical name of a symbol, e.g. ``medium.spring.f`` or ``der(bit.v)``."""
    if isinstance(sym, DerSym):
        name = path_of(sym.base)
        for _ in range(sym.order):
            name = f"der({name})"
        return name
    owner = getattr(sym, "owner", None)
    if owner is None:
        return sym.local
    prefix = owner.path
    return f"{prefix}.{sym.local}" if prefix else sym.local
