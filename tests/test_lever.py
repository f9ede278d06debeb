"""The ideal lever: kinematics x_b = lam x_a, equivalent mass m_a + lam^2 m_b, and
force ratio F_out = F_in / lam (power balance), for a reducing, an amplifying
and a reversing lever.

Tolerances: RTOL = 1e-12, whole trajectories within TOL = 1e-9 of their scale
(see test_oscillators.py).
"""

import numpy as np
import pytest

import vibrolib as vl

RTOL = 1e-12
TOL = 1e-9

MA, MB = 2.0, 3.0   # kg
F = 4.0             # N
LAMS = [0.5, 2.0, -1.5]


def assert_trajectory(actual, expected, scale):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def supports(lever):
    """Both lever supports on Fixed ground."""
    ga, gb = vl.Fixed("ground_a"), vl.Fixed("ground_b")
    return [ga, gb], [vl.connect(lever.support_a, ga.flange), vl.connect(lever.support_b, gb.flange)]


def build_lever_masses(lam, spring_k=None):
    """push -> mass_a -> lever(lam) -> mass_b; optionally a spring from ground to mass_a."""
    a, b = vl.Mass("mass_a", m=MA), vl.Mass("mass_b", m=MB)
    lever, push = vl.Lever("lever", lam=lam), vl.Force("push", F=F)
    ground, conns = supports(lever)
    comps = [a, b, lever, push] + ground
    conns += [vl.connect(push.flange, a.flange_a),
              vl.connect(a.flange_b, lever.flange_a),
              vl.connect(lever.flange_b, b.flange_a)]
    if spring_k is not None:
        rock, spring = vl.Fixed("rock"), vl.Spring("spring", k=spring_k)
        comps += [rock, spring]
        conns += [vl.connect(rock.flange, spring.flange_a), vl.connect(spring.flange_b, b.flange_b)]
    return vl.assemble(vl.System("lever_masses", components=comps, connections=conns))


def build_lever_on_spring(lam, k):
    """push -> (massless) lever input; lever output -> mass_b on a spring to ground."""
    b, lever, push = vl.Mass("mass_b", m=MB), vl.Lever("lever", lam=lam), vl.Force("push", F=F)
    rock, spring = vl.Fixed("rock"), vl.Spring("spring", k=k)
    ground, conns = supports(lever)
    conns += [vl.connect(push.flange, lever.flange_a),
              vl.connect(lever.flange_b, b.flange_a),
              vl.connect(b.flange_b, spring.flange_a),
              vl.connect(spring.flange_b, rock.flange)]
    return vl.assemble(vl.System("lever_spring", components=[b, lever, push, rock, spring] + ground,
                                 connections=conns))


def build_lever_blocked(lam):
    """push -> lever input; lever output held by a Fixed stop (a static network)."""
    lever, push, stop = vl.Lever("lever", lam=lam), vl.Force("push", F=F), vl.Fixed("stop")
    ground, conns = supports(lever)
    conns += [vl.connect(push.flange, lever.flange_a), vl.connect(lever.flange_b, stop.flange)]
    return vl.assemble(vl.System("lever_blocked", components=[lever, push, stop] + ground,
                                 connections=conns))


# ----------------------------------------------------------------------------- exact
def equivalent_mass(lam):
    return MA + lam ** 2 * MB


def exact_accelerated(t, lam):
    """F on mass_a drives m_eq = m_a + lam^2 m_b: x_a = F t^2 / (2 m_eq), x_b = lam x_a."""
    xa = F * t ** 2 / (2 * equivalent_mass(lam))
    return xa, lam * xa


def exact_lever_oscillator(t, lam, k, xb0):
    """Spring k on the output: w^2 = lam^2 k / m_eq about the static point
    x_b* = lam F / (lam^2 k); released at x_b = xb0 from rest."""
    w = np.sqrt(lam ** 2 * k / equivalent_mass(lam))
    xs = F / (lam * k)
    return xs + (xb0 - xs) * np.cos(w * t), w


def exact_force_ratio_response(t, lam, k):
    """Massless lever, F on the input: the output mass feels F / lam,
    x_b = F / (lam k) (1 - cos(sqrt(k/m_b) t))."""
    return F / (lam * k) * (1 - np.cos(np.sqrt(k / MB) * t))


# ----------------------------------------------------------------------------- tests
@pytest.mark.parametrize("lam", LAMS)
def test_equivalent_mass_under_constant_force(lam):
    """A force on mass_a accelerates m_a + lam^2 m_b, and x_b = lam x_a throughout."""
    t_end = 0.5
    res = vl.simulate(build_lever_masses(lam), t_end, rtol=RTOL, atol=1e-14)
    xa, xb = exact_accelerated(res.t, lam)
    scale = F * t_end ** 2 / (2 * equivalent_mass(lam))
    assert_trajectory(res["mass_a.s"], xa, scale)
    assert_trajectory(res["mass_b.s"], xb, abs(lam) * scale)
    # the lever passes F m_b lam / m_eq to mass_b: flange_b.f = -m_b * a_b
    a_b = lam * F / equivalent_mass(lam)
    assert_trajectory(res["lever.flange_b.f"], np.full(res.t.shape, -MB * a_b), F)


@pytest.mark.parametrize("lam", LAMS)
def test_equivalent_mass_sets_frequency(lam):
    """A spring k on the output side: the input mass oscillates at
    w = |lam| sqrt(k / (m_a + lam^2 m_b)) about x_b* = F / (lam k)."""
    k, xb0 = 2000.0, 0.0
    _, w = exact_lever_oscillator(np.zeros(1), lam, k, xb0)
    t_end = 3 * 2 * np.pi / w
    scale = abs(F / (lam * k))
    res = vl.simulate(build_lever_masses(lam, spring_k=k), t_end, rtol=RTOL, atol=1e-12 * scale)
    xb, _ = exact_lever_oscillator(res.t, lam, k, xb0)
    assert_trajectory(res["mass_b.s"], xb, 2 * scale)
    assert_trajectory(res["mass_a.s"], xb / lam, 2 * scale / abs(lam))


@pytest.mark.parametrize("lam", LAMS)
def test_force_ratio_dynamic(lam):
    """F on the massless input: the output mass moves as under F / lam, and every
    flange force follows the power balance F_in dx_a = F_out dx_b."""
    k = 1500.0
    w = np.sqrt(k / MB)
    scale = abs(F / (lam * k))
    res = vl.simulate(build_lever_on_spring(lam, k), 3 * 2 * np.pi / w, rtol=RTOL,
                      atol=1e-12 * scale)
    xb = exact_force_ratio_response(res.t, lam, k)
    ones = np.ones(res.t.shape)
    assert_trajectory(res["mass_b.s"], xb, 2 * scale)
    assert_trajectory(res["lever.flange_a.s"], xb / lam, 2 * scale / abs(lam))
    assert_trajectory(res["lever.flange_a.f"], F * ones, F)
    assert_trajectory(res["lever.flange_b.f"], -F / lam * ones, F / abs(lam))
    assert_trajectory(res["lever.support_a.f"], -F * ones, F)
    assert_trajectory(res["lever.support_b.f"], F / lam * ones, F / abs(lam))


@pytest.mark.parametrize("lam", LAMS)
def test_force_ratio_static(lam):
    """Lever output against a stop: the stop takes F / lam, the input support -F."""
    res = vl.simulate(build_lever_blocked(lam), 1.0, t_eval=np.linspace(0.0, 1.0, 5))
    ones = np.ones(res.t.shape)
    assert res.t.size == 5
    np.testing.assert_allclose(res["stop.flange.f"], F / lam * ones, rtol=1e-12)
    np.testing.assert_allclose(res["ground_a.flange.f"], F * ones, rtol=1e-12)
    np.testing.assert_allclose(res["ground_b.flange.f"], -F / lam * ones, rtol=1e-12)
