"""Closed form of Modelica's Translational.Examples.PreLoad away from its switches (no
vibrolib inside).

Unknowns ``x = (sA, sB, xs)``: the centres of spring plate A, spring plate B (10 g,
2 mm) and the spool (150 g, 190 mm).  The geometry of the model's rods and housing
gives each ElastoGap a penetration ``delta = a . x + g0`` (closed: ``delta > 0``) and
force ``c delta + d delta'`` on the bodies along ``-a``:

* outer contact A (housing - plate A): a = (-1, 0, 0), g0 = -0.093 m
* inner contact A (plate A - spool):   a = (-1, 0, 1), g0 = -0.10775 m
* inner contact B (spool - plate B):   a = (0, 1, -1), g0 = 0.08225 m
* outer contact B (plate B - housing): a = (0, 1, 0),  g0 = 0.0675 m

plus the spring between the plates, ``c_s (sB - sA - 0.027 m)`` along ``-(-1, 1, 0)``,
the damper 2500 N s/m on the spool and the force 150 sin(2 pi 0.01 t) N on it.

With a given set of closed contacts the model is linear with constant coefficients,
``M x'' + D x' + K x = b0 + bF sin(w t)``; its periodic solution
``x = K^-1 b0 + Im(Z e^(i w t))``, ``(K - w^2 M + i w D) Z = bF``, is the motion once
the transients of the last switch have decayed (slowest time constant 0.127 s, in
the phase with one plate lifted: 2500 N s/m on the spring in series with a contact).
:func:`phases` names the contacts closed in each phase: all four while the force is
below the preload, the outer contact of one plate and the inner contact of the other
opened beyond it.
"""

from __future__ import annotations

import math

import numpy as np

C, D, C_S, D_SPOOL = 1e6, 250.0, 20e3, 2500.0
MASSES = np.diag([0.01, 0.01, 0.15])
F0, W = 150.0, 2 * math.pi * 0.01
CONTACTS = {"outerContactA": (np.array([-1.0, 0, 0]), -0.093),
            "innerContactA": (np.array([-1.0, 0, 1]), -0.10775),
            "innerContactB": (np.array([0.0, 1, -1]), 0.08225),
            "outerContactB": (np.array([0.0, 1, 0]), 0.0675)}


def periodic(closed, t):
    """``x(t)`` (3 x len(t)) of the periodic solution with the contacts ``closed``."""
    K, Dm, b0 = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(3)
    for name in closed:
        a, g0 = CONTACTS[name]
        K += C * np.outer(a, a)
        Dm += D * np.outer(a, a)
        b0 -= C * g0 * a
    a_s = np.array([-1.0, 1, 0])
    K += C_S * np.outer(a_s, a_s)
    b0 += C_S * 0.027 * a_s
    Dm[2, 2] += D_SPOOL
    bF = np.array([0, 0, F0])
    static = np.linalg.solve(K, b0)
    Z = np.linalg.solve(K - W ** 2 * MASSES + 1j * W * Dm, bF)
    t = np.atleast_1d(t)
    return static[:, None] + (Z[:, None] * np.exp(1j * W * t)[None, :]).imag


def contact_forces(closed, t):
    """Elastic part ``c delta`` of each closed contact [N] along ``periodic``."""
    x = periodic(closed, t)
    return {name: C * (CONTACTS[name][0] @ x + CONTACTS[name][1]) for name in closed}


ALL = ("outerContactA", "innerContactA", "innerContactB", "outerContactB")
PUSHED = ("innerContactA", "outerContactB")      # F > preload: plate A lifted
PULLED = ("outerContactA", "innerContactB")      # F < -preload: plate B lifted


def phases(preload, stop=100.0):
    """``(t0, t1, closed)`` from the statics: held while |F| < preload."""
    t_sw = math.asin(preload / F0) / W
    half = math.pi / W
    out = []
    edges = sorted({0.0, stop} | {e for k in range(3) for e in
                                  (k * half - t_sw, k * half + t_sw) if 0 < e < stop})
    for t0, t1 in zip(edges[:-1], edges[1:]):
        F = F0 * math.sin(W * (t0 + t1) / 2)
        closed = ALL if abs(F) < preload else PUSHED if F > 0 else PULLED
        out.append((t0, t1, closed))
    return out
