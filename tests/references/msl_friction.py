"""Independent references of Modelica's Translational.Examples.Friction (no vibrolib
inside): one body of mass m on a support with stick/slip friction, driven by a force
``F(t, s)``, optionally between hard stops.

The rules are those of Modelica's PartialFriction / MassWithStopAndFriction, written
out here on their own:

* sliding (``v != 0``): ``m v' = F(t, s) - sign(v) law(|v|)``;
* stuck (``v = 0``): the support holds ``F``; the body breaks away in the direction of
  ``F`` as soon as ``|F| > f0_max``;
* sliding into a stop (``s`` reaches ``right`` moving forward, ``left`` moving
  backward): ``v`` is set to 0 and the body rests at the stop; it leaves only away from
  the stop, once the force pulling it away exceeds ``f0_max``.

Two solvers of these rules:

* :func:`slide` for any law and force: each sliding phase integrated by scipy's
  DOP853 at rtol 1e-13 with event location on the dense output (``v = 0``, the
  stops); stuck phases end where the caller's ``breakaway(t, s)`` says (a closed form,
  e.g. :func:`sine_breakaway`).
* :func:`coulomb_oscillator`: the closed form of a mass on a linear spring with viscous
  and constant Coulomb friction, ``m x'' + c x' + k x = -sign(v) F_C`` (``x`` from the
  spring's rest position), each phase a damped oscillation about ``-sign(v) F_C / k``;
  the instant ``v = 0`` from ``atan``, the instant at a stop by Brent's method on the
  closed form (to ~1e-16 s).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


class Trajectory:
    """Phases ``(t0, t1, kind, fn)``: ``fn(t) -> (s, v, f)`` on ``[t0, t1]``; ``events``
    the list of ``(t, name)`` switches."""

    def __init__(self):
        self.phases = []
        self.events = []

    def sample(self, grid):
        """``s, v, f`` at the instants of ``grid`` (at a switch: the phase after it)."""
        grid = np.asarray(grid, dtype=float)
        out = np.full((3, grid.size), np.nan)
        for t0, t1, _, fn in self.phases:
            sel = (grid >= t0) & (grid <= t1)
            if np.any(sel):
                out[:, sel] = np.array([fn(t) for t in grid[sel]]).T
        return out

    def times(self, name):
        return [t for t, n in self.events if n == name]


def sine_breakaway(amplitude, omega, f0_max):
    """``breakaway(t, s)`` for ``F = amplitude sin(omega t)``: the first instant >= t at
    which ``|F|`` exceeds ``f0_max`` (closed form from asin) and its direction."""
    a = math.asin(f0_max / amplitude)
    period = 2 * math.pi / omega

    def breakaway(t, s):
        phase = (omega * t) % (2 * math.pi)
        base = t - phase / omega
        candidates = []
        for k in (0, 1):
            candidates.append((base + (a + 2 * math.pi * k) / omega, +1))
            candidates.append((base + (math.pi + a + 2 * math.pi * k) / omega, -1))
        force = amplitude * math.sin(omega * t)
        if force > f0_max:
            return t, +1
        if force < -f0_max:
            return t, -1
        t_next, direction = min((c for c in candidates if c[0] > t + 1e-15 * period),
                                key=lambda c: c[0])
        return t_next, direction

    return breakaway


def constant_breakaway(force, f0_max):
    """``breakaway(t, s)`` for a force that is constant while stuck (a spring)."""

    def breakaway(t, s):
        F = force(t, s)
        if F > f0_max:
            return t, +1
        if F < -f0_max:
            return t, -1
        return math.inf, 0

    return breakaway


def slide(m, force, law, f0_max, breakaway, s0, v0, t_end, stops=None, rtol=1e-13,
          atol=1e-15):
    """Integrate the stick/slip rules above from ``(s0, v0)`` to ``t_end``.

    ``force(t, s)`` [N], ``law(speed)`` [N] (the sliding friction force, >= 0),
    ``breakaway(t, s) -> (t_next, direction)``, ``stops = (left, right)`` [m] or None.
    """
    traj = Trajectory()
    t, s, v = 0.0, float(s0), float(v0)
    left, right = stops if stops is not None else (-math.inf, math.inf)
    state = "slip" if v != 0 else "stuck"
    direction = int(np.sign(v))
    at_stop = 0
    while t < t_end:
        if state == "stuck":
            t_next, d = breakaway(t, s)
            if d == at_stop and at_stop != 0:
                t_next, d = math.inf, 0          # it cannot leave into its stop
            t_next = min(t_next, t_end)
            s_hold = s
            traj.phases.append((t, t_next, "stuck",
                                lambda tt, s_hold=s_hold: (s_hold, 0.0, force(tt, s_hold))))
            t = t_next
            if t >= t_end:
                break
            traj.events.append((t, "breakaway" if d > 0 else "breakaway_neg"))
            state, direction, at_stop = "slip", d, 0
            continue
        sign = direction

        def rhs(tt, y, sign=sign):
            return [y[1], (force(tt, y[0]) - sign * law(abs(y[1]))) / m]

        def stop_event(tt, y):
            return y[1]
        stop_event.terminal, stop_event.direction = True, -sign

        def hit(tt, y, sign=sign):
            return y[0] - (right if sign > 0 else left)
        hit.terminal, hit.direction = True, sign
        sol = solve_ivp(rhs, (t, t_end), [s, v], method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=[stop_event, hit])
        t1 = float(sol.t[-1])
        dense = sol.sol

        def fn(tt, dense=dense, sign=sign):
            y = dense(tt)
            return y[0], y[1], sign * law(abs(y[1]))
        traj.phases.append((t, t1, "slip_pos" if sign > 0 else "slip_neg", fn))
        s, v = (float(x) for x in sol.y[:, -1])
        t = t1
        if sol.status != 1:
            break
        if sol.t_events[1].size:                 # a stop: v reset to 0, rests there
            s, v = (right if sign > 0 else left), 0.0
            traj.events.append((t, "hit_max" if sign > 0 else "hit_min"))
            at_stop = sign
        else:
            v = 0.0
            traj.events.append((t, "stop"))
            at_stop = 0
        state = "stuck"
    return traj


def coulomb_oscillator(m, k, c, F_C, f0_max, x0, v0, t_end, stops=(-math.inf, math.inf)):
    """Closed form of ``m x'' + c x' + k x = -sign(v) F_C`` with stick/slip (breakaway
    when ``k |x| > f0_max``) and hard stops ``(left, right)`` on ``x``; underdamped
    (``c^2 < 4 m k``).  Returns a :class:`Trajectory` of ``(x, v, f)``, ``f`` the
    friction force ``c v + sign(v) F_C`` sliding and the holding force ``-k x`` stuck.
    """
    w2 = k / m
    alpha = c / (2 * m)
    wd = math.sqrt(w2 - alpha ** 2)
    left, right = stops
    traj = Trajectory()
    t, x, v = 0.0, float(x0), float(v0)
    at_stop = 0
    while t < t_end:
        if v == 0.0:
            F = -k * x
            d = 1 if F > f0_max else -1 if F < -f0_max else 0
            if d == 0 or d == at_stop:
                traj.phases.append((t, t_end, "stuck",
                                    lambda tt, x=x, F=F: (x, 0.0, F)))
                break
            traj.events.append((t, "breakaway" if d > 0 else "breakaway_neg"))
            sign = d
        else:
            sign = 1 if v > 0 else -1
        xc = -sign * F_C / k                      # centre of this phase
        p0, q0 = x - xc, v

        def state(tau, p0=p0, q0=q0, xc=xc):
            e = math.exp(-alpha * tau)
            cs, sn = math.cos(wd * tau), math.sin(wd * tau)
            b = (q0 + alpha * p0) / wd
            p = e * (p0 * cs + b * sn)
            q = e * (q0 * cs - (w2 * p0 + alpha * q0) / wd * sn)
            return xc + p, q

        # v = 0 again: e (q0 cos - (w2 p0 + alpha q0)/wd sin) = 0 at the first tau > 0
        num, den = q0, (w2 * p0 + alpha * q0) / wd
        theta = math.atan2(num, den) % math.pi
        tau_v = (theta if theta > 1e-15 else math.pi) / wd
        bound = right if sign > 0 else left
        tau_hit = math.inf
        if math.isfinite(bound):
            g = [state(tt)[0] - bound for tt in np.linspace(0.0, tau_v, 2001)]
            for i in range(len(g) - 1):
                if sign * g[i] < 0 <= sign * g[i + 1]:
                    a, b = i * tau_v / 2000, (i + 1) * tau_v / 2000
                    tau_hit = brentq(lambda tt: state(tt)[0] - bound, a, b, xtol=1e-16,
                                     rtol=1e-15)
                    break
        tau = min(tau_v, tau_hit, t_end - t)

        def fn(tt, t0=t, state=state, sign=sign):
            xx, vv = state(tt - t0)
            return xx, vv, c * vv + sign * F_C
        traj.phases.append((t, t + tau, "slip_pos" if sign > 0 else "slip_neg", fn))
        if tau == t_end - t:
            break
        t += tau
        if tau == tau_hit:
            x, v, at_stop = bound, 0.0, sign
            traj.events.append((t, "hit_max" if sign > 0 else "hit_min"))
        else:
            x, v, at_stop = state(tau)[0], 0.0, 0
            traj.events.append((t, "stop"))
    return traj
