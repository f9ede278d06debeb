"""Modelica.Mechanics.Translational.Examples.WhyArrows with vibrolib parts.

Rods of 1 m from a fixed point at 0 end at -1 m or +1 m depending on which of
their flanges is fixed (rod1 by flange_b, rod2 and rod3 by flange_a), as three
position sensors show; two 1 kg masses of length 2 m (centre at 0, at rest),
each pulled by a spring c = 11 N/m (s_rel0 = 2 m) from a wall at -1.9 m to its
flange_b, move alike.  StopTime 1 s, Interval 1 ms.

What to expect: sensors at -1, +1, +1 m; each mass oscillates about -0.9 m (the
spring is 0.9 m too long at the start): s = -0.9 (1 - cos(sqrt(11) t)) m.

Run:  python examples/msl/why_arrows.py
"""

import math

import numpy as np

import vibrolib as vl

STOP, INTERVAL = 1.0, 0.001


def build():
    fixed = vl.Fixed("fixed")
    rods = [vl.Rod(f"rod{i}", L=1.0) for i in (1, 2, 3)]
    sensors = [vl.PositionSensor(f"positionSensor{i}") for i in (1, 2, 3)]
    fixed1, fixed2 = vl.Fixed("fixed1", s0=-1.9), vl.Fixed("fixed2", s0=-1.9)
    spring1 = vl.Spring("spring1", k=11.0, s_rel0=2.0)
    spring2 = vl.Spring("spring2", k=11.0, s_rel0=2.0)
    mass1, inertia2 = vl.Mass("mass1", m=1.0, L=2.0), vl.Mass("inertia2", m=1.0, L=2.0)
    conns = [vl.connect(spring1.flange_b, mass1.flange_b),
             vl.connect(spring2.flange_b, inertia2.flange_b),
             vl.connect(rods[2].flange_b, sensors[2].flange),
             vl.connect(rods[0].flange_a, sensors[0].flange),
             vl.connect(rods[0].flange_b, fixed.flange),
             vl.connect(rods[2].flange_a, fixed.flange),
             vl.connect(fixed.flange, rods[1].flange_a),
             vl.connect(rods[1].flange_b, sensors[1].flange),
             vl.connect(fixed1.flange, spring1.flange_a),
             vl.connect(fixed2.flange, spring2.flange_a)]
    return vl.assemble(vl.System("WhyArrows", components=[fixed, *rods, *sensors, fixed1,
                                                          fixed2, spring1, spring2, mass1,
                                                          inertia2], connections=conns))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      init={"mass1.s": 0.0, "mass1.v": 0.0, "inertia2.s": 0.0,
                            "inertia2.v": 0.0})
    exact = -0.9 * (1 - np.cos(math.sqrt(11.0) * res.t))
    out = {"result": res, "sensors": [res.final(f"positionSensor{i}.s") for i in (1, 2, 3)],
           "err": max(float(np.abs(res[n] - exact).max()) for n in ("mass1.s", "inertia2.s"))}
    print("sensors: " + ", ".join(f"{x:g} m" for x in out["sensors"])
          + f"; masses off -0.9 (1 - cos(sqrt(11) t)) by {out['err']:.1e} m")
    return out


if __name__ == "__main__":
    main()
