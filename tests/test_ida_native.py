"""The IDA path through its own IDA memory (solvers/sundials.py, solvers/ida.py).

Checked against independent results: a state held by der(x) = 0 must not change
IDA's steps (against the same network without it), the advancing loop must give
the event log of the step-by-step loop, and scikit-sundae's own IDA (the
fallback) must give the same run as the native memory.
"""

import math

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.scenes import penetration, run
from vibrolib.solvers import sundials

M, K, V0 = 10.0, 5e6, 1.0          # kg, N/m, m/s


def _oscillator(with_plug: bool):
    bit, rock = vl.Mass("bit", m=M), vl.Fixed("rock")
    if with_plug:
        # a plug that never yields (peak force V0 sqrt(K M) = 7 kN << D): its
        # position is a state held by der(x) = 0 in the stuck mode
        medium = vl.PrandtlPlug("medium", k=K, D=1e9, unilateral=False)
    else:
        medium = vl.Spring("medium", k=K)
    return vl.assemble(vl.System("osc", components=[bit, medium, rock], connections=[
        vl.connect(bit.flange_b, medium.flange_a), vl.connect(medium.flange_b, rock.flange)]))


@pytest.mark.skipif(not sundials.available(), reason="the native IDA calls are unavailable")
def test_a_held_state_does_not_loosen_the_error_test():
    """The stuck plug adds an unknown with der(x4) = 0 and no local error; with the
    tolerances scaled to the moving unknowns IDA works as for the spring alone: the
    error against the closed form x = V0/w sin(w t) within 10 % of the spring's, the
    steps within 2 % (measured: 0.98 times the error, 0.6 % more steps; without the
    scaling 1.37 times the error with 3.6 % fewer steps)."""
    w = math.sqrt(K / M)
    t_end = 20 * 2 * math.pi / w
    runs, errors = {}, {}
    for plug in (False, True):
        res = runs[plug] = vl.simulate(_oscillator(plug), t_end, init={"bit.v": V0},
                                       rtol=1e-8, atol=1e-10)
        errors[plug] = np.abs(res["bit.s"] - V0 / w * np.sin(w * res.t)).max()
    assert len(runs[True].events) == 0
    assert errors[True] < 1.1 * errors[False]
    assert abs(runs[True].stats.steps - runs[False].stats.steps) < 0.02 * runs[False].stats.steps


SCENE_A = dict(I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5, m1=10.0)


@pytest.fixture(scope="module")
def scene_a():
    return penetration("impulse", **SCENE_A)


def _log(res):
    return [(e.component, e.guard) for e in res.events], np.array([e.t for e in res.events])


@pytest.mark.skipif(not sundials.available(), reason="the native IDA calls are unavailable")
def test_advancing_with_band_exit_roots_keeps_the_event_log(scene_a):
    """With an output grid IDA advances in its normal mode, also while guards are
    shifted after a restart (their shifts are released at band-exit roots); without
    one the loop steps and releases them at step ends.  Same events, in order, at
    the same instants to 1e-9 s (0.1 s of 0.5 s of scene A at rtol 1e-8)."""
    a = run(scene_a, 0.5, rtol=1e-8, atol=1e-10, t_eval=np.array([0.5]))
    b = run(scene_a, 0.5, rtol=1e-8, atol=1e-10)
    (na, ta), (nb, tb) = _log(a), _log(b)
    assert len(na) > 20 and na == nb
    assert np.abs(ta - tb).max() < 1e-9
    assert a.final("bit.s") == pytest.approx(b.final("bit.s"), rel=1e-9)


def test_scikit_sundae_fallback_gives_the_same_run(scene_a, monkeypatch):
    """The integrator falls back to sksundae.ida.IDA where the libraries cannot be
    driven directly: the same events and final state (0.3 s of scene A)."""
    native = run(scene_a, 0.3, rtol=1e-8, atol=1e-10)
    monkeypatch.setattr(sundials, "available", lambda: False)
    fallback = run(scene_a, 0.3, rtol=1e-8, atol=1e-10)
    (na, ta), (nb, tb) = _log(native), _log(fallback)
    assert len(na) > 10 and na == nb
    assert np.abs(ta - tb).max() < 1e-9
    assert fallback.final("bit.s") == pytest.approx(native.final("bit.s"), rel=1e-9)
    assert fallback.final("medium.plug.s") == pytest.approx(native.final("medium.plug.s"),
                                                            rel=1e-9)


def test_a_sundials_build_with_other_index_types_is_not_driven_natively(monkeypatch):
    """The ctypes declarations assume 32-bit indices and doubles: a build with
    64-bit indices would be misread silently, so it falls back to scikit-sundae."""
    from sksundae import _cy_common
    config = dict(_cy_common.config, SUNDIALS_INT_TYPE="int64_t")
    monkeypatch.setattr(_cy_common, "config", config)
    monkeypatch.setattr(sundials, "_LIB", None)
    monkeypatch.setattr(sundials, "_FAILED", None)
    assert sundials.available() is False
    assert "SUNDIALS_INT_TYPE" in str(sundials._FAILED)
