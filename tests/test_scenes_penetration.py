"""Scene A (``vibrolib.scenes.penetration``): its parameters, its wiring, and its
trajectories against the independent reference of ``references/scene_a.py``
(SCENES.md's equations integrated by scipy's DOP853 at rtol 1e-12).

Tolerances: the scene runs at RTOL = 1e-10, ATOL = 1e-12; positions within
REL = 2e-7 of their scale (measured 1e-9 .. 2e-8), velocities within REL of
the largest velocity, switching instants within 1e-9 s (measured 1e-11 s).
"""

import math

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.scenes import metrics, penetration, run

from references.scene_a import SceneA, impulse_train, pulse_edges

RTOL, ATOL = 1e-10, 1e-12
REL = 2e-7
T_EVENT = 1e-9


def leaf_types(model):
    return {type(c).__name__ for c in model.flat.leaves}


def scene_parameter_names(model):
    return [n for n in model.system._declarations
            if isinstance(model.system._declarations[n], vl.Parameter)]


# ----------------------------------------------------------------------------- structure
@pytest.mark.parametrize("excitation, names, source", [
    ("impulse", ["I", "f"], "ImpulseTrain"),
    ("pulse", ["F0", "tau", "f"], "PulseTrain"),
    ("sweep", ["F0", "f0", "rate"], "SweptSine"),
    ("sine", ["F0", "f"], "Sine"),
])
def test_parameters_and_components_of_each_excitation(excitation, names, source):
    model = penetration(excitation)
    assert scene_parameter_names(model) == ["m1", "k3", "D", "zeta", "W"] + names
    # the SCENES.md names are the model's run-time parameters, at the top level
    for name in ["m1", "k3", "D", "zeta", "W"] + names:
        assert name in model.parameter_names()
    sources = {"ImpulseTrain", "PulseTrain", "SweptSine", "Sine"}
    assert leaf_types(model) & sources == {source}      # nothing the scene does not need
    assert {"Mass", "Dashpot", "Force", "Fixed"} <= leaf_types(model)


def test_documented_defaults():
    s = penetration("impulse").system
    assert (s.value("m1"), s.value("k3"), s.value("D"), s.value("zeta"), s.value("W")) == \
        (10.0, 5e6, 1e5, 0.5, 0.0)
    assert (s.value("I"), s.value("f")) == (600.0, 10.0)
    p = penetration("pulse").system
    assert (p.value("F0"), p.value("tau"), p.value("f")) == (3e5, 0.002, 10.0)
    w = penetration("sweep").system
    assert (w.value("rate"), w.value("zeta"), w.value("W")) == (1.0, 0.1, 6.5e4)


def test_unknown_parameter_and_excitation_are_named():
    with pytest.raises(vl.ParameterError, match=r"unknown parameter 'F0'.*valid parameters: "
                                                r"D, I, W, f, k3, m1, zeta"):
        penetration("impulse", F0=1.0)
    with pytest.raises(vl.ParameterError, match=r"excitation = 'hammer' is not valid; choose "
                                                r"one of impulse, pulse, sweep, sine"):
        penetration("hammer")
    with pytest.raises(vl.ParameterError, match=r"parameter k3 = -1 is out of range"):
        penetration("pulse", k3=-1.0)


# ----------------------------------------------------------------------------- physics
def reference_for(model, t_end, params=None):
    s = model.system
    value = lambda n: float((params or {}).get(n, s.value(n)))      # noqa: E731
    kw, force = {}, None
    if s.excitation == "impulse":
        kw["impulses"] = impulse_train(value("I"), value("f"), t_end)
    elif s.excitation == "pulse":
        kw["edges"] = pulse_edges(value("F0"), value("tau"), value("f"), t_end)
    elif s.excitation == "sine":
        force = lambda t: value("F0") * math.sin(2 * math.pi * value("f") * t)   # noqa: E731
    else:
        force = lambda t: value("F0") * math.sin(                               # noqa: E731
            2 * math.pi * (value("f0") * t + value("rate") * t * t / 2))
    return SceneA(value("m1"), value("k3"), value("D"), value("zeta"), value("W"), force), kw


CASES = [
    ("impulse", dict(I=600.0, f=15.0), None),                # bit rebounds off the medium
    ("impulse", dict(I=600.0, f=15.0, W=2e4), None),         # thrust keeps it on
    ("pulse", dict(F0=3e5, f=20.0), None),
    ("pulse", dict(F0=2.5e5, f=20.0, W=3e4, k3=2e6), None),
    ("sine", dict(f=110.0, F0=2e4), 0.3),                    # near resonance: slips
    ("sweep", dict(f0=90.0, rate=100.0), 0.3),               # through the resonance
]


@pytest.mark.slow
@pytest.mark.parametrize("excitation, params, t_end", CASES)
def test_trajectory_matches_the_reference(excitation, params, t_end):
    model = penetration(excitation, **params)
    t_end = t_end or model.system.default_t_end(model.system.value)
    res = run(model, t_end, rtol=RTOL, atol=ATOL, t_eval=None)   # every solver step
    # compare at the solver's steps, leaving out event instants (both one-sided
    # limits are stored there) and the points within a few ulp of them
    t = res.t
    event_times = np.array([e.t for e in res.events])
    near = np.min(np.abs(t[:, None] - event_times[None, :]), axis=1) < 1e-12
    keep = ~near & (t > 0) & (t < t_end)
    grid = t[keep]
    ref, kw = reference_for(model, t_end)
    ref.run(t_end, t_eval=grid, **kw)
    _, x3, v3, x4 = ref.samples
    sim = {n: res[n][keep] for n in ("bit.s", "bit.v", "medium.plug.s")}
    scale_x = max(np.max(np.abs(x3)), np.max(np.abs(x4)), 1e-3)
    scale_v = np.max(np.abs(v3))
    assert np.max(np.abs(sim["bit.s"] - x3)) < REL * scale_x
    assert np.max(np.abs(sim["medium.plug.s"] - x4)) < REL * scale_x
    assert np.max(np.abs(sim["bit.v"] - v3)) < REL * scale_v
    final = metrics.final_values(model, res)
    assert final["x3"] == pytest.approx(ref.final[0], abs=REL * scale_x)
    assert final["x4"] == pytest.approx(ref.final[2], abs=REL * scale_x)
    assert final["v3"] == pytest.approx(ref.final[1], abs=REL * scale_v)
    for guard in ("yield", "arrest"):
        got = metrics.event_times(res, "medium.plug", guard, (0.0, t_end))
        want = ref.times(guard)
        assert got.size == want.size > 0
        assert np.max(np.abs(got - want)) < T_EVENT


def test_run_time_parameters_reuse_the_assembly():
    model = penetration("pulse")
    run(model, 0.25, rtol=RTOL, atol=ATOL)
    params = {"k3": 2e6, "F0": 2.5e5, "zeta": 0.8, "W": 1e4}
    res = run(model, 0.25, params=params, rtol=RTOL, atol=ATOL)
    assert res.stats.modes_compiled == 0                      # no symbolic work repeated
    ref, kw = reference_for(model, 0.25, params)
    ref.run(0.25, **kw)
    assert res.final("medium.plug.s") == pytest.approx(ref.final[2], rel=REL)
    assert res.final("bit.s") == pytest.approx(ref.final[0], rel=REL)


def test_thrust_starts_in_static_equilibrium():
    model = penetration("impulse", I=0.0, W=3e4)
    res = run(model, 0.05, rtol=RTOL, atol=ATOL)
    assert res["bit.s"][0] == pytest.approx(3e4 / 5e6, rel=1e-14)
    np.testing.assert_allclose(res["bit.s"], 3e4 / 5e6, rtol=1e-10)
    assert np.max(np.abs(res["bit.v"])) < 1e-12
    assert np.all(res["medium.plug.s"] == 0.0)


@pytest.mark.slow
def test_a_blow_at_t_end_is_not_applied():
    """Ten periods of 1/f end exactly on the tenth blow: the final state is its left limit."""
    model = penetration("impulse", f=15.0, W=2e4)
    t_end = 10 / 15.0
    res = run(model, t_end, rtol=RTOL, atol=ATOL)
    blows = [e.t for e in res.events if e.guard == "impulse"]
    assert len(blows) == 9 and blows[-1] == pytest.approx(9 / 15.0, rel=1e-12)
    assert abs(res.final("bit.v")) < 1e-6                     # at rest, not I/m1 = 60 m/s
    later = run(model, t_end + 1e-6, rtol=RTOL, atol=ATOL)
    assert later.final("bit.v") == pytest.approx(600.0 / 10.0, rel=1e-3)
