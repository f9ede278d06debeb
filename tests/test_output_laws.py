"""Outputs defined by a law of the state equal that law on the returned state.

An eliminated variable (an output such as a friction force) is evaluated from the
solution after the run.  When the same variable is also fixed by a balance in
the mode's derivatives (``f = F - m der(v)`` for a mass pushed through a
friction element), the two expressions agree on the exact solution but not on
the integrator's, whose ``y'`` is less accurate than its ``y``: a table-law
friction force taken from the balance was off its own law by 3.2e-5 N on the
solver's steps at rtol 1e-10.  The output must follow its law: here friction in
slip (table and exponential laws), a Kelvin-Voigt contact force (closed and
clamped) and a plug's force in slip, each compared with the law evaluated
independently (numpy) on the returned states, on the solver's own steps and on
a 1 ms grid.  Tolerance: LAW_TOL = 1e-12 of the force scale (measured <= 5e-15
after the fix; before it 3.2e-5 N = 2.1e-6 of the scale for the table law on the
solver's steps, 9.8e-6 N on the grid; 1.2e-6 N and 2.3e-7 N for the exponential
law).  The contact and plug cases held before the fix too (their laws are
linear and were already taken from the law); they guard the elimination order.
"""

import numpy as np
import pytest

import vibrolib as vl

LAW_TOL = 1e-12
RTOL, ATOL = 1e-10, 1e-12
V_TAB = 12.0 * np.arange(50) / 49
TABLE = np.column_stack([V_TAB, 5 + V_TAB + 10 * np.exp(-2 * V_TAB)])


def table_law(v):
    """The table's force at speed ``v``: linear interpolation, extrapolated
    linearly beyond both ends (as the component's law)."""
    V, F = TABLE[:, 0], TABLE[:, 1]
    out = np.interp(v, V, F)
    lo, hi = v < V[0], v > V[-1]
    out[lo] = F[0] + (F[1] - F[0]) / (V[1] - V[0]) * (v[lo] - V[0])
    out[hi] = F[-1] + (F[-1] - F[-2]) / (V[-1] - V[-2]) * (v[hi] - V[-1])
    return out


def friction_model(law):
    mass = vl.Mass("mass", m=1.0)
    if law == "table":
        fr = vl.DryFriction("fr", Fs=15.0, law="table", table=TABLE)
    else:
        fr = vl.DryFriction("fr", Fs=15.0, Fk=10.0, v_s=0.3)
    force, ground = vl.Sine("force", F0=25.0, f=0.25), vl.Fixed("ground")
    return vl.assemble(vl.System("s", components=[mass, fr, force, ground], connections=[
        vl.connect(force.flange, mass.flange_a, fr.flange_a),
        vl.connect(fr.flange_b, ground.flange)]))


def _grids():
    return [pytest.param(np.linspace(0.0, 5.0, 5001), id="grid"),
            pytest.param(None, id="own-steps")]


@pytest.mark.parametrize("t_eval", _grids())
@pytest.mark.parametrize("law", ["table", "exponential"])
def test_friction_force_in_slip_follows_its_law(law, t_eval):
    res = vl.simulate(friction_model(law), 5.0, t_eval=t_eval, rtol=RTOL, atol=ATOL)
    assert res.success, res.message
    v, f, mode = res["mass.v"], res["fr.f"], res["fr.mode"]   # 1 slip_pos, 2 slip_neg
    slip = mode != 0
    assert slip.sum() > 100 and (mode == 1).any() and (mode == 2).any()
    sign = np.where(mode == 1, 1.0, -1.0)
    if law == "table":
        law_f = sign * table_law(sign * v)
    else:
        law_f = sign * (10.0 + 5.0 * np.exp(-sign * v / 0.3))
    err = np.abs(f - law_f)[slip]
    assert err.max() <= LAW_TOL * 15.0, f"max |f - law(v)| = {err.max():.3g} N"


def contact_model():
    """A free mass at 1 m/s onto a wall through an elastogap contact (closed and
    clamped phases), k = 1e6 N/m, c = 1e3 N s/m, gap 1 mm."""
    bit, rock = vl.Mass("bit", m=1.0), vl.Fixed("rock")
    contact = vl.KelvinVoigtContact("contact", k=1e6, c=1e3, g=1e-3, law="elastogap")
    return vl.assemble(vl.System("drop", components=[bit, contact, rock], connections=[
        vl.connect(bit.flange_b, contact.flange_a), vl.connect(contact.flange_b, rock.flange)]))


@pytest.mark.parametrize("t_eval", [pytest.param(np.linspace(0, 4e-3, 4001), id="grid"),
                                    pytest.param(None, id="own-steps")])
def test_contact_force_follows_its_law(t_eval):
    res = vl.simulate(contact_model(), 4e-3, t_eval=t_eval, rtol=RTOL, atol=1e-13,
                      init={"bit.v": 1.0})
    assert res.success, res.message
    codes = {name: c for c, name in res.mode_codes("contact").items()}
    mode = res["contact.mode"]
    delta, rate = res["bit.s"] - 1e-3, res["bit.v"]       # penetration and its rate
    law = {"closed": 1e6 * delta + 1e3 * rate, "clamped": 2e6 * delta,
           "releasing": 0 * delta, "open": 0 * delta}
    scale = 1e6 * np.abs(delta).max()
    assert (mode == codes["closed"]).sum() > 20 and (mode == codes["clamped"]).sum() > 20
    for name, expected in law.items():
        sel = mode == codes[name]
        err = np.abs(res["contact.F"] - expected)[sel]
        assert err.size == 0 or err.max() <= LAW_TOL * scale, \
            f"{name}: max |F - law| = {err.max():.3g} N of {scale:.3g} N"


def plug_model():
    """A mass pushed by a sine force through a spring onto a two-sided plug."""
    mass, spring = vl.Mass("mass", m=1.0), vl.Spring("spring", k=1e4)
    plug = vl.Plug("plug", D=50.0, two_sided=True)
    force, ground = vl.Sine("force", F0=80.0, f=2.0), vl.Fixed("ground")
    return vl.assemble(vl.System("p", components=[mass, spring, plug, force, ground],
                                 connections=[
        vl.connect(force.flange, mass.flange_a), vl.connect(mass.flange_b, spring.flange_a),
        vl.connect(spring.flange_b, plug.flange_a), vl.connect(plug.flange_b, ground.flange)]))


@pytest.mark.parametrize("t_eval", [pytest.param(np.linspace(0, 2, 2001), id="grid"),
                                    pytest.param(None, id="own-steps")])
def test_plug_and_spring_force_in_slip_follow_their_laws(t_eval):
    res = vl.simulate(plug_model(), 2.0, t_eval=t_eval, rtol=RTOL, atol=ATOL)
    assert res.success, res.message
    codes = {name: c for c, name in res.mode_codes("plug").items()}
    mode = res["plug.mode"]
    for name, sign in (("slipping", 1.0), ("slipping_back", -1.0)):
        sel = mode == codes[name]
        assert sel.sum() > 10, name
        assert np.abs(res["plug.f"][sel] - sign * 50.0).max() <= LAW_TOL * 50.0
    # the spring's force from its own law on the returned positions, in every mode
    spring_f = 1e4 * (res["plug.flange_a.s"] - res["mass.s"])
    assert np.abs(res["spring.f"] - spring_f).max() <= LAW_TOL * 1e4 * np.abs(
        res["mass.s"]).max() + LAW_TOL * 50
