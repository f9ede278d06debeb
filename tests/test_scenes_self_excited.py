"""Scene B (``vibrolib.scenes.self_excited``): the tuned sets and their scaling
rule, the wiring of the reconstruction of Fig. 1, and the two variants.

The kinematic checks compare the result's variables with the constraints the
network must impose (lever, housing following the plug) at every output
point, to 1e-12 m; the claims about the motion are in test_claims_self_excited.py.
"""

import numpy as np
import pytest

import vibrolib as vl
from references import scene_b
from references.scene_b import TABLE, TABLE_NAMES as NAMES
from vibrolib.scenes import metrics, run, self_excited, tuned_set


@pytest.mark.parametrize("f", sorted(TABLE))
def test_scaling_rule_reproduces_the_table(f):
    tuned = tuned_set(f)
    for name, want in zip(NAMES, TABLE[f]):
        want = want * 1e-3 if name == "g" else want
        # the table is rounded to 4-6 digits; its g is rounded from a 10 Hz value
        # 0.21254 mm, so allow 5e-4 (every other entry agrees to 2e-4)
        assert tuned[name] == pytest.approx(want, rel=5e-4), name


def test_target_frequency_selects_defaults_and_single_overrides_win():
    model = self_excited("rigid", f=15.0, k1=9000.0)
    s = model.system
    assert s.f == 15.0
    assert s.value("k1") == 9000.0                          # the override
    assert s.value("k2") == pytest.approx(1114.49 * 2.25)   # the rest scaled to 15 Hz
    assert s.value("g") == pytest.approx(0.2125e-3 / 2.25)
    assert (s.value("m1"), s.value("m2"), s.value("lam"), s.value("Fs"), s.value("Fk")) == \
        (1.0, 0.16, 1.0, 20.0, 15.0)                        # not scaled


def test_variants_and_their_parameters():
    rigid, coupled = self_excited("rigid"), self_excited()      # coupled is the default
    assert type(coupled.system).__name__ == "CoupledSelfExcited"
    kinds = lambda m: {c.path: type(c).__name__ for c in m.flat.leaves}   # noqa: E731
    assert kinds(rigid)["anvil"] == "Fixed" and kinds(rigid)["housing"] == "Fixed"
    assert "medium.plug" not in kinds(rigid)
    assert kinds(coupled)["housing"] == "PrescribedPosition"
    assert kinds(coupled)["medium.plug"] == "Plug"
    for name in NAMES + ("m1", "m2", "lam", "Fs", "Fk"):
        assert name in rigid.parameter_names() and name in coupled.parameter_names()
    for name in ("k3", "zeta", "D", "W"):
        assert name in coupled.parameter_names() and name not in rigid.parameter_names()
    c = coupled.system
    assert (c.value("k3"), c.value("zeta"), c.value("D"), c.value("W")) == (3e6, 0.5, 40.0, 20.0)


def test_errors_name_the_parameter():
    with pytest.raises(vl.ParameterError, match="variant = 'soft' is not valid; choose one of "
                                                "rigid, coupled"):
        self_excited("soft")
    with pytest.raises(vl.ParameterError, match=r"parameter f = -5 is out of range"):
        self_excited("rigid", f=-5)
    with pytest.raises(vl.ParameterError, match=r"unknown parameter 'k3'"):
        self_excited("rigid", k3=1e6)
    with pytest.raises(vl.ParameterError, match=r"Fk = 30 N exceeds Fs = 20 N"):
        self_excited("rigid", Fk=30.0)


@pytest.fixture(scope="module")
def coupled_run():
    model = self_excited("coupled", f=10.0)
    return model, run(model, 0.6)


def test_lever_and_housing_kinematics(coupled_run):
    model, res = coupled_run
    lam = model.system.value("lam")
    drive = model.system.value("v") * res.t
    # the housing follows the plug, x4 (sensor on the plug -> position source)
    np.testing.assert_allclose(res["housing.flange.s"], res["medium.plug.s"], rtol=0, atol=1e-14)
    # the lever: striker relative to the housing = lam * (input relative to the drive)
    lever_in = res["lever.flange_a.s"]
    np.testing.assert_allclose(res["striker.s"] - res["housing.flange.s"],
                               lam * (lever_in - drive), rtol=0, atol=1e-12)
    # the secondary spring joins the bit to the lever's input
    np.testing.assert_allclose(res["secondary_spring.s_rel"], lever_in - res["bit_x.s"],
                               rtol=0, atol=1e-12)


def test_contact_pushes_the_bit_into_the_medium(coupled_run):
    model, res = coupled_run
    touches = metrics.event_times(res, "contact", "touch", (0, res.t_end))
    assert touches.size >= 4
    F = res["contact.F"]
    assert F.min() >= -1e-9 * F.max()                      # never pulls (to round-off)
    # its peak is the independent reference's (tests/references/scene_b.py), less what
    # the output points miss of the top (~2e-5)
    _, peaks = scene_b.solve(res.t_end, 10.0).peak_contact_forces()
    assert peaks.max() * (1 - 1e-3) < F.max() < peaks.max() * (1 + 1e-6)
    # while the striker presses, the bit (at rest before) is pushed into the medium
    release = metrics.event_times(res, "contact", "release", (0, res.t_end))
    t0, t1 = touches[0], release[release > touches[0]][0]
    v = lambda t: float(np.interp(t, res.t, res["bit_z.v"]))     # noqa: E731
    assert abs(v(t0 - 1e-6)) < 1e-6 and v(t1) > 1e-2


def test_initial_state_is_static_equilibrium():
    model = self_excited("coupled", W=30.0)
    res = run(model, 0.02)                         # before the first breakaway
    assert res["bit_z.s"][0] == pytest.approx(30.0 / 3e6, rel=1e-12)
    np.testing.assert_allclose(res["bit_z.s"], 30.0 / 3e6, rtol=1e-9)
    assert np.all(res["medium.spring.F"] == pytest.approx(30.0, rel=1e-9))


def test_run_time_parameters_reuse_the_assembly():
    model = self_excited("rigid", f=10.0)
    run(model, 0.3)
    res = run(model, 0.3, params={"k_c": 2e6, "Fs": 22.0})
    assert res.stats.modes_compiled == 0
