"""Modelica.Mechanics.Translational.Examples.Oscillator with vibrolib parts.

Two 1 kg masses (length 1 m, centre at -0.5 m, at rest) on springs c = 1e4 N/m
(s_rel0 = 1 m) to walls at s0 = 1 m, each driven by a sine force of amplitude
1 N at f = 15.9155 Hz, i.e. at their natural frequency sqrt(c / m) = 100 rad/s;
the second is damped by d = 10 N s/m in parallel to its spring.  StopTime 1 s,
Interval 1 ms, as Modelica.

What to expect (closed forms of m x'' + d x' + c x = sin(w t), x(0) = x'(0) = 0,
x = s + 0.5 m):

* mass1 (undamped, at resonance) grows linearly, x ~ -(t / (2 m w)) cos(w t):
  envelope t / (2 m w) = 5 mm at t = 1 s (its largest |x| over the last 0.1 s: 4.87 mm).
* mass2 settles on the resonant steady state x = -cos(w t) / (d w), amplitude
  1 / (d w) = 1 mm, its transient decaying as exp(-d t / 2m) = exp(-5 t).

Run:  python examples/msl/oscillator.py
"""

import math

import numpy as np

import vibrolib as vl

M, C, D, FREQ = 1.0, 1e4, 10.0, 15.9155
STOP, INTERVAL = 1.0, 0.001


def build():
    parts, conns = [], []
    for i, damped in ((1, False), (2, True)):
        mass = vl.Mass(f"mass{i}", m=M, L=1.0)
        spring = vl.Spring(f"spring{i}", k=C, s_rel0=1.0)
        fixed = vl.Fixed(f"fixed{i}", s0=1.0)
        force = vl.Sine(f"force{i}", F0=1.0, f=FREQ)
        parts += [mass, spring, fixed, force]
        conns += [vl.connect(mass.flange_b, spring.flange_a),
                  vl.connect(spring.flange_b, fixed.flange),
                  vl.connect(force.flange, mass.flange_a)]
        if damped:
            damper = vl.Dashpot("damper1", c=D)
            parts.append(damper)
            conns += [vl.connect(spring.flange_a, damper.flange_a),
                      vl.connect(damper.flange_b, spring.flange_b)]
    return vl.assemble(vl.System("Oscillator", components=parts, connections=conns))


def exact(t, d, derivative=False):
    """x(t) of m x'' + d x' + C x = sin(w t) from rest (particular + homogeneous);
    ``derivative=True``: x'(t)."""
    w, w0 = 2 * math.pi * FREQ, math.sqrt(C / M)
    z = 1.0 / (C - M * w * w + 1j * d * w)            # x_p = Im(z e^(i w t))
    xp0, vp0 = z.imag, (1j * w * z).imag
    a = d / (2 * M)
    wd = math.sqrt(w0 * w0 - a * a)
    A, B = -xp0, (-vp0 + a * -xp0) / wd
    if derivative:
        return (1j * w * z * np.exp(1j * w * t)).imag + np.exp(-a * t) * (
            (B * wd - a * A) * np.cos(wd * t) - (A * wd + a * B) * np.sin(wd * t))
    return (z * np.exp(1j * w * t)).imag + np.exp(-a * t) * (A * np.cos(wd * t)
                                                             + B * np.sin(wd * t))


def main():
    t_eval = np.linspace(0.0, STOP, int(round(STOP / INTERVAL)) + 1)
    res = vl.simulate(build(), STOP, t_eval=t_eval, rtol=1e-10, atol=1e-13,
                      init={"mass1.s": -0.5, "mass1.v": 0.0, "mass2.s": -0.5, "mass2.v": 0.0})
    x1, x2 = res["mass1.s"] + 0.5, res["mass2.s"] + 0.5
    late = res.t >= 0.9
    out = {"result": res,
           "err1": float(np.abs(x1 - exact(res.t, 0.0)).max()),
           "err2": float(np.abs(x2 - exact(res.t, D)).max()),
           "amp1": float(np.abs(x1[late]).max()), "amp2": float(np.abs(x2[late]).max())}
    print(f"mass1: amplitude near t = 1 s {out['amp1'] * 1e3:.4f} mm (t / (2 m w) = "
          f"{1e3 / (2 * 2 * math.pi * FREQ):.4f} mm); deviation from the closed form "
          f"{out['err1']:.1e} m")
    print(f"mass2: amplitude {out['amp2'] * 1e3:.5f} mm (1 / (d w) = "
          f"{1e3 / (D * 2 * math.pi * FREQ):.5f} mm); deviation {out['err2']:.1e} m")
    return out


if __name__ == "__main__":
    main()
