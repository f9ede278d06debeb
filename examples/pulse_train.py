"""PulseTrain on scene A: rectangular blows of 2 ms, with a static thrust, and the energy balance.

The bit (m1 = 10 kg) on the Prandtl medium (k3 = 5 MN/m, D = 100 kN) with the
dashpot c3 (zeta = 0.5) is pressed by a static thrust W = 20 kN (starting from
its equilibrium x3 = W / k3) and hit by pulses F0 = 250 kN for tau = 2 ms every
T = 20 ms (the paper's impact forces and pulse width).  The pulse edges are time
events, hit exactly.  Every pulse makes the plug slip once.  The energy balance
of SCENES.md must close:

    work of F and W = int c3 v^2 dt + D (x4 change) + change of (m1 v^2 / 2 + k3 psi^2 / 2)

What to expect (printed): P / D = F0 tau / (T D) = 0.25; one slip per pulse,
the first step 25.187 mm, later steps 25.195 mm (the first pulse starts from
the static equilibrium), ROP 1.26 m/s over the second half, the contact force
capped at D while slipping; the bit never leaves the medium (W keeps it
pressed); the energy terms (69.0 kJ input: 46.4 kJ dissipated, 22.7 kJ plastic,
-1 J stored change) balance to ~2e-6 of the input (the trapezoid rule on the
5 us output grid limits it; the solver is good to ~1e-9).

Run:  python examples/pulse_train.py [--out DIR]
With --out, DIR/pulse_train.png shows the contact force and the plug position.
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M1, K3, D, ZETA = 10.0, 5e6, 1e5, 0.5
F0, TAU, T, W = 2.5e5, 0.002, 0.02, 2e4


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    # 1. network: the bit pressed by W and hit by the pulses, on medium || dashpot
    c3 = 2 * ZETA * math.sqrt(K3 * M1)
    bit = vl.Mass("bit", m=M1)
    medium = vl.PrandtlPlug("medium", k=K3, D=D)
    dashpot = vl.Dashpot("dashpot", c=c3)
    rock = vl.Fixed("rock")
    pulses = vl.PulseTrain("pulses", F0=F0, tau=TAU, T=T)   # on for nT <= t < nT + tau
    thrust = vl.Force("thrust", F=W)
    system = vl.System("scene_a", components=[bit, medium, dashpot, rock, pulses, thrust],
                       connections=[
        vl.connect(bit.flange_b, medium.flange_a, dashpot.flange_a, pulses.flange,
                   thrust.flange),
        vl.connect(medium.flange_b, dashpot.flange_b, rock.flange)])

    # 2. assemble, 3. simulate from the static equilibrium under W
    t_end = 0.2 - 1e-4                       # nine pulses (20 ... 180 ms)
    model = vl.assemble(system)
    res = vl.simulate(model, t_end, init={"bit.s": W / K3}, rtol=1e-10, atol=1e-12,
                      t_eval=np.arange(0.0, t_end, 5e-6))

    # 4. results: slip episodes, steps, ROP
    t, x, v, x4 = res.t, res["bit.s"], res["bit.v"], res["medium.plug.s"]
    yields = [e.t for e in res.events if e.guard == "yield"]
    at = lambda tt: x4[np.searchsorted(t, tt) - 1]
    steps = np.diff([at(n * T) for n in range(1, 11)])
    half = t >= t_end / 2
    rop = (x4[-1] - x4[half][0]) / (t[-1] - t[half][0])
    print(f"scene A with W = {W / 1e3:g} kN and pulses {F0 / 1e3:g} kN x {TAU * 1e3:g} ms every "
          f"{T * 1e3:g} ms: P/D = {F0 * TAU / T / D:.2f}")
    print(f"  {len(yields)} slips; plug steps [mm]: "
          + ", ".join(f"{s * 1e3:.3f}" for s in steps))
    print(f"  separations: {sum(e.guard == 'separate' for e in res.events)}; peak contact "
          f"force {res['medium.spring.F'].max() / 1e3:.1f} kN; ROP {rop:.4f} m/s")

    # 5. the energy balance (pulse work exact: the force is constant during a pulse)
    gate = res.evaluate(pulses.gate)
    on = np.flatnonzero((gate[:-1] == 1.0) & (np.diff(t) > 0))
    work = F0 * np.sum(x[on + 1] - x[on]) + W * (x[-1] - x[0])
    dissipated = np.trapezoid(c3 * v ** 2, t)       # event instants are duplicated: exact split
    plastic = D * (x4[-1] - x4[0])
    stored = 0.5 * M1 * v ** 2 + 0.5 * K3 * np.maximum(res["medium.spring.delta"], 0) ** 2
    change = stored[-1] - stored[0]
    print(f"  energy: input {work:.3f} J = dissipated {dissipated:.3f} J + plastic "
          f"{plastic:.3f} J + stored change {change:.3f} J; "
          f"residual {(work - dissipated - plastic - change) / work:.1e} of the input")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
        ax1.plot(t * 1e3, res["medium.spring.F"] / 1e3)
        ax1.axhline(D / 1e3, color="k", ls="--", lw=0.8)
        ax1.set(ylabel="contact force N [kN]", title="Scene A under a pulse train")
        ax2.plot(t * 1e3, x * 1e3, label="bit x3")
        ax2.plot(t * 1e3, x4 * 1e3, label="plug x4")
        ax2.set(xlabel="t [ms]", ylabel="position [mm]")
        ax2.legend()
        fig.tight_layout()
        path = os.path.join(args.out, "pulse_train.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
