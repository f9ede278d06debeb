"""The linear form of a compiled mode, for the exact solver.

A linear mode's residual is ``F = Jy y + Jyp y' + c(t, p)`` with constant
``Jy``, ``Jyp`` (:class:`~vibrolib.assembly.model.CompiledMode` ``linear``).
The exact solver (:mod:`vibrolib.solvers.exact`) integrates it in closed form
when every forcing term ``c_i(t, p)`` is one of::

    a(p)                                        constant (also inputs: pulses)
    a(p) t^j                                    polynomial (a drive's ramp v t)
    a(p) sin(w(p) t + phi(p)),  a(p) cos(...)   harmonic
    a(p) sin(alpha(p) t^2 + beta(p) t + phi(p)) linear sweep (alpha = pi rate)

This module splits each ``c_i`` symbolically into such terms, once per mode
(cached as ``mode.linear_form``), and compiles one numeric function of ``p``
for all amplitudes, frequencies and phases.  Anything else in ``t`` (``exp(t)``,
``t sin(w t)``, a Heaviside step, a sine of a sine) and every non-linear
mode are refused with a :class:`~vibrolib.errors.ParameterError` naming the
equation and its component.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..symbols import DerSym, VarSym, t
from ..errors import ParameterError
from .codegen import Program

ACCEPTED = ("constants, impulses, rectangular pulses, polynomials in t (ramps), "
            "a sin(w t + phi) or cos(w t + phi), and linear sweeps a sin(2 pi (f0 t + rate t^2/2) + phi)")


def _refuse(where, what):
    raise ParameterError(f"solver='exact' cannot integrate {where}: {what}. It needs linear "
                         f"equations with constant coefficients and forcing made of "
                         f"{ACCEPTED}; use solver='ida'")


def split_forcing(expr, where):
    """Split ``expr(t, p)`` into ``(constant, sines, sweeps, polys)``.

    ``polys`` are ``(amplitude, j)`` of ``amplitude t^j`` (``j >= 1``), ``sines``
    ``(amplitude, omega, phase)`` of ``amplitude sin(omega t + phase)``,
    ``sweeps`` ``(amplitude, alpha, beta, phase)`` of
    ``amplitude sin(alpha t^2 + beta t + phase)`` (sympy expressions free of ``t``).
    Raises ParameterError (naming ``where``) for any other dependence on ``t``.
    """
    expr = sp.expand(sp.sympify(expr), trig=False)
    const, sines, sweeps, polys = sp.S.Zero, [], [], []
    for term in sp.Add.make_args(expr):
        if not term.has(t):
            const += term
            continue
        if term.is_polynomial(t):
            # one monomial after the expansion: a t^j (a drive's ramp v t, j = 1)
            amp, j = term.as_coeff_exponent(t)
            if j.is_Integer and j >= 1 and not amp.has(t):
                polys.append((amp, int(j)))
                continue
        factors = sp.Mul.make_args(term)
        timed = [f for f in factors if f.has(t)]
        amp = sp.Mul(*[f for f in factors if not f.has(t)])
        if len(timed) != 1 or not isinstance(timed[0], (sp.sin, sp.cos)):
            _refuse(where, f"the term {term} is not a constant, a polynomial, a sine or a "
                           "linear sweep in t")
        trig = timed[0]
        try:
            poly = sp.Poly(sp.expand(trig.args[0]), t)
        except sp.PolynomialError:
            poly = None
        if poly is None or poly.degree() > 2 or any(c.has(t) for c in poly.all_coeffs()):
            _refuse(where, f"the argument of {trig} is not linear or quadratic in t")
        coeffs = [sp.S.Zero] * (3 - len(poly.all_coeffs())) + list(poly.all_coeffs())
        c2, c1, c0 = coeffs
        phase = c0 + (sp.pi / 2 if isinstance(trig, sp.cos) else 0)
        if c2 == 0:
            sines.append((amp, c1, phase))
        else:
            sweeps.append((amp, c2, c1, phase))
    return const, sines, sweeps, polys


def _unknowns(expr):
    return {s for s in expr.free_symbols if isinstance(s, (VarSym, DerSym))}


def check_equation(expr, where):
    """Refuse an equation (of flat symbols) that is not linear with constant
    coefficients and admissible forcing (ParameterError naming ``where``)."""
    expr = sp.sympify(expr)
    unknown = _unknowns(expr)
    for s in unknown:
        d = sp.diff(expr, s)
        if _unknowns(d) or d.has(t):
            _refuse(where, f"it is not linear in {s} with a constant coefficient")
    split_forcing(expr.xreplace({s: sp.S.Zero for s in unknown}), where)


def check_model(model):
    """Check every equation of every component and mode of ``model`` before a run.

    The modes are compiled on first use, so a non-linear mode would otherwise be
    found only when the run reaches it.
    """
    flat = model.flat
    for eq in flat.static:
        check_equation(eq.expr, eq.describe())
    for comp, modes in flat.mode_tables.items():
        for mname, mode in modes.items():
            for i, e in enumerate(mode.equations):
                expr = sp.sympify(e)
                if isinstance(e, sp.Equality):
                    expr = e.lhs - e.rhs
                check_equation(expr, f"{comp.describe()}: mode '{mname}' equation {i + 1}: "
                               f"{expr} = 0")


class LinearForm:
    """Forcing of one linear mode as numbers of ``p``.

    ``values(p)`` returns ``(c0, sines, sweeps)``: ``c0`` the constant part of the
    residual (length ``mode.n``), ``sines`` an array of rows ``(equation, a, omega,
    phase)``, ``sweeps`` of rows ``(equation, a, alpha, beta, phase)``, for
    ``a sin(omega t + phase)`` and ``a sin(alpha t^2 + beta t + phase)`` added to
    the residual of ``equation``.  ``ramps(p)`` returns the polynomial part: a
    matrix ``P`` (``mode.n`` by :attr:`degree`), ``P[i, j - 1] t^j`` added to the
    residual of equation ``i``.
    """

    def __init__(self, mode):
        self.mode = mode
        self.n = mode.n
        unknown = set(mode.y_index) | set(mode.yp_role) | set(mode.links)
        if not mode.linear:
            for i, expr in enumerate(mode.equations):
                for s in expr.free_symbols & unknown:
                    d = sp.diff(expr, s)
                    if d.free_symbols & (unknown | {t}):
                        _refuse(f"{mode.describe_equation(i)} "
                                f"({mode.model.mode_label(mode.key)})",
                                "it is not linear in the unknowns with constant coefficients")
            _refuse(mode.model.mode_label(mode.key), "the mode is not linear")
        zero = {s: sp.S.Zero for s in unknown}
        exprs, consts, sines, sweeps, polys = [], [], [], [], []
        for i, e in enumerate(mode.equations):
            c = e.xreplace(zero)
            if c == 0:
                continue
            const, sn, sw, po = split_forcing(c, f"{mode.describe_equation(i)} "
                                                 f"({mode.model.mode_label(mode.key)})")
            if const != 0:
                consts.append((i, const))
            sines += [(i, *s) for s in sn]
            sweeps += [(i, *s) for s in sw]
            polys += [(i, *s) for s in po]
        self.const_rows = np.array([i for i, _ in consts], dtype=np.int64)
        self.sine_rows = np.array([s[0] for s in sines], dtype=np.int64)
        self.sweep_rows = np.array([s[0] for s in sweeps], dtype=np.int64)
        exprs = [c for _, c in consts]
        for s in sines:
            exprs += list(s[1:])
        for s in sweeps:
            exprs += list(s[1:])
        self.poly_rows = np.array([s[0] for s in polys], dtype=np.int64)
        self.poly_powers = np.array([s[2] for s in polys], dtype=np.int64)
        self.degree = int(self.poly_powers.max()) if polys else 0    # highest power of t
        exprs += [s[1] for s in polys]
        self._fn = Program(mode.refs).vector_function("linear_forcing", exprs)
        self._out = np.zeros(len(exprs))
        self._zero = np.zeros(mode.n)

    @property
    def has_sweeps(self) -> bool:
        return self.sweep_rows.size > 0

    def values(self, p):
        self._fn(0.0, self._zero, self._zero, p, self._out)
        out = self._out
        nc, ns = self.const_rows.size, self.sine_rows.size
        c0 = np.zeros(self.n)
        c0[self.const_rows] = out[:nc]
        sines = out[nc:nc + 3 * ns].reshape(ns, 3)
        nw = 4 * self.sweep_rows.size
        sweeps = out[nc + 3 * ns:nc + 3 * ns + nw].reshape(-1, 4)
        if not (np.all(np.isfinite(out))):
            raise ParameterError(f"solver='exact': the forcing of "
                                 f"{self.mode.model.mode_label(self.mode.key)} is not finite "
                                 "for these parameters")
        return c0, sines, sweeps

    def ramps(self, p):
        """``P`` (``n`` by :attr:`degree`): ``P[i, j - 1]`` is the coefficient of ``t^j``
        in the residual of equation ``i`` (absolute time ``t``)."""
        P = np.zeros((self.n, self.degree))
        if self.degree:
            self.values(p)
            np.add.at(P, (self.poly_rows, self.poly_powers - 1),
                      self._out[self._out.size - self.poly_rows.size:])
        return P


def linear_form(mode) -> LinearForm:
    """The mode's :class:`LinearForm`, built once and cached on the mode."""
    lf = getattr(mode, "_linear_form", None)
    if lf is None:
        lf = LinearForm(mode)
        mode._linear_form = lf
    return lf


__all__ = ["LinearForm", "linear_form", "split_forcing", "check_model", "check_equation"]


def affine_guards(mode):
    """``f(p) -> (m, 2n + 1 + d)`` rows ``[dg/dy, dg/dy', g(y = y' = 0), b_1 .. b_d]``
    when every guard is affine in ``y`` and ``y'`` with coefficients free of ``t``
    and a rest ``g(y = y' = 0) + sum_j b_j t^j`` polynomial in ``t`` (a drive's ramp
    in a spring's force; ``d = f.degree``, 0 without) (then guards and their rates
    along the closed form are dot products); else ``None``."""
    if hasattr(mode, "_exact_affine"):
        return mode._exact_affine
    where = {}
    for sym, ref in mode.refs.items():
        if ref.startswith("y[") or ref.startswith("yp["):
            kind, idx = ref.split("[")
            where[sym] = (kind, int(idx[:-1]))
    n = mode.n
    exprs, rows, ok = [], [], True
    for g in mode.guard_exprs:
        row = [sp.S.Zero] * (2 * n)
        syms = [s for s in g.free_symbols if s in where]
        for s in syms:
            d = sp.diff(g, s)
            if any(x in where or str(x) == "t" for x in d.free_symbols):
                ok = False
                break
            kind, i = where[s]
            row[i if kind == "y" else n + i] += d
        const = g.xreplace({s: sp.S.Zero for s in syms})
        if not ok:
            break
        tsym = [x for x in const.free_symbols if str(x) == "t"]
        powers = {}
        if tsym:
            poly = sp.Poly(sp.expand(const), tsym[0]) if const.is_polynomial(tsym[0]) \
                else None
            if poly is None or any(c.has(tsym[0]) for c in poly.coeffs()):
                ok = False
                break
            powers = {mon[0]: c for mon, c in zip(poly.monoms(), poly.coeffs())}
        rows.append((row, powers.pop(0, sp.S.Zero) if tsym else const, powers))
    fn = None
    if ok and mode.guards:
        degree = max([max(pw, default=0) for _, _, pw in rows], default=0)
        for row, const, pw in rows:
            exprs += row + [const] + [pw.get(j, sp.S.Zero) for j in range(1, degree + 1)]
        vec = Program(mode.refs).vector_function("affine_guards", exprs)
        size = len(exprs)
        zero = np.zeros(n)

        def fn(p):
            out = np.zeros(size)
            vec(0.0, zero, zero, p, out)
            return out.reshape(len(mode.guards), 2 * n + 1 + degree)
        fn.degree = degree
    mode._exact_affine = fn
    return fn
