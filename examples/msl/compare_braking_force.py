"""Modelica.Mechanics.Translational.Examples.CompareBrakingForce with vibrolib parts.

Four 1 kg masses start at 100 m/s, each braked by f_nominal = 100 N at
v_nominal = 100 m/s with a different speed law (signs following the velocity,
Modelica's ForceDirection = false): a regularised Coulomb force (SignForce,
linear below v0 = 1 m/s), a linear, a quadratic and an inverse speed-dependent
force (regularised below v0 = 1 m/s as Modelica does).  StopTime 5 s,
Interval 0.1 ms.

What to expect (closed forms, m = 1 kg):

* Coulomb: v = 100 - 100 t until v0 = 1 m/s at t = 0.99 s, then v = e^(-100 (t - 0.99)).
* Linear: v = 100 e^(-t), 0.6738 m/s at 5 s.
* Quadratic: v = 100 / (1 + t), 16.667 m/s at 5 s.
* Inverse: v^2 = 100^2 - 2 f_nominal v_nominal t until v0 at t = 0.49995 s, then
  v = e^(-100 (t - 0.49995)).

On the 0.1 ms output grid (the default, ``main(grid=False)``: the solver's own
steps) the first three curves match their closed forms to 1e-9 m/s and the
inverse law to 6e-5 m/s (its v' = -1e4 m/s2 at v0 turns 6e-9 s of timing of
its switch into velocity); about 200 of the 50001 samples used to be stored at
the wrong instant (vibrolib issue 8, item 1, fixed), which the test guards.

Run:  python examples/msl/compare_braking_force.py
"""

import numpy as np

import vibrolib as vl

M, V0, F_NOM, V_NOM, V_REG = 1.0, 100.0, 100.0, 100.0, 1.0
STOP, INTERVAL = 5.0, 1e-4


def build():
    masses = [vl.Mass(f"mass{i}", m=M) for i in (1, 2, 3, 4)]
    forces = [vl.SignForce("signForce", f_nominal=-F_NOM, reg="linear", v0=V_REG),
              vl.LinearSpeedDependentForce("linearSpeedDependentForce", f_nominal=-F_NOM,
                                           v_nominal=V_NOM, force_direction=False),
              vl.QuadraticSpeedDependentForce("quadraticSpeedDependentForce",
                                              f_nominal=-F_NOM, v_nominal=V_NOM,
                                              force_direction=False),
              vl.InverseSpeedDependentForce("inverseSpeedDependentForce", f_nominal=-F_NOM,
                                            v_nominal=V_NOM, v0=V_REG,
                                            force_direction=False)]
    conns = [vl.connect(f.flange, m.flange_a) for f, m in zip(forces, masses)]
    return vl.assemble(vl.System("CompareBrakingForce", components=masses + forces,
                                 connections=conns))


def exact(t):
    t1 = (V0 - V_REG) * M / F_NOM
    coulomb = np.where(t <= t1, V0 - F_NOM / M * t, V_REG * np.exp(-(F_NOM / (M * V_REG))
                                                                      * (t - t1)))
    linear = V0 * np.exp(-F_NOM / (M * V_NOM) * t)
    quadratic = V0 / (1 + F_NOM * V0 / (M * V_NOM ** 2) * t)
    t4 = (V0 ** 2 - V_REG ** 2) * M / (2 * F_NOM * V_NOM)
    inverse = np.where(t <= t4, np.sqrt(np.maximum(V0 ** 2 - 2 * F_NOM * V_NOM / M * t, 0)),
                       V_REG * np.exp(-(F_NOM / (M * V_REG)) * (t - t4)))
    return [coulomb, linear, quadratic, inverse], (t1, t4)


def main(grid=True):
    """Run on Modelica's output grid (``grid=False``: on the solver's own steps)."""
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1) if grid else None
    init = {k: v for i in (1, 2, 3, 4) for k, v in ((f"mass{i}.s", 0.0), (f"mass{i}.v", V0))}
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12, init=init)
    curves, (t1, t4) = exact(res.t)
    errors = [float(np.abs(res[f"mass{i}.v"] - c).max()) for i, c in zip((1, 2, 3, 4), curves)]
    switch = {e.component: e.t for e in res.events if e.kind == "guard"}
    out = {"result": res, "errors": errors, "t_coulomb": switch.get("signForce"),
           "t_inverse": switch.get("inverseSpeedDependentForce"), "t1": t1, "t4": t4,
           "final": [res.final(f"mass{i}.v") for i in (1, 2, 3, 4)]}
    print(f"Coulomb reaches v0 at {out['t_coulomb']:.9f} s (0.99 s), inverse at "
          f"{out['t_inverse']:.9f} s ({t4:.5f} s)")
    print("v at 5 s: " + ", ".join(f"{v:.6g}" for v in out["final"])
          + " m/s; largest deviations " + ", ".join(f"{e:.1e}" for e in errors) + " m/s")
    return out


if __name__ == "__main__":
    main()
