"""Modelica.Mechanics.Translational.Examples.ElastoGap with vibrolib parts.

Two unit masses between two walls 4 m apart (a Fixed at 0 and two Rods of 2 m):
mass1 on two SpringDampers (c = 10 N/m, d = 1.5 N s/m, s_rel0 = 1 m), mass2 on two
ElastoGaps with the same c and d and s_rel0 = 1.5 m, both released from s = 2 m
at rest; StopTime 5 s, Interval 0.01 s (as Modelica).  Modelica's
ElastoGap(c, d, s_rel0) is KelvinVoigtContact(k=c, c=d, g=-s_rel0), and its
SpringDamper(c, d) is SpringDamper(k=c, c=d).

What to expect (closed forms):

* mass1 is a linear oscillator, k = 20 N/m, c = 3 N s/m, about s = 0:
  s = 2 e^(-1.5 t) (cos wd t + 1.5 / wd sin wd t), wd = sqrt(20 - 2.25) = 4.2131 rad/s.
* mass2 starts with elastoGap2 compressed by delta = s - 0.5 = 1.5 m and moves
  as the oscillator k = 10, c = 1.5 about s = 0.5 until the contact force
  k delta + c delta' falls to zero (release at t_r = 0.433373 s, separation at
  0.583373 s, touch at 0.875161 s, computed by mass2_exact()), flies freely at
  its release velocity through the gap -0.5 m < s < 0.5 m (the contact force is
  zero there) and hits elastoGap1 at
  s = -0.5 m, where the force starts clamped at 2 k delta until c delta' = k delta
  after atan(c w2 / k) / w2, w2 = sqrt(2 k / m).

Run:  python examples/msl/elasto_gap.py
"""

import math

import numpy as np
from scipy.optimize import brentq

import vibrolib as vl

K, D, M = 10.0, 1.5, 1.0
STOP, INTERVAL = 5.0, 0.01


def build():
    fixed = vl.Fixed("fixed")
    rod1, rod2 = vl.Rod("rod1", L=2.0), vl.Rod("rod2", L=2.0)
    sd1 = vl.SpringDamper("springDamper1", k=K, c=D, s_rel0=1.0)
    sd2 = vl.SpringDamper("springDamper2", k=K, c=D, s_rel0=1.0)
    gap1 = vl.KelvinVoigtContact("elastoGap1", k=K, c=D, g=-1.5)
    gap2 = vl.KelvinVoigtContact("elastoGap2", k=K, c=D, g=-1.5)
    mass1, mass2 = vl.Mass("mass1", m=M), vl.Mass("mass2", m=M)
    connections = [
        vl.connect(rod1.flange_b, fixed.flange),
        vl.connect(fixed.flange, rod2.flange_a),
        vl.connect(sd1.flange_a, rod1.flange_a),
        vl.connect(sd2.flange_b, rod2.flange_b),
        vl.connect(sd1.flange_b, mass1.flange_a),
        vl.connect(mass1.flange_b, sd2.flange_a),
        vl.connect(rod1.flange_a, gap1.flange_a),
        vl.connect(rod2.flange_b, gap2.flange_b),
        vl.connect(gap1.flange_b, mass2.flange_a),
        vl.connect(mass2.flange_b, gap2.flange_a),
    ]
    return vl.assemble(vl.System("ElastoGap", components=[fixed, rod1, rod2, sd1, sd2, gap1,
                                                          gap2, mass1, mass2],
                                 connections=connections))


def mass1_exact(t):
    a = 2 * D / (2 * M)
    wd = math.sqrt(2 * K / M - a * a)
    return 2 * np.exp(-a * t) * (np.cos(wd * t) + a / wd * np.sin(wd * t))


def mass2_exact():
    """Release instant and state, separation, next touch, and the clamp duration."""
    a, wd = D / (2 * M), math.sqrt(K / M - (D / (2 * M)) ** 2)

    def delta(t):
        return 1.5 * math.exp(-a * t) * (math.cos(wd * t) + a / wd * math.sin(wd * t))

    def rate(t):
        return -1.5 * math.exp(-a * t) * (K / M) / wd * math.sin(wd * t)

    t_r = brentq(lambda t: K * delta(t) + D * rate(t), 1e-6, math.pi / wd, xtol=1e-15)
    d_r, v_r = delta(t_r), rate(t_r)
    t_sep = t_r + d_r / -v_r
    t_touch = t_sep + 1.0 / -v_r
    w2 = math.sqrt(2 * K / M)
    return {"release": t_r, "s_release": 0.5 + d_r, "v_release": v_r, "separate": t_sep,
            "touch": t_touch, "clamp": math.atan(D * w2 / K) / w2}


def main():
    model = build()
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(model, STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      init={"mass1.s": 2.0, "mass1.v": 0.0, "mass2.s": 2.0, "mass2.v": 0.0})
    exp = mass2_exact()
    ev = [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]
    first = {}
    for t, comp, guard in ev:
        first.setdefault((comp, guard), t)
    out = {"result": res, "expected": exp,
           "mass1_error": float(np.abs(res["mass1.s"] - mass1_exact(res.t)).max()),
           "release": first.get(("elastoGap2", "release")),
           "separate": first.get(("elastoGap2", "separate")),
           "touch": first.get(("elastoGap1", "touch")),
           "unclamp": first.get(("elastoGap1", "unclamp"))}
    print(f"mass1: largest deviation from the closed form {out['mass1_error']:.2e} m")
    for key in ("release", "separate", "touch"):
        print(f"mass2 {key}: {out[key]:.9f} s (closed form {exp[key]:.9f} s)")
    print(f"elastoGap1 clamped for {out['unclamp'] - out['touch']:.9f} s (closed form "
          f"{exp['clamp']:.9f} s)")
    return out


if __name__ == "__main__":
    main()
