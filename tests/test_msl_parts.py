"""The parts a Modelica user needs for the Translational examples, each against a
closed form: Mass with a length and Rod; Accelerate, Speed and Move; the signals
Step, Ramp, Pulse and Table (breakpoints as exact time events); the acceleration
sensor and the multi-sensor; linear, quadratic and regularised Coulomb speed forces;
the eddy-current brake with its heat output; dry friction with a table law.

Tolerances: rtol 1e-10 (atol 1e-12) for the runs; values compared at 1e-7 relative
unless stated (the closed forms are exact).
"""

import math

import numpy as np
import pytest

import vibrolib as vl

pytestmark = pytest.mark.filterwarnings("error::vibrolib.DefaultParameterWarning")
RTOL, ATOL = 1e-10, 1e-12


def system(components, connections):
    return vl.assemble(vl.System("net", components=components, connections=connections))


def run(model, t_end, **kw):
    kw.setdefault("rtol", RTOL)
    kw.setdefault("atol", ATOL)
    return vl.simulate(model, t_end, **kw)


def guard_times(res, name=None):
    return [e.t for e in res.events if name is None or e.guard == name]


# ------------------------------------------------------------------- Mass L, Rod
def test_mass_with_length_places_its_flanges_and_oscillates():
    """A wall at 0, a spring k (unstretched), a mass of length L: flange_a.s = s - L/2,
    flange_b.s = s + L/2; released 0.1 m out of equilibrium (s = L/2) it oscillates
    with period 2 pi sqrt(m / k)."""
    m, k, L = 2.0, 50.0, 0.6
    wall, spring, mass = vl.Fixed("wall"), vl.Spring("spring", k=k), vl.Mass("mass", m=m, L=L)
    res = run(system([wall, spring, mass], [vl.connect(wall.flange, spring.flange_a),
                                            vl.connect(spring.flange_b, mass.flange_a)]),
              2.0, init={"mass.s": L / 2 + 0.1, "mass.v": 0.0})
    w = math.sqrt(k / m)
    np.testing.assert_allclose(res["mass.s"], L / 2 + 0.1 * np.cos(w * res.t), rtol=0,
                               atol=1e-8)
    np.testing.assert_allclose(res["mass.flange_a.s"], res["mass.s"] - L / 2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(res["mass.flange_b.s"], res["mass.s"] + L / 2, rtol=0, atol=1e-14)


def test_mass_length_must_be_nonnegative():
    with pytest.raises(vl.ParameterError, match=r"Mass 'mass': parameter L = -1 .*>= 0"):
        vl.Mass("mass", m=1.0, L=-1.0)


def test_rod_transmits_the_force_over_its_length():
    """wall - spring - rod (L) - mass, force F on the mass from rest at s = L (spring
    unstretched): s = L + F/k (1 - cos w t); the rod carries the spring force."""
    m, k, L, F = 1.0, 100.0, 0.5, 3.0
    wall, spring = vl.Fixed("wall"), vl.Spring("spring", k=k)
    rod, mass, push = vl.Rod("rod", L=L), vl.Mass("mass", m=m), vl.Force("push", F=F)
    res = run(system([wall, spring, rod, mass, push],
                     [vl.connect(wall.flange, spring.flange_a),
                      vl.connect(spring.flange_b, rod.flange_a),
                      vl.connect(rod.flange_b, mass.flange_a, push.flange)]),
              1.0, init={"mass.s": L, "mass.v": 0.0})
    w = math.sqrt(k / m)
    np.testing.assert_allclose(res["mass.s"], L + F / k * (1 - np.cos(w * res.t)), rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(res["rod.flange_b.s"] - res["rod.flange_a.s"], L, rtol=0,
                               atol=1e-14)
    np.testing.assert_allclose(res["rod.flange_a.f"], -res["rod.flange_b.f"], rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(res["rod.flange_a.f"], -res["spring.f"], rtol=0, atol=1e-9)


# ------------------------------------------------------------------- motion sources
def test_accelerate_with_a_step_drives_a_mass():
    """a_ref = 2 m/s2 from t = 0.5 s: s = (t - 0.5)^2 after it; the mass needs m a."""
    m = 3.0
    step = vl.Step("step", height=2.0, start_time=0.5)
    acc, mass = vl.Accelerate("acc", a_ref=step.y), vl.Mass("mass", m=m)
    sensor = vl.AccelerationSensor("sensor")
    res = run(system([step, acc, mass, sensor],
                     [vl.connect(acc.flange, mass.flange_a, sensor.flange)]), 1.5)
    assert guard_times(res) == [0.5]
    after = res.t > 0.5
    np.testing.assert_allclose(res["mass.s"], np.where(after, (res.t - 0.5) ** 2, 0.0),
                               rtol=0, atol=1e-9)
    assert res.final("mass.v") == pytest.approx(2.0, rel=1e-9)
    assert res.final("sensor.a") == pytest.approx(2.0, rel=1e-12)
    assert res.final("mass.flange_a.f") == pytest.approx(m * 2.0, rel=1e-12)


def test_speed_with_a_ramp():
    """v_ref: 0 until 1 s, ramp to 1 m/s over 2 s, then 1 m/s; a = 0.5 m/s2 on the
    ramp (exact derivative of the signal), s = (t-1)^2/4, then 1 + (t - 3)."""
    ramp = vl.Ramp("ramp", height=1.0, duration=2.0, start_time=1.0)
    speed, mass = vl.Speed("speed", v_ref=ramp.y), vl.Mass("mass", m=2.0)
    res = run(system([ramp, speed, mass], [vl.connect(speed.flange, mass.flange_a)]), 4.0)
    assert guard_times(res) == [1.0, 3.0]
    t = res.t
    exact = np.where(t <= 1, 0.0, np.where(t <= 3, (t - 1) ** 2 / 4, 1 + (t - 3)))
    np.testing.assert_allclose(res["mass.s"], exact, rtol=0, atol=1e-9)
    i = np.flatnonzero((t > 1.5) & (t < 2.5))
    np.testing.assert_allclose(res["speed.a"][i], 0.5, rtol=1e-12)
    np.testing.assert_allclose(res["mass.flange_a.f"][i], 2.0 * 0.5, rtol=1e-9)


def test_move_follows_an_analytic_position():
    move, mass = vl.Move("move", s_ref=0.2 * vl.t ** 3), vl.Mass("mass", m=1.0)
    res = run(system([move, mass], [vl.connect(move.flange, mass.flange_a)]), 1.0)
    t = res.t
    np.testing.assert_allclose(res["move.v"], 0.6 * t ** 2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["move.a"], 1.2 * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["mass.v"], 0.6 * t ** 2, rtol=0, atol=1e-8)


# ------------------------------------------------------------------- signals
def free_mass_under(signal, m=1.0):
    force = vl.PrescribedForce("force", force=signal.y)
    mass = vl.Mass("mass", m=m)
    return system([signal, force, mass], [vl.connect(force.flange, mass.flange_a)])


def test_table_interpolates_linearly_with_events_at_its_breakpoints():
    """F: 0 -> 2 N over [0, 1], 2 -> -2 N over [1, 3], held at -2 N: v(1) = 1, v(3) = 1,
    v(4) = -1 m/s for 1 kg; the breakpoints are events at exactly 1 s and 3 s."""
    table = vl.Table("table", table=[(0.0, 0.0), (1.0, 2.0), (3.0, -2.0)])
    res = run(free_mass_under(table), 4.0)
    assert guard_times(res) == [1.0, 3.0]
    np.testing.assert_allclose(res["table.y"], table.interpolate(res.t), rtol=0, atol=1e-12)
    t = res.t
    v = np.where(t <= 1, t ** 2, np.where(t <= 3, 1 + 2 * (t - 1) - (t - 1) ** 2,
                                          1 - 2 * (t - 3)))
    np.testing.assert_allclose(res["mass.v"], v, rtol=0, atol=1e-9)


def test_table_linear_extrapolation_and_bad_tables():
    table = vl.Table("table", table=[(1.0, 1.0), (2.0, 3.0)], extrapolation="linear")
    res = run(free_mass_under(table), 3.0)
    np.testing.assert_allclose(res["table.y"], 2 * res.t - 1, rtol=0, atol=1e-12)
    assert guard_times(res) == []         # one straight line: no breakpoint to switch at
    with pytest.raises(vl.ParameterError, match=r"Table 'bad': the times of the table must "
                                                r"be increasing \(a time given twice is a jump"):
        vl.Table("bad", table=[(0, 0), (1, 1), (1, 2), (1, 3), (2, 0)])
    with pytest.raises(vl.ParameterError, match=r"Table 'bad': table must be a list of at "
                                                r"least two finite \(t, y\) points"):
        vl.Table("bad", table=[(0, 0)])


def test_table_with_a_jump():
    """(0, 0), (1, 0), (1, 2), (2, 2): a step of 2 N at 1 s given as a repeated time,
    as Modelica's CombiTimeTable: v = 2 (t - 1) after it; one event at 1 s."""
    table = vl.Table("table", table=[(0, 0), (1, 0), (1, 2), (2, 2)])
    res = run(free_mass_under(table), 2.0)
    assert guard_times(res) == [1.0]
    assert res.final("mass.v") == pytest.approx(2.0, rel=1e-9)
    assert float(table.interpolate(1.0)) == 2.0 and float(table.interpolate(0.999)) == 0.0


def test_pulse_gives_its_impulse():
    """Two pulses of 3 N, width 25 % of 0.4 s, from 0.1 s: v = 2 * 3 * 0.1 = 0.6 m/s."""
    pulse = vl.Pulse("pulse", amplitude=3.0, width=25.0, period=0.4, start_time=0.1, count=2)
    res = run(free_mass_under(pulse), 1.5)
    assert guard_times(res) == pytest.approx([0.1, 0.2, 0.5, 0.6], abs=1e-15)
    assert res.final("mass.v") == pytest.approx(0.6, rel=1e-9)


def test_step_offset_and_height():
    step = vl.Step("step", height=-2.0, offset=1.0, start_time=0.25)
    res = run(free_mass_under(step), 1.0)
    assert res.final("mass.v") == pytest.approx(1.0 * 0.25 - 1.0 * 0.75, rel=1e-9)


# ------------------------------------------------------------------- sensors
def test_multisensor_reads_force_velocity_and_power():
    F, m = 2.0, 4.0
    push, sensor, mass = vl.Force("push", F=F), vl.MultiSensor("sensor"), vl.Mass("mass", m=m)
    acc = vl.AccelerationSensor("acc")
    res = run(system([push, sensor, mass, acc],
                     [vl.connect(push.flange, sensor.flange_a),
                      vl.connect(sensor.flange_b, mass.flange_a, acc.flange)]), 1.0,
              init={"mass.v": 0.5})
    v = 0.5 + F / m * res.t
    np.testing.assert_allclose(res["sensor.v"], v, rtol=1e-10)
    # f = flange_a.f: the push's flange takes -F, so the sensor's flange_a takes +F
    np.testing.assert_allclose(res["sensor.f"], F, rtol=1e-12)
    np.testing.assert_allclose(res["sensor.power"], F * v, rtol=1e-10)
    np.testing.assert_allclose(res["acc.a"], F / m, rtol=1e-10)


# ------------------------------------------------------------------- speed forces
def coasting(force, v0, t_end, m=1.0, **kw):
    mass = vl.Mass("mass", m=m)
    return run(system([mass, force], [vl.connect(mass.flange_a, force.flange)]), t_end,
               init={"mass.v": v0}, **kw)


def test_linear_speed_dependent_force_is_a_viscous_brake():
    """f_nominal = -4 N at 2 m/s, both signs: m v' = -2 v, v = v0 exp(-2 t / m)."""
    res = coasting(vl.LinearSpeedDependentForce("drag", f_nominal=-4.0, v_nominal=2.0,
                                                force_direction=False), -1.5, 2.0, m=2.0)
    np.testing.assert_allclose(res["mass.v"], -1.5 * np.exp(-res.t), rtol=1e-8)


def test_linear_speed_dependent_force_same_direction():
    """force_direction=True, f_nominal = 1 N at 1 m/s on 1 kg moving at -1 m/s:
    v' = |v| (it pushes +x both ways): v = -exp(-t) from -1."""
    res = coasting(vl.LinearSpeedDependentForce("push", f_nominal=1.0, v_nominal=1.0), -1.0,
                   1.0)
    np.testing.assert_allclose(res["mass.v"], -np.exp(-res.t), rtol=1e-8)


def test_quadratic_speed_dependent_force():
    """Drag f_nominal = -2 N at 1 m/s, sign following v: m v' = -2 v |v|,
    v = v0 / (1 + 2 v0 t / m) for v0 > 0."""
    res = coasting(vl.QuadraticSpeedDependentForce("drag", f_nominal=-2.0, v_nominal=1.0,
                                                   force_direction=False), 3.0, 2.0, m=1.5)
    np.testing.assert_allclose(res["mass.v"], 3.0 / (1 + 2 * 3.0 * res.t / 1.5), rtol=1e-8)
    same = coasting(vl.QuadraticSpeedDependentForce("drag", f_nominal=-2.0, v_nominal=1.0),
                    3.0, 0.2)                       # -2 (v/1)^2 brakes while v > 0
    np.testing.assert_allclose(same["mass.v"], 3.0 / (1 + 2 * 3.0 * same.t), rtol=1e-8)


def test_sign_force_linear_regularisation():
    """Coulomb brake Fc = 2 N with a linear ramp below v0 = 0.1 m/s on 1 kg from 1 m/s:
    v = 1 - 2 t until v0 at t1 = 0.45 s, then v = v0 exp(-(Fc / v0)(t - t1))."""
    Fc, v0 = 2.0, 0.1
    res = coasting(vl.SignForce("coulomb", f_nominal=-Fc, v0=v0, reg="linear"), 1.0, 0.6)
    t1 = (1.0 - v0) / Fc
    assert [(e.guard, e.mode_after) for e in res.events] == [("enter", "ramp")]
    assert res.events[0].t == pytest.approx(t1, rel=1e-9)
    t = res.t
    exact = np.where(t <= t1, 1 - Fc * t, v0 * np.exp(-(Fc / v0) * (t - t1)))
    np.testing.assert_allclose(res["mass.v"], exact, rtol=0, atol=1e-8)


@pytest.mark.parametrize("reg, scale", [("exp", 0.02), ("tanh", 1.0)])
def test_sign_force_smooth_regularisations(reg, scale):
    """F = f_nominal tanh(v / (scale v0)) (Modelica's exp form is tanh(v / 0.02 v0))."""
    force = vl.SignForce("sf", f_nominal=-2.0, v0=0.5, reg=reg)
    res = coasting(force, 1.0, 0.3)
    np.testing.assert_allclose(res["sf.F"], -2.0 * np.tanh(res["sf.v"] / (scale * 0.5)),
                               rtol=1e-7)
    np.testing.assert_allclose(res["sf.v"], res["mass.v"], rtol=1e-7)


def test_eddy_current_brake_and_its_heat():
    """m v' = -2 f_n r / (1 + r^2), r = v / v_n: ln r + r^2 / 2 = ln r0 + r0^2 / 2 -
    2 f_n t / (m v_n); the heat lossPower integrates to the kinetic energy lost."""
    from scipy.optimize import brentq
    m, fn, vn, v0 = 2.0, 5.0, 1.0, 3.0
    brake = vl.EddyCurrentForce("brake", f_nominal=fn, v_nominal=vn)
    res = coasting(brake, v0, 1.0, m=m, t_eval=np.linspace(0.0, 1.0, 4001))
    for t in (0.25, 0.5, 1.0):
        rhs = math.log(v0 / vn) + (v0 / vn) ** 2 / 2 - 2 * fn * t / (m * vn)
        r = brentq(lambda r: math.log(r) + r * r / 2 - rhs, 1e-12, 10.0, xtol=1e-15)
        v = float(np.interp(t, res.t, res["mass.v"]))
        assert v == pytest.approx(r * vn, rel=1e-6), t
    lost = 0.5 * m * (v0 ** 2 - res.final("mass.v") ** 2)
    heat = np.trapezoid(res["brake.lossPower"], res.t) if hasattr(np, "trapezoid") \
        else np.trapz(res["brake.lossPower"], res.t)
    assert heat == pytest.approx(lost, rel=1e-4)
    assert res["brake.lossPower"].min() >= 0


# ------------------------------------------------------------------- friction table
def test_dry_friction_table_law_slides_then_sticks():
    """Sliding force F(v) = 1 - 0.5 v (table (0, 1), (1, 0.5)) on m = 1 kg from 0.5 m/s:
    u = 1 - 0.5 v grows as exp(t / 2m), the block stops at 2 m ln(4/3) and sticks."""
    m = 1.0
    block, ground = vl.Mass("block", m=m), vl.Fixed("ground")
    friction = vl.DryFriction("friction", Fs=1.2, law="table", table=[(0, 1.0), (1, 0.5)])
    res = run(system([block, ground, friction], [vl.connect(block.flange_a, friction.flange_a),
                                                 vl.connect(friction.flange_b, ground.flange)]),
              2.0, init={"block.v": 0.5})
    t_stop = 2 * m * math.log(4 / 3)
    assert [(e.guard, e.mode_after) for e in res.events] == [("stop", "stuck")]
    assert res.events[0].t == pytest.approx(t_stop, rel=1e-8)
    t = res.t
    v = np.where(t < t_stop, 2 * (1 - 0.75 * np.exp(t / (2 * m))), 0.0)
    np.testing.assert_allclose(res["block.v"], v, rtol=0, atol=1e-8)


def test_dry_friction_table_errors():
    with pytest.raises(vl.ParameterError, match=r"DryFriction 'f': parameter Fs = 0.5 N is "
                                                r"below the table's force at zero speed, 1 N"):
        vl.DryFriction("f", Fs=0.5, law="table", table=[(0, 1.0), (1, 0.5)])
    with pytest.raises(vl.ParameterError, match=r"table speeds must start at 0"):
        vl.DryFriction("f", Fs=2.0, law="table", table=[(0.1, 1.0), (1, 0.5)])
    with pytest.raises(vl.ParameterError, match=r"goes with law='table' and only with it"):
        vl.DryFriction("f", Fs=2.0, Fk=1.0, v_s=0.1, table=[(0, 1.0), (1, 0.5)])
