"""DryFriction: a constant-velocity drive pulls a block through a spring (stick-slip).

drive (s = V t) -- spring K -- block M -- Coulomb friction (Fs > Fk) -- ground.

* Stuck from rest: the friction force holds the spring force K (V t - x); the
  block breaks away when it reaches Fs, at t* = Fs / (K V).
* Slipping, with u = x - V t + Fk / K: M u'' = -K u from u = -(Fs - Fk) / K,
  u' = -V, so the block velocity is V (1 - cos(omega s)) + V beta sin(omega s),
  omega = sqrt(K / M), beta = V K / (omega (Fs - Fk)); it sticks again after
  (pi + 2 atan(beta)) / omega, with the spring force 2 Fk - Fs, and stays
  stuck 2 (Fs - Fk) / (K V) until the force is back at Fs.  The steady period
  is T = 2 (Fs - Fk) / (K V) + (pi + 2 atan(beta)) / omega, from the first
  cycle on.

Tolerances: RTOL = 1e-11, ATOL = 1e-13; event times and periods within 1e-8
relative (measured ~1e-10), the trajectory within 1e-8 of its scale.
"""

import math

import numpy as np

import vibrolib as vl

RTOL, ATOL = 1e-11, 1e-13
M, K, V, FS, FK = 1.0, 100.0, 0.1, 5.0, 3.0
OMEGA = math.sqrt(K / M)
BETA = V * K / (OMEGA * (FS - FK))
T_STICK = 2 * (FS - FK) / (K * V)
T_SLIP = (math.pi + 2 * math.atan(BETA)) / OMEGA
PERIOD = T_STICK + T_SLIP
T_BREAK = FS / (K * V)
TOL = 1e-8


def build(v=V, law="coulomb"):
    drive = vl.ConstantVelocityDrive("drive", v=v)
    spring = vl.Spring("spring", k=K)
    block = vl.Mass("block", m=M)
    friction = vl.DryFriction("friction", Fs=FS, Fk=FK, v_s=0.01, law=law)
    ground = vl.Fixed("ground")
    return vl.assemble(vl.System(
        "stick_slip", components=[drive, spring, block, friction, ground],
        connections=[vl.connect(drive.flange, spring.flange_b),
                     vl.connect(spring.flange_a, block.flange_b),
                     vl.connect(block.flange_a, friction.flange_a),
                     vl.connect(friction.flange_b, ground.flange)]))


def run(t_end, **kw):
    return vl.simulate(build(**kw), t_end, rtol=RTOL, atol=ATOL)


def times(res, guard):
    return np.array([e.t for e in res.events if e.guard == guard])


def exact_first_cycle(t):
    """Block position over [0, T_BREAK + T_SLIP + T_STICK) (stuck, slipping, stuck)."""
    t = np.asarray(t, float)
    s = np.clip(t - T_BREAK, 0.0, T_SLIP)
    u0 = -(FS - FK) / K
    u = u0 * np.cos(OMEGA * s) - V / OMEGA * np.sin(OMEGA * s)
    x_slip = u + V * (T_BREAK + s) - FK / K
    return np.where(t < T_BREAK, 0.0, x_slip)


def test_breakaway_from_rest():
    """Stuck from rest, the friction force equals the spring force until Fs: breakaway at
    exactly t* = Fs / (K V)."""
    res = run(1.2 * T_BREAK)
    evs = [e for e in res.events if e.component == "friction"]
    assert [(e.guard, e.mode_before, e.mode_after) for e in evs] == [
        ("breakaway", "stuck", "slip_pos")]
    assert abs(evs[0].t - T_BREAK) <= TOL * T_BREAK
    t = res.t
    stuck = t < evs[0].t
    assert np.all(res["block.v"][stuck] == 0.0)
    np.testing.assert_allclose(res["friction.f"][stuck], K * V * t[stuck], rtol=0,
                               atol=TOL * FS)


def test_stick_slip_period():
    """Stick and slip durations, and the period T = 2 (Fs - Fk)/(K V) + (pi + 2 atan beta)/omega."""
    n = 5
    res = run(T_BREAK + n * PERIOD + 0.5 * T_STICK)
    breaks, stops = times(res, "breakaway"), times(res, "stop")
    assert breaks.size == n + 1 and stops.size == n
    assert abs(breaks[0] - T_BREAK) <= TOL * T_BREAK
    np.testing.assert_allclose(np.diff(breaks), PERIOD, rtol=TOL)
    np.testing.assert_allclose(stops - breaks[:-1], T_SLIP, rtol=TOL)
    np.testing.assert_allclose(breaks[1:] - stops, T_STICK, rtol=TOL)
    # every stop sticks (no slip back) with the spring force 2 Fk - Fs
    for e in res.events:
        if e.guard == "stop":
            assert (e.mode_before, e.mode_after) == ("slip_pos", "stuck")
    i = np.flatnonzero(np.isin(res.t, stops))
    np.testing.assert_allclose(res["spring.f"][i], 2 * FK - FS, rtol=0, atol=TOL * FS)


def test_first_cycle_trajectory():
    """The block's position over the first stick, slip and stick phases."""
    t_end = T_BREAK + T_SLIP + 0.9 * T_STICK
    res = run(t_end)
    scale = V * t_end
    np.testing.assert_allclose(res["block.s"], exact_first_cycle(res.t), rtol=0,
                               atol=TOL * scale)
    # sliding velocity stays >= 0 (Coulomb: no back-slip) and the friction force is Fk
    slip = (res.t > T_BREAK + 1e-9) & (res.t < T_BREAK + T_SLIP - 1e-9)
    np.testing.assert_allclose(res["friction.f"][slip], FK, rtol=1e-12)
    assert res["block.v"].min() >= -TOL * V


def test_mirror_drive_slips_negative():
    """Driving the other way gives the mirror image: breakaway_neg at t*, the same period."""
    n = 2
    res = run(T_BREAK + n * PERIOD + 0.5 * T_STICK, v=-V)
    breaks = times(res, "breakaway_neg")
    assert breaks.size == n + 1
    assert not any(e.guard == "breakaway" for e in res.events)
    assert abs(breaks[0] - T_BREAK) <= TOL * T_BREAK
    np.testing.assert_allclose(np.diff(breaks), PERIOD, rtol=TOL)
    assert res["block.v"].max() <= TOL * V


def test_exponential_law_breakaway_and_falling_force():
    """The falling characteristic does not change the breakaway instant, and while
    sliding f = Fk + (Fs - Fk) exp(-|v| / v_s) (default v_s)."""
    res = run(1.5 * T_BREAK, law="exponential")
    br = times(res, "breakaway")
    assert br.size == 1 and abs(br[0] - T_BREAK) <= TOL * T_BREAK
    slip = res.t > br[0]
    v = res["block.v"][slip]
    v_s = 0.01   # DryFriction default
    # (friction.f is recovered through the block's acceleration, i.e. IDA's y', which is
    # less accurate than the states: 1e-8 of Fs measured)
    np.testing.assert_allclose(res["friction.f"][slip],
                               FK + (FS - FK) * np.exp(-np.abs(v) / v_s), rtol=0,
                               atol=1e-7 * FS)
