"""ImpulseTrain on scene A: the plug advances stepwise, one step per blow (paper, Fig. 7).

The bit (m1 = 10 kg) sits on the Prandtl medium (k3 = 5 MN/m in series with the
plug D = 100 kN) with the dashpot c3 = 2 zeta sqrt(k3 m1), zeta = 0.5, parallel
to it, and receives blows I = 600 N s every T = 10 ms (mean force P = I / T =
60 kN, P / D = 0.6).  Each blow is a velocity jump I / m1 = 60 m/s, found from
the network's momentum balance.  The first blow has a closed form: the plug
starts to slip at t1 where k3 x3(t1) = D, stops at
t2 = t1 + (m1 / c3) ln(1 + c3 v1 / D), and moves by
(m1 / c3) v1 - (D / c3)(t2 - t1).

What to expect (printed): slip from 0.385592 ms to 2.380761 ms after the first
blow and a first step of 33.7685 mm, all equal to the closed form to ~1e-9; then
one slip episode per blow, each 29.107 mm (the bit separates from the medium
after every blow and comes back with less speed), the contact force capped at
D = 100 kN, ROP 2.91 m/s over the second half; a softer medium (k3 = 1 MN/m)
takes the same blows with one slip of 3.7 mm only (paper, claims A1/A2).

Run:  python examples/impulse_train.py [--out DIR]
With --out, DIR/impulse_train.png shows x3 and x4 against time.
"""

import argparse
import math
import os

import numpy as np
from scipy.optimize import brentq

import vibrolib as vl

M1, ZETA, D, I, T = 10.0, 0.5, 1e5, 600.0, 0.01


def scene_a(k3, t_end):
    # 1. the network: bit, medium (spring + plug) and dashpot to the rock, blows on the bit
    bit = vl.Mass("bit", m=M1)
    medium = vl.PrandtlPlug("medium", k=k3, D=D)
    dashpot = vl.Dashpot("dashpot", c=2 * ZETA * math.sqrt(k3 * M1))
    rock = vl.Fixed("rock")
    blow = vl.ImpulseTrain("blow", I=I, T=T)               # blows at T, 2T, ...
    system = vl.System("scene_a", components=[bit, medium, dashpot, rock, blow], connections=[
        vl.connect(blow.flange, bit.flange_b, medium.flange_a, dashpot.flange_a),
        vl.connect(medium.flange_b, dashpot.flange_b, rock.flange)])
    # 2. assemble, 3. simulate (the paper's Eq. 1 with W = 0)
    return vl.simulate(vl.assemble(system), t_end, rtol=1e-10, atol=1e-12)


def first_blow_exact(k3):
    c3 = 2 * ZETA * math.sqrt(k3 * M1)
    w = math.sqrt(k3 / M1)
    wd, a, v0 = w * math.sqrt(1 - ZETA ** 2), ZETA * w, I / M1
    x = lambda s: v0 / wd * math.exp(-a * s) * math.sin(wd * s)
    t1 = brentq(lambda s: k3 * x(s) - D, 0.0, math.atan2(wd, a) / wd, xtol=1e-16)
    v1 = v0 * math.exp(-a * t1) * (math.cos(wd * t1) - a / wd * math.sin(wd * t1))
    t2 = t1 + M1 / c3 * math.log(1 + c3 * v1 / D)
    return t1, t2, M1 / c3 * v1 - D / c3 * (t2 - t1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    t_end = 0.1 - 1e-4        # ten blows at 10, 20, ..., 90 ms; stop before the 10th
    res = scene_a(5e6, t_end)
    # 4. read the event log: slip episodes of the plug
    yields = [e.t for e in res.events if e.guard == "yield"]
    arrests = [e.t for e in res.events if e.guard == "arrest"]
    t1, t2, dx = first_blow_exact(5e6)
    x4 = res["medium.plug.s"]
    print(f"scene A: m1 = {M1:g} kg, k3 = 5 MN/m, D = {D / 1e3:g} kN, zeta = {ZETA:g}; "
          f"I = {I:g} N s every {T * 1e3:g} ms (P/D = {I / T / D:.2f})")
    print(f"  first blow: slip {(yields[0] - T) * 1e3:.6f} .. {(arrests[0] - T) * 1e3:.6f} ms "
          f"(exact {t1 * 1e3:.6f} .. {t2 * 1e3:.6f} ms)")
    step1 = x4[np.searchsorted(res.t, 2 * T) - 1]
    print(f"  first step {step1 * 1e3:.6f} mm (exact {dx * 1e3:.6f} mm)")
    steps = np.diff([0.0] + [x4[np.searchsorted(res.t, t) - 1] for t in
                             np.arange(2, 10) * T] + [res.final("medium.plug.s")])
    print(f"  {len(yields)} slip episodes for {sum(e.guard == 'impulse' for e in res.events)} "
          "blows; steps [mm]: " + ", ".join(f"{s * 1e3:.3f}" for s in steps))
    n_sep = sum(e.guard == "separate" for e in res.events)
    print(f"  the bit left the medium {n_sep} times; peak contact force "
          f"{res['medium.spring.F'].max() / 1e3:.1f} kN")
    half = res.t >= t_end / 2
    rop = (x4[-1] - x4[half][0]) / (res.t[-1] - res.t[half][0])
    print(f"  ROP over the second half {rop:.3f} m/s")
    soft = scene_a(1e6, t_end)
    print(f"  softer medium k3 = 1 MN/m: plug advance {soft.final('medium.plug.s') * 1e3:.3f} mm "
          f"in {sum(e.guard == 'yield' for e in soft.events)} slips "
          f"(stiff: {res.final('medium.plug.s') * 1e3:.1f} mm)")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(res.t * 1e3, res["bit.s"] * 1e3, label="bit x3")
        ax.plot(res.t * 1e3, x4 * 1e3, label="plug x4")
        ax.set(xlabel="t [ms]", ylabel="position [mm]", title="Scene A under an impulse train")
        ax.legend()
        fig.tight_layout()
        path = os.path.join(args.out, "impulse_train.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
