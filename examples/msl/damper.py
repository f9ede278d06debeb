"""Modelica.Mechanics.Translational.Examples.Damper with vibrolib parts.

Three 1 kg masses (length 1 m, centre at 3 m, moving at 10 m/s) against walls at
4.5 m: mass1 through a damper d = 25 N s/m; mass2 through the same damper in
parallel with a spring c = 1 N/m (s_rel0 = 1 m: unstretched at the start); mass3
through a SpringDamper with the same c and d.  StopTime 1 s, Interval 1 ms.
Modelica's Damper(d) is Dashpot(c=d), SpringDamper(c, d) is SpringDamper(k=c, c=d).

What to expect (closed forms, x = s - 3 m):

* mass1: v = 10 e^(-25 t), x = 0.4 (1 - e^(-25 t)): it creeps to 3.4 m.
* mass2 and mass3 are the same system, x'' + 25 x' + x = 0, over-damped with
  roots r = (-25 +- sqrt(621)) / 2: x = 10 (e^(r1 t) - e^(r2 t)) / (r1 - r2),
  0.385527 m at t = 1 s (s = 3.385527 m); the two trajectories agree to the solver's tolerance.

Run:  python examples/msl/damper.py
"""

import math

import numpy as np

import vibrolib as vl

D, C = 25.0, 1.0
STOP, INTERVAL = 1.0, 0.001


def build():
    masses = [vl.Mass(f"mass{i}", m=1.0, L=1.0) for i in (1, 2, 3)]
    fixed = [vl.Fixed(f"fixed{i}", s0=4.5) for i in (1, 2, 3)]
    damper1, damper2 = vl.Dashpot("damper1", c=D), vl.Dashpot("damper2", c=D)
    spring2 = vl.Spring("spring2", k=C, s_rel0=1.0)
    sd3 = vl.SpringDamper("springDamper3", k=C, c=D, s_rel0=1.0)
    conns = [vl.connect(masses[0].flange_b, damper1.flange_a),
             vl.connect(masses[1].flange_b, damper2.flange_a),
             vl.connect(damper2.flange_b, spring2.flange_b),
             vl.connect(damper2.flange_a, spring2.flange_a),
             vl.connect(masses[2].flange_b, sd3.flange_a),
             vl.connect(damper1.flange_b, fixed[0].flange),
             vl.connect(damper2.flange_b, fixed[1].flange),
             vl.connect(sd3.flange_b, fixed[2].flange)]
    return vl.assemble(vl.System("Damper", components=masses + fixed
                                 + [damper1, damper2, spring2, sd3], connections=conns))


def exact(t, derivative=False):
    """Displacements from s = 3 m of mass1 (damper) and mass2 = mass3 (spring and
    damper), from 10 m/s; ``derivative=True``: their velocities."""
    r1, r2 = (-D + math.sqrt(D * D - 4 * C)) / 2, (-D - math.sqrt(D * D - 4 * C)) / 2
    if derivative:
        return 10.0 * np.exp(-D * t), \
            10.0 * (r1 * np.exp(r1 * t) - r2 * np.exp(r2 * t)) / (r1 - r2)
    x1 = 10.0 / D * (1 - np.exp(-D * t))
    x2 = 10.0 * (np.exp(r1 * t) - np.exp(r2 * t)) / (r1 - r2)
    return x1, x2


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    init = {}
    for i in (1, 2, 3):
        init.update({f"mass{i}.s": 3.0, f"mass{i}.v": 10.0})
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12, init=init)
    x1, x2 = exact(res.t)
    out = {"result": res,
           "err1": float(np.abs(res["mass1.s"] - 3 - x1).max()),
           "err2": float(np.abs(res["mass2.s"] - 3 - x2).max()),
           "err3": float(np.abs(res["mass3.s"] - 3 - x2).max()),
           "same23": float(np.abs(res["mass2.s"] - res["mass3.s"]).max()),
           "final": {k: res.final(f"{k}.s") for k in ("mass1", "mass2", "mass3")}}
    print(f"final positions: " + ", ".join(f"{k} {v:.6f} m" for k, v in out["final"].items())
          + f" (closed forms {3 + x1[-1]:.6f}, {3 + x2[-1]:.6f} m)")
    print(f"deviations from the closed forms: {out['err1']:.1e}, {out['err2']:.1e}, "
          f"{out['err3']:.1e} m; mass2 - mass3: {out['same23']:.1e} m")
    return out


if __name__ == "__main__":
    main()
