"""Energy balance of hybrid runs: input work = dissipation + plastic work + stored change.

Scene A (bit M1, Prandtl medium K3 / D, dashpot C3, excitation F, thrust W)::

    W_in = int C3 v^2 dt + D (x4(end) - x4(0)) + [M1 v^2 / 2 + K3 max(delta, 0)^2 / 2]

* impulses: each adds I (v- + v+) / 2 (= its kinetic-energy jump), from the
  values just before and after the instant in the output;
* rectangular pulses (force constant while on): F0 times the bit's advance
  during each pulse, exactly;
* a sine force: int F v dt by quadrature;
* the thrust W: W (x(end) - x(0)).

The integrals use the solver's own output (every internal step, no t_eval):
on each step the velocity is the cubic Hermite interpolant of the values and
accelerations at its ends (acceleration = net flange force / M1), integrated
by 5-point Gauss-Legendre; event instants split the steps, so jumps are not
smeared.  Tolerance: the balance closes to 1e-8 of the input work at rtol =
1e-10 (measured 3e-10 to 2e-9); a run that lost an impulse, a plastic step or
the dissipation of a phase would be off by O(1).

Stick-slip (test_friction.py): the drive's work V int f_spring dt equals the
Coulomb dissipation Fk (x(end) - x(0)) (the block never slides backwards)
plus the change of kinetic and spring energy.
"""

import math

import numpy as np
import pytest

import vibrolib as vl

import networks
import test_friction as tf

RTOL, ATOL = 1e-10, 1e-12
TOL = 1e-8
M1, K3, D = networks.M1, networks.K3, networks.D

_XG, _WG = np.polynomial.legendre.leggauss(5)


def hermite_quad(t, y, dy, fn):
    """int fn(t, y(t)) dt with y the piecewise cubic Hermite interpolant of (y, dy)
    on the output steps (zero-length steps, the event instants, skipped)."""
    t, y, dy = (np.asarray(a, float) for a in (t, y, dy))
    h = np.diff(t)
    keep = h > 0
    t0, h = t[:-1][keep], h[keep]
    y0, y1, d0, d1 = y[:-1][keep], y[1:][keep], dy[:-1][keep], dy[1:][keep]
    total = 0.0
    for x, w in zip(_XG, _WG):
        s = (x + 1) / 2
        yy = ((2 * s ** 3 - 3 * s ** 2 + 1) * y0 + (s ** 3 - 2 * s ** 2 + s) * h * d0
              + (-2 * s ** 3 + 3 * s ** 2) * y1 + (s ** 3 - s ** 2) * h * d1)
        total += np.sum(w * h / 2 * fn(t0 + s * h, yy))
    return total


def build(source=None, zeta=0.5, thrust=None):
    """Scene A; returns (model, components) so that expressions can use the symbols."""
    sources = [x for x in (source, thrust) if x is not None]
    components, connections, parts = networks.scene_a_parts(*sources, zeta=zeta)
    model = networks.build(components, connections, "scene_a")
    return model, dict(bit=parts["bit"], dashpot=parts["dashpot"], source=source)


def balance(res, c3, input_work):
    """(input work, residual of the balance) for a scene-A result."""
    t, v, x4 = res.t, res["bit.v"], res["medium.plug.s"]
    a = (res["bit.flange_a.f"] + res["bit.flange_b.f"]) / M1
    dissipated = hermite_quad(t, v, a, lambda _, vv: c3 * vv ** 2)
    plastic = D * (x4[-1] - x4[0])
    stored = 0.5 * M1 * v ** 2 + 0.5 * K3 * np.maximum(res["medium.spring.delta"], 0.0) ** 2
    assert dissipated > 0 and plastic > 0
    return input_work, input_work - dissipated - plastic - (stored[-1] - stored[0])


def impulse_work(res, I):
    t, v = res.t, res["bit.v"]
    times = [e.t for e in res.events if e.kind == "time" and e.guard == "impulse"]
    work = 0.0
    for te in times:
        i = np.flatnonzero(t == te)
        work += I * (v[i[0]] + v[i[-1]]) / 2
    return work, len(times)


def pulse_work(res, F0, gate):
    """F0 times the bit's advance while the pulse is on (exact: F is constant there)."""
    t, x = res.t, res["bit.s"]
    on = np.flatnonzero((gate[:-1] == 1.0) & (np.diff(t) > 0))
    return F0 * np.sum(x[on + 1] - x[on])


@pytest.mark.parametrize("zeta", [0.5, 1.5])
def test_impulse_train(zeta):
    I, T, t_end = 600.0, 0.01, 0.0595
    model, _ = build(vl.ImpulseTrain("blow", I=I, T=T), zeta=zeta)
    res = vl.simulate(model, t_end, rtol=RTOL, atol=ATOL)
    work, n = impulse_work(res, I)
    assert n == 5
    w_in, residual = balance(res, networks.c3(zeta), work)
    assert abs(residual) <= TOL * w_in


def test_pulse_train():
    F0, tau, T, t_end = 3 * D, 0.002, 0.02, 0.1
    model, comps = build(vl.PulseTrain("pulse", F0=F0, tau=tau, T=T))
    res = vl.simulate(model, t_end, rtol=RTOL, atol=ATOL)
    gate = res.evaluate(comps["source"].gate)
    assert set(np.unique(gate)) == {0.0, 1.0}
    w_in, residual = balance(res, networks.c3(0.5), pulse_work(res, F0, gate))
    assert abs(residual) <= TOL * w_in


def test_pulse_train_with_thrust():
    """From the static equilibrium under W: W's work is W times the bit's advance, and
    the initial elastic energy K3 (W / K3)^2 / 2 enters the stored change."""
    F0, tau, T, t_end, W = 3 * D, 0.002, 0.02, 0.1, 0.3 * D
    model, comps = build(vl.PulseTrain("pulse", F0=F0, tau=tau, T=T),
                         thrust=vl.Force("thrust", F=W))
    res = vl.simulate(model, t_end, init={"bit.s": W / K3}, rtol=RTOL, atol=ATOL)
    x = res["bit.s"]
    assert x[0] == pytest.approx(W / K3, rel=1e-12)
    work = pulse_work(res, F0, res.evaluate(comps["source"].gate)) + W * (x[-1] - x[0])
    w_in, residual = balance(res, networks.c3(0.5), work)
    assert abs(residual) <= TOL * w_in


def test_sine_with_thrust():
    """A plain sine superimposed on W (paper, Section 6): int F v dt by quadrature."""
    F0, f, W, t_end = 2 * D, 60.0, 0.3 * D, 0.1
    model, comps = build(vl.Sine("vibration", F0=F0, f=f), thrust=vl.Force("thrust", F=W))
    res = vl.simulate(model, t_end, init={"bit.s": W / K3}, rtol=RTOL, atol=ATOL)
    t, v, x = res.t, res["bit.v"], res["bit.s"]
    a = (res["bit.flange_a.f"] + res["bit.flange_b.f"]) / M1
    sine = hermite_quad(t, v, a, lambda tt, vv: F0 * np.sin(2 * math.pi * f * tt) * vv)
    w_in, residual = balance(res, networks.c3(0.5), sine + W * (x[-1] - x[0]))
    assert abs(residual) <= TOL * w_in


def test_stick_slip_drive_work():
    """The drive's work = Coulomb dissipation Fk * slide + kinetic and spring energy change."""
    t_end = tf.T_BREAK + 3 * tf.PERIOD + 0.3
    res = vl.simulate(tf.build(), t_end, rtol=1e-11, atol=1e-13)
    t, x, v, f = res.t, res["block.s"], res["block.v"], res["spring.f"]
    assert v.min() >= -1e-9
    # f = K (V t - x): V int f dt with x integrated from (x, v) by Hermite quadrature
    int_x = hermite_quad(t, x, v, lambda _, xx: xx)
    work = tf.V * (tf.K * tf.V * (t[-1] ** 2 - t[0] ** 2) / 2 - tf.K * int_x)
    dissipated = tf.FK * (x[-1] - x[0])
    stored = 0.5 * tf.M * v ** 2 + 0.5 * f ** 2 / tf.K
    residual = work - dissipated - (stored[-1] - stored[0])
    assert work > 0
    assert abs(residual) <= TOL * work
