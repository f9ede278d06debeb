"""Stage 5: code generation.

Residual ``F(t, y, y', p)``, the IDA Jacobian ``dF/dy + cj dF/dy'`` (values on a
fixed sparsity pattern), its two parts separately (for consistent
initialisation and impulses), and the guard functions become plain Python
functions compiled once per mode.  One common-subexpression elimination runs
over the residual and the Jacobian together; each function then computes only
the shared subexpressions it needs.  Parameters enter through the vector ``p``,
so a new parameter value never repeats symbolic work.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter

ITEMWISE_MAX = 32
"""Generated functions store up to this many results one by one (see ``_store``)."""

_MATH_NS = {name: getattr(math, name) for name in dir(math) if not name.startswith("_")}
_MATH_NS.update(abs=abs, max=max, min=min)
_MATH_NS["pow"] = math.pow


def _copysign_sign(x):
    return 0.0 if x == 0 else math.copysign(1.0, x)


class _RefsMixin:
    """Print model symbols as array references (``y[3]``, ``p[0]``) and floats exactly."""

    def _print_Symbol(self, expr):
        ref = self.refs.get(expr)
        return ref if ref is not None else super()._print_Symbol(expr)

    _print_Dummy = _print_Symbol

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_DiracDelta(self, expr):
        # the derivative of sign() or Heaviside() (in a Jacobian or a time derivative)
        # is zero wherever it is defined; the jump itself needs an event
        return "0.0"


class _ScalarPrinter(_RefsMixin, PythonCodePrinter):
    def __init__(self, refs):
        super().__init__({"fully_qualified_modules": False, "inline": True, "order": "none"})
        self.refs = refs

    def _print_sign(self, expr):
        return f"_sign({self._print(expr.args[0])})"

    def _print_Pow(self, expr, rational=False):
        # x**1.5 of a negative x is a complex number in Python; pow() raises instead
        if expr.exp.is_Integer or expr.exp in (sp.S.Half, -sp.S.Half):
            return super()._print_Pow(expr, rational=rational)
        return f"pow({self._print(expr.base)}, {self._print(expr.exp)})"


class _ArrayPrinter(_RefsMixin, NumPyPrinter):
    def __init__(self, refs):
        super().__init__({"fully_qualified_modules": True, "inline": True, "order": "none"})
        self.refs = refs


def compile_source(src: str, name: str, extra=None):
    ns = dict(_MATH_NS)
    ns["_sign"] = _copysign_sign
    ns["numpy"] = np
    if extra:
        ns.update(extra)
    code = compile(src, f"<vibrolib generated {name}>", "exec")
    exec(code, ns)  # noqa: S102 - source generated from the model's own equations
    fn = ns[name]
    fn.source = src
    return fn


def _needed(replacements, exprs):
    """Indices of the CSE replacements that ``exprs`` depend on, in order."""
    index = {sym: i for i, (sym, _) in enumerate(replacements)}
    need = set()
    stack = [s for e in exprs for s in e.free_symbols if s in index]
    while stack:
        s = stack.pop()
        i = index[s]
        if i in need:
            continue
        need.add(i)
        stack.extend(x for x in replacements[i][1].free_symbols if x in index)
    return sorted(need)


def cse_lines(replacements, used, line):
    """One line per CSE replacement that ``used`` needs, in order: ``line(symbol,
    expression)`` prints it (a Python assignment here, a C declaration in
    :mod:`.ccode`)."""
    return [line(*replacements[i]) for i in _needed(replacements, used)]


class Program:
    """Generates the numeric functions of one compiled mode."""

    def __init__(self, refs: dict):
        self.refs = refs
        self.printer = _ScalarPrinter(refs)

    def _body(self, replacements, used):
        return cse_lines(replacements, used,
                         lambda sym, expr: f"    {sym} = {self.printer.doprint(expr)}")

    def _tuple(self, exprs):
        items = ", ".join(self.printer.doprint(e) for e in exprs)
        return f"({items},)" if exprs else "()"

    def _store(self, name, exprs):
        """Lines writing ``exprs`` into the array ``name``: item by item for short
        vectors (numpy converts a tuple by discovering its shape and type first,
        slower than a few scalar stores; these functions run at every step)."""
        if len(exprs) <= ITEMWISE_MAX:
            return [f"    {name}[{i}] = {self.printer.doprint(e)}" for i, e in enumerate(exprs)]
        return [f"    {name}[:] = {self._tuple(exprs)}"]

    def residual_and_jacobian(self, residuals, jac_y, jac_yp):
        """Residual, Jacobian values and Jacobian parts with one shared CSE.

        ``jac_y``/``jac_yp`` are lists of expressions aligned with the pattern.
        """
        cj = sp.Symbol("cj")
        all_exprs = list(residuals) + list(jac_y) + list(jac_yp)
        # atoms and products of parameters hold nothing to share: keep them out of CSE
        simple = [e.is_Atom or (e.is_Mul and all(a.is_Atom for a in e.args))
                  for e in all_exprs]
        hard = [e for e, easy in zip(all_exprs, simple) if not easy]
        replacements, reduced_hard = sp.cse(hard, symbols=sp.numbered_symbols("_c"),
                                            order="none")
        it = iter(reduced_hard)
        reduced = [e if easy else next(it) for e, easy in zip(all_exprs, simple)]
        n_r, n_j = len(residuals), len(jac_y)
        red_res = reduced[:n_r]
        red_jy = reduced[n_r:n_r + n_j]
        red_jyp = reduced[n_r + n_j:]
        red_comb = [a + cj * b if b != 0 else a for a, b in zip(red_jy, red_jyp)]
        # kept for the C callbacks (``ccode.py``), printed from the same CSE
        self.residual_plan = (replacements, red_res, red_comb)
        head = ["    y = y.tolist()", "    yp = yp.tolist()", "    p = p.tolist()"]
        res_src = "\n".join(["def residual(t, y, yp, p, out):"] + head
                            + self._body(replacements, red_res)
                            + (self._store("out", red_res) if red_res else ["    pass"]))
        jac_src = "\n".join(["def jacobian(t, y, yp, p, cj, out):"] + head
                            + self._body(replacements, red_comb)
                            + (self._store("out", red_comb) if red_comb else ["    pass"]))
        parts_src = "\n".join(["def jacobian_parts(t, y, yp, p, out_y, out_yp):"] + head
                              + self._body(replacements, red_jy + red_jyp)
                              + (self._store("out_y", red_jy) + self._store("out_yp", red_jyp)
                                 if red_jy else ["    pass"]))
        return (compile_source(res_src, "residual"), compile_source(jac_src, "jacobian"),
                compile_source(parts_src, "jacobian_parts"))

    def vector_function(self, name, exprs):
        """``name(t, y, yp, p, out)`` filling ``out`` with ``exprs`` (with CSE)."""
        head = ["    y = y.tolist()", "    yp = yp.tolist()", "    p = p.tolist()"]
        if not exprs:
            return compile_source(f"def {name}(t, y, yp, p, out):\n    pass", name)
        replacements, reduced = sp.cse(list(exprs), symbols=sp.numbered_symbols("_c"),
                                       order="none")
        src = "\n".join([f"def {name}(t, y, yp, p, out):"] + head
                        + self._body(replacements, reduced)
                        + self._store("out", reduced))
        return compile_source(src, name)


    def root_function(self, guards, rates, directions, margin, name="roots"):
        """The integrator's root functions in one call (see ``solvers/ida.py``)::

            name(t, y, yp, p, s, out) -> float

        ``out`` gets, for the guards ``g`` and their ``rates``, ``g_k - s_k`` and
        ``rate_j - s_(m+j)`` (``s``: the shifts), then per guard
        ``d_k g_k + |s_k| (1 + margin)`` while it is shifted (``s_k != 0``; it
        falls through zero where the guard leaves its shift's band on the
        non-firing side) and ``1.0`` otherwise.  Returns the sum of the shifted
        guards and rates (not finite if one of them is not).
        """
        head = ["    y = y.tolist()", "    yp = yp.tolist()", "    p = p.tolist()",
                "    s = s.tolist()"]
        exprs = list(guards) + list(rates)
        if not exprs:
            return compile_source(f"def {name}(t, y, yp, p, s, out):\n    return 0.0", name)
        replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"),
                                       order="none")
        lines = [f"def {name}(t, y, yp, p, s, out):"] + head + self._body(replacements, reduced)
        for i, e in enumerate(reduced):
            lines.append(f"    _r{i} = {self.printer.doprint(e)}")
        for i in range(len(reduced)):
            lines.append(f"    out[{i}] = _r{i} - s[{i}]")
        scale = repr(1.0 + float(margin))
        for k, d in enumerate(directions):
            lines.append(f"    out[{len(reduced) + k}] = {float(d)!r} * _r{k} + abs(s[{k}]) * "
                         f"{scale} if s[{k}] != 0.0 else 1.0")
        total = " + ".join(f"(_r{i} - s[{i}])" for i in range(len(reduced)))
        lines.append(f"    return {total}")
        fn = compile_source("\n".join(lines), name)
        fn.plan = (replacements, reduced)     # for the C callbacks (``ccode.py``)
        return fn


def array_function(refs: dict, exprs, name="evaluate"):
    """Vectorised ``f(t, y, yp, p) -> array (len(exprs), ...)``.

    ``y`` and ``yp`` may be 1-D (one instant) or 2-D (variables by instants).
    """
    printer = _ArrayPrinter(refs)
    items = ", ".join(f"_b({printer.doprint(e)})" for e in exprs)
    src = (f"def {name}(t, y, yp, p):\n"
           "    _shape = numpy.shape(t)\n"
           "    def _b(v):\n"
           "        return numpy.broadcast_to(numpy.asarray(v, dtype=float), _shape)\n"
           f"    return numpy.array([{items}], dtype=float).reshape((-1,) + _shape)\n")
    return compile_source(src, name)
