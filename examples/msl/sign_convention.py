"""Modelica.Mechanics.Translational.Examples.SignConvention with vibrolib parts.

Three 1 kg masses (length 1 m, from rest at 0) each pushed by a constant 1 N
force: at flange_a (system 1), at flange_b (system 2), and with the force's
flange at flange_b and its reaction on a fixed support (system 3).  In vibrolib
as in Modelica a force source pushes its flange in +x whatever side it is
connected to; its reaction goes to the ground.  StopTime 1 s, Interval 1 ms.

What to expect: all three accelerate at 1 m/s2 in +x, s = t^2 / 2 = 0.5 m at 1 s.

Run:  python examples/msl/sign_convention.py
"""

import numpy as np

import vibrolib as vl

STOP, INTERVAL = 1.0, 0.001


def build():
    masses = [vl.Mass(f"mass{i}", m=1.0, L=1.0) for i in (1, 2, 3)]
    forces = [vl.Force(f"force{i}", F=1.0) for i in (1, 2, 3)]
    conns = [vl.connect(forces[0].flange, masses[0].flange_a),
             vl.connect(forces[1].flange, masses[1].flange_b),
             vl.connect(masses[2].flange_b, forces[2].flange)]
    return vl.assemble(vl.System("SignConvention", components=masses + forces,
                                 connections=conns))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    init = {k: 0.0 for i in (1, 2, 3) for k in (f"mass{i}.s", f"mass{i}.v")}
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12, init=init)
    out = {"result": res, "final": [res.final(f"mass{i}.s") for i in (1, 2, 3)],
           "err": max(float(np.abs(res[f"mass{i}.s"] - res.t ** 2 / 2).max())
                      for i in (1, 2, 3))}
    print("positions at 1 s: " + ", ".join(f"{x:.9f} m" for x in out["final"])
          + f" (t^2/2 = 0.5 m); largest deviation {out['err']:.1e} m")
    return out


if __name__ == "__main__":
    main()
