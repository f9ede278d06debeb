"""Modelica.Mechanics.Translational.Examples.Vehicle with vibrolib parts.

Three 100 kg vehicles with driving resistances (wheel radius R = 0.25 m, drag
Cd = 0.5 on A = 1 m2 in air of 1.2 kg/m3 (the Vehicle component's default; the
example's rho = 1.18 only enters the nominal torque), rolling resistance
Cr = 0.01, linear below 1 mm/s, gravity on an inclination from a table, no
drive-train inertia, J = 0): ``vehicle`` driven by a torque, ``vehicle1`` driven
by twice that torque and pulling an undriven ``trailer`` through a MultiSensor.
The torque is tau = k u(t), k = (fDrag(vNom) + fRoll) R, vNom = 25/3.5 m/s, with
u and the inclination from Modelica's table (steps at 5, 10.8, 20, 25, 50,
55 s; inclination 0.05 between 20 and 25 s).  StopTime 60 s, Interval 10 ms.

Each Vehicle is its parts: a Mass, an IdealGearR2T (ratio 1/R) as the ideal
rolling wheel, a QuadraticSpeedDependentForce (drag), a SignForce with the
linear regularisation scaled by cos(atan(inclination)) (rolling), and a
PrescribedForce -m g sin(atan(inclination)) (gravity).

What to expect (exact by symmetry): the pair vehicle1 + trailer is twice
vehicle in mass, drive and every resistance, so all three move alike
(velocities equal to the solver's tolerance) and the coupling force in the
multi-sensor is the drive force of one vehicle, k u(t) / R; nothing moves before
5 s; on the 5 % slope the speed drops, then recovers.

Run:  python examples/msl/vehicle.py
"""


import numpy as np
import sympy as sp

import vibrolib as vl

M, R, A, CD, CR, G_N = 100.0, 0.25, 1.0, 0.5, 0.01, 9.80665
RHO_VEHICLE, RHO_NOMINAL, V_NOM = 1.2, 1.18, 25 / 3.5
TABLE = [(0, 0, 0), (5, 0, 0), (5, 5.6, 0), (10.8, 5.6, 0), (10.8, 1, 0), (20, 1, 0),
         (20, 2.8, 0.05), (25, 2.8, 0.05), (25, 1, 0), (50, 1, 0), (50, -5, 0), (55, -5, 0),
         (55, 0, 0), (60, 0, 0)]
K_TORQUE = (CD * A * RHO_NOMINAL * V_NOM ** 2 / 2 + CR * M * G_N) * R
STOP, INTERVAL = 60.0, 0.01


def vehicle(name, inclination):
    """The parts of one Modelica Vehicle (J = 0) and its internal connections."""
    mass = vl.Mass(f"{name}_mass", m=M)
    wheel = vl.IdealGearR2T(f"{name}_wheel", ratio=1 / R)
    drag = vl.QuadraticSpeedDependentForce(f"{name}_drag", f_nominal=-CD * A * RHO_VEHICLE / 2,
                                           v_nominal=1.0, force_direction=False)
    roll = vl.SignForce(f"{name}_roll", f_nominal=-CR * M * G_N, v0=1e-3, reg="linear",
                        gain=sp.cos(sp.atan(inclination)))
    grav = vl.PrescribedForce(f"{name}_grav", force=-M * G_N * sp.sin(sp.atan(inclination)))
    parts = [mass, wheel, drag, roll, grav]
    conns = [vl.connect(wheel.flangeT, mass.flange_a),
             vl.connect(mass.flange_b, drag.flange),
             vl.connect(mass.flange_b, roll.flange),
             vl.connect(mass.flange_b, grav.flange)]
    return mass, wheel, parts, conns


def build():
    torque_u = vl.Table("u", table=[(t, u) for t, u, _ in TABLE])
    slope = vl.Table("inclination", table=[(t, i) for t, _, i in TABLE])
    m0, w0, p0, c0 = vehicle("vehicle", slope.y)
    m1, w1, p1, c1 = vehicle("vehicle1", slope.y)
    m2, w2, p2, c2 = vehicle("trailer", slope.y)
    torque = vl.Torque("torque", tau=K_TORQUE * torque_u.y)
    torque1 = vl.Torque("torque1", tau=2 * K_TORQUE * torque_u.y)
    sensor = vl.MultiSensor("multiSensor")
    conns = c0 + c1 + c2 + [vl.connect(torque.flange, w0.flangeR),
                            vl.connect(torque1.flange, w1.flangeR),
                            vl.connect(m1.flange_b, sensor.flange_a),
                            vl.connect(sensor.flange_b, m2.flange_b)]
    # the trailer's wheel turns freely (its rotational flange carries no torque)
    return vl.assemble(vl.System("Vehicle", components=[torque_u, slope, torque, torque1, sensor]
                                 + p0 + p1 + p2, connections=conns))


def main(grid=True):
    """Run on Modelica's output grid (``grid=False``: on the solver's own steps)."""
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1) if grid else None
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-10,
                      init={"vehicle_mass.s": 0.0, "vehicle_mass.v": 0.0,
                            "vehicle1_mass.s": 0.0, "vehicle1_mass.v": 0.0})
    u = np.interp(res.t, [r[0] for r in TABLE], [r[1] for r in TABLE])
    v0, v1, v2 = res["vehicle_mass.v"], res["vehicle1_mass.v"], res["trailer_mass.v"]
    f = res["multiSensor.f"]
    inside = np.ones_like(res.t, bool)                    # away from the table's jumps
    for t_jump in (5, 10.8, 20, 25, 50, 55):
        inside &= np.abs(res.t - t_jump) > 1e-9
    out = {"result": res, "dv": float(max(np.abs(v1 - v0).max(), np.abs(v2 - v0).max())),
           "force_error": float(np.abs(f - K_TORQUE * u / R)[inside].max()),
           "v_before": float(np.abs(v0[res.t < 5]).max()),
           "v_at": {t: float(np.interp(t, res.t, v0)) for t in (10.8, 20, 25, 50, 60)}}
    print(f"velocities of vehicle, vehicle1 and trailer agree to {out['dv']:.1e} m/s; "
          f"coupling force off k u / R by {out['force_error']:.1e} N")
    print("vehicle speed: " + ", ".join(f"{v:.4f} m/s at {t:g} s"
                                         for t, v in out["v_at"].items()))
    return out


if __name__ == "__main__":
    main()
