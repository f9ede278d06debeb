"""Peaks, minima and means between the stored instants (vibrolib/scenes/hermite.py).

:func:`~vibrolib.scenes.metrics.peak`, :func:`minimum` and :func:`time_average`
read a variable between two stored instants as the cubic Hermite of its values
and rates there, never across an event.  Checked against closed forms:

* an undamped oscillator (m 2 kg, k 800 N/m, v0 0.5 m/s: spring force
  ``-k v0 / w sin(w t)``, amplitude 20 N) stored on 64 instants per period,
  shifted so that no instant hits a crest: the peak within 1e-6 of the
  amplitude (measured 2.1e-7; the stored points alone: 6.6e-4 off), the mean
  over 8.7 periods, not aligned to the instants, within 1e-8 of the amplitude
  (measured 2.9e-9; the cubic's error ``h^4 |f'''(t2) - f'''(t1)| / 720`` over the
  window sets it: 1e-8 needs some 60 instants per period); on IDA's own
  steps both within the trajectory's own error;
* a mass hitting a wall through a linear Kelvin-Voigt contact (the closed
  forms of tests/test_contact.py), on a coarse grid: the force jumps at touch
  (to ``c v0``) and at separation (from ``-c v0 r``, ``r`` the restitution):
  the extremes are those jumps' values and the mean is ``m v0 (1 + r)`` over
  the window's length, which a cubic across either event would miss;
* scene B coupled against an rtol 1e-11 run (see its test).
"""

import math

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.components.base import Parameter
from vibrolib.components.ports import PartialCompliant
from vibrolib.scenes import hermite, metrics

# ----------------------------------------------------------------------------- oscillator
M_OSC, K_OSC, V0_OSC = 2.0, 800.0, 0.5
W_OSC = math.sqrt(K_OSC / M_OSC)                 # 20 rad/s
T_OSC = 2 * math.pi / W_OSC
AMP = K_OSC * V0_OSC / W_OSC                     # 20 N
PER_PERIOD = 64


def oscillator():
    mass, spring, wall = vl.Mass("mass", m=M_OSC), vl.Spring("spring", k=K_OSC), \
        vl.Fixed("wall")
    return vl.assemble(vl.System("osc", components=[mass, spring, wall], connections=[
        vl.connect(mass.flange_a, spring.flange_a), vl.connect(spring.flange_b, wall.flange)]))


def oscillator_run(per_period=PER_PERIOD, periods=10):
    t_end = periods * T_OSC
    h = T_OSC / per_period
    # the crests (w t = pi/2 + k pi, at multiples of 16 h) fall 0.63 h past an instant
    grid = np.append(0.0, np.arange(0.37 * h, t_end, h))
    return vl.simulate(oscillator(), t_end, init={"mass.s": 0.0, "mass.v": V0_OSC},
                       rtol=1e-11, atol=1e-13, t_eval=grid)


def old_peak(res, name, window):
    """The stored points alone (the metrics before the Hermite pieces)."""
    t = res.t
    return float(res[name][(t >= window[0]) & (t <= window[1])].max())


def test_peak_of_an_oscillation_between_the_stored_instants():
    res = oscillator_run()
    assert hermite.interpolation(res, "spring.f") == "hermite"
    window = (1.03 * T_OSC, 9.71 * T_OSC)
    # spring.f = -k x = -AMP sin(w t): crests of +-AMP inside the window
    assert metrics.peak(res, "spring.f", window) == pytest.approx(AMP, rel=1e-6)
    assert metrics.minimum(res, "spring.f", window) == pytest.approx(-AMP, rel=1e-6)
    # the stored points alone miss the crest by 6.6e-4: this test can fail
    assert old_peak(res, "spring.f", window) < AMP * (1 - 3e-4)
    # a state, read the same way: x = v0 / w sin(w t)
    assert metrics.peak(res, "mass.s", window) == pytest.approx(V0_OSC / W_OSC, rel=1e-6)


@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_on_the_solvers_own_steps_the_peak_is_as_good_as_the_trajectory(rtol):
    """On IDA's own steps (150 and 670 per period) the peak and the mean are within
    the trajectory's own largest error, relative to the amplitude (measured: 1.4e-6
    and 2.4e-8; peak 2.4e-7 and 1.4e-9; mean 1.1e-8 and 1.3e-10); the stored
    points alone missed the crest by 1.5e-7 at rtol 1e-10, 6 times the
    trajectory's error."""
    res = vl.simulate(oscillator(), 10 * T_OSC, init={"mass.s": 0.0, "mass.v": V0_OSC},
                      rtol=rtol, atol=1e-2 * rtol)
    x = V0_OSC / W_OSC
    trajectory = np.max(np.abs(res["mass.s"] - x * np.sin(W_OSC * res.t))) / x
    t1, t2 = window = (1.03 * T_OSC, 9.71 * T_OSC)
    exact = -AMP / W_OSC * (math.cos(W_OSC * t1) - math.cos(W_OSC * t2)) / (t2 - t1)
    assert abs(metrics.peak(res, "spring.f", window) / AMP - 1) < trajectory
    assert abs(metrics.time_average(res, "spring.f", window) - exact) / AMP < trajectory
    if rtol == 1e-10:
        assert abs(old_peak(res, "spring.f", window) / AMP - 1) > 3 * trajectory


def test_mean_over_a_window_not_aligned_to_the_instants():
    res = oscillator_run()
    h = T_OSC / PER_PERIOD
    t1, t2 = 1.03 * T_OSC + 0.3 * h, 9.71 * T_OSC         # both between two instants
    exact = -AMP / W_OSC * (math.cos(W_OSC * t1) - math.cos(W_OSC * t2)) / (t2 - t1)
    got = metrics.time_average(res, "spring.f", (t1, t2))
    assert got == pytest.approx(exact, abs=1e-8 * AMP)
    # the trapezoidal rule over the stored points inside, divided by their span (the
    # metric before): off by far more
    t, f = res.t, res["spring.f"]
    keep = (t >= t1) & (t <= t2)
    old = np.trapezoid(f[keep], t[keep]) / (t[keep][-1] - t[keep][0])
    assert abs(old - exact) > 2e-5 * AMP           # measured 5e-5
    # a window inside one interval: the cubic's own integral
    a, b = 2 * T_OSC + 0.1 * h, 2 * T_OSC + 0.6 * h
    inner = -AMP / W_OSC * (math.cos(W_OSC * a) - math.cos(W_OSC * b)) / (b - a)
    assert metrics.time_average(res, "spring.f", (a, b)) == pytest.approx(inner,
                                                                          abs=1e-6 * AMP)


# ----------------------------------------------------------------------------- contact
M_C, K_C, V0_C, G_C, ZETA_C = 1.0, 1e6, 1.0, 1e-3, 0.1
C_C = 2 * ZETA_C * math.sqrt(K_C * M_C)
WN = math.sqrt(K_C / M_C)
WD = WN * math.sqrt(1 - ZETA_C ** 2)
SIGMA = ZETA_C * WN
T_TOUCH = G_C / V0_C
T_SEP = T_TOUCH + math.pi / WD
R = math.exp(-SIGMA * math.pi / WD)              # restitution


def contact_force(tau):
    """``k delta + c delta'`` at ``tau`` after touch (closed form, no vibrolib)."""
    e = np.exp(-SIGMA * tau)
    delta = V0_C / WD * e * np.sin(WD * tau)
    rate = V0_C * e * (np.cos(WD * tau) - SIGMA / WD * np.sin(WD * tau))
    return K_C * delta + C_C * rate


def contact_run():
    bit, rock = vl.Mass("bit", m=M_C), vl.Fixed("rock")
    contact = vl.KelvinVoigtContact("contact", k=K_C, c=C_C, g=G_C, law="linear")
    model = vl.assemble(vl.System("drop", components=[bit, contact, rock], connections=[
        vl.connect(bit.flange_b, contact.flange_a), vl.connect(contact.flange_b, rock.flange)]))
    h = (T_SEP - T_TOUCH) / 80                   # 160 instants per period of the contact
    grid = np.arange(0.0, 2e-3 + T_SEP, h) + 0.45 * h
    return vl.simulate(model, 2e-3 + T_SEP, init={"bit.s": 0.0, "bit.v": V0_C}, rtol=1e-12,
                       atol=1e-13, t_eval=grid[grid < 2e-3 + T_SEP]), h


def test_events_inside_the_window_are_not_crossed():
    res, h = contact_run()
    touch, sep = [e.t for e in res.events if e.component == "contact"]
    assert touch == pytest.approx(T_TOUCH, rel=1e-9) and sep == pytest.approx(T_SEP, rel=1e-9)
    # both events inside a window whose ends lie between two instants
    window = (T_TOUCH - 3.3 * h, T_SEP + 5.7 * h)
    impulse = M_C * V0_C * (1 + R)              # integral of F over the contact
    assert metrics.time_average(res, "contact.F", window) == pytest.approx(
        impulse / (window[1] - window[0]), rel=1e-8)
    # the least force: the pull just before separation, -c v0 r (the stored left limit)
    assert metrics.minimum(res, "contact.F", window) == pytest.approx(-C_C * V0_C * R,
                                                                      rel=1e-8)
    tau = np.linspace(0.0, math.pi / WD, 200001)
    crest = float(contact_force(tau).max())
    assert metrics.peak(res, "contact.F", window) == pytest.approx(crest, rel=1e-7)
    # a cubic across the touch, from the instant before it (F = 0, F' = 0) to the one
    # after: its integral differs from the true one by far more than the tolerance
    before = T_TOUCH - (T_TOUCH - 0.45 * h) % h
    after = before + h
    f1 = float(contact_force(after - T_TOUCH))
    d1 = float((contact_force(after - T_TOUCH + 1e-9) - contact_force(after - T_TOUCH - 1e-9))
               / 2e-9)
    crossing = h / 2 * f1 + h * h / 12 * (0.0 - d1)
    s = np.linspace(0.0, after - T_TOUCH, 20001)
    true = float(np.trapezoid(contact_force(s), s))
    assert abs(crossing - true) > 1e3 * 1e-8 * impulse


def test_window_ends_at_the_events():
    res, h = contact_run()
    touch, sep = [e.t for e in res.events if e.component == "contact"]
    # [touch, separation]: the whole contact, both limits of each end instant stored
    assert metrics.time_average(res, "contact.F", (touch, sep)) == pytest.approx(
        M_C * V0_C * (1 + R) / (sep - touch), rel=1e-8)
    # the window's ends hold both values stored there: 0 before touch, c v0 after it
    assert metrics.minimum(res, "contact.F", (touch, touch + 2 * h)) == 0.0
    assert metrics.peak(res, "contact.F", (touch - 2 * h, touch)) == pytest.approx(
        C_C * V0_C, rel=1e-9)
    # free flight after separation: 0 exactly, whatever the window
    after = (sep + 0.2 * h, sep + 7.9 * h)
    assert metrics.peak(res, "contact.F", after) == 0.0
    assert metrics.time_average(res, "contact.F", after) == 0.0
    # a window of zero length between two instants: the cubic's value there
    mid = touch + 10.5 * h
    assert metrics.time_average(res, "contact.F", (mid, mid)) == pytest.approx(
        float(contact_force(mid - T_TOUCH)), rel=1e-6)


# ----------------------------------------------------------------------------- fallback
class Hardening(PartialCompliant):
    """A test spring ``f = k (s_rel + a s_rel^3)`` (not in the library)."""

    k = Parameter(1.0, "N/m", "stiffness", min=0.0, law=True)
    a = Parameter(1.0, "1/m2", "hardening")

    def equations(self):
        return [self.f - self.k * (self.s_rel + self.a * self.s_rel ** 3)]


def chain_run(t_eval=None):
    """wall -- soft spring -- (massless node) -- hardening spring -- mass: the node's
    force balance ``k x_n = k ((x - x_n) + a (x - x_n)^3)`` is implicit in the
    node; the springs' force is then ``-m der(mass.v)``, the y' of a state in an
    implicit residual, whose rate is a second derivative."""
    wall, soft = vl.Fixed("wall"), vl.Spring("soft", k=800.0)
    hard, mass = Hardening("hard", k=800.0, a=1e2), vl.Mass("mass", m=2.0)
    model = vl.assemble(vl.System("chain", components=[wall, soft, hard, mass], connections=[
        vl.connect(wall.flange, soft.flange_a), vl.connect(soft.flange_b, hard.flange_a),
        vl.connect(hard.flange_b, mass.flange_a)]))
    return vl.simulate(model, 1.0, init={"mass.s": 0.0, "mass.v": 0.5}, rtol=1e-11,
                       atol=1e-13, t_eval=t_eval)


CHAIN_WINDOW = (0.2013, 0.8571)


def test_a_rate_from_the_differentiated_dae():
    """The springs' force of the chain needs ``der(der(mass.v))``: its rate comes from
    the mode's DAE differentiated once.  On 401 instants (64 per period) its peak
    and mean equal those of a run on its own steps (967 instants) to 1e-8 of
    the peak (measured 5e-10, 4e-10), and the rate is the closed form's: with the
    node at ``x_n = f / k`` and ``u = x - x_n``, ``k x_n = k (u + a u^3)`` gives
    ``f' = k (1 + 3 a u^2) v / (2 + 3 a u^2)`` (to 1e-12 of its largest; measured
    2.8e-16)."""
    coarse = chain_run(np.linspace(0.0, 1.0, 401))
    fine = chain_run()
    assert hermite.interpolation(coarse, "soft.f") == "hermite"
    mode = coarse.segments[0].mode
    assert mode.to_mode_expr(coarse.model.flat.lookup("soft.f")).has(
        *[s for s in mode.yp_role])                  # a y' in the force's expression
    want = metrics.peak(fine, "soft.f", CHAIN_WINDOW)
    assert metrics.peak(coarse, "soft.f", CHAIN_WINDOW) == pytest.approx(want, rel=1e-8)
    assert metrics.time_average(coarse, "soft.f", CHAIN_WINDOW) == pytest.approx(
        metrics.time_average(fine, "soft.f", CHAIN_WINDOW), abs=1e-8 * want)
    t, f, d, how = hermite.pieces(coarse, "soft.f")[0]
    x, v = coarse["mass.s"][:t.size], coarse["mass.v"][:t.size]
    u = x - f / 800.0
    want = 800.0 * (1 + 3e2 * u * u) * v / (2 + 3e2 * u * u)
    assert np.max(np.abs(d - want)) < 1e-12 * np.max(np.abs(want))


def test_a_variable_without_a_rate_falls_back_to_straight_lines(monkeypatch):
    """With the differentiated DAE out of reach (here: no mode small enough for it,
    ``MAX_IMPLICIT = 0``), the chain's spring force has no rate: it is read from
    the stored points and straight lines (the sampling's error), says so (a
    SamplingWarning, once per result and variable) and
    :func:`~vibrolib.scenes.hermite.interpolation` tells it; the mass's position,
    a state, is still read by its cubics."""
    monkeypatch.setattr(hermite, "MAX_IMPLICIT", 0)
    coarse = chain_run(np.linspace(0.0, 1.0, 401))
    with pytest.warns(hermite.SamplingWarning, match=r"soft\.f: no rate .* straight lines"):
        assert hermite.interpolation(coarse, "soft.f") == "linear"
    assert hermite.interpolation(coarse, "mass.s") == "hermite"
    mode = coarse.segments[0].mode
    assert hermite.rate_function(mode, coarse.model.flat.lookup("soft.f")) is None
    monkeypatch.undo()
    fine = chain_run()
    window = CHAIN_WINDOW
    # the peak: the largest stored value (the window's ends are no crests here)
    got = metrics.peak(coarse, "soft.f", window)
    assert got == old_peak(coarse, "soft.f", window)
    true = metrics.peak(fine, "soft.f", window)
    assert 1e-6 * true < true - got < 1e-2 * true          # the crest is cut
    # the mean: the trapezoidal rule over exactly the window
    t, f = coarse.t, coarse["soft.f"]
    inside = (t > window[0]) & (t < window[1])
    tt = np.concatenate([[window[0]], t[inside], [window[1]]])
    ff = np.interp(tt, t, f)
    trapezoid = np.trapezoid(ff, tt) / (window[1] - window[0])
    assert metrics.time_average(coarse, "soft.f", window) == pytest.approx(trapezoid,
                                                                          rel=1e-12)
    assert metrics.peak(coarse, "mass.s", window) == pytest.approx(
        metrics.peak(fine, "mass.s", window), rel=1e-7)


# ----------------------------------------------------------------------------- scene B
def _sampled(res, name, window):
    """(peak, mean) from the stored points alone: the metrics before the cubics."""
    t = res.t
    keep = (t >= window[0]) & (t <= window[1])
    f, tt = res[name][keep], t[keep]
    return float(f.max()), float(np.trapezoid(f, tt) / (tt[-1] - tt[0]))


def test_scene_b_contact_force_to_the_solver_error():
    """Scene B coupled, 0.6 s at rtol 1e-8, window the second half, against an rtol 1e-11
    run (its own steps).  The solver's error: the same metric read from the rtol
    1e-11 run at the rtol 1e-8 run's instants (the sampling then the same).
    Measured: peak contact force off by 5.7e-5 N (solver: 6.1e-5 N; the stored
    points alone: 3.1e-3 N), mean contact force by 1.25e-7 N (solver: 1.22e-7 N;
    stored points alone: 4.9e-4 N; p_over_d is the mean / D, D = 40 N).  Over 1 s:
    5.7e-5 N (5.9e-5; 3.1e-3) and 1.8e-7 N (1.7e-7; 2.5e-4)."""
    from vibrolib.scenes import run, self_excited
    model = self_excited("coupled")
    res = run(model, 0.6, rtol=1e-8)
    ref = run(model, 0.6, rtol=1e-11)
    same = run(model, 0.6, rtol=1e-11, t_eval=np.unique(res.t))
    window = metrics.default_window(res)
    assert hermite.interpolation(res, "contact.F") == "hermite"
    # a state's rate is its der(): the striker's position moves at its velocity
    rates = np.concatenate([d for _, _, d, _ in hermite.pieces(res, "striker.s")])
    np.testing.assert_array_equal(rates, res["striker.v"])
    solver_peak, solver_mean = np.abs(np.subtract(_sampled(res, "contact.F", window),
                                                  _sampled(same, "contact.F", window)))
    assert 0 < solver_peak < 1e-3 and 0 < solver_mean < 1e-5      # N
    got = metrics.scene_metrics(model, res)
    want = metrics.scene_metrics(model, ref)
    assert abs(got["peak_contact_force"] - want["peak_contact_force"]) < 10 * solver_peak
    assert abs(got["mean_contact_force"] - want["mean_contact_force"]) < 10 * solver_mean
    assert got["p_over_d"] == got["mean_contact_force"] / 40.0
    # the stored points alone are off by far more than 10x the solver's error
    old_peak, old_mean = _sampled(res, "contact.F", window)
    ref_peak, ref_mean = _sampled(ref, "contact.F", window)
    assert abs(old_peak - ref_peak) > 10 * solver_peak
    assert abs(old_mean - ref_mean) > 10 * solver_mean


def test_a_mode_code_is_read_as_constant_between_events():
    """``metrics`` takes a hybrid component's mode code (``medium.plug.mode``: 0
    stuck, 1 slipping) as every other name: constant between events, so its mean
    over a window is the fraction of the window spent slipping, which the event
    log gives exactly (yield to arrest), and its peak 1 where it slips."""
    from vibrolib.scenes import penetration, run
    res = run(penetration("impulse"), 0.5, solver="exact", max_step=0.0,
              t_eval=np.linspace(0.0, 0.5, 501))
    assert res.mode_codes("medium.plug") == {0: "stuck", 1: "slipping"}
    t1, t2 = 0.05, 0.45
    slips = [(e.t, e.guard) for e in res.events if e.component == "medium.plug"]
    slipping, start = 0.0, None
    for te, guard in slips:
        if guard == "yield":
            start = te
        elif guard == "arrest" and start is not None:
            slipping += max(0.0, min(te, t2) - max(start, t1))
            start = None
    assert slipping > 0
    assert metrics.peak(res, "medium.plug.mode", (t1, t2)) == 1.0
    assert metrics.minimum(res, "medium.plug.mode", (t1, t2)) == 0.0
    assert metrics.time_average(res, "medium.plug.mode", (t1, t2)) == pytest.approx(
        slipping / (t2 - t1), rel=1e-12)
