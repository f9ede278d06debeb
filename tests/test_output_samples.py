"""Every ``t_eval`` sample is the state *at* its instant (issue 8, item 1).

An output instant just before a root that IDA finds later in the same step is
the dangerous case: asking IDA's normal mode for it returns the root instead,
and that later state used to be stored under the requested time (a mass with
a dashpot beside a contact, sampled on a 5001-point grid, had 181 wrong
samples, worst 0.8 %).  Here random hybrid networks are sampled on a fine grid
and the samples right before every event, plus random ones, are compared with
a separate run that ends exactly at that instant.  Both runs use the same
tolerances, so they agree to the integration error: 1e-6 of the motion's scale
at rtol 1e-10 (the wrong samples were off by the motion between the sample and
the root, up to 1e-2 of the scale).
"""

from __future__ import annotations

import numpy as np
import pytest

import vibrolib as vl

RTOL, ATOL = 1e-10, 1e-13


def contact_network(rng):
    """A mass on a dashpot and a spring, hitting a Kelvin-Voigt stop, pushed by a sine."""
    m = rng.uniform(0.5, 5.0)
    k = rng.uniform(1e3, 1e4)
    c = rng.uniform(1.0, 30.0)
    mass = vl.Mass("mass", m=m)
    spring = vl.Spring("spring", k=k)
    dashpot = vl.Dashpot("dashpot", c=c)
    stop = vl.KelvinVoigtContact("stop", k=rng.uniform(1e5, 1e6), c=rng.uniform(0.0, 50.0),
                                 g=rng.uniform(1e-4, 1e-3), law=rng.choice(["linear", "max"]))
    force = vl.Sine("force", F0=rng.uniform(5.0, 20.0), f=rng.uniform(3.0, 12.0))
    wall = vl.Fixed("wall")
    rock = vl.Fixed("rock")
    system = vl.System("contact", components=[mass, spring, dashpot, stop, force, wall, rock],
                       connections=[vl.connect(wall.flange, spring.flange_a, dashpot.flange_a),
                                    vl.connect(spring.flange_b, dashpot.flange_b,
                                               mass.flange_a, force.flange, stop.flange_a),
                                    vl.connect(stop.flange_b, rock.flange)])
    return vl.assemble(system), ["mass.s", "mass.v"]


def plug_network(rng):
    """A bit on a Prandtl medium with a parallel dashpot, under pulses."""
    mass = vl.Mass("bit", m=rng.uniform(1.0, 10.0))
    medium = vl.PrandtlPlug("medium", k=rng.uniform(1e5, 1e6), D=rng.uniform(50.0, 200.0))
    dashpot = vl.Dashpot("dashpot", c=rng.uniform(20.0, 200.0))
    pulses = vl.PulseTrain("pulses", F0=rng.uniform(300.0, 900.0), tau=0.004, T=0.05)
    rock = vl.Fixed("rock")
    system = vl.System("plug", components=[mass, medium, dashpot, pulses, rock],
                       connections=[vl.connect(pulses.flange, mass.flange_a),
                                    vl.connect(mass.flange_b, medium.flange_a,
                                               dashpot.flange_a),
                                    vl.connect(medium.flange_b, dashpot.flange_b,
                                               rock.flange)])
    return vl.assemble(system), ["bit.s", "bit.v", "medium.plug.s"]


@pytest.mark.parametrize("builder,seed", [(contact_network, 1), (contact_network, 2),
                                          (plug_network, 4)])
def test_every_sample_is_the_state_at_its_instant(builder, seed):
    rng = np.random.default_rng(seed)
    model, names = builder(rng)
    t_end = 0.4
    grid = np.linspace(0.0, t_end, 5001)
    res = vl.simulate(model, t_end, t_eval=grid, rtol=RTOL, atol=ATOL)
    assert len(res.events) >= 4, "the network must switch for the test to mean anything"
    on_grid = np.isin(res.t, grid)
    t, v = res.t[on_grid], res[names[1]][on_grid]
    # the risky samples: right before a turning point of the mass (where IDA's
    # extremum roots of the guards lie) and right before an event
    turning = t[:-1][np.sign(v[:-1]) != np.sign(v[1:])]
    before_events = [float(grid[np.searchsorted(grid, e.t) - 1]) for e in res.events
                     if np.searchsorted(grid, e.t) > 1]
    chosen = sorted(te for te in set(turning.tolist()) | set(before_events) if te > 0)
    chosen = [chosen[i] for i in np.linspace(0, len(chosen) - 1, min(12, len(chosen)),
                                             dtype=int)]
    assert len(chosen) >= 6
    scales = {name: float(np.max(np.abs(res[name]))) for name in names}
    for te in chosen:
        k = np.flatnonzero(res.t == te)
        assert k.size >= 1, f"the grid instant {te} is missing from the output"
        direct = vl.simulate(model, te, rtol=RTOL, atol=ATOL)
        for name in names:
            got, want = res[name][k[0]], direct.final(name)
            assert got == pytest.approx(want, abs=1e-6 * scales[name]), \
                f"{name} at t = {te}: sample {got!r}, direct run {want!r}"


def test_outputs_are_only_grid_and_event_instants():
    """Nothing is stored under an instant that is neither requested nor an event."""
    model, _ = plug_network(np.random.default_rng(7))
    grid = np.linspace(0.0, 0.3, 301)
    res = vl.simulate(model, 0.3, t_eval=grid, rtol=1e-8, atol=1e-11)
    allowed = set(grid.tolist()) | {e.t for e in res.events}
    assert set(res.t.tolist()) <= allowed
    assert set(grid.tolist()) <= set(res.t.tolist())
