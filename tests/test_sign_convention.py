"""The sign convention of ports.py, checked on whole trajectories.

``flange.f`` is the cut force *into* the flange, positive in +x (Modelica): a
force source with F > 0 pushes what it drives in +x, a stretched spring has
tension ``f > 0`` and pulls its ends together, an extending dashpot resists
with tension ``f > 0``, and a support takes the reaction.
"""

import numpy as np
import pytest

import vibrolib as vl

RTOL = 1e-12   # solver relative tolerance (see test_oscillators.py for the choice)
TOL = 1e-9   # relative to the scale of each compared signal

M = 4.0      # kg


def assert_trajectory(actual, expected, scale):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def build_pushed_mass(source):
    """A free mass with a force source on its flange_a."""
    bit = vl.Mass("bit", m=M)
    return vl.assemble(vl.System("pushed", components=[bit, source],
                                 connections=[vl.connect(source.flange, bit.flange_a)]))


def build_spring_on_mass(k):
    """rock (s = 0) | spring | bit: the spring's stretch is the bit's position."""
    bit, spring, rock = vl.Mass("bit", m=M), vl.Spring("spring", k=k), vl.Fixed("rock")
    return vl.assemble(vl.System("tether", components=[bit, spring, rock],
                                 connections=[vl.connect(rock.flange, spring.flange_a),
                                              vl.connect(spring.flange_b, bit.flange_a)]))


def build_dashpot_on_mass(c):
    """rock | dashpot | bit: a mass sliding away from the rock is braked."""
    bit, dashpot, rock = vl.Mass("bit", m=M), vl.Dashpot("dashpot", c=c), vl.Fixed("rock")
    return vl.assemble(vl.System("brake", components=[bit, dashpot, rock],
                                 connections=[vl.connect(rock.flange, dashpot.flange_a),
                                              vl.connect(dashpot.flange_b, bit.flange_a)]))


# ----------------------------------------------------------------------------- exact
def exact_constant_force(t, F, s0, v0):
    """x = s0 + v0 t + F t^2 / (2 m)."""
    return s0 + v0 * t + F * t ** 2 / (2 * M), v0 + F * t / M


def exact_ramp_force(t, rate):
    """F = rate t from rest: x = rate t^3 / (6 m)."""
    return rate * t ** 3 / (6 * M)


def exact_braked(t, c, v0):
    """m v' = -c v: v = v0 exp(-c t / m), x = v0 m / c (1 - exp(-c t / m))."""
    e = np.exp(-c * t / M)
    return M * v0 / c * (1 - e), v0 * e


# ----------------------------------------------------------------------------- tests
@pytest.mark.parametrize("F", [5.0, -5.0])
def test_constant_force_moves_mass_in_its_direction(F):
    """A Force F on a free mass: x = s0 + v0 t + F t^2/(2m); F > 0 moves it in +x,
    F < 0 in -x; the mass's flange receives +F and the source's flange -F."""
    s0, v0, t_end = 0.1, 0.0, 0.5
    model = build_pushed_mass(vl.Force("push", F=F))
    res = vl.simulate(model, t_end, init={"bit.s": s0, "bit.v": v0}, rtol=RTOL, atol=1e-14)
    x, v = exact_constant_force(res.t, F, s0, v0)
    scale = abs(F) * t_end ** 2 / (2 * M)
    assert np.sign(res.final("bit.s") - s0) == np.sign(F)
    assert_trajectory(res["bit.s"], x, scale)
    assert_trajectory(res["bit.v"], v, abs(F) * t_end / M)
    assert_trajectory(res["bit.flange_a.f"], np.full(res.t.shape, F), abs(F))
    assert_trajectory(res["push.flange.f"], np.full(res.t.shape, -F), abs(F))


def test_force_parameter_override_at_run_time():
    """The same model run with params={"push.F": -F}: the motion reverses exactly."""
    F, t_end = 2.0, 0.5
    model = build_pushed_mass(vl.Force("push", F=F))
    res = vl.simulate(model, t_end, params={"push.F": -F}, rtol=RTOL, atol=1e-14)
    x, _ = exact_constant_force(res.t, -F, 0.0, 0.0)
    assert_trajectory(res["bit.s"], x, F * t_end ** 2 / (2 * M))


def test_prescribed_force_of_time():
    """PrescribedForce with force = rate * t pushes in +x: x = rate t^3 / (6 m)."""
    rate, t_end = 3.0, 0.5
    model = build_pushed_mass(vl.PrescribedForce("push", force=rate * vl.t))
    res = vl.simulate(model, t_end, rtol=RTOL, atol=1e-14)
    assert_trajectory(res["bit.s"], exact_ramp_force(res.t, rate), rate * t_end ** 3 / (6 * M))


def test_stretched_spring_is_in_tension_and_pulls_back():
    """A bit released at x0 > 0 from a spring anchored at 0: spring.f = k x (tension
    while stretched), the spring pulls the bit with -k x and the rock with +k x,
    so the bit first moves towards the rock."""
    k, x0 = 400.0, 0.02
    w = np.sqrt(k / M)
    res = vl.simulate(build_spring_on_mass(k), np.pi / w, init={"bit.s": x0}, rtol=RTOL,
                      atol=1e-12 * x0)
    x = x0 * np.cos(w * res.t)
    fscale = k * x0
    assert res["bit.v"][1] < 0                      # pulled back towards the rock
    assert res["spring.f"][0] == pytest.approx(k * x0, rel=1e-12)
    assert_trajectory(res["bit.s"], x, x0)
    assert_trajectory(res["spring.s_rel"], x, x0)
    assert_trajectory(res["spring.f"], k * x, fscale)
    assert_trajectory(res["spring.flange_b.f"], k * x, fscale)
    assert_trajectory(res["bit.flange_a.f"], -k * x, fscale)
    assert_trajectory(res["rock.flange.f"], k * x, fscale)


def test_extending_dashpot_resists_in_tension():
    """A bit sliding away from the rock at v0 > 0 through a dashpot: dashpot.f = c v > 0
    (tension), the bit is braked exponentially, x = m v0/c (1 - exp(-c t/m))."""
    c, v0, t_end = 8.0, 0.3, 1.5
    res = vl.simulate(build_dashpot_on_mass(c), t_end, init={"bit.v": v0}, rtol=RTOL,
                      atol=1e-12 * M * v0 / c)
    x, v = exact_braked(res.t, c, v0)
    assert np.all(res["dashpot.f"] > 0)
    assert_trajectory(res["bit.s"], x, M * v0 / c)
    assert_trajectory(res["bit.v"], v, v0)
    assert_trajectory(res["dashpot.f"], c * v, c * v0)
    assert_trajectory(res["bit.flange_a.f"], -c * v, c * v0)
