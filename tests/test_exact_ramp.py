"""solver="exact" with forcing polynomial in t (a drive's ramp v t), and scene B.

References, each with its tolerance:

* the split of the forcing: ``a t^j`` terms found with their powers; ``t sin(w t)``
  and ``exp(t)`` still refused, naming the component and the equation;
* a mass on a spring pulled by a ConstantVelocityDrive, from rest:
  ``x = v t - (v / w) sin(w t)``, 1e-12 of the amplitude ``v / w``;
* a mass on a spring under a cubic force ``c t^3`` (degree 3 of the chain):
  ``x = c / (m w^2) (t^3 - 6 t / w^2) + 6 c / (m w^5) sin(w t)``, 1e-11 relative;
* stick-slip of a drive-spring-block on Coulomb friction (Fs > Fk): breakaway at
  ``Fs / (k v)``, slip of ``(pi + 2 phi) / w`` with ``tan phi = v k / (w (Fs - Fk))``,
  stick of ``2 (Fs - Fk) / (k v)``; event times to 1e-10 s over 5 cycles;
* a free mass under a ramp force, its cubic motion rising above a stop and falling
  back between two grid points: the touch at the cubic's root, 1e-10 s;
* 1000 s of the ramp: the mass within 1e-13 of v t of the closed form;
* the stick-slip started at t0 = 1e3 s and 1e6 s (the ramp's value v t large): event
  times within 16 rounding units of t and of v t / v (positions are absolute, so
  the spring's stretch carries the rounding of v t), the drive's position v t to
  4 rounding units;
* scene B (rigid, coupled) refused: its friction law's slip modes are non-linear;
* scene B with the friction law set to Coulomb (linear in every mode) against IDA
  at rtol 1e-12, atol 1e-14: the same event sequence, event times to 1e-10 s,
  states on a grid to 1e-7 of each variable's range (measured: 4e-12 s and 6e-9;
  IDA at rtol 1e-10 with the scene's atol differs by 7e-10 s and 5e-7, its own
  error: the difference shrinks with IDA's tolerance, not with the exact solver's).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import vibrolib as vl
from vibrolib.assembly.linear import split_forcing
from vibrolib.scenes import CoupledSelfExcited, RigidSelfExcited, model_for, run

EXACT = dict(solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0)


def spring_mass(source, m=2.0, k=800.0, drive_end=False):
    """A mass on a spring; ``source`` acts on the mass, or moves the spring's far end."""
    mass = vl.Mass("mass", m=m)
    spring = vl.Spring("spring", k=k)
    comps = [mass, spring, source]
    if drive_end:
        links = [vl.connect(source.flange, spring.flange_a),
                 vl.connect(spring.flange_b, mass.flange_a)]
    else:
        wall = vl.Fixed("wall")
        comps.append(wall)
        links = [vl.connect(mass.flange_b, spring.flange_a, source.flange),
                 vl.connect(spring.flange_b, wall.flange)]
    return vl.assemble(vl.System("spring_mass", components=comps, connections=links))


# ------------------------------------------------------------------------- the split
def test_split_finds_powers_of_t():
    a, b, w = sp.symbols("a b w")
    const, sines, sweeps, polys = split_forcing(5 + a * vl.t + 2 * b * vl.t ** 3
                                                + a * sp.sin(w * vl.t), "here")
    assert const == 5
    assert sorted(polys, key=lambda q: q[1]) == [(a, 1), (2 * b, 3)]
    assert sines == [(a, w, 0)] and sweeps == []


@pytest.mark.parametrize("force", [vl.t * sp.sin(3 * vl.t), sp.exp(-vl.t)])
def test_non_polynomial_forcing_still_refused(force):
    model = spring_mass(vl.PrescribedForce("push", force=force))
    with pytest.raises(vl.ParameterError, match=r"solver='exact' cannot integrate .*push.*"
                       r"not a constant, a polynomial, a sine or a linear sweep in t.*"
                       r"use solver='ida'"):
        vl.simulate(model, 0.1, solver="exact")


# ------------------------------------------------------------------------- closed forms
def test_drive_pulls_spring_mass():
    m, k, v = 2.0, 800.0, 0.3
    w = math.sqrt(k / m)
    model = spring_mass(vl.ConstantVelocityDrive("drive", v=v), m, k, drive_end=True)
    times = np.linspace(0.0, 3.0, 301)
    res = vl.simulate(model, 3.0, init={"mass.s": 0.0, "mass.v": 0.0}, t_eval=times,
                      **EXACT)
    assert res.success, res.message
    want = v * times - v / w * np.sin(w * times)
    np.testing.assert_allclose(res["mass.s"], want, rtol=0, atol=1e-12 * v / w)
    np.testing.assert_allclose(res["mass.v"], v - v * np.cos(w * times), rtol=0,
                               atol=1e-12 * v)
    # the drive's position is the ramp itself
    np.testing.assert_allclose(res["drive.flange.s"], v * times, rtol=0,
                               atol=4 * np.spacing(v * 3.0))


def test_cubic_force():
    m, k, c = 2.0, 800.0, 7.0
    w = math.sqrt(k / m)
    model = spring_mass(vl.PrescribedForce("push", force=c * vl.t ** 3), m, k)
    times = np.linspace(0.0, 2.0, 201)
    res = vl.simulate(model, 2.0, init={"mass.s": 0.0, "mass.v": 0.0}, t_eval=times,
                      **EXACT)
    assert res.success, res.message
    want = (c / (m * w ** 2) * (times ** 3 - 6 * times / w ** 2)
            + 6 * c / (m * w ** 5) * np.sin(w * times))
    np.testing.assert_allclose(res["mass.s"], want, rtol=1e-11,
                               atol=1e-11 * float(np.abs(want).max()))


# ---------------------------------------------------------------- Coulomb stick-slip
M, K, V, FS, FK = 2.0, 800.0, 0.05, 10.0, 6.0


def stick_slip():
    drive = vl.ConstantVelocityDrive("drive", v=V)
    spring = vl.Spring("spring", k=K)
    block = vl.Mass("block", m=M)
    pad = vl.DryFriction("pad", Fs=FS, Fk=FK, law="coulomb")
    ground = vl.Fixed("ground")
    return vl.assemble(vl.System("stick_slip", components=[drive, spring, block, pad, ground],
                                 connections=[
        vl.connect(drive.flange, spring.flange_a),
        vl.connect(spring.flange_b, block.flange_a, pad.flange_a),
        vl.connect(pad.flange_b, ground.flange)]))


def stick_slip_times(cycles):
    """Breakaway and stop instants (from a relaxed spring, at rest) in closed form."""
    w, dF = math.sqrt(K / M), FS - FK
    phi = math.atan2(V / w, dF / K)       # e(tau) = dF/k cos(w tau) + v/w sin(w tau)
    t_slip = (math.pi + 2 * phi) / w
    period = 2 * dF / (K * V) + t_slip
    t_b = FS / (K * V)
    out = []
    for n in range(cycles):
        out += [("breakaway", t_b + n * period), ("stop", t_b + n * period + t_slip)]
    return out


@pytest.fixture(scope="module")
def stick_slip_model():
    return stick_slip()


def stick_slip_run(model, t0, cycles, **tol):
    want = stick_slip_times(cycles)
    t_end = t0 + want[-1][1] + 0.5 * (want[2][1] - want[1][1])
    res = vl.simulate(model, t_end, t_start=t0, init={"block.s": V * t0, "block.v": 0.0},
                      t_eval=np.linspace(t0, t_end, 101), **{**EXACT, **tol})
    assert res.success, res.message
    got = [(e.guard, e.t - t0) for e in res.events if e.component == "pad"]
    assert [g for g, _ in got] == [g for g, _ in want]
    return res, np.array([x for _, x in got]), np.array([x for _, x in want])


def test_coulomb_stick_slip_closed_form(stick_slip_model):
    res, got, want = stick_slip_run(stick_slip_model, 0.0, 5)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)


@pytest.mark.parametrize("t0, atol", [(1e3, 1e-14), (1e6, 1e-8)])
def test_stick_slip_late_start(stick_slip_model, t0, atol):
    """Started at a large t0, where the ramp's value v t0 is large: event times are
    within a few rounding units of the instant t0 + tau, the drive's position is v t
    to rounding.  (At 1e6 s the stop instant's rounding, 1.2e-10 s, leaves a
    velocity of 2e-10 m/s in the stuck mode; atol 1e-8 puts it inside the band.)"""
    res, got, want = stick_slip_run(stick_slip_model, t0, 3, atol=atol)
    np.testing.assert_allclose(got, want, rtol=0,
                               atol=16 * (np.spacing(t0) + np.spacing(V * t0) / V))
    s = res["drive.flange.s"]
    np.testing.assert_allclose(s, V * res.t, rtol=0, atol=4 * np.spacing(V * res.t[-1]))


# --------------------------------------------------------------------------- scene B
@pytest.mark.parametrize("variant", [RigidSelfExcited, CoupledSelfExcited])
def test_scene_b_refused_for_its_friction_law(variant):
    """The drive's ramp passes now; what is left is the falling friction law."""
    model = model_for(variant, {"f": 15})
    with pytest.raises(vl.ParameterError, match=r"DryFriction 'friction': mode 'slip_pos' "
                       r"equation 1: .*exp\(-friction.v/v_s\).*not linear in friction.v"):
        run(model, 0.2, solver="exact")


SCENE_B_STATES = ("bit_x.s", "bit_x.v", "striker.s", "striker.v", "friction.f", "contact.F")


@pytest.mark.parametrize("variant", [RigidSelfExcited, CoupledSelfExcited])
def test_scene_b_coulomb_against_ida(variant):
    # Coulomb friction makes every mode linear: a test network, not the paper's (SCENES.md:
    # with Coulomb friction the machine loses its stick-slip in the long run)
    model = vl.assemble(variant("self_excited", f=15, friction_law="coulomb"))
    grid = np.linspace(0.0, 0.5, 501)
    ex = run(model, 0.5, rtol=1e-12, solver="exact", t_eval=grid)
    ida = run(model, 0.5, rtol=1e-12, atol=1e-14, solver="ida", t_eval=grid)
    assert ex.success and ida.success
    assert [(e.component, e.guard) for e in ex.events] == \
        [(e.component, e.guard) for e in ida.events]
    assert sum(e.guard == "touch" for e in ex.events) >= 2
    np.testing.assert_allclose([e.t for e in ex.events], [e.t for e in ida.events],
                               rtol=0, atol=1e-10)
    names = SCENE_B_STATES
    if variant is CoupledSelfExcited:
        names += ("bit_z.s", "medium.plug.s")
    for name in names:
        span = float(np.ptp(ida[name]))
        np.testing.assert_allclose(ex[name], ida[name], rtol=0, atol=1e-7 * span,
                                   err_msg=name)


def test_ramp_crossing_between_grid_points():
    """A free mass under the ramp force 12 - 6 t: ``x = -t^3 + 6 t^2 - 9 t + 2``, falling
    to a minimum at t = 1 and rising to a maximum at t = 3 above a stop at x = 1: both
    extrema lie between two points of a grid set by no eigenvalue (the mode has none
    but zero), the rate is negative at both ends.  The touch is at the cubic's root."""
    mass = vl.Mass("mass", m=1.0)
    push = vl.PrescribedForce("push", force=12.0 - 6.0 * vl.t)
    wall = vl.Fixed("wall")
    stop = vl.KelvinVoigtContact("stop", k=1e3, c=0.0, g=1.0, law="linear")
    model = vl.assemble(vl.System("cubic", components=[mass, push, wall, stop], connections=[
        vl.connect(mass.flange_b, push.flange, stop.flange_a),
        vl.connect(stop.flange_b, wall.flange)]))
    t0 = 0.5
    res = vl.simulate(model, 20.5, t_start=t0, init={
        "mass.s": -t0 ** 3 + 6 * t0 ** 2 - 9 * t0 + 2, "mass.v": -3 * t0 ** 2 + 12 * t0 - 9},
        **EXACT)
    assert res.success, res.message
    touch = [e.t for e in res.events if e.guard == "touch"]
    roots = np.roots([-1.0, 6.0, -9.0, 2.0 - 1.0])
    want = min(r.real for r in roots if abs(r.imag) < 1e-12 and 1.0 < r.real < 3.0)
    assert touch and touch[0] == pytest.approx(want, abs=1e-10)


def test_long_ramp_keeps_its_accuracy():
    """1000 s of the drive pulling the spring-mass (12 700 periods, v t = 300 m): the
    drive's position is v t to rounding, the mass's the closed form to 1e-13 of v t
    (positions are absolute: what accumulates is the rounding of a state of 300 m over
    64 000 grid steps; measured 3e-15)."""
    m, k, v, T = 2.0, 800.0, 0.3, 1e3
    w = math.sqrt(k / m)
    model = spring_mass(vl.ConstantVelocityDrive("drive", v=v), m, k, drive_end=True)
    res = vl.simulate(model, T, init={"mass.s": 0.0, "mass.v": 0.0},
                      t_eval=np.linspace(T - 1.0, T, 101), **EXACT)
    assert res.success, res.message
    late = res.t >= T - 1.0
    t_late = res.t[late]
    assert t_late.size == 101
    want = v * t_late - v / w * np.sin(w * t_late)
    np.testing.assert_allclose(res["mass.s"][late], want, rtol=0, atol=1e-13 * v * T)
    np.testing.assert_allclose(res["drive.flange.s"][late], v * t_late, rtol=0,
                               atol=4 * np.spacing(v * T))


def test_ramp_and_sweep_together_against_ida():
    """A drive's ramp and a swept force on one mass that hits a stop: the generators
    of both (the ramp's Jordan chain, the sweep's Taylor path) in one mode; every
    touch and separation as IDA at rtol 1e-12 finds them (its own error ~1e-10 s)."""
    drive = vl.ConstantVelocityDrive("drive", v=0.02)
    spring, bit = vl.Spring("spring", k=400.0), vl.Mass("bit", m=1.0)
    damper = vl.Dashpot("damper", c=2.0)
    sweep = vl.SweptSine("sweep", F0=2.0, f0=2.0, rate=4.0)
    stop = vl.KelvinVoigtContact("stop", k=1e5, c=20.0, g=0.03, law="linear")
    wall, ground = vl.Fixed("wall"), vl.Fixed("ground")
    model = vl.assemble(vl.System(
        "ramp_sweep", components=[drive, spring, bit, damper, sweep, stop, wall, ground],
        connections=[vl.connect(drive.flange, spring.flange_a),
                     vl.connect(spring.flange_b, bit.flange_a, sweep.flange,
                                damper.flange_a, stop.flange_a),
                     vl.connect(damper.flange_b, ground.flange),
                     vl.connect(stop.flange_b, wall.flange)]))
    grid = np.linspace(0.0, 3.0, 601)
    ex = vl.simulate(model, 3.0, solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0,
                     t_eval=grid)
    with pytest.warns(vl.PrecisionWarning):
        ida = vl.simulate(model, 3.0, solver="ida", rtol=1e-12, atol=1e-14, t_eval=grid)
    assert [e.guard for e in ex.events] == [e.guard for e in ida.events]
    assert sum(e.guard == "touch" for e in ex.events) >= 10
    np.testing.assert_allclose([e.t for e in ex.events], [e.t for e in ida.events],
                               rtol=0, atol=5e-9)
    np.testing.assert_allclose(ex["bit.s"], ida["bit.s"], rtol=0, atol=2e-9)
