"""Modelica.Mechanics.Translational.Examples.InitialConditions with vibrolib parts.

Initial conditions given on the states a Modelica user fixes, here by name in
``init=``, including relative ones (a spring's ``s_rel``, a spring-damper's
``s_rel`` and ``v_rel``).  StopTime 5 s, Interval 1 ms, as Modelica.  Note the
names: Modelica's SpringDamper(c=111, d=1) is SpringDamper(k=111, c=1) here.

* System 1 (at rest, in equilibrium): a wall at 1 m, a spring c = 1e3 N/m
  (s_rel0 = 2 m), a 1 kg mass of length 3 m at 4.5 m, a spring-damper (c = 111 N/m,
  d = 1 N s/m, s_rel0 = 4 m), a 1 kg mass of length 5 m at 12.5 m.  Every element
  is at its unstretched length: nothing moves.
* System 2: a wall at -1 m, a spring c = 1e3 N/m (s_rel0 = 1 m) started at
  s_rel = 0.5 m, mass m1 (1 kg, 1 m) at rest, a spring-damper (c = 111, d = 1,
  s_rel0 = 1 m) started at s_rel = 1 m, v_rel = 0, mass m2 (1 kg, 2 m).  So m1 starts
  at 0 m, m2 at 2.5 m, both at rest, 0.5 m each behind their equilibria (0.5 m
  and 3 m).

What to expect: system 1 stays exactly where it is; system 2 is the linear
two-mass system M u'' + C u' + K u = 0, u(0) = (-0.5, -0.5) m, u'(0) = 0, with
K = [[1111, -111], [-111, 111]] N/m, C = [[1, -1], [-1, 1]] N s/m, solved in
closed form by the matrix exponential (undamped modes 9.94 and 33.51 rad/s).

Run:  python examples/msl/initial_conditions.py
"""

import numpy as np
from scipy.linalg import expm

import vibrolib as vl

STOP, INTERVAL = 5.0, 0.001


def build():
    fixed2, s2 = vl.Fixed("fixed2", s0=1.0), vl.Spring("s2", k=1e3, s_rel0=2.0)
    m3, m4 = vl.Mass("m3", m=1.0, L=3.0), vl.Mass("m4", m=1.0, L=5.0)
    sd2 = vl.SpringDamper("sd2", k=111.0, c=1.0, s_rel0=4.0)
    fixed1, s1 = vl.Fixed("fixed1", s0=-1.0), vl.Spring("s1", k=1e3, s_rel0=1.0)
    m1, m2 = vl.Mass("m1", m=1.0, L=1.0), vl.Mass("m2", m=1.0, L=2.0)
    sd1 = vl.SpringDamper("sd1", k=111.0, c=1.0, s_rel0=1.0)
    conns = [vl.connect(s2.flange_a, fixed2.flange), vl.connect(s1.flange_a, fixed1.flange),
             vl.connect(m1.flange_a, s1.flange_b), vl.connect(sd1.flange_a, m1.flange_b),
             vl.connect(m2.flange_a, sd1.flange_b), vl.connect(m4.flange_a, sd2.flange_b),
             vl.connect(sd2.flange_a, m3.flange_b), vl.connect(m3.flange_a, s2.flange_b)]
    return vl.assemble(vl.System("InitialConditions", components=[fixed2, s2, m3, m4, sd2,
                                                                  fixed1, s1, m1, m2, sd1],
                                 connections=conns))


def expm_path(A, x0, t):
    """``expm(A t_i) x0`` at every instant of ``t``; on a uniform grid from 0 (Modelica's
    output grid) one matrix exponential of the step, applied step after step
    (rounding grows by about 1e-16 a step)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    h = t[1] - t[0] if t.size > 1 else 0.0
    if t.size > 2 and t[0] == 0.0 and np.all(np.abs(np.diff(t) - h) <= 1e-9 * h):
        step = expm(A * h)
        X = np.empty((t.size, len(x0)))
        X[0] = x0
        for i in range(1, t.size):
            X[i] = step @ X[i - 1]
        return X
    return np.array([expm(A * ti) @ x0 for ti in t])


def exact(t):
    K = np.array([[1111.0, -111.0], [-111.0, 111.0]])
    C = np.array([[1.0, -1.0], [-1.0, 1.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -C]])
    x0 = np.array([-0.5, -0.5, 0.0, 0.0])
    u = expm_path(A, x0, t)
    return 0.5 + u[:, 0], 3.0 + u[:, 1], u[:, 2], u[:, 3]


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    init = {"m3.s": 4.5, "m3.v": 0.0, "m4.s": 12.5, "m4.v": 0.0,
            "s1.s_rel": 0.5, "m1.v": 0.0, "sd1.s_rel": 1.0, "sd1.v_rel": 0.0}
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12, init=init)
    m1_exact, m2_exact, _, _ = exact(res.t)
    out = {"result": res,
           "start": {n: float(res[n][0]) for n in ("m1.s", "m2.s", "m3.s", "m4.s")},
           "rest": max(float(np.abs(res["m3.s"] - 4.5).max()),
                       float(np.abs(res["m4.s"] - 12.5).max())),
           "err": max(float(np.abs(res["m1.s"] - m1_exact).max()),
                      float(np.abs(res["m2.s"] - m2_exact).max()))}
    print("start: " + ", ".join(f"{k} = {v:g} m" for k, v in out["start"].items()))
    print(f"system 1 moves by {out['rest']:.1e} m; system 2 off the closed form by "
          f"{out['err']:.1e} m")
    return out


if __name__ == "__main__":
    main()
