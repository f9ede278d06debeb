"""PrandtlPlug under a slow force ramp: elastic, then perfectly plastic.

A 1 kg bit rests on the paper's medium, a spring k = 1e4 N/m in series with a
plug of threshold D = 100 N (``PrandtlPlug``), and is pushed by F = R t with
R = 100 N/s.  While the plug sticks, m x'' + k x = R t, so the spring force is
R (t - sin(omega t) / omega) (omega = 100 rad/s): it follows the ramp with a
1 N ripple.  The plug starts moving exactly when that force reaches D, at the
root t* of R (t* - sin(omega t*) / omega) = D, close to D / R = 1 s.  From then
on the spring holds D (perfectly plastic), the bit obeys m x'' = R t - D and
the plug follows it at x - D / k.

What to expect (printed): yield at t* = 0.990008264 s in the simulation and in
the closed form (agreement ~1e-10 s), the spring force at yield = 100 N, the
plug still (within 1e-12 m) before t*, and afterwards the plug displacement
equal to the closed-form cubic (1.314043 mm at t* + 0.05 s, 12.630152 mm at
t* + 0.1 s, to ~1e-9 mm).  The
force-displacement curve is a straight line of slope k up to D, then flat.

Run:  python examples/prandtl_plug_ramp.py [--out DIR]
With --out, DIR/prandtl_plug_ramp.png shows the spring force against the bit
displacement (matplotlib Agg backend).
"""

import argparse
import math
import os

import numpy as np
from scipy.optimize import brentq

import vibrolib as vl

M, K, D, R = 1.0, 1e4, 100.0, 100.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    # 1. the network: push -> bit -> medium (spring + plug) -> rock
    bit = vl.Mass("bit", m=M)
    medium = vl.PrandtlPlug("medium", k=K, D=D)
    rock = vl.Fixed("rock")
    push = vl.PrescribedForce("push", force=R * vl.t)      # any expression of time
    system = vl.System("ramp", components=[bit, medium, rock, push], connections=[
        vl.connect(push.flange, bit.flange_b, medium.flange_a),
        vl.connect(medium.flange_b, rock.flange)])

    # 2. the exact yield instant and post-yield motion (closed form)
    w = math.sqrt(K / M)
    t_star = brentq(lambda t: R * (t - math.sin(w * t) / w) - D, 0.9, 1.1, xtol=1e-15)
    x_star = R / K * (t_star - math.sin(w * t_star) / w)
    v_star = R / K * (1 - math.cos(w * t_star))

    def plug_exact(t):        # x4 = x - D / k, x from m x'' = R t - D
        s = t - t_star
        return (x_star + v_star * s + (R * t_star - D) * s ** 2 / (2 * M)
                + R * s ** 3 / (6 * M) - D / K)

    # 3. assemble and simulate 0.1 s past the yield, with outputs every ms and at
    #    t* + 0.05 s and t* + 0.1 s (between its steps IDA interpolates)
    model = vl.assemble(system)
    t_eval = np.sort(np.r_[np.linspace(0.0, 1.1, 1101), t_star + 0.05, t_star + 0.1])
    res = vl.simulate(model, 1.1, rtol=1e-12, atol=1e-14, t_eval=t_eval)

    yield_event = next(e for e in res.events if e.guard == "yield")
    t, x4 = res.t, res["medium.plug.s"]
    print(f"bit {M:g} kg on PrandtlPlug k = {K:g} N/m, D = {D:g} N, push F = {R:g} t N")
    print(f"  yield at t = {yield_event.t:.9f} s (exact {t_star:.9f} s, quasi-static D/R "
          f"= {D / R:g} s)")
    print(f"  spring force at yield {K * yield_event.state_before['bit.s']:.6f} N; largest "
          f"plug motion before it {np.abs(x4[t < yield_event.t]).max():.1e} m")
    for s in (0.05, 0.1):
        i = np.searchsorted(t, t_star + s)
        print(f"  plug displacement at t* + {s:g} s: {x4[i] * 1e3:.6f} mm "
              f"(exact {plug_exact(t[i]) * 1e3:.6f} mm)")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(res["bit.s"] * 1e3, res["medium.spring.F"], label="spring force")
        ax.axhline(D, color="k", ls="--", lw=0.8, label="D")
        ax.set(xlabel="bit displacement x3 [mm]", ylabel="force in the medium [N]",
               title="PrandtlPlug under a force ramp")
        ax.legend(loc="lower right")
        fig.tight_layout()
        path = os.path.join(args.out, "prandtl_plug_ramp.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
