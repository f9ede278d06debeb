"""Modelica.Mechanics.Translational.Examples.PreLoad with vibrolib parts.

A valve spool held in place by one preloaded spring between two spring plates:
each plate rests against the housing through an ElastoGap (outer contacts) and
the spool pushes on a plate through another (inner contacts), so the spool does
not move while the working force stays below the preload, and moves linearly
with the force beyond it.  Parameters and stop time as in Modelica (MSL 4):
contacts c = 1e6 N/m, d = 250 N s/m (inner s_rel0 = 1 mm, outer 1.5 mm), spring
c = 20 kN/m, s_rel0 = 25 mm, plates 10 g, 2 mm, spool 150 g, 190 mm, a damper
d = 2500 N s/m to the housing, force 150 sin(2 pi 0.01 t) N, StopTime 100 s,
Interval 0.1 s.  Modelica's ElastoGap(c, d, s_rel0) is
KelvinVoigtContact(k=c, c=d, g=-s_rel0).

What to expect (closed forms, quasi-static: the spool's relaxation time
d / c_spring = 0.125 s is short against the 100 s force period):

* The plates first settle on the housing; at rest each plate is held by its
  outer and its inner contact, deflected by d each (F_pre = 2 c d), which lets
  the plates move apart by 2 d: the spring is compressed by 1.5 mm - 2 d, and
  F_pre = c_s 1.5 mm / (1 + c_s / c) = 29.4118 N (t = 50 s, where F = 0).
* While |F| < F_pre the spool stays at 14.75 mm (at F = 0 by symmetry, up to the
  lag of the damper: 3e-8 m).
* At the force peaks (t = 25 s and 75 s, F = +-150 N) the spool is at
  21.05 mm and 8.45 mm: one plate lifted off, the spring compressed by
  7.5 mm = 150 N / c_s, both loaded contacts deflected by 150 N / c = 0.15 mm
  (the geometry below); printed with the simulated values.

Away from its switches each phase is a linear network forced by a sine, so the
motion there is its periodic solution in closed form (tests/references/
msl_preload.py); tests/test_msl_examples.py compares the plates and the spool
with it on 866 of the 1001 samples of the 0.1 s grid.

Run:  python examples/msl/preload.py
"""

import numpy as np

import vibrolib as vl

C, D = 1e6, 250.0            # contacts: Modelica c [N/m], d [N s/m]
C_S = 20e3                   # spring [N/m]
F0, FREQ = 150.0, 0.01       # working force [N], [Hz]
STOP, INTERVAL = 100.0, 0.1


def build():
    fixed = vl.Fixed("fixedLe", s0=-0.0955)
    housing = vl.Rod("housing", L=0.0305)
    outerA = vl.KelvinVoigtContact("outerContactA", k=C, c=D, g=-0.0015)
    outerB = vl.KelvinVoigtContact("outerContactB", k=C, c=D, g=-0.0015)
    innerA = vl.KelvinVoigtContact("innerContactA", k=C, c=D, g=-0.001)
    innerB = vl.KelvinVoigtContact("innerContactB", k=C, c=D, g=-0.001)
    plateA = vl.Mass("springPlateA", m=10e-3, L=0.002)
    plateB = vl.Mass("springPlateB", m=10e-3, L=0.002)
    spring = vl.Spring("spring", k=C_S, s_rel0=0.025)
    spool = vl.Mass("spool", m=0.150, L=0.19)
    rod1, rod2 = vl.Rod("rod1", L=0.007), vl.Rod("rod2", L=0.007)
    rod3, rod4 = vl.Rod("rod3", L=0.00575), vl.Rod("rod4", L=0.00575)
    friction = vl.Dashpot("friction", c=2500.0)
    force = vl.Sine("force", F0=F0, f=FREQ)
    parts = [fixed, housing, outerA, outerB, innerA, innerB, plateA, plateB, spring, spool,
             rod1, rod2, rod3, rod4, friction, force]
    # the connections of the Modelica model, one connect() per line as there
    connections = [
        vl.connect(outerA.flange_b, plateA.flange_a),
        vl.connect(plateA.flange_b, spring.flange_a),
        vl.connect(spring.flange_b, plateB.flange_a),
        vl.connect(plateB.flange_b, outerB.flange_a),
        vl.connect(outerB.flange_b, housing.flange_b),
        vl.connect(plateA.flange_b, rod1.flange_a),
        vl.connect(innerA.flange_a, rod3.flange_a),
        vl.connect(innerA.flange_b, rod1.flange_b),
        vl.connect(rod2.flange_a, innerB.flange_a),
        vl.connect(rod4.flange_b, innerB.flange_b),
        vl.connect(friction.flange_b, rod3.flange_a),
        vl.connect(rod3.flange_b, rod4.flange_a),
        vl.connect(rod2.flange_b, plateB.flange_a),
        vl.connect(spool.flange_a, rod4.flange_a),
        vl.connect(force.flange, spool.flange_a),
        vl.connect(outerA.flange_a, fixed.flange),
        vl.connect(housing.flange_a, fixed.flange),
        vl.connect(friction.flange_a, fixed.flange),
    ]
    return vl.assemble(vl.System("PreLoad", components=parts, connections=connections))


def expected():
    """Preload and the spool positions at rest and at the force peaks (statics)."""
    f_pre = C_S * 0.0015 / (1 + C_S / C)
    # +150 N: plate B on the housing (outer B deflected F/C), plate A lifted off,
    # spring shortened by F/C_S, inner A deflected F/C
    F = F0
    plateB_b = -0.0955 + 0.0305 - 0.0015 + F / C
    plateA_b = plateB_b - 0.002 - (0.025 - F / C_S)
    spool_a = plateA_b + 0.007 - 0.001 + F / C + 0.00575
    return {"preload": f_pre, "rest": 0.01475, "peak_pos": spool_a + 0.095,
            "peak_neg": 2 * 0.01475 - (spool_a + 0.095)}


def main():
    model = build()
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    # rtol 1e-10 with atol 1e-9 (2643 steps); atol 1e-10 runs too (3643 steps, the
    # same closed-form agreement: tests/test_reinit_rounding.py)
    res = vl.simulate(model, STOP, t_eval=t_eval, rtol=1e-10, atol=1e-9,
                      init={"spool.s": 0.01475, "spool.v": 0.0, "springPlateA.s": -0.093,
                            "springPlateA.v": 0.0, "springPlateB.s": -0.06925,
                            "springPlateB.v": 0.0})
    exp = expected()
    x = res["spool.s"]
    out = {"result": res, "expected": exp,
           "preload": -float(np.interp(50.0, res.t, res["spring.f"])),
           "peak_pos": float(np.interp(25.0, res.t, x)),
           "peak_neg": float(np.interp(75.0, res.t, x)),
           "x_at_small_force": float(np.interp(50.0, res.t, x))}
    print(f"preload (spring force at t = 50 s, F = 0): {out['preload']:.4f} N, "
          f"expected {exp['preload']:.4f} N")
    print(f"spool at F = +150 N (t = 25 s): {out['peak_pos'] * 1e3:.4f} mm, expected "
          f"{exp['peak_pos'] * 1e3:.4f} mm")
    print(f"spool at F = -150 N (t = 75 s): {out['peak_neg'] * 1e3:.4f} mm, expected "
          f"{exp['peak_neg'] * 1e3:.4f} mm")
    print(f"spool at F = 0 (t = 50 s): {out['x_at_small_force'] * 1e3:.4f} mm, expected "
          f"{exp['rest'] * 1e3:.4f} mm; {len(res.events)} events")
    return out


if __name__ == "__main__":
    main()
