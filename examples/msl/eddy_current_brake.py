"""Modelica.Mechanics.Translational.Examples.EddyCurrentBrake with vibrolib parts.

A 1 kg mass moving at 20 m/s is braked by an eddy-current brake, f_nominal = 100 N
at v_nominal = 10 m/s, whose excitation ramps from 0 to 1 between 0.1 s and
0.2 s; the braking fin (copper, alpha20 = 3.92e-3 1/K, reference 293.15 K)
heats a heat capacity of 1 J/K from 293.15 K, which raises the speed of the
maximum force as v_nominal (1 + alpha (T - T_ref)).  StopTime 1 s, Interval
1 ms, as Modelica.  The heat port and HeatCapacitor of Modelica are the
brake's ``thermal=True`` with ``C_th``.

What to expect (closed forms):

* No braking before the excitation rises: v = 20 m/s, T = 293.15 K until 0.1 s.
* Energy: all kinetic energy lost becomes heat in the fin, so at every instant
  T = 293.15 K + m (20^2 - v^2) / (2 C) exactly, ``lossPower`` = -F v >= 0 and
  its integral equals the kinetic energy lost.
* The mass comes almost to rest (the force vanishes with v: it creeps), so the
  fin ends near 293.15 + 200 = 493.15 K.
* The speed itself: the energy balance makes the temperature a function of v, so
  m v' = -e(t)^2 F(v) separates and v(t) is the root of a closed-form integral
  (tests/test_msl_examples.py, ``eddy_brake_speed``).

Run:  python examples/msl/eddy_current_brake.py
"""

import numpy as np

import vibrolib as vl

M, V0, C_TH, T0 = 1.0, 20.0, 1.0, 293.15
STOP, INTERVAL = 1.0, 0.001


def build():
    ramp = vl.Ramp("ramp", height=1.0, duration=0.1, offset=0.0, start_time=0.1)
    brake = vl.EddyCurrentForce("eddyCurrentForce", f_nominal=100.0, v_nominal=10.0,
                                alpha=3.92e-3, T_ref=T0, thermal=True, C_th=C_TH,
                                excitation=ramp.y)
    mass = vl.Mass("mass", m=M)
    return vl.assemble(vl.System("EddyCurrentBrake", components=[ramp, brake, mass],
                                 connections=[vl.connect(brake.flange, mass.flange_a)]))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      init={"mass.s": 0.0, "mass.v": V0, "eddyCurrentForce.T": T0})
    v, T = res["mass.v"], res["eddyCurrentForce.T"]
    heat_exact = T0 + M * (V0 ** 2 - v ** 2) / (2 * C_TH)
    before = res.t <= 0.1
    out = {"result": res, "v_before": float(np.abs(v[before] - V0).max()),
           "T_error": float(np.abs(T - heat_exact).max()),
           "T_end": res.final("eddyCurrentForce.T"), "v_end": res.final("mass.v"),
           "min_loss": float(res["eddyCurrentForce.lossPower"].min())}
    print(f"v stays 20 m/s until 0.1 s (deviation {out['v_before']:.1e}); "
          f"T - (T0 + m (v0^2 - v^2) / 2C) at most {out['T_error']:.1e} K")
    print(f"at 1 s: v = {out['v_end']:.5f} m/s, T = {out['T_end']:.4f} K "
          f"(energy balance: {T0 + M * (V0 ** 2 - out['v_end'] ** 2) / (2 * C_TH):.4f} K)")
    return out


if __name__ == "__main__":
    main()
