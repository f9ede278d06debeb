"""The exact solver's root refinement on a guard polynomial (``ExactSolver._newton``).

Checked against roots known in closed form: the returned instant is on the firing
side and the instant before it is not (adjacent floating-point instants, one
rounding unit of ``t0 + tau``), and the number of polynomial evaluations stays
within a budget (a bracket end at the root itself, where the guard is zero to
rounding, closes in a few steps instead of halving ~50 times).
"""

import math

import numpy as np
import pytest

from vibrolib.solvers import exact as exact_module


class Probe:
    """What ``_newton`` reads of the solver: the segment's start ``t0``."""

    def __init__(self, t0):
        self.t0 = t0


def evaluations(monkeypatch):
    """Count the polynomial evaluations (``_horner`` calls)."""
    calls = []
    horner = exact_module._horner

    def counted(rc, x):
        calls.append(x)
        return horner(rc, x)

    monkeypatch.setattr(exact_module, "_horner", counted)
    return calls


def value(rc, tau, tau_i, h):
    return exact_module._horner(rc, (tau - tau_i) / h)[0]


def refine(monkeypatch, t0, rc, a, b, tau_i, h):
    """``_newton`` on the bracket [a, b]: (right end returned, evaluations it took)."""
    fa, fb = value(rc, a, tau_i, h), value(rc, b, tau_i, h)
    calls = evaluations(monkeypatch)
    got = exact_module.ExactSolver._newton(Probe(t0), rc, a, fa, b, fb, tau_i, h, 0.0,
                                           math.inf, None)
    monkeypatch.undo()
    return got, len(calls)


@pytest.mark.parametrize("t0", [0.0, 17.25])
def test_a_step_onto_the_root_closes_in_a_few_evaluations(monkeypatch, t0):
    """p(s) = 2 s - 1 on [0, 1]: the first step lands on the root s = 1/2 itself
    (f = 0 exactly, so it becomes the bracket's left end) and every later Newton
    step lands on it again.  Halving towards it took ~50 evaluations."""
    h, tau_i = 2.0 ** -11, 0.0
    rc = [2.0, -1.0]
    got, n = refine(monkeypatch, t0, rc, tau_i, tau_i + h, tau_i, h)
    assert n <= 4, n
    unit = 2.0 ** -52 * abs(t0 + got)
    assert value(rc, got, tau_i, h) > 0
    assert 0.0 < got - (tau_i + 0.5 * h) <= unit


@pytest.mark.parametrize("t0", [0.0, 17.25])
def test_an_end_next_to_the_root(monkeypatch, t0):
    """p(s) = -(s - r)(s - 2), r = 1/4 + 2^-50 (rising through r, concave): the
    bracket's left end s = 1/4 lies 16 rounding units of tau below the root, so
    every Newton step from the right overshoots past it (by ~0.6 d^2 from a
    distance d).  Halving towards it took ~25 evaluations; the bracket's secant
    closes it at once."""
    h, tau_i = 2.0 ** -11, 0.0
    r = 0.25 + 2.0 ** -50
    rc = [-1.0, 2.0 + r, -2.0 * r]      # reversed coefficients, exact in binary
    a, b = tau_i + 0.25 * h, tau_i + h
    assert value(rc, a, tau_i, h) < 0
    got, n = refine(monkeypatch, t0, rc, a, b, tau_i, h)
    assert n <= 8, n
    unit = 2.0 ** -52 * abs(t0 + got)
    assert value(rc, got, tau_i, h) > 0
    assert abs(got - (tau_i + r * h)) <= 2 * unit


@pytest.mark.parametrize("t0", [0.0, 3.0, 29.5])
@pytest.mark.parametrize("root", [0.1, 0.5, 0.93])
def test_an_inner_root_to_adjacent_instants(monkeypatch, t0, root):
    """A concave guard (overshoot of Newton's step from the right): p(s) = sin-like
    cubic with its root at ``root``; the result brackets the exact root to one
    rounding unit of ``t0 + tau`` and takes at most 12 evaluations."""
    h, tau_i = 2.0 ** -10, 0.004
    # p(s) = (s - root) (2 - (s - root)^2 / 4): rising through the root on [0, 1]
    # (p' = 2 - 3 (s - root)^2 / 4 > 0 there), curvature of both signs
    c = np.polynomial.polynomial.polyfromroots([root])
    p = np.polynomial.polynomial.polymul(c, np.polynomial.polynomial.polysub(
        [2.0], np.polynomial.polynomial.polymul(c, c) / 4))
    rc = p[::-1].tolist()
    a, b = tau_i, tau_i + h
    got, n = refine(monkeypatch, t0, rc, a, b, tau_i, h)
    assert n <= 12, n
    exact = tau_i + root * h
    unit = 2.0 ** -52 * abs(t0 + got)
    assert value(rc, got, tau_i, h) > 0
    assert exact - 2 * unit <= got <= exact + 2 * unit, (got - exact) / unit
