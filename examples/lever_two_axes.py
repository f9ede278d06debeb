"""A lever joining two axes: its equivalent mass and its force ratio.

An input mass m_a = 1 kg on the x axis hangs on a spring k = 400 N/m; a massless
lever of ratio lam = 2 (pinned to fixed supports on both axes) drives an output
mass m_b = 0.25 kg on the z axis.  The kinematic constraint z = lam x ties the two
masses, so the input sees the equivalent mass m_a + lam^2 m_b = 2 kg, and the
lever transmits force in the ratio 1/lam (power balance).  The network is
index-3 as written; vibrolib reduces it (the constraint is solved for z).

What to expect (printed): the oscillation period 2 pi sqrt(2 / 400) = 0.4443 s
(the simulated one agrees to 1e-9), z = 2 x at every instant, the force on the
output mass equal to 1/lam = 0.5 times the force on the lever's input, and an
energy drift below 1e-8 of E(0).

Run:  python examples/lever_two_axes.py
"""

import math

import numpy as np

import vibrolib as vl

MA, MB, LAM, K = 1.0, 0.25, 2.0, 400.0

# network: support -- spring -- input mass -- lever input; lever output -- output mass
spring, ground_x, ground_z = vl.Spring("spring", k=K), vl.Fixed("ground_x"), vl.Fixed("ground_z")
mass_a, mass_b = vl.Mass("mass_a", m=MA), vl.Mass("mass_b", m=MB)
lever = vl.Lever("lever", lam=LAM)
system = vl.System("lever_demo", components=[spring, ground_x, ground_z, mass_a, mass_b, lever],
                   connections=[vl.connect(ground_x.flange, spring.flange_a, lever.support_a),
                                vl.connect(spring.flange_b, mass_a.flange_a),
                                vl.connect(mass_a.flange_b, lever.flange_a),
                                vl.connect(lever.flange_b, mass_b.flange_a),
                                vl.connect(lever.support_b, ground_z.flange)])
model = vl.assemble(system)

# released from x = 10 mm at rest
res = vl.simulate(model, 2.0, init={"mass_a.s": 0.01, "mass_a.v": 0.0}, rtol=1e-11,
                  atol=1e-14)
x, z = res["mass_a.s"], res["mass_b.s"]

# period from the upward zero crossings of the input velocity
v = res["mass_a.v"]
up = np.flatnonzero((v[:-1] < 0) & (v[1:] >= 0))
crossings = [res.t[i] - v[i] * (res.t[i + 1] - res.t[i]) / (v[i + 1] - v[i]) for i in up]
period = float(np.mean(np.diff(crossings)))
expected = 2 * math.pi * math.sqrt((MA + LAM ** 2 * MB) / K)
print(f"period {period:.6f} s, equivalent-mass formula {expected:.6f} s "
      f"(relative difference {abs(period - expected) / expected:.1e})")
print(f"max |z - lam x| = {np.max(np.abs(z - LAM * x)):.1e} m")
ratio = res["mass_b.flange_a.f"] / res["lever.flange_a.f"]
moving = np.abs(res["lever.flange_a.f"]) > 1e-3
print(f"force on the output mass / force on the lever's input: "
      f"{np.median(ratio[moving]):.6f} (1/lam = {1 / LAM:g})")
energy = 0.5 * MA * v ** 2 + 0.5 * MB * res["mass_b.v"] ** 2 + 0.5 * K * x ** 2
print(f"energy drift over 2 s: {np.max(np.abs(energy - energy[0])) / energy[0]:.1e} of E(0)")
