"""Rheological models composed from Spring and Dashpot, in series and in parallel.

* Maxwell (series): held at a step stretch L the force relaxes as k L exp(-k t/c);
  under a constant force it creeps as F/k + F t/c.
* Kelvin-Voigt (parallel, also the SpringDamper element): under a constant force
  it creeps as F/k (1 - exp(-k t/c)) and recovers as x0 exp(-k t/c).
* Standard linear solid (spring parallel to a Maxwell arm): relaxation to k1 L.

The networks are massless; the node between the elements is a valid index-1
DAE.  Tolerances: RTOL = 1e-12, whole trajectories within TOL = 1e-9 of their
scale (see test_oscillators.py).
"""

import numpy as np
import pytest

import vibrolib as vl

RTOL = 1e-12
TOL = 1e-9

K = 1000.0      # N/m
C = 10.0        # N s/m
TAU = C / K     # s, relaxation / retardation time
L = 0.01        # m, step stretch
F = 5.0         # N, creep load


def assert_trajectory(actual, expected, scale):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def holder(kind):
    """Something holding the far end at x = L: a zero-speed drive or a prescribed
    position."""
    if kind == "drive":
        return vl.ConstantVelocityDrive("hold", v=0.0, s0=L)
    return vl.PrescribedPosition("hold", position=L)


def build_maxwell(end):
    """rock | spring | dashpot | end, where ``end`` has a single ``flange``."""
    rock, spring, dashpot = vl.Fixed("rock"), vl.Spring("spring", k=K), vl.Dashpot("dashpot", c=C)
    return vl.assemble(vl.System(
        "maxwell", components=[rock, spring, dashpot, end],
        connections=[vl.connect(rock.flange, spring.flange_a),
                     vl.connect(spring.flange_b, dashpot.flange_a),
                     vl.connect(dashpot.flange_b, end.flange)]))


def build_kelvin_voigt(kind):
    """rock | (spring || dashpot) | load F; ``kind`` = "parallel" composes a Spring and
    a Dashpot with three-flange connects, "spring_damper" uses the SpringDamper."""
    rock, load = vl.Fixed("rock"), vl.Force("load", F=F)
    if kind == "parallel":
        spring, dashpot = vl.Spring("spring", k=K), vl.Dashpot("dashpot", c=C)
        comps = [rock, spring, dashpot, load]
        conns = [vl.connect(rock.flange, spring.flange_a, dashpot.flange_a),
                 vl.connect(spring.flange_b, dashpot.flange_b, load.flange)]
    else:
        sd = vl.SpringDamper("spring", k=K, c=C)
        comps = [rock, sd, load]
        conns = [vl.connect(rock.flange, sd.flange_a), vl.connect(sd.flange_b, load.flange)]
    return vl.assemble(vl.System("kelvin_voigt", components=comps, connections=conns))


def build_standard_linear_solid(k1, k2, c):
    """rock | (spring k1 || (spring k2 -- dashpot c)) | hold at L."""
    rock, hold = vl.Fixed("rock"), holder("drive")
    s1, s2, dashpot = vl.Spring("s1", k=k1), vl.Spring("s2", k=k2), vl.Dashpot("dashpot", c=c)
    return vl.assemble(vl.System(
        "zener", components=[rock, s1, s2, dashpot, hold],
        connections=[vl.connect(rock.flange, s1.flange_a, s2.flange_a),
                     vl.connect(s2.flange_b, dashpot.flange_a),
                     vl.connect(dashpot.flange_b, s1.flange_b, hold.flange)]))


# ----------------------------------------------------------------------------- exact
def exact_maxwell_relaxation(t):
    """Spring force k L exp(-t/tau); the dashpot takes up the stretch L - f/k."""
    return K * L * np.exp(-t / TAU)


def exact_maxwell_creep(t):
    """End position under F, dashpot initially unstretched: F/k + F t / c."""
    return F / K + F * t / C


def exact_kelvin_voigt_creep(t):
    """x = F/k (1 - exp(-t/tau))."""
    return F / K * (1 - np.exp(-t / TAU))


def exact_kelvin_voigt_recovery(t, x0):
    """Unloaded from x0: x = x0 exp(-t/tau)."""
    return x0 * np.exp(-t / TAU)


def exact_sls_relaxation(t, k1, k2, c):
    """Total force k1 L + k2 L exp(-k2 t / c)."""
    return k1 * L + k2 * L * np.exp(-k2 * t / c)


# ----------------------------------------------------------------------------- tests
@pytest.mark.parametrize("kind", ["drive", "prescribed"])
@pytest.mark.parametrize("init", [{"spring.s_rel": L}, {"spring.f": K * L},
                                  {"dashpot.s_rel": 0.0}])
def test_maxwell_relaxation(kind, init):
    """Series Spring-Dashpot held at stretch L (given as the spring's stretch, the
    spring's force or the dashpot's zero stretch): f = k L exp(-k t / c) over 8 tau."""
    res = vl.simulate(build_maxwell(holder(kind)), 8 * TAU, init=init, rtol=RTOL,
                      atol=1e-12 * L)
    f = exact_maxwell_relaxation(res.t)
    assert res["spring.f"][0] == pytest.approx(K * L, rel=1e-12)
    assert_trajectory(res["spring.f"], f, K * L)
    assert_trajectory(res["spring.s_rel"], f / K, L)
    assert_trajectory(res["dashpot.s_rel"], L - f / K, L)
    assert_trajectory(res["hold.flange.s"], np.full(res.t.shape, L), L)


def test_maxwell_creep():
    """Series Spring-Dashpot under a constant force: instantaneous stretch F/k of the
    spring, then viscous flow at F/c."""
    t_end = 5 * TAU
    res = vl.simulate(build_maxwell(vl.Force("load", F=F)), t_end, rtol=RTOL, atol=1e-14)
    scale = exact_maxwell_creep(t_end)
    assert_trajectory(res["load.flange.s"], exact_maxwell_creep(res.t), scale)
    assert_trajectory(res["spring.s_rel"], np.full(res.t.shape, F / K), F / K)
    assert_trajectory(res["dashpot.s_rel"], F * res.t / C, scale)


@pytest.mark.parametrize("kind", ["parallel", "spring_damper"])
def test_kelvin_voigt_creep(kind):
    """Spring || Dashpot under a constant force: x = F/k (1 - exp(-k t / c)); the spring
    carries k x and the rest, F - k x, goes through the dashpot."""
    res = vl.simulate(build_kelvin_voigt(kind), 8 * TAU, rtol=RTOL, atol=1e-12 * F / K)
    x = exact_kelvin_voigt_creep(res.t)
    assert_trajectory(res["load.flange.s"], x, F / K)
    assert_trajectory(res["spring.s_rel"], x, F / K)
    if kind == "parallel":
        assert_trajectory(res["spring.f"], K * x, F)


@pytest.mark.parametrize("kind", ["parallel", "spring_damper"])
def test_kelvin_voigt_recovery(kind):
    """The same element unloaded (params load.F = 0) from x0 creeps back: x0 exp(-t/tau)."""
    x0 = F / K
    res = vl.simulate(build_kelvin_voigt(kind), 8 * TAU, params={"load.F": 0.0},
                      init={"load.flange.s": x0}, rtol=RTOL, atol=1e-12 * x0)
    assert_trajectory(res["load.flange.s"], exact_kelvin_voigt_recovery(res.t, x0), x0)


def test_standard_linear_solid_relaxation():
    """Spring k1 parallel to a Maxwell arm (k2, c), held at L: the force relaxes from
    (k1 + k2) L to k1 L with time constant c / k2."""
    k1, k2, c = 400.0, 1000.0, 10.0
    res = vl.simulate(build_standard_linear_solid(k1, k2, c), 8 * c / k2,
                      init={"s2.s_rel": L}, rtol=RTOL, atol=1e-12 * L)
    total = res["s1.f"] + res["s2.f"]
    expected = exact_sls_relaxation(res.t, k1, k2, c)
    assert_trajectory(total, expected, (k1 + k2) * L)
    assert_trajectory(res["hold.flange.f"], -expected, (k1 + k2) * L)
    assert_trajectory(res["s1.f"], np.full(res.t.shape, k1 * L), k1 * L)


@pytest.mark.parametrize("case", ["relaxation", "pull_from_rest"])
def test_series_elements_carry_the_same_force(case):
    """In series the dashpot's force ``dashpot.f`` must equal the spring's at every
    output point (force balance of the massless node between them) and follow the
    exact law, to the same 1e-9 of the scale as the spring's force: held at L
    (relaxation) and pulled from rest at speed V (f = c V (1 - exp(-k t/c)))."""
    if case == "relaxation":
        res = vl.simulate(build_maxwell(holder("drive")), 8 * TAU, init={"spring.s_rel": L},
                          rtol=RTOL, atol=1e-12 * L)
        f, scale = exact_maxwell_relaxation(res.t), K * L
    else:
        v = 0.25
        res = vl.simulate(build_maxwell(vl.ConstantVelocityDrive("hold", v=v)), 8 * TAU,
                          rtol=RTOL, atol=1e-12 * L)
        f, scale = C * v * (1 - np.exp(-res.t / TAU)), C * v
    assert_trajectory(res["spring.f"], f, scale)
    assert_trajectory(res["dashpot.f"], res["spring.f"], scale)
    assert_trajectory(res["dashpot.f"], f, scale)
