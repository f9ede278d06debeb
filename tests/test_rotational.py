"""The rotational domain against closed forms: an inertia under a constant torque, a
torsional oscillator's period, a gear's speed and torque ratio and its power
balance, the breakaway instant of a rotational friction pulled through a torsion
spring, a motor torque through a rack and pinion accelerating a mass (derived
below), and the port errors between domains.
"""

import math

import numpy as np
import pytest

import vibrolib as vl

pytestmark = pytest.mark.filterwarnings("error::vibrolib.DefaultParameterWarning")
RTOL, ATOL = 1e-10, 1e-12


def system(components, connections):
    return vl.assemble(vl.System("net", components=components, connections=connections))


def test_inertia_under_constant_torque():
    """J w' = T: w = T t / J, phi = T t^2 / (2 J)."""
    J, T = 0.5, 2.0
    rotor, motor = vl.Inertia("rotor", J=J), vl.Torque("motor", tau=T)
    res = vl.simulate(system([rotor, motor], [vl.connect(motor.flange, rotor.flange_a)]), 2.0,
                      rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(res["rotor.w"], T * res.t / J, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["rotor.phi"], T * res.t ** 2 / (2 * J), rtol=0, atol=1e-9)
    assert res.final("rotor.flange_a.tau") == pytest.approx(T, rel=1e-12)


def test_torsional_oscillator_period():
    """Inertia J on a torsion spring k to ground, released from phi0: phi = phi0 cos(w t),
    period 2 pi sqrt(J / k); with a damper c the decay is exp(-c t / 2J)."""
    J, k, c, phi0 = 0.2, 80.0, 0.4, 0.3
    ground, spring = vl.RotFixed("ground"), vl.RotSpring("spring", k=k)
    damper, rotor = vl.RotDamper("damper", c=c), vl.Inertia("rotor", J=J)
    res = vl.simulate(system([ground, spring, damper, rotor],
                             [vl.connect(ground.flange, spring.flange_a, damper.flange_a),
                              vl.connect(spring.flange_b, damper.flange_b, rotor.flange_a)]),
                      1.0, init={"rotor.phi": phi0, "rotor.w": 0.0}, rtol=RTOL, atol=ATOL)
    a = c / (2 * J)
    wd = math.sqrt(k / J - a * a)
    exact = phi0 * np.exp(-a * res.t) * (np.cos(wd * res.t) + a / wd * np.sin(wd * res.t))
    np.testing.assert_allclose(res["rotor.phi"], exact, rtol=0, atol=1e-8)
    # zero crossings of the velocity: half the damped period 2 pi / wd apart
    w = res["rotor.w"]
    down = np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))
    times = [np.interp(0.0, w[i:i + 2], res.t[i:i + 2]) for i in down]
    assert np.diff(times) == pytest.approx(2 * math.pi / wd, rel=1e-6)


def test_ideal_gear_ratio_and_power_balance():
    """Torque T on J1 -> gear (ratio r = w_a / w_b) -> J2: the effective inertia at a is
    J1 + J2 / r^2, so w_a = T t / (J1 + J2 / r^2), w_b = w_a / r, and the output torque
    is r times the input torque; no power is lost."""
    J1, J2, r, T = 0.1, 2.0, 4.0, 3.0
    motor, j1 = vl.Torque("motor", tau=T), vl.Inertia("j1", J=J1)
    gear, j2 = vl.IdealGear("gear", ratio=r), vl.Inertia("j2", J=J2)
    res = vl.simulate(system([motor, j1, gear, j2],
                             [vl.connect(motor.flange, j1.flange_a),
                              vl.connect(j1.flange_b, gear.flange_a),
                              vl.connect(gear.flange_b, j2.flange_a)]), 1.0,
                      rtol=RTOL, atol=ATOL)
    wa = T * res.t / (J1 + J2 / r ** 2)
    np.testing.assert_allclose(res["j1.w"], wa, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["j2.w"], wa / r, rtol=0, atol=1e-9)
    tau_a, tau_b = res["gear.flange_a.tau"], res["gear.flange_b.tau"]
    np.testing.assert_allclose(tau_b, -r * tau_a, rtol=1e-12)
    np.testing.assert_allclose(tau_a * res["j1.w"] + tau_b * res["j2.w"], 0.0, rtol=0,
                               atol=1e-9)
    assert tau_a[-1] == pytest.approx(T * (J2 / r ** 2) / (J1 + J2 / r ** 2), rel=1e-9)


def test_rotational_stick_slip_breakaway_time():
    """ConstantSpeed w0 -> torsion spring k -> rotor J on a friction to ground: stuck
    until the spring torque k w0 t reaches Ts, at t = Ts / (k w0); then slips
    (Coulomb Tk): phi'' = (k (w0 t - phi) - Tk) / J, the closed form of a driven
    oscillator, until w_rel returns to 0."""
    J, k, w0, Ts, Tk = 0.01, 5.0, 0.4, 1.0, 0.6
    drive, spring = vl.ConstantSpeed("drive", w=w0), vl.RotSpring("spring", k=k)
    rotor, ground = vl.Inertia("rotor", J=J), vl.RotFixed("ground")
    clutch = vl.RotFriction("clutch", Ts=Ts, Tk=Tk, law="coulomb")
    t_b = Ts / (k * w0)
    # slip: with u = phi - w0 t + Tk / k, u'' + (k/J) u = 0, u(t_b) = (Tk - Ts)/k,
    # u'(t_b) = -w0 (the rotor at rest), and w = w0 + u'; it stops when w = 0
    from scipy.optimize import brentq
    om = math.sqrt(k / J)
    u0, du0 = (Tk - Ts) / k, -w0
    s_stop = brentq(lambda s: w0 + du0 * math.cos(om * s) - u0 * om * math.sin(om * s),
                    1e-6, 2 * math.pi / om - 1e-9)
    s = np.linspace(0, s_stop, 52)[1:-1]
    res = vl.simulate(system([drive, spring, rotor, ground, clutch],
                             [vl.connect(drive.flange, spring.flange_b),
                              vl.connect(spring.flange_a, rotor.flange_b),
                              vl.connect(rotor.flange_a, clutch.flange_a),
                              vl.connect(clutch.flange_b, ground.flange)]),
                      t_b + 0.2, rtol=RTOL, atol=ATOL, t_eval=t_b + s)
    first = res.events[0]
    assert (first.guard, first.mode_before, first.mode_after) == ("breakaway", "stuck",
                                                                  "slip_pos")
    assert first.t == pytest.approx(t_b, rel=1e-9)
    t_stop = next(e.t for e in res.events if e.guard == "stop")
    w_exact = w0 + (-u0 * om * np.sin(om * s) + du0 * np.cos(om * s))
    on_grid = np.isin(res.t, t_b + s)
    np.testing.assert_allclose(res["rotor.w"][on_grid], w_exact, rtol=0, atol=1e-7 * w0)
    assert t_stop - t_b == pytest.approx(s_stop, rel=1e-7)


def test_motor_torque_through_a_rack_and_pinion_accelerates_a_mass():
    """Torque T on a pinion J, IdealGearR2T(ratio) to a mass m: phi = ratio s; the
    virtual work of the torque, T dphi = T ratio ds, against the kinetic energy
    (J ratio^2 + m) v^2 / 2 gives a = T ratio / (J ratio^2 + m); the rack force on
    the mass is m a, so the rack's cut force is -m a and ratio tau_R + f_T = 0 makes
    the torque into the pinion flange of the gear m a / ratio."""
    J, m, ratio, T = 0.02, 3.0, 25.0, 1.5
    motor, pinion = vl.Torque("motor", tau=T), vl.Inertia("pinion", J=J)
    rack, mass = vl.IdealGearR2T("rack", ratio=ratio), vl.Mass("mass", m=m)
    res = vl.simulate(system([motor, pinion, rack, mass],
                             [vl.connect(motor.flange, pinion.flange_a),
                              vl.connect(pinion.flange_b, rack.flangeR),
                              vl.connect(rack.flangeT, mass.flange_a)]), 1.0,
                      rtol=RTOL, atol=ATOL)
    a = T * ratio / (J * ratio ** 2 + m)
    np.testing.assert_allclose(res["mass.v"], a * res.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["pinion.phi"], ratio * res["mass.s"], rtol=0, atol=1e-9)
    assert res.final("mass.flange_a.f") == pytest.approx(m * a, rel=1e-9)
    assert res.final("rack.flangeR.tau") == pytest.approx(m * a / ratio, rel=1e-9)


def test_rotational_and_translational_flanges_cannot_be_joined():
    rotor, mass = vl.Inertia("rotor", J=1.0), vl.Mass("mass", m=1.0)
    with pytest.raises(vl.PortError, match=r"joins incompatible ports: rotor\.flange_a "
                                           r"\(RotFlange, rotational\), mass\.flange_a \(Flange,"
                                           r" translational\).*IdealGearR2T"):
        vl.connect(rotor.flange_a, mass.flange_a)


def test_bad_ratio_and_inertia():
    with pytest.raises(vl.ParameterError, match=r"IdealGear 'gear': parameter ratio = 0 is "
                                                r"not valid"):
        vl.IdealGear("gear", ratio=0.0)
    with pytest.raises(vl.ParameterError, match=r"Inertia 'rotor': parameter J = 0 .*> 0"):
        vl.Inertia("rotor", J=0.0)
    with pytest.raises(vl.ParameterError, match=r"RotFriction 'c': parameter Tk = 2 N m "
                                                r"exceeds Ts = 1 N m"):
        vl.RotFriction("c", Ts=1.0, Tk=2.0, w_s=0.1)


def test_rotational_composite_exposes_its_flanges():
    """A shaft (two inertias and a torsion spring) as a Composite with exposed
    RotFlange ports: the exposed names alias the inner variables, and under a torque T
    the centre of inertia accelerates at T / (J1 + J2)."""
    j1, j2 = vl.Inertia("j1", J=0.3), vl.Inertia("j2", J=0.7)
    spring = vl.RotSpring("spring", k=1e3)
    shaft = vl.Composite("shaft", components=[j1, spring, j2],
                         connections=[vl.connect(j1.flange_b, spring.flange_a),
                                      vl.connect(spring.flange_b, j2.flange_a)],
                         ports={"flange_a": j1.flange_a, "flange_b": j2.flange_b})
    motor = vl.Torque("motor", tau=2.0)
    res = vl.simulate(system([shaft, motor], [vl.connect(motor.flange, shaft.flange_a)]), 0.5,
                      rtol=RTOL, atol=ATOL)
    centre = (0.3 * res["shaft.j1.w"] + 0.7 * res["shaft.j2.w"]) / 1.0
    np.testing.assert_allclose(centre, 2.0 * res.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["shaft.flange_a.phi"], res["shaft.j1.phi"], rtol=0, atol=0)
    assert res.final("shaft.flange_a.tau") == pytest.approx(2.0, rel=1e-12)
