"""Energy: conserved in undamped networks, balanced in damped and forced ones.

E = sum 1/2 m v^2 + sum 1/2 k s_rel^2 is evaluated on the solution with
``res.evaluate`` (sympy expressions of the components' symbols).  Undamped, E(t)
must stay at E(0); with dashpots, E(0) - E(t) must equal the dissipated energy
integral of c v_rel^2 (cumulative Simpson on a fine output grid); with a source,
the work it does (integral of the power measured by a PowerSensor) must equal
the change of E plus the dissipation.

Tolerances: RTOL = 1e-12.  BDF damps a little (numerically), so E drifts
linearly in time: over the 1 s runs here (2-8 periods) the measured drift is
1.2e-9 to 2.5e-9 of E(0); the conservation tests allow ETOL = 5e-9 of E(0).
The balance tests (damped, forced) allow ETOL of the energy scale too, which
covers the quadrature's error.
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

import vibrolib as vl

RTOL = 1e-12
ETOL = 5e-9


def energy_of(masses, springs):
    """Sympy expression of the kinetic plus elastic energy of a network."""
    kinetic = sum(m.m * m.v ** 2 / 2 for m in masses)
    elastic = sum(s.k * s.s_rel ** 2 / 2 for s in springs)
    return kinetic, elastic


def integral(t, y):
    """int_0^t y dt on the output grid (cumulative Simpson), starting at 0."""
    return np.concatenate([[0.0], cumulative_simpson(y, x=t)])


# ----------------------------------------------------------------------------- builders
def build_three_mass_chain():
    """rock | k1 | m1 | k2 | m2 | k3 | m3 (free end)."""
    rock = vl.Fixed("rock")
    masses = [vl.Mass("m1", m=1.0), vl.Mass("m2", m=2.5), vl.Mass("m3", m=0.7)]
    springs = [vl.Spring("k1", k=900.0), vl.Spring("k2", k=400.0), vl.Spring("k3", k=1500.0)]
    conns = [vl.connect(rock.flange, springs[0].flange_a)]
    for s, m in zip(springs, masses):
        conns.append(vl.connect(s.flange_b, m.flange_a))
    for m, s in zip(masses[:-1], springs[1:]):
        conns.append(vl.connect(m.flange_b, s.flange_a))
    model = vl.assemble(vl.System("chain3", components=[rock] + masses + springs,
                                  connections=conns))
    return model, masses, springs


def build_lever_network(lam):
    """spring_a | mass_a -> lever(lam) -> mass_b | spring_b, both springs to ground."""
    ma, mb = vl.Mass("mass_a", m=2.0), vl.Mass("mass_b", m=0.5)
    sa, sb = vl.Spring("spring_a", k=700.0), vl.Spring("spring_b", k=300.0)
    lever = vl.Lever("lever", lam=lam)
    g = [vl.Fixed(n) for n in ("ground_a", "ground_b", "rock_a", "rock_b")]
    conns = [vl.connect(g[2].flange, sa.flange_a), vl.connect(sa.flange_b, ma.flange_a),
             vl.connect(ma.flange_b, lever.flange_a), vl.connect(lever.flange_b, mb.flange_a),
             vl.connect(mb.flange_b, sb.flange_a), vl.connect(sb.flange_b, g[3].flange),
             vl.connect(lever.support_a, g[0].flange), vl.connect(lever.support_b, g[1].flange)]
    model = vl.assemble(vl.System("lever_net", components=[ma, mb, sa, sb, lever] + g,
                                  connections=conns))
    return model, [ma, mb], [sa, sb]


def build_damped_two_mass(source=None):
    """rock | spring_damper(k1, c1) | m1 | spring k2 || dashpot c2 | m2 [<- source]."""
    rock = vl.Fixed("rock")
    m1, m2 = vl.Mass("m1", m=1.0), vl.Mass("m2", m=1.5)
    sd = vl.SpringDamper("sd", k=800.0, c=3.0)
    k2, c2 = vl.Spring("k2", k=500.0), vl.Dashpot("c2", c=2.0)
    comps = [rock, m1, m2, sd, k2, c2]
    conns = [vl.connect(rock.flange, sd.flange_a), vl.connect(sd.flange_b, m1.flange_a),
             vl.connect(m1.flange_b, k2.flange_a, c2.flange_a),
             vl.connect(k2.flange_b, c2.flange_b, m2.flange_a)]
    sensor = None
    if source is not None:
        sensor = vl.PowerSensor("meter")
        comps += [source, sensor]
        conns += [vl.connect(source.flange, sensor.flange_a),
                  vl.connect(sensor.flange_b, m2.flange_b)]
    model = vl.assemble(vl.System("damped", components=comps, connections=conns))
    return model, (m1, m2), (sd, k2), (sd, c2)


# ----------------------------------------------------------------------------- tests
def test_three_mass_chain_conserves_energy():
    """Undamped chain from an arbitrary start: E(t) = E(0), while kinetic and elastic
    energy trade places (so the check is not vacuous)."""
    model, masses, springs = build_three_mass_chain()
    init = {"m1.s": 0.01, "m2.s": -0.004, "m3.s": 0.002, "m1.v": 0.0, "m2.v": 0.3, "m3.v": -0.2}
    res = vl.simulate(model, 1.0, init=init, rtol=RTOL, atol=1e-14)
    kinetic, elastic = energy_of(masses, springs)
    T, V = res.evaluate(kinetic), res.evaluate(elastic)
    E = T + V
    E0 = E[0]
    assert T.max() > 0.5 * E0 and V.max() > 0.5 * E0
    np.testing.assert_allclose(E, np.full(E.shape, E0), rtol=0, atol=ETOL * E0)


@pytest.mark.parametrize("lam", [0.5, -2.0])
def test_lever_network_conserves_energy(lam):
    """An ideal lever stores and loses nothing: two mass-spring sides coupled by it
    conserve E; the lever's input power equals minus its output power."""
    model, masses, springs = build_lever_network(lam)
    res = vl.simulate(model, 1.0, init={"mass_a.s": 0.01, "mass_a.v": 0.1}, rtol=RTOL,
                      atol=1e-14)
    kinetic, elastic = energy_of(masses, springs)
    E = res.evaluate(kinetic + elastic)
    E0 = E[0]
    np.testing.assert_allclose(E, np.full(E.shape, E0), rtol=0, atol=ETOL * E0)
    lever = model.system.lever
    p_in = res.evaluate(lever.flange_a.f * masses[0].v)
    p_out = res.evaluate(lever.flange_b.f * masses[1].v)
    p_scale = np.abs(p_in).max()
    assert p_scale > 0
    np.testing.assert_allclose(p_in + p_out, 0.0, rtol=0, atol=ETOL * p_scale)


def test_damped_network_energy_balance():
    """Free decay with two dashpots: E(0) - E(t) = int (c1 v1^2 + c2 v_rel2^2) dt."""
    model, masses, springs, dampers = build_damped_two_mass()
    t = np.linspace(0.0, 1.0, 20001)
    res = vl.simulate(model, 1.0, init={"m1.s": 0.01, "m2.v": -0.2}, rtol=RTOL, atol=1e-14,
                      t_eval=t)
    kinetic, elastic = energy_of(masses, springs)
    E = res.evaluate(kinetic + elastic)
    sd, c2 = dampers
    dissipation = res.evaluate(sd.c * sd.v_rel ** 2 + c2.c * c2.v_rel ** 2)
    lost = integral(res.t, dissipation)
    assert res.t.size == t.size
    assert lost[-1] > 0.5 * E[0]                 # the damping matters
    np.testing.assert_allclose(E[0] - E, lost, rtol=0, atol=ETOL * E[0])


def test_forced_network_work_balance():
    """Driven by a Sine force through a PowerSensor: the work it measures equals the
    change of E plus the dissipated energy."""
    source = vl.Sine("shaker", F0=4.0, f=3.0)
    model, masses, springs, dampers = build_damped_two_mass(source)
    t = np.linspace(0.0, 1.0, 20001)
    res = vl.simulate(model, 1.0, rtol=RTOL, atol=1e-14, t_eval=t)
    kinetic, elastic = energy_of(masses, springs)
    E = res.evaluate(kinetic + elastic)
    sd, c2 = dampers
    lost = integral(res.t, res.evaluate(sd.c * sd.v_rel ** 2 + c2.c * c2.v_rel ** 2))
    work = integral(res.t, res["meter.power"])
    scale = np.abs(work).max()
    assert scale > 0
    np.testing.assert_allclose(work, E - E[0] + lost, rtol=0, atol=ETOL * scale)
