"""Extension example: a new component in a few lines -- a hardening cubic spring.

``CubicSpring`` extends ``PartialCompliant``, which already supplies the two
flanges, the stretch ``s_rel``, the force ``f`` and the sign convention; the new
class only declares its parameters and writes its force law
``f = k*s_rel + k3*s_rel**3``.  A 1 kg mass resting on it is struck to
0.4 m/s: an undamped Duffing oscillator.

What to expect (printed): the mass swings between about -10.24 mm and
+10.24 mm (a linear spring k would let it reach 12.65 mm), the energy
1/2 m v^2 + k s^2/2 + k3 s^4/4 stays constant to better than 1e-8, and the period is
about 0.149 s instead of the linear 2 pi sqrt(m/k) = 0.199 s, because the
spring stiffens as it stretches.  The exact amplitude (from the energy) and
period (4 K(kappa)/omega, K the complete elliptic integral) are printed
alongside.

Run:  python examples/custom_component.py [--out duffing.png]
Without --out nothing is written; with it a plot of the motion is saved
(matplotlib's Agg backend: no display needed).
"""

import argparse

import numpy as np
from scipy.special import ellipk

import vibrolib as vl


class CubicSpring(vl.PartialCompliant):
    """Massless nonlinear spring: f = k*s_rel + k3*s_rel**3 (tension positive)."""

    k = vl.Parameter(1.0, "N/m", "linear stiffness", min=0.0)
    k3 = vl.Parameter(0.0, "N/m^3", "cubic stiffness (> 0: hardening)")

    def equations(self):
        return [self.f - (self.k * self.s_rel + self.k3 * self.s_rel ** 3)]


def duffing(m=1.0, k=1000.0, k3=1e7, init=None, t_end=0.5, rtol=1e-10, t_eval=None):
    """A mass on a CubicSpring anchored at 0; ``init`` defaults to a blow v = 0.4 m/s."""
    bit, spring, rock = vl.Mass("bit", m=m), CubicSpring("spring", k=k, k3=k3), vl.Fixed("rock")
    system = vl.System("duffing", components=[bit, spring, rock],
                       connections=[vl.connect(rock.flange, spring.flange_a),
                                    vl.connect(spring.flange_b, bit.flange_a)])
    return vl.simulate(vl.assemble(system), t_end, init=init or {"bit.v": 0.4}, rtol=rtol,
                       atol=1e-14, t_eval=t_eval)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="save a plot of the motion to this file")
    args = parser.parse_args()

    m, k, k3, v0 = 1.0, 1000.0, 1e7, 0.4
    res = duffing(m, k, k3, {"bit.v": v0}, t_eval=np.linspace(0.0, 0.5, 5001))
    t, x, v = res.t, res["bit.s"], res["bit.v"]
    energy = 0.5 * m * v ** 2 + 0.5 * k * x ** 2 + 0.25 * k3 * x ** 4
    # period: successive maxima of x, where v crosses zero from + to - (interpolated)
    i = np.flatnonzero((v[:-1] > 0) & (v[1:] <= 0))
    t_max = t[i] - v[i] * (t[i + 1] - t[i]) / (v[i + 1] - v[i])
    # exact: amplitude from the energy, period from the elliptic integral
    amp = np.sqrt((-k / 2 + np.sqrt(k ** 2 / 4 + k3 * m * v0 ** 2 / 2)) / (k3 / 2))
    omega = np.sqrt((k + k3 * amp ** 2) / m)
    kappa = k3 * amp ** 2 / (2 * (k + k3 * amp ** 2))
    print(f"CubicSpring k = {k:g} N/m, k3 = {k3:g} N/m^3; {m:g} kg mass struck to {v0:g} m/s")
    print(f"  motion between {x.min() * 1e3:.5f} mm and {x.max() * 1e3:.5f} mm "
          f"(exact amplitude {amp * 1e3:.5f} mm; linear spring {v0 / np.sqrt(k / m) * 1e3:.5f} mm)")
    print(f"  energy drift {np.abs(energy - energy[0]).max() / energy[0]:.2e} of E(0)")
    print(f"  period {np.diff(t_max).mean():.6f} s (exact {4 * ellipk(kappa) / omega:.6f} s; "
          f"linear spring {2 * np.pi * np.sqrt(m / k):.6f} s)")
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(t, x * 1e3, label="cubic spring (simulated)")
        ax.plot(t, v0 / np.sqrt(k / m) * 1e3 * np.sin(np.sqrt(k / m) * t), "--",
                label="linear spring k only")
        ax.set(xlabel="t [s]", ylabel="bit.s [mm]", title="Struck mass on a CubicSpring (Duffing)")
        ax.set_ylim(-20, 20)
        ax.legend(loc="upper right", ncols=2)
        fig.tight_layout()
        fig.savefig(args.out, dpi=120)
        print(f"  plot saved to {args.out}")


if __name__ == "__main__":
    main()
