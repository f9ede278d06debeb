"""KelvinVoigtContact with a negative gap: a preloaded contact (Modelica's ElastoGap
with ``s_rel0 > 0`` is ``g = -s_rel0``).

1. Preloaded equilibrium.  A mass held at the origin by a spring ``KS`` to a wall
   at 0 and pressed by a contact of gap ``g = -P`` against the same wall: at
   ``s = 0`` the contact is compressed by ``P``.  Statics ``KS s + K (s + P) = 0``
   give ``s_eq = -K P / (K + KS)`` and the preload ``F = K (s_eq + P) = KS K P /
   (K + KS)``; started at rest on ``s_eq`` the network stays there, started at 0
   it settles to it (the damping makes the transient decay by exp(-zeta w t)).
2. First contact of a preloaded contact.  A free mass starting at ``-2 P`` with
   speed V0 touches at ``delta = s + P = 0``, i.e. at ``t = P / V0``, then the
   ElastoGap clamp holds ``F = 2 K delta`` until ``C delta' = K delta``:
   ``delta = V0 / w2 sin(w2 s)``, ``w2 = sqrt(2 K / M)``, unclamp after
   ``atan(C w2 / K) / w2``.
"""

import math

import pytest

import vibrolib as vl

K, C, KS, M, P = 1e6, 200.0, 1e5, 1.0, 1e-3       # N/m, N s/m, N/m, kg, m
V0 = 1.0


def preloaded():
    mass, wall = vl.Mass("mass", m=M), vl.Fixed("wall")
    spring = vl.Spring("spring", k=KS)
    contact = vl.KelvinVoigtContact("contact", k=K, c=C, g=-P)
    return vl.assemble(vl.System(
        "preload", components=[mass, wall, spring, contact],
        connections=[vl.connect(wall.flange, spring.flange_a, contact.flange_b),
                     vl.connect(spring.flange_b, mass.flange_a, contact.flange_a)]))


def test_negative_gap_is_accepted_and_reads_back():
    contact = vl.KelvinVoigtContact("contact", k=K, c=C, g=-P)
    assert contact.value("g") == -P


def test_preloaded_equilibrium_holds():
    s_eq = -K * P / (K + KS)
    res = vl.simulate(preloaded(), 0.05, init={"mass.s": s_eq, "mass.v": 0.0},
                      rtol=1e-10, atol=1e-14)
    assert res.modes_at_end()["contact"] == "closed"
    assert not [e for e in res.events if e.kind == "guard"]
    assert res.final("mass.s") == pytest.approx(s_eq, rel=1e-9)
    assert res.final("contact.F") == pytest.approx(KS * K * P / (K + KS), rel=1e-9)
    assert res.final("spring.f") == pytest.approx(-res.final("contact.F"), rel=1e-9)


def test_preloaded_contact_settles_to_the_equilibrium():
    s_eq = -K * P / (K + KS)
    w = math.sqrt((K + KS) / M)
    zeta = C / (2 * math.sqrt((K + KS) * M))
    t_end = 30 / (zeta * w)                       # transient below exp(-30) of P
    res = vl.simulate(preloaded(), t_end, init={"mass.s": 0.0, "mass.v": 0.0},
                      rtol=1e-10, atol=1e-14)
    assert res.final("mass.s") == pytest.approx(s_eq, rel=1e-8)
    assert res.final("contact.F") == pytest.approx(KS * K * P / (K + KS), rel=1e-8)
    # the contact starts compressed by P: closed at t = 0, with the preload force K P
    assert res["contact.F"][0] == pytest.approx(K * P, rel=1e-12)


def test_first_contact_of_a_preloaded_contact_clamps():
    mass, wall = vl.Mass("mass", m=M), vl.Fixed("wall")
    contact = vl.KelvinVoigtContact("contact", k=K, c=C, g=-P)
    model = vl.assemble(vl.System(
        "hit", components=[mass, wall, contact],
        connections=[vl.connect(mass.flange_b, contact.flange_a),
                     vl.connect(contact.flange_b, wall.flange)]))
    w2 = math.sqrt(2 * K / M)
    s_u = math.atan(C * w2 / K) / w2
    res = vl.simulate(model, P / V0 + 2 * s_u, init={"mass.s": -2 * P, "mass.v": V0},
                      rtol=1e-12, atol=1e-15)
    guards = [(e.guard, e.t) for e in res.events if e.kind == "guard"]
    assert [g for g, _ in guards][:3] == ["touch", "clamp", "unclamp"]
    t_touch = guards[0][1]
    assert t_touch == pytest.approx(P / V0, rel=1e-9)
    assert guards[1][1] == t_touch
    assert guards[2][1] - t_touch == pytest.approx(s_u, rel=1e-7)
    unclamp = [e for e in res.events if e.guard == "unclamp"][0]
    delta_u = unclamp.state_before["mass.s"] + P
    assert delta_u == pytest.approx(V0 / w2 * math.sin(w2 * s_u), rel=1e-7)
