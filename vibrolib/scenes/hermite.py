"""A variable between the stored instants of a run: cubic Hermite pieces.

A run stores, at each instant, the unknowns ``y`` *and* their rates ``y'``.
A variable's value and its time derivative at the two ends of an interval
define one cubic (Hermite); its extrema (the roots of its quadratic
derivative) and its integral are closed forms.  So a peak or a mean read from
these pieces is off by the interpolation's error, ``h^4 max|f''''| / 384`` on
a step ``h`` (the mean ``h^4 |f'''(t2) - f'''(t1)| / 720`` over the window),
instead of the ``h^2 |f''| / 8`` of the stored points alone (a peak between
two steps is cut; the trapezoidal rule's error).  At the steps the solver
takes that is below the solver's own error (scene B, 1 s, ``--estimate-error``:
at rtol 1e-6 the peak contact force 10 and the mean 50 times below, at rtol 1e-8
78 and 900 times); on a coarse ``t_eval`` grid
(a few instants per period) it is not, and ``--estimate-error``'s
``sampling`` says how large it is.

The pieces never cross a segment boundary: an event instant is stored at the
end of one segment and at the start of the next, and the variable (or its
rate) jumps there.

The rate of a variable comes from its segment's mode: its expression in the
mode's unknowns (:meth:`CompiledMode.to_mode_expr`), differentiated by the
chain rule, ``dF/dt = dF/dt|_y + sum_i dF/dy_i y'_i + sum_j dF/dy'_j y''_j``.
The rate of a *differential* unknown is the right side ``g(t, y)`` of its row
``der(y_i) = g`` where the mode has one (a position's rate is then exactly
its velocity), else its stored ``y'`` (which the DAE's residual holds, to the
corrector's tolerance); where the expression also needs the rate of an
algebraic unknown or a second derivative, those come from the mode's DAE
differentiated once, a linear system at each instant (:func:`_second_rates`).
A variable for which neither works in a mode (the second derivative of an
algebraic unknown, a mode of more than :data:`MAX_IMPLICIT` unknowns, a
singular system) falls back there to the stored points joined by straight
lines (:func:`pieces` reports ``"linear"``), with the sampling's error, and
says so once per result and variable (a :class:`SamplingWarning`;
:func:`interpolation` tells it too).
"""

from __future__ import annotations

import warnings
import weakref

import numpy as np
import sympy as sp

from ..assembly.codegen import array_function
from ..symbols import fast_diff, t as t_sym

_RATES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


class SamplingWarning(UserWarning):
    """A variable is read between the stored instants by straight lines, not cubics."""


def rate_function(mode, sym):
    """``f(t, Y, YP, p) -> (values, rates)`` of the flat symbol ``sym`` in ``mode``
    (``Y``, ``YP`` one column per instant), or ``None`` when its rate cannot be
    formed (cached per mode and symbol; see the module docstring)."""
    cache = _RATES.setdefault(mode, {})
    if sym not in cache:
        cache[sym] = _build_rate(mode, sym)
    return cache[sym]


def _yp_column(mode, refs, s):
    """The column ``j`` of ``y'`` a symbol of a mode expression stands for, or None."""
    ref = refs.get(s)
    if isinstance(ref, str) and ref.startswith("yp["):
        return int(ref[3:-1])
    return None


def _chain(mode, expr, refs, explicit):
    """``(known, implicit)``: the time derivative of ``expr`` (a mode expression) by
    the chain rule, split into what the stored state gives, ``dF/dt|_y + sum_i
    dF/dy_i y'_i`` over the differential unknowns (``y'_i`` their explicit right
    side, else the stored ``y'``, entered in ``refs``), and ``[(dF/ds, j)]`` for the
    symbols whose rate must be solved for: an algebraic unknown ``j`` (its rate)
    and the ``y'`` of a differential unknown ``j`` (its second derivative).
    ``None`` where ``expr`` holds a symbol of no unknown or the rate of an
    algebraic one (its second derivative is not available)."""
    params = mode.model.p_index
    known = sp.diff(expr, t_sym) if expr.has(t_sym) else sp.S.Zero
    implicit = []
    for s in expr.free_symbols:
        if s is t_sym or s in params:
            continue
        d = fast_diff(expr, s)
        i = mode.y_index.get(s)
        if i is not None and mode.differential[i]:
            if i in explicit:
                known += d * explicit[i]
                continue
            rate_sym = sp.Dummy(f"rate_of_{i}")
            refs[rate_sym] = f"yp[{i}]"
            known += d * rate_sym
            continue
        j = _yp_column(mode, refs, s) if i is None else i
        if j is None or (i is None and not mode.differential[j]):
            return None
        implicit.append((d, j))
    return known, implicit


def _build_rate(mode, sym):
    """The chain rule through the unknowns (:func:`_chain`): ``dF/dt|_y + sum_i
    dF/dy_i y'_i + sum_j dF/dy'_j y''_j``.  ``y'_i`` of a differential unknown is
    its explicit right side or the stored ``y'`` (:func:`_explicit_rates`); the
    rates of the algebraic unknowns and the ``y''`` of the differential ones,
    where the expression needs them, come from the mode's DAE differentiated
    once (:func:`_second_rates`)."""
    expr = mode.to_mode_expr(sym, str(sym))
    refs = dict(mode.refs)
    chained = _chain(mode, expr, refs, _explicit_rates(mode))
    if chained is None:
        return None         # not a mode symbol, or the second derivative of an algebraic one
    rate, implicit = chained
    solve = _second_rates(mode) if implicit else None
    if implicit and solve is None:
        return None
    try:
        fn = array_function(refs, [expr, rate] + [c for c, _ in implicit],
                            name="value_and_rate")
    except Exception:       # a form the code printer does not take (a Heaviside of a Max)
        return None
    if not implicit:
        return fn
    columns = [j for _, j in implicit]

    def value_and_rate(t, Y, YP, p):
        out = fn(t, Y, YP, p)
        solved = solve(t, Y, YP, p)
        if solved is None:
            raise np.linalg.LinAlgError
        return out[0], out[1] + np.einsum("kn,kn->n", out[2:], solved[columns])
    return value_and_rate


def _explicit_rates(mode):
    """``{i: g(t, y, p)}`` for each differential unknown ``y_i`` with a row ``der(y_i) =
    g`` in its mode (the vector field at the stored state, not the corrector's y')."""
    out = {}
    for d, i in mode.yp_role.items():
        g = mode._explicit_yp.get(d)
        if g is not None:
            out[i] = g
    return out


MAX_IMPLICIT = 40
"""Largest mode (unknowns) whose DAE :func:`_second_rates` differentiates (its
matrix has ``n^2`` entries at every instant)."""


def _second_rates(mode):
    """``f(t, Y, YP, p) -> X`` (``n`` rows, one column per instant): the rate of
    each algebraic unknown and the second derivative of each differential one,
    from ``dF/dt = F_t + F_y y' + F_y' y'' = 0`` with the stored ``y'`` of the
    differential unknowns; the matrix (the columns ``F_z`` of the algebraic
    unknowns and ``F_y'`` of the differential ones) is the one an index-1 DAE
    keeps regular.  ``None`` for a mode larger than :data:`MAX_IMPLICIT` or whose
    equations hold the rate of an algebraic unknown (cached per mode)."""
    cache = _RATES.setdefault(mode, {})
    if "__second" in cache:
        return cache["__second"]
    cache["__second"] = None
    n = mode.n
    if n == 0 or n > MAX_IMPLICIT:
        return None
    refs = dict(mode.refs)
    explicit = _explicit_rates(mode)
    entries, rhs = {}, []
    for i, eq in enumerate(mode.equations):
        # dF_i/dt = known + sum_j d_j x_j = 0 for the solved rates x
        chained = _chain(mode, eq, refs, explicit)
        if chained is None:
            return None
        known, implicit = chained
        for d, j in implicit:
            entries[(i, j)] = entries.get((i, j), sp.S.Zero) + d
        rhs.append(-known)
    keys = sorted(entries)
    try:
        fn = array_function(refs, [entries[k] for k in keys] + rhs, name="second_rates")
    except Exception:
        return None
    rows = np.array([i for i, _ in keys], dtype=np.int64)
    cols = np.array([j for _, j in keys], dtype=np.int64)

    def solve(t, Y, YP, p):
        values = fn(t, Y, YP, p)
        m = np.size(t)
        A = np.zeros((m, n, n))
        A[:, rows, cols] = values[:len(keys)].T
        b = values[len(keys):].T
        try:
            return np.linalg.solve(A, b[:, :, None])[:, :, 0].T
        except np.linalg.LinAlgError:
            return None
    cache["__second"] = solve
    return solve


def pieces(result, name):
    """Per segment of ``result`` with output: ``(t, values, rates or None, how)``.

    ``how`` is ``"hermite"`` with the rates, ``"linear"`` (rates ``None``) where
    the variable's rate cannot be formed in the segment's mode; a parameter
    or an input (constant in a segment) has zero rate, and so has a hybrid
    component's mode code (``"medium.plug.mode"``: constant between events).
    """
    if name.endswith(".mode") and result._hybrid_component(name[:-5]) is not None:
        key = ("__hermite", name)
        if key not in result._cache:
            codes, out, at = result[name].astype(float), [], 0
            for seg in result.segments:
                if seg.t:
                    t = seg.arrays()[0]
                    out.append((t, codes[at:at + t.size], np.zeros(t.size), "hermite"))
                    at += t.size
            result._cache[key] = out
        return result._cache[key]
    sym = result._symbol(name)
    key = ("__hermite", sym)
    if key in result._cache:            # (peak and mean of one variable share them)
        return result._cache[key]
    out, flat = [], []
    if sym in result.model.p_index:
        k = result.model.p_index[sym]
        for seg in result.segments:
            if seg.t:
                t = seg.arrays()[0]
                out.append((t, np.full(t.shape, seg.p[k]), np.zeros(t.shape), "hermite"))
        result._cache[key] = out
        return out
    # the values and rates of all segments of a mode and parameter set at once
    # (Result._groups), then cut into the segments' pieces
    total, groups = result._groups()
    values, rates = np.empty(total), np.empty(total)
    linear = np.zeros(total, dtype=bool)
    for seg0, T, Y, YP, where, members in groups:
        fn = rate_function(seg0.mode, sym)
        got = None
        if fn is not None:
            try:
                got = fn(T, Y, YP, seg0.p)
            # a singular differentiated DAE at some instant, or a derivative the
            # generated code cannot evaluate (a Heaviside of a Max): segment by
            # segment below, so that only the segments where it fails fall back
            except Exception:
                got = None
        if got is not None:
            values[where], rates[where] = got
            continue
        at = np.arange(total)[where] if isinstance(where, slice) else where
        start = 0
        for seg in members:
            t, Ys, YPs = seg.arrays()
            idx = at[start:start + t.size]
            start += t.size
            try:
                v, r = fn(t, Ys, YPs, seg.p) if fn is not None else (None, None)
            except Exception:
                v = None
            if v is None:
                values[idx] = seg.mode.evaluator([sym])(t, Ys, YPs, seg.p)[0]
                linear[idx] = True
                if seg.mode.key not in flat:
                    flat.append(seg.mode.key)
            else:
                values[idx], rates[idx] = v, r
    at = 0
    for seg in result.segments:
        if not seg.t:
            continue
        t = seg.arrays()[0]
        b = at + t.size
        if linear[at]:
            out.append((t, values[at:b], None, "linear"))
        else:
            out.append((t, values[at:b], rates[at:b], "hermite"))
        at = b
    if flat:
        modes = "; ".join(result.model.mode_label(k) for k in flat[:3])
        warnings.warn(f"{name}: no rate from the states' y' in {modes}"
                      f"{' and others' if len(flat) > 3 else ''}; its peak, minimum and "
                      "mean there are read from the stored points and straight lines "
                      "(the sampling's error, O(h^2), not the solver's)", SamplingWarning,
                      stacklevel=3)
    result._cache[key] = out
    return out


def interpolation(result, name) -> str:
    """How :func:`extremes` and :func:`integral` read ``name`` between the stored
    instants: ``"hermite"``, ``"linear"`` (no rate in any mode) or ``"mixed"``."""
    kinds = {how for *_, how in pieces(result, name)}
    if len(kinds) == 1:
        return kinds.pop()
    return "mixed" if kinds else "hermite"


def _intervals(parts, t1, t2):
    """The intervals of all segments that meet ``[t1, t2]``, as arrays: ``t0, h``,
    ``f0, f1, d0, d1`` (rates 0 and ``linear`` True on the fallback's
    pieces), and the part ``[sa, sb]`` of each in the unit variable ``s``."""
    cols = {k: [] for k in ("t0", "h", "f0", "f1", "d0", "d1", "linear")}
    for t, f, d, how in parts:
        if t.size < 2 or t[-1] < t1 or t[0] > t2:
            continue
        h = np.diff(t)
        keep = (h > 0) & (t[1:] >= t1) & (t[:-1] <= t2)
        if not keep.any():
            continue
        rates = np.zeros(t.shape) if d is None else d
        cols["t0"].append(t[:-1][keep])
        cols["h"].append(h[keep])
        cols["f0"].append(f[:-1][keep])
        cols["f1"].append(f[1:][keep])
        cols["d0"].append(rates[:-1][keep])
        cols["d1"].append(rates[1:][keep])
        cols["linear"].append(np.full(int(keep.sum()), d is None))
    if not cols["t0"]:
        return None
    iv = {k: np.concatenate(v) for k, v in cols.items()}
    iv["sa"] = np.clip((t1 - iv["t0"]) / iv["h"], 0.0, 1.0)
    iv["sb"] = np.clip((t2 - iv["t0"]) / iv["h"], 0.0, 1.0)
    return iv


def _coefficients(iv):
    """``c0 + c1 s + c2 s^2 + c3 s^3`` on ``s`` in [0, 1] of each interval (the
    cubic Hermite of the values and the rates times ``h``; a straight line on the
    fallback's pieces)."""
    f0, f1, h = iv["f0"], iv["f1"], iv["h"]
    m0 = np.where(iv["linear"], f1 - f0, h * iv["d0"])
    m1 = np.where(iv["linear"], f1 - f0, h * iv["d1"])
    return f0, m0, 3 * (f1 - f0) - 2 * m0 - m1, 2 * (f0 - f1) + m0 + m1


def _cubic(c, s):
    c0, c1, c2, c3 = c
    return c0 + s * (c1 + s * (c2 + s * c3))


def _points_in(parts, t1, t2):
    """The stored values at instants within ``[t1, t2]`` (segments of one point too)."""
    vals = [f[(t >= t1) & (t <= t2)] for t, f, _, _ in parts if t[-1] >= t1 and t[0] <= t2]
    return np.concatenate(vals) if vals else np.zeros(0)


def extremes(result, name, t1, t2):
    """``(smallest, largest)`` value of ``name`` over ``[t1, t2]`` [its unit], or
    ``None`` when no output meets the window.

    The extrema of each interval's cubic within the window (its ends, the roots
    of its derivative), and the stored values inside: error the interpolation's,
    ``O(h^4)`` (the module docstring); on the ``"linear"`` fallback the largest
    stored or interpolated value (the sampling's error)."""
    parts = pieces(result, name)
    stored = _points_in(parts, t1, t2)
    iv = _intervals(parts, t1, t2)
    cands = [stored]
    if iv is not None:
        c = _coefficients(iv)
        sa, sb = iv["sa"], iv["sb"]
        cands += [_cubic(c, sa), _cubic(c, sb)]
        # p'(s) = c1 + 2 c2 s + 3 c3 s^2 = 0, inside (sa, sb)
        a, b, cc = 3 * c[3], 2 * c[2], c[1]
        disc = b * b - 4 * a * cc
        real = disc >= 0
        sq = np.sqrt(np.where(real, disc, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            # the stable pair of roots: q = -(b + sign(b) sqrt(disc)) / 2
            q = -0.5 * (b + np.where(b >= 0, sq, -sq))
            r1 = np.where(a != 0, q / a, np.nan)
            r2 = np.where(q != 0, cc / q, np.nan)
        for r in (r1, r2):
            ok = real & np.isfinite(r) & (r > sa) & (r < sb)
            cands.append(_cubic(tuple(x[ok] for x in c), r[ok]))
    values = np.concatenate(cands)
    if values.size == 0:
        return None
    return float(values.min()), float(values.max())


def integral(result, name, t1, t2):
    """``(integral of name over [t1, t2], covered length)`` [unit s, s]: the exact
    integral of the cubics (a full interval ``h/2 (f0 + f1) + h^2/12 (f0' - f1')``,
    the partial ones at ``t1`` and ``t2`` by the cubic's antiderivative); the
    covered length is ``t2 - t1`` unless the output does not reach over the
    window.  ``None`` when no interval meets the window."""
    parts = pieces(result, name)
    iv = _intervals(parts, t1, t2)
    if iv is None:
        return None
    h, sa, sb = iv["h"], iv["sa"], iv["sb"]
    full = (sa == 0) & (sb == 1)
    lin = iv["linear"]
    d0 = np.where(lin, 0.0, iv["d0"])
    d1 = np.where(lin, 0.0, iv["d1"])
    whole = h / 2 * (iv["f0"] + iv["f1"]) + h * h / 12 * (d0 - d1)
    c = _coefficients(iv)

    def anti(s):
        return s * (c[0] + s * (c[1] / 2 + s * (c[2] / 3 + s * c[3] / 4)))
    part = h * (anti(sb) - anti(sa))
    total = float(np.sum(np.where(full, whole, part)))
    return total, float(np.sum(h * (sb - sa)))
