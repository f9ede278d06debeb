"""Position drives: straight on a mass, and pulling a load through a spring.

A drive prescribes its flange position whatever it drives; the force it needs
is whatever the network asks.  Tolerances: RTOL = 1e-12, whole trajectories
within TOL = 1e-9 of their scale (see test_oscillators.py).
"""

import numpy as np
import pytest
import sympy as sp

import vibrolib as vl

RTOL = 1e-12
TOL = 1e-9

M = 2.0       # kg
K = 800.0     # N/m
W0 = np.sqrt(K / M)
V = 0.25      # m/s, drive velocity


def assert_trajectory(actual, expected, scale):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def build_driven_mass(drive):
    """drive -> bit (the drive's flange is the bit's flange_a)."""
    bit = vl.Mass("bit", m=M)
    return vl.assemble(vl.System("driven", components=[bit, drive],
                                 connections=[vl.connect(drive.flange, bit.flange_a)]))


def build_pull_through_spring(c=None):
    """bit <- spring <- drive at V; with c: a dashpot from ground to the bit."""
    bit, spring = vl.Mass("bit", m=M), vl.Spring("spring", k=K)
    drive = vl.ConstantVelocityDrive("drive", v=V)
    comps = [bit, spring, drive]
    conns = [vl.connect(bit.flange_b, spring.flange_a),
             vl.connect(spring.flange_b, drive.flange)]
    if c is not None:
        rock, dashpot = vl.Fixed("rock"), vl.Dashpot("dashpot", c=c)
        comps += [rock, dashpot]
        conns += [vl.connect(rock.flange, dashpot.flange_a),
                  vl.connect(dashpot.flange_b, bit.flange_a)]
    return vl.assemble(vl.System("pull", components=comps, connections=conns))


def build_pull_spring_dashpot(k, c):
    """rock | dashpot | spring | drive at V: massless, the node between them is free."""
    rock, dashpot, spring = vl.Fixed("rock"), vl.Dashpot("dashpot", c=c), vl.Spring("spring", k=k)
    drive = vl.ConstantVelocityDrive("drive", v=V)
    return vl.assemble(vl.System(
        "pull_maxwell", components=[rock, dashpot, spring, drive],
        connections=[vl.connect(rock.flange, dashpot.flange_a),
                     vl.connect(dashpot.flange_b, spring.flange_a),
                     vl.connect(spring.flange_b, drive.flange)]))


# ----------------------------------------------------------------------------- exact
def exact_pull_undamped(t):
    """m x'' = k (V t - x), from rest: x = V t - V/w sin(w t), spring.f = k V/w sin(w t)."""
    x = V * t - V / W0 * np.sin(W0 * t)
    return x, K * (V * t - x)


def exact_pull_damped(t, c):
    """m x'' + c x' + k x = k V t from rest: x = V t - c V/k + transient; the spring
    force k (V t - x) settles at c V (what the dashpot needs at speed V)."""
    zeta = c / (2 * np.sqrt(K * M))
    wd = W0 * np.sqrt(1 - zeta ** 2)
    a = c * V / K                                  # x(0) = 0
    b = (zeta * W0 * a - V) / wd                   # x'(0) = 0
    x = V * t - c * V / K + np.exp(-zeta * W0 * t) * (a * np.cos(wd * t) + b * np.sin(wd * t))
    return x, K * (V * t - x)


def exact_pull_maxwell(t, k, c):
    """Spring and dashpot in series pulled at V: f = c V (1 - exp(-k t / c))."""
    return c * V * (1 - np.exp(-k * t / c))


# ----------------------------------------------------------------------------- tests
def test_constant_velocity_drive_on_mass():
    """The drive imposes s = s0 + v t on the bit exactly, and needs no force (the
    bit does not accelerate)."""
    s0, t_end = 0.05, 0.8
    res = vl.simulate(build_driven_mass(vl.ConstantVelocityDrive("drive", v=V, s0=s0)), t_end,
                      rtol=RTOL, atol=1e-14)
    assert_trajectory(res["bit.s"], s0 + V * res.t, V * t_end)
    assert_trajectory(res["bit.v"], np.full(res.t.shape, V), V)
    assert_trajectory(res["drive.flange.f"], np.zeros(res.t.shape), M * V)


def test_drive_velocity_override():
    """params={"drive.v": ...} changes the imposed velocity at run time."""
    v2, t_end = -0.4, 0.5
    model = build_driven_mass(vl.ConstantVelocityDrive("drive", v=V))
    res = vl.simulate(model, t_end, params={"drive.v": v2}, rtol=RTOL, atol=1e-14)
    assert_trajectory(res["bit.s"], v2 * res.t, abs(v2) * t_end)


def test_prescribed_position_on_mass_needs_inertial_force():
    """Prescribed s = A sin(W t): the bit follows it and the drive's flange takes
    -m a = m A W^2 sin(W t) (the drive must push the bit with m a)."""
    A, om, t_end = 0.01, 30.0, 0.5
    drive = vl.PrescribedPosition("drive", position=A * sp.sin(om * vl.t))
    res = vl.simulate(build_driven_mass(drive), t_end, rtol=RTOL, atol=1e-12 * A)
    t = res.t
    assert_trajectory(res["bit.s"], A * np.sin(om * t), A)
    assert_trajectory(res["bit.v"], A * om * np.cos(om * t), A * om)
    assert_trajectory(res["drive.flange.f"], M * A * om ** 2 * np.sin(om * t), M * A * om ** 2)


def test_drive_pulls_mass_through_spring():
    """Undamped: the bit oscillates about the drive's motion, x = V t - V/w sin(w t);
    with no damping there is no steady force, the spring force k V/w sin(w t)
    swings between tension and compression."""
    t_end = 3 * 2 * np.pi / W0
    res = vl.simulate(build_pull_through_spring(), t_end, rtol=RTOL, atol=1e-12 * V / W0)
    x, f = exact_pull_undamped(res.t)
    assert_trajectory(res["bit.s"], x, V * t_end)
    assert_trajectory(res["spring.f"], f, K * V / W0)


def test_drive_pulls_damped_mass_through_spring_steady_force():
    """With a dashpot c from ground to the bit the spring force is exact over the
    whole run and settles at the steady value c V."""
    c = 2 * 0.5 * np.sqrt(K * M)            # zeta = 0.5
    t_end = 1.0                              # 10 time constants 1/(zeta w)
    res = vl.simulate(build_pull_through_spring(c), t_end, rtol=RTOL, atol=1e-12 * c * V / K)
    x, f = exact_pull_damped(res.t, c)
    assert_trajectory(res["bit.s"], x, V * t_end)
    assert_trajectory(res["spring.f"], f, c * V)
    assert res.final("spring.f") == pytest.approx(c * V, rel=1e-4)     # steady: c V
    assert_trajectory(res["dashpot.f"], c * res["bit.v"], c * V)


def test_drive_pulls_spring_dashpot_in_series():
    """Massless Maxwell element pulled at constant speed: f = c V (1 - exp(-k t/c)),
    steady spring force c V; the dashpot's stretch grows as V t - f/k.  (The
    dashpot's own force output is checked in test_rheology.py.)"""
    k, c = 1000.0, 20.0
    t_end = 10 * c / k
    res = vl.simulate(build_pull_spring_dashpot(k, c), t_end, rtol=RTOL, atol=1e-14)
    f = exact_pull_maxwell(res.t, k, c)
    assert_trajectory(res["spring.f"], f, c * V)
    assert_trajectory(res["spring.s_rel"], f / k, c * V / k)
    assert_trajectory(res["dashpot.s_rel"], V * res.t - f / k, V * t_end)
    assert res.final("spring.f") == pytest.approx(c * V, rel=1e-4)
