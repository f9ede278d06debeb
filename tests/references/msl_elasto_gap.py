"""Closed form of mass2 in Modelica's Translational.Examples.ElastoGap (no vibrolib
inside): a unit mass between two ElastoGaps (stiffness k, damping d), whose contact
surfaces are at s = -0.5 m (left) and s = 0.5 m (right); it starts at s = 2 m at rest,
pressed 1.5 m into the right one.

In a contact with penetration ``delta`` (``delta = s - 0.5`` on the right,
``-0.5 - s`` on the left) the mass obeys ``m delta'' = -F``, with Modelica's ElastoGap
force: ``F = k delta + d delta'`` limited to ``0 <= F <= 2 k delta``.  Each contact
from first touch at approach speed w0 goes through

* clamped, ``F = 2 k delta``: ``delta = (w0 / w2) sin(w2 tau)``, ``w2 = sqrt(2 k / m)``,
  until ``d delta' = k delta`` at ``tau = atan(d w2 / k) / w2``;
* closed, ``F = k delta + d delta'``: a damped oscillation, until the force falls to 0
  (Brent's method on the closed form);
* released, ``F = 0``: free flight at constant speed to the other surface.

The first contact starts closed (pressed 1.5 m, at rest).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


def mass2(k, d, m, t_end):
    """``(phases, events)``: phases ``(t0, t1, fn)`` with ``fn(t) -> (s, v)``, events
    ``(t, name)`` (``release``, ``touch``, ``unclamp``) up to ``t_end``."""
    a, w0sq = d / (2 * m), k / m
    wd = math.sqrt(w0sq - a * a)
    w2 = math.sqrt(2 * k / m)
    phases, events = [], []

    def closed(delta0, rate0):
        def state(tau):
            e = math.exp(-a * tau)
            b = (rate0 + a * delta0) / wd
            dl = e * (delta0 * math.cos(wd * tau) + b * math.sin(wd * tau))
            rt = e * (rate0 * math.cos(wd * tau) - (w0sq * delta0 + a * rate0) / wd
                      * math.sin(wd * tau))
            return dl, rt
        return state

    side, t = +1, 0.0                      # +1: right contact, delta = s - 0.5
    delta0, rate0 = 1.5, 0.0               # starts closed
    while t < t_end:
        state = closed(delta0, rate0)

        def force(tau, state=state):
            dl, rt = state(tau)
            return k * dl + d * rt
        # the force falls to zero within half a damped period
        n = 4000
        taus = np.linspace(0.0, math.pi / wd, n + 1)
        vals = [force(x) for x in taus]
        i = next(j for j in range(1, n + 1) if vals[j] <= 0 < vals[j - 1])
        tau_r = brentq(force, taus[i - 1], taus[i], xtol=1e-16, rtol=1e-15)

        def fn(tt, t0=t, state=state, side=side):
            dl, rt = state(tt - t0)
            return side * (dl + 0.5), side * rt
        phases.append((t, min(t + tau_r, t_end), fn))
        t += tau_r
        if t >= t_end:
            break
        events.append((t, "release"))
        dl, rt = state(tau_r)
        s_r, v_r = side * (dl + 0.5), side * rt      # leaving: v_r against side
        target = -0.5 * side                         # the other contact surface
        t_touch = t + (target - s_r) / v_r

        def flight(tt, t0=t, s_r=s_r, v_r=v_r):
            return s_r + v_r * (tt - t0), v_r
        phases.append((t, min(t_touch, t_end), flight))
        t = t_touch
        if t >= t_end:
            break
        events.append((t, "touch"))
        side = -side
        w_in = abs(v_r)                              # approach speed, delta' at touch
        tau_c = math.atan(d * w2 / k) / w2

        def clamped(tt, t0=t, side=side, w_in=w_in):
            tau = tt - t0
            dl, rt = w_in / w2 * math.sin(w2 * tau), w_in * math.cos(w2 * tau)
            return side * (dl + 0.5), side * rt
        phases.append((t, min(t + tau_c, t_end), clamped))
        t += tau_c
        if t >= t_end:
            break
        events.append((t, "unclamp"))
        delta0, rate0 = w_in / w2 * math.sin(w2 * tau_c), w_in * math.cos(w2 * tau_c)
    return phases, events


def sample(phases, grid):
    """``s, v`` at the grid instants (at a switch: the phase after it)."""
    out = np.full((2, len(grid)), np.nan)
    for t0, t1, fn in phases:
        sel = (grid >= t0) & (grid <= t1)
        if np.any(sel):
            out[:, sel] = np.array([fn(x) for x in grid[sel]]).T
    return out
