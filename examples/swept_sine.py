"""SweptSine on scene A: amplitude-frequency response, and slip only around the resonance
(paper, Figs. 3-4).

The bit (m1 = 10 kg) on the Prandtl medium (k3 = 1 MN/m, so f_n = 50.3 Hz;
D = 60 kN) with the dashpot c3 (zeta = 0.2) is pressed by W = 30 kN and shaken
by F0 sin(2 pi (f0 t + r t^2 / 2)), F0 = 20 kN, swept from f0 = 10 Hz at
r = 50 Hz/s for 2 s (to 110 Hz).  Far from the resonance the medium force
W + k3 psi stays below D and the plug does not move; near the resonance the
dynamic amplification lifts it above D and the plug slips once per cycle; once
the sweep has passed the resonance, raising the frequency produces no more
slip (paper, Fig. 4).  The paper's sweep rates (0.25-1 Hz/s) give the
stationary response but take minutes; this fast sweep runs in about a second
and lags the resonance slightly.

What to expect (printed): per 10-Hz band the amplitude of psi3 = x3 - x4 and of
the bit velocity, and the plug advance: no advance below ~30 Hz, ~28 slips from
~32 Hz to ~61 Hz, none above; the velocity amplitude peaks (~14 m/s) in the
40-60 Hz bands, then falls as 1/f (4 m/s at 100-110 Hz).

Run:  python examples/swept_sine.py [--out DIR]
With --out, DIR/swept_sine.png shows the bit velocity and the plug position
against the instantaneous frequency.
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M1, K3, ZETA, D, W, F0 = 10.0, 1e6, 0.2, 6e4, 3e4, 2e4
F_START, RATE, T_END = 10.0, 50.0, 2.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    # 1. network: scene A with the thrust W and the swept sine on the bit
    bit = vl.Mass("bit", m=M1)
    medium = vl.PrandtlPlug("medium", k=K3, D=D)
    dashpot = vl.Dashpot("dashpot", c=2 * ZETA * math.sqrt(K3 * M1))
    rock = vl.Fixed("rock")
    sweep = vl.SweptSine("sweep", F0=F0, f0=F_START, rate=RATE)
    thrust = vl.Force("thrust", F=W)
    system = vl.System("scene_a", components=[bit, medium, dashpot, rock, sweep, thrust],
                       connections=[
        vl.connect(bit.flange_b, medium.flange_a, dashpot.flange_a, sweep.flange,
                   thrust.flange),
        vl.connect(medium.flange_b, dashpot.flange_b, rock.flange)])

    # 2. assemble, 3. simulate from the static equilibrium under W
    res = vl.simulate(vl.assemble(system), T_END, init={"bit.s": W / K3}, rtol=1e-8,
                      atol=1e-10)

    # 4. response against the instantaneous frequency f = f0 + r t
    f = sweep.frequency(res.t)
    psi = res["bit.s"] - res["medium.plug.s"]
    v, x4 = res["bit.v"], res["medium.plug.s"]
    slip_f = [sweep.frequency(e.t) for e in res.events if e.guard == "yield"]
    print(f"scene A, f_n = {math.sqrt(K3 / M1) / (2 * math.pi):.1f} Hz, W = {W / 1e3:g} kN, "
          f"F0 = {F0 / 1e3:g} kN, D = {D / 1e3:g} kN, sweep {F_START:g} -> "
          f"{sweep.frequency(T_END):g} Hz at {RATE:g} Hz/s")
    print("  band [Hz]   psi3 ampl. [mm]   velocity ampl. [m/s]   plug advance [mm]")
    for lo in range(10, 110, 10):
        sel = (f >= lo) & (f < lo + 10)
        advance = round((x4[sel][-1] - x4[sel][0]) * 1e3, 3) + 0.0     # no "-0.000"
        print(f"  {lo:3d}-{lo + 10:<3d}     {np.ptp(psi[sel]) / 2 * 1e3:8.3f}        "
              f"{np.abs(v[sel]).max():8.3f}            {advance:8.3f}")
    print(f"  {len(slip_f)} slips between {min(slip_f):.1f} and {max(slip_f):.1f} Hz; "
          f"total plug advance {res.final('medium.plug.s') * 1e3:.2f} mm")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
        ax1.plot(f, v, lw=0.5)
        ax1.set(ylabel="bit velocity [m/s]", title="Scene A under a swept sine")
        ax2.plot(f, x4 * 1e3)
        ax2.set(xlabel="instantaneous frequency [Hz]", ylabel="plug x4 [mm]")
        fig.tight_layout()
        path = os.path.join(args.out, "swept_sine.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
