"""KelvinVoigtContact: a free mass hitting a fixed wall through the contact.

The bit (mass M) starts at the origin with velocity V0 towards the wall, the
contact has gap G, so it touches at t = G / V0 and the penetration is
``delta = bit.s - G``.  Every phase has a closed form:

* ``law="linear"``: ``M delta'' + C delta' + K delta = 0`` until delta returns
  to 0 at ``pi / omega_d`` after touch; the exit velocity is
  ``-V0 exp(-zeta pi / sqrt(1 - zeta^2))`` (the classical restitution).
* ``law="max"``: the same until ``K delta + C delta'`` falls to 0 (release):
  ``omega_d t_r = pi - atan2(C omega_d, K - C a)`` with ``a = zeta omega``
  (over-damped: ``t_r = ln(r2 / r1) / sqrt(a^2 - omega^2)``); then free flight
  at the release velocity until delta = 0.
* ``law="elastogap"``: the damper force is clamped to ``|C delta'| <= K delta``:
  clamped (``F = 2 K delta``) from first contact until ``C delta' = K delta``
  (``tan(omega_2 s) = C omega_2 / K``, ``omega_2 = sqrt(2 K / M)``), then
  Kelvin-Voigt until the force falls to 0, then free flight.  The force is
  continuous (zero) at first contact and never pulls.

Tolerances: RTOL = 1e-12 and ATOL = 1e-15 m (1e-12 of the gap); event times
within 1e-8 relative of the contact time (measured 5e-12 to 2e-9), exit
velocities within 1e-9 of V0 (measured <= 4e-11), trajectories within 1e-8 of
their scale (measured ~1e-10).
"""

import math

import numpy as np
import pytest

import vibrolib as vl

from references.scene_a import damped

RTOL, ATOL = 1e-12, 1e-15
M = 1.0           # kg
K = 1e6           # N/m
V0 = 1.0          # m/s, approach velocity
G = 1e-3          # m, gap: touch at t = G / V0
W = math.sqrt(K / M)
T_TOUCH = G / V0
TIME_TOL = 1e-8   # relative to the contact time
VEL_TOL = 1e-9    # relative to V0
TRAJ_TOL = 1e-8   # relative to the scale of the motion


def c_for(zeta, k=K, m=M):
    return 2.0 * zeta * math.sqrt(k * m)


def build(law, zeta, k=K, m=M, g=G):
    """bit (free mass) -> contact -> rock."""
    bit, rock = vl.Mass("bit", m=m), vl.Fixed("rock")
    contact = vl.KelvinVoigtContact("contact", k=k, c=c_for(zeta, k, m), g=g, law=law)
    return vl.assemble(vl.System(
        "drop", components=[bit, contact, rock],
        connections=[vl.connect(bit.flange_b, contact.flange_a),
                     vl.connect(contact.flange_b, rock.flange)]))


def run(model, t_end, v0=V0, rtol=RTOL, atol=ATOL, **kw):
    return vl.simulate(model, t_end, init={"bit.s": 0.0, "bit.v": v0}, rtol=rtol, atol=atol,
                       **kw)


def guard_events(res):
    return [e for e in res.events if e.kind == "guard"]


def sequence(res):
    return [(e.guard, e.mode_before, e.mode_after) for e in guard_events(res)]


def event_time(res, guard):
    times = [e.t for e in guard_events(res) if e.guard == guard]
    assert len(times) == 1, f"expected one '{guard}' event, got {times}"
    return times[0]


def event(res, guard):
    return next(e for e in guard_events(res) if e.guard == guard)


# ----------------------------------------------------------------------------- linear law
def linear_exact(zeta, k=K, m=M):
    """Contact time, exit velocity and the trajectory of the linear law."""
    w = math.sqrt(k / m)
    wd = w * math.sqrt(1.0 - zeta ** 2)
    t_contact = math.pi / wd
    v_exit = -V0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta ** 2))
    x_in, _ = damped(0.0, V0, m, k, c_for(zeta, k, m))
    t_sep = T_TOUCH + t_contact

    def position(t):
        t = np.asarray(t, float)
        free_in = V0 * t
        inside = G + x_in(np.clip(t - T_TOUCH, 0.0, None))
        after = G + v_exit * (t - t_sep)
        return np.where(t < T_TOUCH, free_in, np.where(t < t_sep, inside, after))
    return t_contact, v_exit, position


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.2, 0.5, 0.7, 0.9])
def test_linear_restitution_and_contact_time(zeta):
    """Restitution exp(-zeta pi / sqrt(1 - zeta^2)) and contact time pi / omega_d."""
    t_contact, v_exit, _ = linear_exact(zeta)
    res = run(build("linear", zeta), 2 * T_TOUCH + t_contact)
    assert sequence(res) == [("touch", "open", "closed"), ("separate", "closed", "open")]
    t_touch, t_sep = event_time(res, "touch"), event_time(res, "separate")
    assert abs(t_touch - T_TOUCH) <= TIME_TOL * t_contact
    assert abs((t_sep - t_touch) - t_contact) <= TIME_TOL * t_contact
    restitution = -event(res, "separate").state_after["bit.v"] / V0
    assert restitution == pytest.approx(-v_exit / V0, rel=0, abs=VEL_TOL)
    # after separation the bit flies off freely at the exit velocity
    assert res.final("bit.v") == pytest.approx(v_exit, rel=0, abs=VEL_TOL * V0)


def test_linear_trajectory_and_pulling_force():
    """Whole trajectory against the piecewise closed form; the linear law pulls just
    before separation (F = C delta' < 0 there), which the other laws forbid."""
    zeta = 0.3
    t_contact, v_exit, position = linear_exact(zeta)
    res = run(build("linear", zeta), 2 * T_TOUCH + t_contact)
    scale = G + V0 / W
    np.testing.assert_allclose(res["bit.s"], position(res.t), rtol=0, atol=TRAJ_TOL * scale)
    F = res["contact.F"]
    sep = event(res, "separate")
    i = int(np.flatnonzero(res.t == sep.t)[0])        # the value just before separation
    assert F[i] == pytest.approx(c_for(zeta) * v_exit, rel=1e-6)
    assert F.min() < 0.0
    # the contact force is K delta + C delta' while closed, zero while open
    closed = (res.t > event_time(res, "touch")) & (res.t < sep.t)
    law = K * res["contact.delta"] + c_for(zeta) * res["bit.v"]
    np.testing.assert_allclose(F[closed], law[closed], rtol=0, atol=1e-9 * K * scale)
    assert np.all(F[res.t < T_TOUCH] == 0.0)


# ----------------------------------------------------------------------------- max law
def max_law_exact(zeta, k=K, m=M):
    """Release time after touch, release state and separation time (law="max")."""
    w = math.sqrt(k / m)
    a = zeta * w
    c = c_for(zeta, k, m)
    if zeta < 1.0:
        wd = w * math.sqrt(1.0 - zeta ** 2)
        t_r = (math.pi - math.atan2(c * wd, k - c * a)) / wd
    else:
        root = math.sqrt(a * a - w * w)
        r1, r2 = -a + root, -a - root
        t_r = math.log(r2 / r1) / root
    x, v = damped(0.0, V0, m, k, c)
    x_r, v_r = float(x(t_r)), float(v(t_r))
    return t_r, x_r, v_r, t_r + x_r / -v_r


@pytest.mark.parametrize("zeta", [0.1, 0.5, 0.9])
def test_max_law_release_and_exit_velocity(zeta):
    """law="max": release when K delta + C delta' reaches 0 (closed form), then free
    flight at the release velocity until delta = 0; F jumps to C V0 at touch and
    never pulls."""
    t_r, x_r, v_r, t_s = max_law_exact(zeta)
    res = run(build("max", zeta), 2 * T_TOUCH + t_s)
    assert sequence(res) == [("touch", "open", "closed"), ("release", "closed", "releasing"),
                             ("separate", "releasing", "open")]
    t_touch = event_time(res, "touch")
    assert abs(t_touch - T_TOUCH) <= TIME_TOL * t_s
    assert abs(event_time(res, "release") - t_touch - t_r) <= TIME_TOL * t_s
    assert abs(event_time(res, "separate") - t_touch - t_s) <= TIME_TOL * t_s
    rel = event(res, "release")
    assert rel.state_before["bit.s"] - G == pytest.approx(x_r, rel=0, abs=1e-8 * G)
    assert rel.state_before["bit.v"] == pytest.approx(v_r, rel=0, abs=VEL_TOL * V0)
    assert event(res, "separate").state_after["bit.v"] == pytest.approx(v_r, rel=0,
                                                                       abs=VEL_TOL * V0)
    F = res["contact.F"]
    i_after_touch = int(np.flatnonzero(res.t == t_touch)[-1])
    assert F[i_after_touch] == pytest.approx(c_for(zeta) * V0, rel=1e-9)
    assert F.min() >= -1e-9 * F.max()


# ----------------------------------------------------------------------------- elastogap
def elastogap_exact(zeta, k=K, m=M):
    """Unclamp, release and separation times after touch, and the exit velocity."""
    c = c_for(zeta, k, m)
    w2 = math.sqrt(2 * k / m)
    s_u = math.atan(c * w2 / k) / w2                      # c x' = k x on x = V0/w2 sin
    x_u, v_u = V0 / w2 * math.sin(w2 * s_u), V0 * math.cos(w2 * s_u)
    x, v = damped(x_u, v_u, m, k, c)
    from scipy.optimize import brentq
    horizon = math.pi / math.sqrt(k / m)
    grid = np.linspace(0.0, horizon, 20001)
    f = k * x(grid) + c * v(grid)
    i = int(np.flatnonzero((f[1:] <= 0) & (f[:-1] > 0))[0])
    s_r = brentq(lambda s: k * float(x(s)) + c * float(v(s)), grid[i], grid[i + 1],
                 xtol=1e-18, rtol=1e-15)
    x_r, v_r = float(x(s_r)), float(v(s_r))
    return s_u, s_u + s_r, s_u + s_r + x_r / -v_r, v_r


@pytest.mark.parametrize("zeta", [0.1, 0.5])
def test_elastogap_continuous_force_never_pulls(zeta):
    """law="elastogap": zero force at first contact (continuous), never pulling, never
    above 2 K delta; clamp/unclamp/release/separation at their closed-form instants."""
    s_u, s_r, s_s, v_exit = elastogap_exact(zeta)
    res = run(build("elastogap", zeta), 2 * T_TOUCH + s_s)
    assert sequence(res) == [("touch", "open", "closed"), ("clamp", "closed", "clamped"),
                             ("unclamp", "clamped", "closed"),
                             ("release", "closed", "releasing"),
                             ("separate", "releasing", "open")]
    t_touch = event_time(res, "touch")
    assert abs(t_touch - T_TOUCH) <= TIME_TOL * s_s
    assert event_time(res, "clamp") == t_touch
    for guard, s in (("unclamp", s_u), ("release", s_r), ("separate", s_s)):
        assert abs(event_time(res, guard) - t_touch - s) <= TIME_TOL * s_s, guard
    assert event(res, "separate").state_after["bit.v"] == pytest.approx(v_exit, rel=0,
                                                                       abs=VEL_TOL * V0)
    F, delta = res["contact.F"], res["contact.delta"]
    peak = F.max()
    # continuity at first contact: the force right after touch is zero, and small nearby
    for i in np.flatnonzero(res.t == t_touch):
        assert abs(F[i]) <= 1e-9 * peak
    near = (res.t > t_touch) & (res.t < t_touch + 1e-3 * s_s)
    assert np.all(F[near] <= 2 * K * delta[near] + 1e-9 * peak)
    assert F.min() >= -1e-9 * peak
    assert np.all(F <= 2 * K * np.maximum(delta, 0.0) + 1e-9 * peak)
