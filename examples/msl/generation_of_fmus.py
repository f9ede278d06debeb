"""Modelica.Mechanics.Translational.Examples.GenerationOfFMUs, as physical networks.

Modelica's example builds the same two-mass drive three times from input/output
blocks meant for FMU export (force-to-position adaptors, DirectMass,
InverseMass).  vibrolib has no FMU adaptors: each variant is rebuilt here as the
physical network those blocks represent, with Modelica's parameters
(StopTime 1 s, Interval 1 ms):

1. ``directMass`` (1.1 kg) driven by 10 sin(2 pi 2 t) N, rigidly joined to
   ``inverseMass`` (2.2 kg): one body of 3.3 kg;
2. ``mass2a`` (1.1 kg, driven by the same force) and ``mass2b`` (2.2 kg) joined
   by a spring-damper c = 1e4 N/m, d = 100 N s/m (Modelica's names; vibrolib's
   ``SpringDamper(k=1e4, c=100)``);
3. ``mass3a`` and ``mass3b`` the same, joined by a spring c = 1e4 N/m alone.

All start at rest at 0.

What to expect (closed forms): variant 1, v = F0 / (M w) (1 - cos w t) with
M = 3.3 kg, w = 4 pi rad/s: its mean drift velocity F0 / (M w) = 0.2411 m/s and
s(1 s) = F0 / (M w) * 1 s = 0.2411 m (two full periods); variants 2 and 3 are
linear ODEs solved exactly by the matrix exponential of the system with the
forcing's harmonic oscillator appended; their centres of mass follow variant 1
exactly (the coupling forces are internal), up to the solver's tolerance.

Run:  python examples/msl/generation_of_fmus.py
"""

import math

import numpy as np
from scipy.linalg import expm

import vibrolib as vl

F0, FREQ, M1, M2, K, D = 10.0, 2.0, 1.1, 2.2, 1e4, 100.0
STOP, INTERVAL = 1.0, 0.001


def build():
    sines = [vl.Sine(f"sine{i}", F0=F0, f=FREQ) for i in (1, 2, 3)]
    direct, inverse = vl.Mass("directMass", m=M1), vl.Mass("inverseMass", m=M2)
    m2a, m2b = vl.Mass("mass2a", m=M1), vl.Mass("mass2b", m=M2)
    m3a, m3b = vl.Mass("mass3a", m=M1), vl.Mass("mass3b", m=M2)
    sd, spring = vl.SpringDamper("springDamper", k=K, c=D), vl.Spring("spring", k=K)
    conns = [vl.connect(sines[0].flange, direct.flange_a),
             vl.connect(direct.flange_b, inverse.flange_a),
             vl.connect(sines[1].flange, m2a.flange_a),
             vl.connect(m2a.flange_b, sd.flange_a), vl.connect(sd.flange_b, m2b.flange_a),
             vl.connect(sines[2].flange, m3a.flange_a),
             vl.connect(m3a.flange_b, spring.flange_a),
             vl.connect(spring.flange_b, m3b.flange_a)]
    return vl.assemble(vl.System("GenerationOfFMUs", components=sines + [
        direct, inverse, m2a, m2b, m3a, m3b, sd, spring], connections=conns))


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


def two_mass_exact(t, k, d):
    """Positions and velocities x1, x2, v1, v2 of m1, m2 from rest under F0 sin(w t)
    on m1 (matrix exponential of [x1, x2, v1, v2, sin, cos])."""
    w = 2 * math.pi * FREQ
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = 1.0
    A[2, :4] = [-k / M1, k / M1, -d / M1, d / M1]
    A[3, :4] = [k / M2, -k / M2, d / M2, -d / M2]
    A[2, 4] = F0 / M1
    A[4, 5], A[5, 4] = w, -w                   # sin' = w cos, cos' = -w sin
    x0 = np.array([0, 0, 0, 0, 0.0, 1.0])
    X = expm_path(A, x0, t)
    return X[:, 0], X[:, 1], X[:, 2], X[:, 3]


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    init = {n: 0.0 for n in ("directMass.s", "directMass.v", "mass2a.s", "mass2a.v",
                             "mass2b.s", "mass2b.v", "mass3a.s", "mass3a.v", "mass3b.s",
                             "mass3b.v")}
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-13, init=init)
    t, w, M = res.t, 2 * math.pi * FREQ, M1 + M2
    s1 = F0 / (M * w) * (t - np.sin(w * t) / w)
    x2a, x2b, _, _ = two_mass_exact(t, K, D)
    x3a, x3b, _, _ = two_mass_exact(t, K, 0.0)
    centre = lambda a, b: (M1 * res[a] + M2 * res[b]) / M  # noqa: E731
    out = {"result": res, "s1_end": res.final("directMass.s"),
           "err1": float(np.abs(res["directMass.s"] - s1).max()),
           "err2": max(float(np.abs(res["mass2a.s"] - x2a).max()),
                       float(np.abs(res["mass2b.s"] - x2b).max())),
           "err3": max(float(np.abs(res["mass3a.s"] - x3a).max()),
                       float(np.abs(res["mass3b.s"] - x3b).max())),
           "centre": max(float(np.abs(centre("mass2a.s", "mass2b.s") - s1).max()),
                         float(np.abs(centre("mass3a.s", "mass3b.s") - s1).max()))}
    print(f"variant 1: s(1 s) = {out['s1_end']:.6f} m (closed form "
          f"{F0 / (M * w):.6f} m); deviations {out['err1']:.1e}, {out['err2']:.1e}, "
          f"{out['err3']:.1e} m; centres of mass off variant 1 by {out['centre']:.1e} m")
    return out


if __name__ == "__main__":
    main()
