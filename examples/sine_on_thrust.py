"""A vibration superimposed on a static thrust: penetration where the thrust alone
makes none (the idea of the paper's drilling experiment, Section 6).

A 10 kg bit presses on a sandstone-like medium (k3 = 0.9 MN/m, threshold D = 1.8
kN, damping ratio 0.5) with a static thrust W = 1.5 kN: W < D, so on its own the
thrust compresses the medium by W/k3 = 1.67 mm and the plug never moves.  A sine
force of 500 N at 15 Hz (well below the bit's resonance on the medium,
sqrt(k3/m1) / 2 pi = 47.7 Hz) is then added.  The medium force swings about W by
about 500 N times the dynamic amplification (1.1 here), so it exceeds D for part
of every cycle and the plug advances once per cycle.

What to expect (printed): no plug motion without the vibration (peak medium
force 1500 N); with it, one slip in every one of the 20 cycles, the plug at
17.94 mm after 1.33 s (about 0.9 mm per cycle, ROP 13.5 mm/s over the second
half) and the medium force capped at D = 1800 N.

Run:  python examples/sine_on_thrust.py [--out DIR]
With --out, DIR/sine_on_thrust.png shows x3, x4 and the medium force.
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M1, K3, D, ZETA, W, F0, F = 10.0, 0.9e6, 1800.0, 0.5, 1500.0, 500.0, 15.0


def build(vibrating: bool):
    """bit -- medium (spring + plug) -- rock, dashpot in parallel, thrust (+ sine)."""
    bit = vl.Mass("bit", m=M1)
    medium = vl.PrandtlPlug("medium", k=K3, D=D)
    dashpot = vl.Dashpot("dashpot", c=2 * ZETA * math.sqrt(K3 * M1))
    thrust = vl.Force("thrust", F=W)
    rock = vl.Fixed("rock")
    loads = [thrust]
    if vibrating:
        loads.append(vl.Sine("vibration", F0=F0, f=F))
    system = vl.System("drilling", components=[bit, medium, dashpot, rock] + loads,
                       connections=[
                           vl.connect(bit.flange_a, *[ld.flange for ld in loads]),
                           vl.connect(bit.flange_b, medium.flange_a, dashpot.flange_a),
                           vl.connect(medium.flange_b, dashpot.flange_b, rock.flange)])
    return vl.assemble(system)


def main(out=None):
    t_end = 20 / F
    # start at rest in static equilibrium under the thrust, plug at 0
    init = {"bit.s": W / K3, "bit.v": 0.0, "medium.plug.s": 0.0}
    results = {}
    for vibrating in (False, True):
        res = vl.simulate(build(vibrating), t_end, init=init, rtol=1e-9, atol=1e-12)
        results[vibrating] = res
        slips = [e for e in res.events if e.guard == "yield"]
        x4 = res.final("medium.plug.s")
        half = res.t >= t_end / 2
        rop = (x4 - res["medium.plug.s"][half][0]) / (t_end - res.t[half][0])
        print(f"{'with' if vibrating else 'without'} vibration: {len(slips)} slips, "
              f"x4 = {1e3 * x4:.4f} mm, ROP = {1e3 * rop:.3f} mm/s, peak medium force "
              f"{res['medium.spring.F'].max():.1f} N (rtol 1e-9)")
    if out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        res = results[True]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        a1.plot(res.t, 1e3 * res["bit.s"], label="bit x3")
        a1.plot(res.t, 1e3 * res["medium.plug.s"], label="plug x4")
        a1.set_ylabel("position [mm]")
        a1.legend()
        a2.plot(res.t, res["medium.spring.F"], label="medium force N")
        a2.axhline(D, color="0.5", ls=":", label="threshold D")
        a2.set_xlabel("time t [s]")
        a2.set_ylabel("force [N]")
        a2.legend()
        os.makedirs(out, exist_ok=True)
        fig.savefig(os.path.join(out, "sine_on_thrust.png"), dpi=110)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="directory for the plot")
    main(parser.parse_args().out)
