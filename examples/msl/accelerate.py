"""Modelica.Mechanics.Translational.Examples.Accelerate with vibrolib parts.

An Accelerate source with a constant 1 m/s2 acceleration signal moves a 1 kg
mass of length 1 m by its flange_a (the source's position and velocity start at
0).  StopTime 1 s, Interval 1 ms.

What to expect: flange_a at t^2 / 2, the mass's centre at 0.5 m + t^2 / 2 = 1 m at
1 s, its velocity t, and the source pushing with m a = 1 N.

Run:  python examples/msl/accelerate.py
"""

import numpy as np

import vibrolib as vl

STOP, INTERVAL = 1.0, 0.001


def build():
    accelerate = vl.Accelerate("accelerate", a_ref=1.0)
    mass = vl.Mass("mass", m=1.0, L=1.0)
    return vl.assemble(vl.System("Accelerate", components=[accelerate, mass],
                                 connections=[vl.connect(accelerate.flange, mass.flange_a)]))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      init={"accelerate.s": 0.0, "accelerate.v": 0.0})
    out = {"result": res, "s_end": res.final("mass.s"), "v_end": res.final("mass.v"),
           "force": res.final("mass.flange_a.f"),
           "err": float(np.abs(res["mass.s"] - (0.5 + res.t ** 2 / 2)).max())}
    print(f"mass at 1 s: s = {out['s_end']:.9f} m (1 m), v = {out['v_end']:.9f} m/s (1), "
          f"force {out['force']:.9f} N (1); deviation {out['err']:.1e} m")
    return out


if __name__ == "__main__":
    main()
