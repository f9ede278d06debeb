"""Bingham medium: a Plug parallel to a Dashpot, hit by rectangular pulses.

A Bingham (rigid-viscoplastic) medium is built from two primitives, a ``Plug``
(threshold D) and a ``Dashpot`` (c) between the bit and the rock, connected
in parallel.  Below D nothing moves at all (rigid); above it the bit flows
with the plug force D plus the viscous force c v.  Under a pulse F0 > D of
width tau from rest, with m = 10 kg:

    during the pulse  m v' = F0 - D - c v:  v = v_inf (1 - exp(-s / tau_c)),
                      v_inf = (F0 - D) / c,  tau_c = m / c
    after it          m v' = -D - c v: stops after tau_c ln(1 + c v(tau) / D),
                      having moved tau_c v(tau) - (D / c) * (that time)

so every pulse advances the bit by the same closed-form step.

What to expect (printed): with F0 = 250 kN, D = 100 kN, c = 20 kN s/m,
tau = 2 ms every 20 ms, the plug yields at each rising edge (the guard is
already past D when the edge arrives), stops 0.45 ms after each falling edge,
and advances 12.7369 mm per pulse, equal to the closed form to ~1e-9; with
F0 = 90 kN < D the bit does not move at all.

Run:  python examples/bingham_medium.py [--out DIR]
With --out, DIR/bingham_medium.png shows the bit position and velocity.
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M, D, C = 10.0, 1e5, 2e4
TAU, T = 0.002, 0.02


def bingham_run(F0, t_end):
    # 1. network: pulses on the bit; plug || dashpot between the bit and the rock
    bit = vl.Mass("bit", m=M)
    plug = vl.Plug("plug", D=D)
    dashpot = vl.Dashpot("dashpot", c=C)
    rock = vl.Fixed("rock")
    pulses = vl.PulseTrain("pulses", F0=F0, tau=TAU, T=T)
    system = vl.System("bingham", components=[bit, plug, dashpot, rock, pulses], connections=[
        vl.connect(pulses.flange, bit.flange_b, plug.flange_a, dashpot.flange_a),
        vl.connect(plug.flange_b, dashpot.flange_b, rock.flange)])
    # 2. assemble, 3. simulate
    return vl.simulate(vl.assemble(system), t_end, rtol=1e-10, atol=1e-12)


def step_exact(F0):
    """Advance per pulse and the stopping delay after the falling edge."""
    tau_c, v_inf = M / C, (F0 - D) / C
    v_tau = v_inf * (1 - math.exp(-TAU / tau_c))
    x_tau = v_inf * (TAU - tau_c * (1 - math.exp(-TAU / tau_c)))
    s_stop = tau_c * math.log(1 + C * v_tau / D)
    return x_tau + tau_c * v_tau - D / C * s_stop, s_stop


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    F0, t_end = 2.5e5, 0.1 - 1e-4                          # four pulses
    res = bingham_run(F0, t_end)
    step, s_stop = step_exact(F0)
    # 4. the event log: yields at the rising edges, arrests after the falling ones
    rises = [e.t for e in res.events if e.guard == "rise"]
    yields = [e.t for e in res.events if e.guard == "yield"]
    arrests = [e.t for e in res.events if e.guard == "arrest"]
    falls = [e.t for e in res.events if e.guard == "fall"]
    print(f"Bingham medium D = {D / 1e3:g} kN, c = {C / 1e3:g} kN s/m under {F0 / 1e3:g} kN x "
          f"{TAU * 1e3:g} ms pulses on {M:g} kg")
    print("  yield - rising edge [s]: " + ", ".join(f"{y - r:.1e}" for y, r in
                                                     zip(yields, rises)))
    print("  arrest - falling edge [ms]: " + ", ".join(f"{(a - f) * 1e3:.6f}" for a, f in
                                                        zip(arrests, falls))
          + f" (exact {s_stop * 1e3:.6f})")
    x = res["bit.s"]
    ends = [x[np.searchsorted(res.t, (n + 1) * T) - 1] for n in range(1, 5)]
    steps = np.diff([0.0] + ends)
    print("  advance per pulse [mm]: " + ", ".join(f"{s * 1e3:.6f}" for s in steps)
          + f" (exact {step * 1e3:.6f}; largest relative error "
          f"{np.abs(steps / step - 1).max():.1e})")

    below = bingham_run(0.9 * D, t_end)
    print(f"  F0 = {0.9 * D / 1e3:g} kN < D: largest |x| = {np.abs(below['bit.s']).max():.1e} m, "
          f"{sum(e.guard == 'yield' for e in below.events)} yields")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
        ax1.plot(res.t * 1e3, x * 1e3)
        ax1.set(ylabel="bit position [mm]", title="Bingham medium under pulses")
        ax2.plot(res.t * 1e3, res["bit.v"])
        ax2.set(xlabel="t [ms]", ylabel="bit velocity [m/s]")
        fig.tight_layout()
        path = os.path.join(args.out, "bingham_medium.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
