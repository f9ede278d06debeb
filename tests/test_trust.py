"""Issue 8: no silent wrong value, no false failure inside the paper's parameter range.

Each test reproduces a defect found by trying the library as a user would, and
checks the corrected behaviour against an independent reference or a closed form.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.scenes import penetration, run
from vibrolib.solvers.ida import IDA_FLAGS

from references.scene_a import SceneA, impulse_train, pulse_edges

ZETAS = (0.0, 0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 1.5, 3.0, 10.0)
BLOWS = 4


def scene_a_case(excitation, zeta, f):
    """Scene A at W = 0 (the paper's Eq. 1): ``BLOWS`` blows, model and reference."""
    t_end = (BLOWS + 0.5) / f
    if excitation == "impulse":
        model = penetration("impulse", I=600.0, f=f, zeta=zeta, D=1.4e5)
        kw = dict(impulses=impulse_train(600.0, f, t_end))
    else:
        model = penetration("pulse", F0=3e5, tau=0.002, f=f, zeta=zeta, D=1.4e5)
        kw = dict(edges=pulse_edges(3e5, 0.002, f, t_end))
    ref = SceneA(10.0, 5e6, 1.4e5, zeta, 0.0).run(t_end, **kw)
    return model, ref, t_end


@pytest.mark.slow
@pytest.mark.parametrize("f", (5.0, 10.0, 25.0))
@pytest.mark.parametrize("excitation", ("impulse", "pulse"))
@pytest.mark.parametrize("zeta", ZETAS)
def test_scene_a_across_damping_against_the_reference(zeta, excitation, f):
    """Critical damping included: the bit creeps to rest exactly on the medium's
    surface (gap 0, rate 0) and the next blow must switch the contact once, not be
    read as chattering.  Final x3, x4 to 1e-6 of the peak motion and every slip's
    start and end to 1e-8 s against the event-driven DOP853 reference (rtol 1e-12)."""
    model, ref, t_end = scene_a_case(excitation, zeta, f)
    res = run(model, t_end, rtol=1e-10, atol=1e-13)
    assert res.success, res.message
    x3, _, x4 = ref.final
    # relative to the motion's peak: the reference's own error is ~4e-7 of it in the
    # overdamped tails (zeta = 1.5, pulses: x3 = 6.8675425e-8 m by the closed form,
    # vibrolib 6.8675428e-8, the DOP853 reference 8.02e-8 of a 3e-2 m peak)
    scale = float(np.max(np.abs(res["bit.s"])))
    assert res.final("bit.s") == pytest.approx(x3, abs=1e-6 * scale)
    assert res.final("medium.plug.s") == pytest.approx(x4, abs=1e-6 * scale)
    for guard in ("yield", "arrest"):
        got = np.array([e.t for e in res.events if e.component == "medium.plug"
                        and e.guard == guard])
        want = ref.times(guard)
        assert got.size == want.size, f"{guard}: {got} vs {want}"
        assert np.allclose(got, want, rtol=0, atol=1e-8)


def test_critical_damping_blow_on_a_bit_resting_on_the_surface():
    """``vibrolib simulate penetration --set zeta=1`` used to stop at the second blow
    with a ChatteringError.  At critical damping the bit creeps back after each slip,
    psi = psi0 (1 + w t) exp(-w t) > 0: it never separates from the medium (the
    rounding-level 'crossing' at psi ~ 1e-17 m is re-armed, not switched), so the
    contact closes once, at the first blow, and every blow slips the plug."""
    model = penetration("impulse", zeta=1.0)
    res = run(model, 0.55)
    assert res.success, res.message
    guards = [e.guard for e in res.events if e.component == "medium.spring"]
    assert guards == ["touch"]
    assert [e.t for e in res.events if e.guard == "touch"] == [0.1]
    assert len([e for e in res.events if e.guard == "yield"]) == 5


# -- item 3: diagnostics scaled by the system, not by the horizon ----------------------
def test_long_horizon_ends_on_the_step_budget_not_as_chattering():
    """A 3e5 s run of a 10 Hz hammer switches ~50 times a second: that is not
    chattering; the run must end on its step budget."""
    model = penetration("impulse")
    res = run(model, 3e5, max_steps=3000, on_failure="return")
    assert res.status == "failed"
    assert isinstance(res.error, vl.BudgetExceededError), res.message
    assert "step budget of 3000 steps" in res.message


def test_huge_horizon_is_not_a_step_size_collapse():
    model = penetration("impulse")
    res = run(model, 1e9, max_steps=3000, on_failure="return")
    assert isinstance(res.error, vl.BudgetExceededError), res.message
    assert res.t[-1] > 0.15          # several blows integrated normally


def test_chattering_window_is_ten_fastest_time_scales():
    """The default window: 10 / max|lambda| of the modes entered (the bit on the
    medium: omega_n sqrt(1 - zeta^2) ~ its fastest rate, 707 rad/s at the default)."""
    model = penetration("impulse")
    res = run(model, 0.12, chatter=(1, None), on_failure="return")   # one switch allowed
    assert isinstance(res.error, vl.ChatteringError)
    window = float(res.message.split("within ")[1].split(" s")[0])
    omega = math.sqrt(5e6 / 10.0)
    # the fastest eigenvalue of the modes seen: |lambda| = omega for zeta <= 1 (stuck),
    # c/m = 2 zeta omega for the slipping mode
    assert window == pytest.approx(10.0 / omega, rel=5e-3)      # printed with 3 digits


# -- item 10: IDA's flags ------------------------------------------------------------
def test_ida_flags_are_named_as_in_sundials():
    assert "IDA_RTFUNC_FAIL" in IDA_FLAGS[-10]
    assert "IDA_CONSTR_FAIL" in IDA_FLAGS[-11]
    assert "IDA_FIRST_RES_FAIL" in IDA_FLAGS[-12]
    assert "first call" in IDA_FLAGS[-12]


# -- item 4: re-initialisation down to rounding --------------------------------------
def test_newton_accepts_a_residual_at_its_rounding_floor():
    """Ill-conditioned systems (condition 1e8..1e12) with atol 1e-14: the update can
    never drop below the weights, but the residual reaches its rounding floor; that
    is converged.  (The previous criterion stopped 174 of these 200 cases with
    "Newton's method made no progress (largest residual ...)".)"""
    from vibrolib.solvers.initialization import newton
    rng = np.random.default_rng(0)
    for _ in range(200):
        A = np.array([[1.0, 1.0], [1.0, 1.0 + 10 ** rng.uniform(-12, -8)]]) \
            * 10 ** rng.uniform(-3, 3)
        b = rng.normal(size=2)
        x = newton(lambda x: A @ x - b, lambda x: A, rng.normal(size=2), 1e-12, 1e-14, "t")
        scale = np.abs(A) @ np.abs(x) + np.abs(b)
        assert np.all(np.abs(A @ x - b) <= 1e-12 * scale)


def test_newton_still_reports_inconsistent_equations():
    """A residual far above its rounding floor is not converged: the message says so."""
    from vibrolib.solvers.initialization import newton
    fun = lambda x: np.array([x[0] ** 2 + 1.0])       # noqa: E731 - no real root
    jac = lambda x: np.array([[2.0 * x[0] + 1e-3]])   # noqa: E731
    with pytest.raises(vl.InitializationError, match="rounding floor"):
        newton(fun, jac, np.array([0.3]), 1e-10, 1e-12, "test")


# -- item 5: tight tolerances -----------------------------------------------------------
@pytest.mark.parametrize("rtol,atol", [(1e-11, 1e-13), (1e-12, 1e-14)])
def test_tight_tolerances_reach_the_end_with_the_floor_reported(rtol, atol):
    """zeta = 0.01: at the end of the first slip the bit's velocity (58 m/s at the
    blow) falls to 0, where an atol of 1e-13 is below the rounding error of the
    solution history (IDA_ERR_FAIL before).  The run completes, agrees with the
    reference, and says which tolerance it raised and why."""
    model = penetration("impulse", zeta=0.01, D=1e5)
    t_end = 0.25
    with pytest.warns(vl.PrecisionWarning, match="bit.v from"):
        res = run(model, t_end, rtol=rtol, atol=atol)
    assert res.success, res.message
    assert any("rounding floor" in w and "bit.v" in w for w in res.warnings)
    ref = SceneA(10.0, 5e6, 1e5, 0.01, 0.0).run(t_end, impulses=impulse_train(600.0, 10.0,
                                                                               t_end))
    scale = float(np.max(np.abs(res["bit.s"])))
    assert res.final("medium.plug.s") == pytest.approx(ref.final[2], abs=1e-7 * scale)
    assert res.final("bit.s") == pytest.approx(ref.final[0], abs=1e-7 * scale)


def test_no_floor_message_at_ordinary_tolerances():
    res = run(penetration("impulse"), 0.15, rtol=1e-8, atol=1e-10)
    assert res.success and res.warnings == []


# -- item 6: tolerances that fit the variables -------------------------------------
def test_motion_below_atol_is_reported():
    """Impulses of 1e-6 N s move the bit by ~4e-10 m: with atol 1e-10 the run used to
    'succeed' silently, missing most contacts."""
    model = penetration("impulse", I=1e-6)
    with pytest.warns(vl.PrecisionWarning, match="bit.s reaches only"):
        res = run(model, 0.35, atol=1e-10)
    assert any("below the absolute tolerance" in w for w in res.warnings)


def test_atol_by_name_resolves_small_motion():
    """Per-variable atol: the same tiny blows resolved, every blow touches the medium
    and the bit's largest excursion matches the linear closed form I/(m1 omega_d)
    exp(-zeta atan(sqrt(1-z^2)/z) / sqrt(1-z^2)) of a damped oscillator from rest."""
    model = penetration("impulse", I=1e-6)
    res = run(model, 0.35, rtol=1e-10, atol={"bit.s": 1e-20, "bit.v": 1e-16,
                                             "medium.plug.s": 1e-20})
    assert res.success
    assert not any("bit.s" in w for w in res.warnings)
    touches = [e for e in res.events if e.guard == "touch"]
    assert len(touches) == 3
    z, w = 0.5, math.sqrt(5e6 / 10.0)
    wd = w * math.sqrt(1 - z * z)
    peak = 1e-6 / (10.0 * wd) * math.exp(-z * w * math.atan(wd / (z * w)) / wd) * wd / w
    assert float(np.max(res["bit.s"])) == pytest.approx(peak, rel=1e-6)


def test_atol_array_and_bad_atol_messages():
    model = penetration("impulse")
    names = model.variable_names()
    res = run(model, 0.05, atol=np.full(len(names), 1e-10))
    assert res.success
    with pytest.raises(vl.ParameterError, match="one value per variable"):
        run(model, 0.05, atol=[1e-10, 1e-10])
    with pytest.raises(vl.ParameterError, match=r"atol: no variable or parameter named "
                                                r"'bit\.x'"):
        run(model, 0.05, atol={"bit.x": 1e-9})
    with pytest.raises(vl.ParameterError, match=r"atol\['bit.s'\]"):
        run(model, 0.05, atol={"bit.s": -1.0})


# -- item 9: API edges ---------------------------------------------------------------
def test_tiny_wall_budget_is_a_budget_error():
    res = vl.simulate(penetration("impulse"), 1.0, max_wall_time=1e-9, on_failure="return")
    assert isinstance(res.error, vl.BudgetExceededError)
    assert "wall-clock budget of 1e-09 s" in res.message


def test_duplicate_output_instants_are_refused():
    with pytest.raises(vl.ParameterError, match=r"t_eval lists 0\.1.* more than once"):
        vl.simulate(penetration("impulse"), 0.2, t_eval=[0.0, 0.1, 0.1, 0.2])


@pytest.mark.parametrize("jump", [lambda t: __import__("sympy").Heaviside(t - 0.5),
                                  lambda t: __import__("sympy").sign(t - 0.5)])
def test_jump_in_time_inside_a_prescribed_force_is_refused(jump):
    with pytest.raises(vl.ParameterError, match=r"PrescribedForce 'f': force: .* jumps at "
                                                r"an instant of time.*PulseTrain"):
        vl.PrescribedForce("f", force=jump(vl.t))


def test_sign_of_a_velocity_is_compiled():
    """sign(v) of a state has a Jacobian (its derivative, 0 away from v = 0): a mass
    sliding against a constant friction force 2 sign(v) stops at t = v0 m / F."""
    import sympy as sp
    mass = vl.Mass("mass", m=2.0)
    friction = vl.PrescribedForce("friction", force=-2.0 * sp.sign(mass.flange_a.v))
    system = vl.System("s", components=[mass, friction],
                       connections=[vl.connect(friction.flange, mass.flange_a)])
    res = vl.simulate(vl.assemble(system), 0.9, init={"mass.v": 1.0}, rtol=1e-10,
                      atol=1e-12)
    assert res.final("mass.v") == pytest.approx(1.0 - 0.9, abs=1e-8)


def test_progress_callback_that_raises_keeps_the_partial_run():
    def progress(t, t_end):
        raise RuntimeError("display gone")
    res = vl.simulate(penetration("impulse"), 5.0, progress=progress, on_failure="return",
                      max_step=1e-4)
    assert res.status == "failed" and res.t.size > 1
    assert "progress callback raised RuntimeError: display gone" in res.message


@pytest.mark.parametrize("name,value,valid", [("k3", 1e300, "<= 1e+12"),
                                              ("m1", 1e-300, ">= 1e-06")])
def test_absurd_scene_parameters_are_named(name, value, valid):
    with pytest.raises(vl.ParameterError, match=re.escape(f"parameter {name} = {value:g} is "
                                                          "out of range; valid: ")
                       + ".*" + re.escape(valid)):
        run(penetration("impulse"), 0.2, params={name: value})


def test_absurd_time_scale_names_the_parameter():
    """A network whose fastest time scale is absurd for the run (a 1e-300 kg mass on
    a 1 MN/m spring: 1e-153 s) is refused before the first step, naming it."""
    mass, spring, wall = vl.Mass("mass", m=1e-300), vl.Spring("spring", k=1e6), \
        vl.Fixed("wall")
    model = vl.assemble(vl.System("s", components=[mass, spring, wall],
                                  connections=[vl.connect(wall.flange, spring.flange_a),
                                               vl.connect(spring.flange_b, mass.flange_a)]))
    res = vl.simulate(model, 1.0, init={"mass.v": 1.0}, on_failure="return")
    assert not res.success
    assert "mass.m = 1e-300" in res.message and "fastest time scale" in res.message


def test_scene_default_tolerances_follow_the_motion():
    """scenes.run(atol=None): a tenth of rtol times the scene's own displacement,
    velocity and force (scaled by the blow), so tiny blows are resolved without
    asking: the same contacts and separations as the reference, no warning."""
    from vibrolib.scenes import default_atol
    from vibrolib.scenes.common import parameter_values
    model = penetration("impulse")
    small = default_atol(model, parameter_values(model.system, {"I": 1e-6}), 1e-8)
    big = default_atol(model, parameter_values(model.system, {}), 1e-8)
    omega = math.sqrt(5e6 / 10.0)
    assert small["bit.s"] == pytest.approx(0.1 * 1e-8 * 1e-6 * omega / 5e6)
    assert big["bit.s"] / small["bit.s"] == pytest.approx(600.0 / 1e-6)
    res = run(model, 0.35, params={"I": 1e-6}, rtol=1e-10)
    assert res.success and res.warnings == []
    ref = SceneA(10.0, 5e6, 1e5, 0.5, 0.0).run(0.35, impulses=impulse_train(1e-6, 10.0, 0.35))
    # (the reference selects the first contact at the first blow as a mode, not an
    # event; its atol of 1e-15 m is 1e-5 of this motion: event times to ~1e-7 s)
    blows = {0.1, 0.2, 0.3}
    for guard in ("touch", "separate"):
        got = [e.t for e in res.events if e.guard == guard
               and not any(abs(e.t - b) < 1e-12 for b in blows)]
        assert np.allclose(got, ref.times(guard), rtol=0, atol=2e-7), guard
    assert len([e for e in res.events if e.guard == "separate"]) == 3
