"""DryFriction: stick-slip of a block pulled through a spring by a constant-velocity drive.

The drive moves at V = 0.1 m/s and pulls a 1 kg block through a spring
k = 100 N/m; the block rests on a floor with Coulomb friction, static force
Fs = 5 N and sliding force Fk = 3 N (``law="coulomb"``).  While stuck, the
friction force holds the spring force k (V t - x); the block breaks away when
it reaches Fs, at t* = Fs / (k V) = 0.5 s.  It then slides half an oscillation
and more, sticks again with the spring force 2 Fk - Fs, and waits until the
force is back at Fs.  The steady period is

    T = 2 (Fs - Fk) / (k V) + (pi + 2 atan(beta)) / omega,
    omega = sqrt(k / m),  beta = V k / (omega (Fs - Fk)),

here 0.4 s stuck + 0.40689 s slipping = 0.806889 s.

What to expect (printed): breakaway at 0.500000000 s, each period 0.806888787 s
to 9 digits (exact 0.806888787), the block never sliding backwards (smallest
velocity ~ -1e-11 m/s, the tolerance), the friction force between 0 and Fs.
With the falling law (``law="exponential"``, Fk + (Fs - Fk) exp(-|v| / v_s),
v_s = 0.01 m/s) the breakaway instant is the same and the period is longer,
0.835449 s.

Run:  python examples/stick_slip.py [--out DIR]
With --out, DIR/stick_slip.png shows the block velocity and the friction force.
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M, K, V, FS, FK = 1.0, 100.0, 0.1, 5.0, 3.0


def stick_slip(law, t_end):
    # 1. drive -- spring -- block -- friction -- ground
    drive = vl.ConstantVelocityDrive("drive", v=V)
    spring = vl.Spring("spring", k=K)
    block = vl.Mass("block", m=M)
    friction = vl.DryFriction("friction", Fs=FS, Fk=FK, v_s=0.01, law=law)
    ground = vl.Fixed("ground")
    system = vl.System("stick_slip", components=[drive, spring, block, friction, ground],
                       connections=[vl.connect(drive.flange, spring.flange_b),
                                    vl.connect(spring.flange_a, block.flange_b),
                                    vl.connect(block.flange_a, friction.flange_a),
                                    vl.connect(friction.flange_b, ground.flange)])
    # 2. assemble, 3. simulate
    return vl.simulate(vl.assemble(system), t_end, rtol=1e-11, atol=1e-13)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    omega = math.sqrt(K / M)
    beta = V * K / (omega * (FS - FK))
    period = 2 * (FS - FK) / (K * V) + (math.pi + 2 * math.atan(beta)) / omega
    res = stick_slip("coulomb", 4.0)
    # 4. the event log: breakaway and stop instants
    breaks = np.array([e.t for e in res.events if e.guard == "breakaway"])
    print(f"block {M:g} kg, spring {K:g} N/m, drive {V:g} m/s, Fs = {FS:g} N, Fk = {FK:g} N")
    print(f"  breakaway at {breaks[0]:.9f} s (exact Fs/(k V) = {FS / (K * V):.9f} s)")
    print("  periods " + ", ".join(f"{p:.9f}" for p in np.diff(breaks))
          + f" s (exact {period:.9f} s)")
    print(f"  smallest block velocity {res['block.v'].min():.1e} m/s (no back-sliding); "
          f"friction force in [{res['friction.f'].min():.6f}, {res['friction.f'].max():.6f}] N")
    modes = [f"{e.mode_before}->{e.mode_after}" for e in res.events[:4]]
    print("  first switches: " + ", ".join(modes))

    falling = stick_slip("exponential", 4.0)
    fb = np.array([e.t for e in falling.events if e.guard == "breakaway"])
    print(f"  falling law (v_s = 0.01 m/s): breakaway at {fb[0]:.9f} s, periods "
          + ", ".join(f"{p:.6f}" for p in np.diff(fb)) + " s")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
        ax1.plot(res.t, res["block.v"], label="coulomb")
        ax1.plot(falling.t, falling["block.v"], label="exponential")
        ax1.axhline(V, color="k", ls="--", lw=0.8)
        ax1.set(ylabel="block velocity [m/s]", title="Stick-slip behind a spring")
        ax1.legend(loc="upper right")
        ax2.plot(res.t, res["friction.f"])
        ax2.plot(falling.t, falling["friction.f"])
        ax2.set(xlabel="t [s]", ylabel="friction force [N]")
        fig.tight_layout()
        path = os.path.join(args.out, "stick_slip.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
