"""Connections as Modelica users write them: repeated connect(a, b), connect(b, c)
merge into one node; the one-call form connect(a, b, c) stays; a flange connected to
itself is an error; flanges of different domains cannot be joined.

The merged network must be the same network: its trajectories equal those of the
one-call form exactly (the same equations in the same order, so bit for bit).
"""

import numpy as np
import pytest

import vibrolib as vl


def network(style):
    """Two masses on springs to a wall, a dashpot in parallel, a pulse on the first:
    node A = {wall, spring1.a, damper.a}, node B = {m1.b, spring1.b, damper.b, spring2.a,
    push}, node C = {spring2.b, m2.a}."""
    wall, m1, m2 = vl.Fixed("wall"), vl.Mass("m1", m=1.0), vl.Mass("m2", m=0.5)
    s1, s2 = vl.Spring("s1", k=1e3), vl.Spring("s2", k=4e2)
    damper = vl.Dashpot("damper", c=3.0)
    push = vl.PulseTrain("push", F0=10.0, tau=0.01, T=0.2)
    comps = [wall, m1, m2, s1, s2, damper, push]
    if style == "one call":
        conns = [vl.connect(wall.flange, s1.flange_a, damper.flange_a),
                 vl.connect(m1.flange_b, s1.flange_b, damper.flange_b, s2.flange_a,
                            push.flange),
                 vl.connect(s2.flange_b, m2.flange_a)]
    elif style == "pairs":
        conns = [vl.connect(wall.flange, s1.flange_a), vl.connect(s1.flange_a, damper.flange_a),
                 vl.connect(m1.flange_b, s1.flange_b), vl.connect(s1.flange_b, damper.flange_b),
                 vl.connect(damper.flange_b, s2.flange_a), vl.connect(push.flange, m1.flange_b),
                 vl.connect(s2.flange_b, m2.flange_a)]
    else:  # chains written backwards and a redundant connect repeated
        conns = [vl.connect(damper.flange_a, wall.flange), vl.connect(s1.flange_a, wall.flange),
                 vl.connect(s2.flange_a, push.flange), vl.connect(damper.flange_b, s1.flange_b),
                 vl.connect(push.flange, s1.flange_b), vl.connect(m1.flange_b, s2.flange_a),
                 vl.connect(m1.flange_b, s2.flange_a), vl.connect(m2.flange_a, s2.flange_b)]
    return vl.assemble(vl.System("net", components=comps, connections=conns))


@pytest.fixture(scope="module")
def reference():
    return vl.simulate(network("one call"), 0.6, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("style", ["pairs", "mixed"])
def test_merged_nodes_equal_the_one_call_form_exactly(reference, style):
    res = vl.simulate(network(style), 0.6, rtol=1e-9, atol=1e-12)
    assert np.array_equal(res.t, reference.t)
    for name in ("m1.s", "m1.v", "m2.s", "s1.f", "s2.f", "damper.f", "wall.flange.f"):
        assert np.array_equal(res[name], reference[name]), name
    assert len(res.events) == len(reference.events) == 4


def test_one_call_form_has_the_expected_statics(reference):
    """The node's force balance: the wall takes the spring and dashpot forces."""
    f = reference["wall.flange.f"]
    np.testing.assert_allclose(f, reference["s1.f"] + reference["damper.f"], rtol=0,
                               atol=1e-9 * np.abs(f).max())


def test_flange_connected_to_itself_is_an_error():
    bit = vl.Mass("bit", m=1.0)
    with pytest.raises(vl.PortError,
                       match=r"flange bit\.flange_a appears twice; a port cannot be "
                             r"connected to itself"):
        vl.connect(bit.flange_a, bit.flange_a)


def test_merged_node_with_a_connector_of_another_domain():
    """Joining a translational and a rotational flange through two connects is refused
    with both flanges and their domains named."""
    bit, rock = vl.Mass("bit", m=1.0), vl.Fixed("rock")
    shaft = vl.Inertia("shaft", J=1.0)
    with pytest.raises(vl.PortError, match=r"incompatible ports.*bit\.flange_a \(Flange, "
                                           r"translational\).*shaft\.flange_a \(RotFlange, "
                                           r"rotational\)"):
        vl.connect(bit.flange_a, shaft.flange_a)
