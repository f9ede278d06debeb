"""Modelica.Mechanics.Translational.Examples.Friction with vibrolib parts.

Three bodies of 1 kg and length 1 m on a fixed support; StopTime 5 s, Interval
1 ms (as Modelica):

1. ``stop1``, a MassWithStopAndFriction (Stribeck friction F_prop = 1 N s/m,
   F_Coulomb = 5 N, F_Stribeck = 10 N, fexp = 2 s/m; stops at +-25 m, never
   reached), pushed by ``force`` = 25 sin(2 pi 0.25 t) N from rest at s = 0.  Its
   friction force ``stop1.f`` against ``stop1.v`` is the Stribeck curve
   F_prop v + F_Coulomb + F_Stribeck exp(-fexp |v|) (sign(v) on the last two).
2. ``mass`` (a Mass) on ``supportFriction`` (a DryFriction with ``law="table"``:
   the 50 points over 0..12 m/s of Modelica's GenerateStribeckFrictionTable, linear
   interpolation, breakaway Fs = F(0) = 15 N as SupportFriction's peak = 1),
   pushed by the same force from rest at 0.
3. ``stop2``, a MassWithStopAndFriction (F_prop = 1 N s/m, F_Coulomb = 3 N,
   F_Stribeck = 5 N, fexp = 2 s/m, stops smin = -0.9 m, smax = 0.9 m for its ends,
   so -0.4 m <= s <= 0.4 m for its centre), on a Spring (c = 500 N/m, s_rel0 =
   1 m) to ``fixed2`` at -1.75 m, thrown from s = 0 at v = -5 m/s.

Both MassWithStopAndFriction break away at 1.001 (F_Coulomb + F_Stribeck), the
``f0_max`` of Modelica's class (the component's ``peak`` parameter).

What to expect:

* stop1 sticks until the force reaches 1.001 x 15 N, at
  t = asin(15.015 / 25) / (pi / 2) = 0.410143 s (``mass``: at 15 N, 0.409666 s);
  both slide forward, stick when their velocity returns to zero, break away
  backwards at the same force levels, three breakaways each in 5 s; the two
  differ by the table's interpolation error and stop1's later breakaways
  (largest velocity difference about 0.04 m/s).
* stop2 starts 0.25 m beyond the spring's rest position s = -0.25 m (the spring
  pulls it back with 125 N) and flies into its left stop (s = -0.4 m) at
  t = 0.0606 s, stops dead there (v reset to 0), is pulled away at once by the spring (75 N > 8.008 N), rings about s = -0.25 m with
  a friction loss each half period (pi / sqrt(500) = 0.1405 s) and sticks for good
  near t = 1.046 s inside the band |500 (s + 0.25)| <= 8.008 N.

One instant differs by construction: at t = 0 Modelica's equations take stop2's
force from their ``startBackward`` branch, F_prop v - F_Coulomb - F_Stribeck =
-13 N (and ``a`` from it), while vibrolib gives the Stribeck law's -8.0002 N;
from the first step on both integrate the Stribeck law, so the trajectories agree.

tests/test_msl_examples.py compares s, v and f of the three bodies on the 1 ms
grid with independent references (tests/references/msl_friction.py: the
stick/slip rules integrated by scipy's DOP853 at rtol 1e-13, the stuck phases ended
at the closed-form breakaway instants).  With the Stribeck term there is no
closed form of the sliding motion; with F_Stribeck = 0 there is, and
tests/test_mass_with_stop.py checks the component against it.

Run:  python examples/msl/friction.py
"""

import math

import numpy as np

import vibrolib as vl

F_PROP, F_C, F_S, FEXP = 1.0, 5.0, 10.0, 2.0          # stop1 and the table
STOP2 = dict(F_prop=1.0, F_Coulomb=3.0, F_Stribeck=5.0, fexp=2.0)
AMPLITUDE, FREQ = 25.0, 0.25
K_SPRING, S_REL0, S_FIXED2 = 500.0, 1.0, -1.75
STOP, INTERVAL = 5.0, 0.001
INIT = {"stop1.s": 0.0, "stop1.v": 0.0, "mass.s": 0.0, "mass.v": 0.0,
        "stop2.s": 0.0, "stop2.v": -5.0}


def stribeck_table(v_max=12.0, n=50):
    """Modelica's GenerateStribeckFrictionTable: (v, F_C + F_prop v + F_S e^(-fexp v))."""
    v = v_max * np.arange(n) / (n - 1)
    return np.column_stack([v, F_C + F_PROP * v + F_S * np.exp(-FEXP * v)])


def build():
    stop1 = vl.MassWithStopAndFriction("stop1", m=1.0, L=1.0, smax=25.0, smin=-25.0,
                                       F_prop=F_PROP, F_Coulomb=F_C, F_Stribeck=F_S,
                                       fexp=FEXP)
    force = vl.Sine("force", F0=AMPLITUDE, f=FREQ)
    mass = vl.Mass("mass", m=1.0, L=1.0)
    support = vl.DryFriction("supportFriction", Fs=F_C + F_S, law="table",
                             table=stribeck_table())
    force2 = vl.Sine("force2", F0=AMPLITUDE, f=FREQ)
    ground = vl.Fixed("ground")
    stop2 = vl.MassWithStopAndFriction("stop2", m=1.0, L=1.0, smax=0.9, smin=-0.9, **STOP2)
    spring = vl.Spring("spring", k=K_SPRING, s_rel0=S_REL0)
    fixed2 = vl.Fixed("fixed2", s0=S_FIXED2)
    conns = [vl.connect(force.flange, stop1.flange_a),
             vl.connect(force2.flange, mass.flange_a),
             vl.connect(mass.flange_b, support.flange_a),
             vl.connect(support.flange_b, ground.flange),
             vl.connect(spring.flange_b, stop2.flange_a),
             vl.connect(spring.flange_a, fixed2.flange)]
    return vl.assemble(vl.System("Friction", components=[stop1, force, mass, support, force2,
                                                         ground, stop2, spring, fixed2],
                                 connections=conns))


def grid():
    """Modelica's output grid: 0 .. StopTime every Interval."""
    return np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)


def on_grid(res, name, instants):
    """``res[name]`` at the output instants (at an event instant, the value after it)."""
    idx = np.searchsorted(res.t, instants, side="right") - 1
    if np.any(np.abs(res.t[idx] - instants) > 1e-12 * max(1.0, STOP)):
        raise ValueError("the result does not hold every output instant")
    return res[name][idx]


def main():
    instants = grid()
    res = vl.simulate(build(), STOP, t_eval=instants, rtol=1e-10, atol=1e-12, init=INIT)
    breaks = {c: [e.t for e in res.events if e.component == c and "breakaway" in e.guard]
              for c in ("stop1", "supportFriction")}
    hits = [(e.t, e.guard) for e in res.events if e.component == "stop2"
            and e.guard.startswith("hit")]
    stop2_events = [(e.t, e.guard) for e in res.events if e.component == "stop2"]
    out = {"result": res, "grid": instants, "breaks": breaks, "stop2_hits": hits,
           "stop2_events": stop2_events,
           "t_break_stop1": math.asin(1.001 * (F_C + F_S) / AMPLITUDE) / (2 * math.pi * FREQ),
           "t_break_mass": math.asin((F_C + F_S) / AMPLITUDE) / (2 * math.pi * FREQ),
           "sampled": {name: on_grid(res, name, instants) for name in
                       ("stop1.s", "stop1.v", "stop1.f", "mass.s", "mass.v",
                        "supportFriction.f", "stop2.s", "stop2.v", "stop2.f")}}
    smp = out["sampled"]
    out["dv"] = float(np.abs(smp["stop1.v"] - smp["mass.v"]).max())
    print(f"breakaway: stop1 {breaks['stop1'][0]:.6f} s (closed form "
          f"{out['t_break_stop1']:.6f} s), mass {breaks['supportFriction'][0]:.6f} s "
          f"(closed form {out['t_break_mass']:.6f} s); breakaways: {len(breaks['stop1'])} "
          f"and {len(breaks['supportFriction'])}")
    print(f"largest velocity difference of stop1 and mass {out['dv']:.4f} m/s")
    last = stop2_events[-1]
    print(f"stop2: hits {', '.join(f'{g} at {t:.6f} s' for t, g in hits)}; "
          f"{len(stop2_events)} switches, last {last[1]} at {last[0]:.6f} s, rests at "
          f"s = {smp['stop2.s'][-1]:.6f} m")
    return out


if __name__ == "__main__":
    main()
