"""Modelica.Mechanics.Translational.Examples.Sensors with vibrolib parts.

A sine force 10 sin(2 pi 4 t) N drives a 1 kg mass (length 1 m, from rest at 0)
through a ForceSensor and a MultiSensor in line; position, speed and
acceleration sensors sit on the mass's flange_a (each joined by its own
connect(), Modelica style), a second position sensor on flange_b.  StopTime
1 s, Interval 1 ms.

What to expect (closed forms, w = 8 pi rad/s): force 10 sin(w t) N in both
force sensors; a = 10 sin(w t) m/s2; v = (10 / w)(1 - cos(w t)), 0 at 1 s
(four full periods) with mean 10 / w = 0.3979 m/s; flange_a at
(10 / w) (t - sin(w t) / w) - 0.5 m, 0.3979 - 0.5 = -0.1021 m at 1 s; power
f v in the multi-sensor.

Run:  python examples/msl/sensors.py
"""

import math

import numpy as np

import vibrolib as vl

F0, FREQ = 10.0, 4.0
STOP, INTERVAL = 1.0, 0.001


def build():
    force = vl.Sine("force", F0=F0, f=FREQ)
    fsensor, multi = vl.ForceSensor("forceSensor"), vl.MultiSensor("multiSensor")
    speed, pos1 = vl.VelocitySensor("speedSensor1"), vl.PositionSensor("positionSensor1")
    acc, pos2 = vl.AccelerationSensor("accSensor1"), vl.PositionSensor("positionSensor2")
    mass = vl.Mass("mass", m=1.0, L=1.0)
    conns = [vl.connect(fsensor.flange_a, force.flange),
             vl.connect(mass.flange_a, pos1.flange),
             vl.connect(mass.flange_a, speed.flange),
             vl.connect(mass.flange_a, acc.flange),
             vl.connect(mass.flange_b, pos2.flange),
             vl.connect(fsensor.flange_b, multi.flange_a),
             vl.connect(multi.flange_b, mass.flange_a)]
    return vl.assemble(vl.System("Sensors", components=[force, fsensor, multi, speed, pos1,
                                                        acc, pos2, mass], connections=conns))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      init={"mass.s": 0.0, "mass.v": 0.0})
    t, w = res.t, 2 * math.pi * FREQ
    f = F0 * np.sin(w * t)
    v = F0 / w * (1 - np.cos(w * t))
    s = F0 / w * (t - np.sin(w * t) / w)
    err = {"force": np.abs(res["forceSensor.f"] - f).max(),
           "multi_f": np.abs(res["multiSensor.f"] - f).max(),
           "acc": np.abs(res["accSensor1.a"] - f).max(),
           "speed": np.abs(res["speedSensor1.v"] - v).max(),
           "multi_v": np.abs(res["multiSensor.v"] - v).max(),
           "power": np.abs(res["multiSensor.power"] - f * v).max(),
           "pos1": np.abs(res["positionSensor1.s"] - (s - 0.5)).max(),
           "pos2": np.abs(res["positionSensor2.s"] - (s + 0.5)).max()}
    out = {"result": res, "err": {k: float(e) for k, e in err.items()},
           "pos1_end": res.final("positionSensor1.s")}
    print("largest deviations from the closed forms: "
          + ", ".join(f"{k} {e:.1e}" for k, e in out["err"].items()))
    print(f"flange_a at 1 s: {out['pos1_end']:.6f} m (closed form {10 / w - 0.5:.6f} m)")
    return out


if __name__ == "__main__":
    main()
