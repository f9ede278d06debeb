"""Modelica.Mechanics.Translational.Examples.Friction with vibrolib parts.

A sine force 25 sin(2 pi 0.25 t) N drives two 1 kg bodies (length 1 m, from
rest at 0) with the same Stribeck friction, F(v) = F_prop v + F_Coulomb +
F_Stribeck exp(-fexp |v|) with F_prop = 1 N s/m, F_Coulomb = 5 N,
F_Stribeck = 10 N, fexp = 2 s/m; StopTime 5 s, Interval 1 ms (as Modelica):

* ``stop1``: Modelica's MassWithStopAndFriction, here a Mass with a Dashpot
  (F_prop) to the ground and a DryFriction with the exponential law
  (Fs = F_Coulomb + F_Stribeck = 15 N, Fk = 5 N, v_s = 1 / fexp = 0.5 m/s).  Its
  stops at +-25 m are never reached and are left out.
* ``mass`` with ``supportFriction``: a Mass on a DryFriction with ``law="table"``
  and the table of Modelica's GenerateStribeckFrictionTable (50 points over
  0..12 m/s, linear interpolation), breakaway Fs = F(0) = 15 N (peak = 1).

Not rebuilt: Modelica's ``stop2`` (a spring-loaded mass thrown against hard
stops at +-0.9 m that reinit its velocity to zero); vibrolib models stops with a
contact (see elasto_gap.py), as the Modelica documentation advises.  Modelica's
stop1 breaks away at 1.001 F(0) (its f0_max), 0.0006 s later than here.

What to expect: both bodies stick until the force reaches 15 N, at
t = asin(0.6) / (pi / 2) = 0.409666 s; they slide forward, stick again when
their velocity returns to zero and break away backwards at the same force
level; the two models agree to the table's interpolation error (largest velocity
difference 0.04 m/s, the table's linear segments being 0.245 m/s wide where the
curve bends most); while sliding, stop1's dry friction force is
F_Coulomb + F_Stribeck exp(-fexp |v|) and its dashpot adds F_prop v.

Known defect: on the 1 ms output grid a few samples of the algebraic friction
force are off the law by up to 0.05 N (vibrolib issue 8, item 1); on the solver's
own steps it holds to 1e-5 N (tests/test_msl_examples.py checks that).

Run:  python examples/msl/friction.py
"""

import math

import numpy as np

import vibrolib as vl

F_PROP, F_C, F_S, FEXP = 1.0, 5.0, 10.0, 2.0
STOP, INTERVAL = 5.0, 0.001


def stribeck_table(v_max=12.0, n=50):
    v = v_max * np.arange(n) / (n - 1)
    return np.column_stack([v, F_C + F_PROP * v + F_S * np.exp(-FEXP * v)])


def build():
    stop1 = vl.Mass("stop1", m=1.0, L=1.0)
    viscous = vl.Dashpot("stop1_viscous", c=F_PROP)
    dry = vl.DryFriction("stop1_friction", Fs=F_C + F_S, Fk=F_C, v_s=1 / FEXP)
    mass = vl.Mass("mass", m=1.0, L=1.0)
    support = vl.DryFriction("supportFriction", Fs=F_C + F_S, law="table",
                             table=stribeck_table())
    force, force2 = vl.Sine("force", F0=25.0, f=0.25), vl.Sine("force2", F0=25.0, f=0.25)
    ground = vl.Fixed("ground")
    conns = [vl.connect(force.flange, stop1.flange_a),
             vl.connect(stop1.flange_b, viscous.flange_a, dry.flange_a),
             vl.connect(viscous.flange_b, dry.flange_b, ground.flange, support.flange_b),
             vl.connect(force2.flange, mass.flange_a),
             vl.connect(mass.flange_b, support.flange_a)]
    return vl.assemble(vl.System("Friction", components=[stop1, viscous, dry, mass, support,
                                                         force, force2, ground],
                                 connections=conns))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12)
    t_break = math.asin((F_C + F_S) / 25.0) / (2 * math.pi * 0.25)
    breaks = {c: [e.t for e in res.events if e.component == c and "breakaway" in e.guard]
              for c in ("stop1_friction", "supportFriction")}
    v1, v2 = res["stop1.v"], res["mass.v"]
    slipping = res["stop1_friction.mode"] != 0                 # code 0: stuck
    law = F_C + F_S * np.exp(-FEXP * np.abs(v1))          # the dry part; the dashpot adds v
    friction = np.abs(res["stop1_friction.f"])
    out = {"result": res, "t_break": t_break, "breaks": breaks,
           "dv": float(np.abs(v1 - v2).max()),
           "law_error": float(np.abs(friction[slipping] - law[slipping]).max()),
           "modes": res["supportFriction.mode"]}
    print(f"breakaway: stop1 {breaks['stop1_friction'][0]:.6f} s, mass "
          f"{breaks['supportFriction'][0]:.6f} s (closed form {t_break:.6f} s); "
          f"breakaways: {len(breaks['stop1_friction'])} and {len(breaks['supportFriction'])}")
    print(f"largest velocity difference of the two models {out['dv']:.4f} m/s; stop1's "
          f"friction off the Stribeck curve by {out['law_error']:.1e} N")
    return out


if __name__ == "__main__":
    main()
