"""KelvinVoigtContact: a mass bouncing off a wall, and what the three force laws do.

A 1 kg mass flies at 1 m/s towards a wall 1 mm away; the contact is a spring
k = 1e6 N/m parallel to a dashpot c = 2 zeta sqrt(k m).  For the linear law
(``law="linear"``) the classical results hold exactly: the contact lasts
pi / omega_d, omega_d = omega sqrt(1 - zeta^2), and the mass leaves with the
restitution e = exp(-zeta pi / sqrt(1 - zeta^2)).  The other laws never pull:
``"max"`` cuts the force when k delta + c delta' reaches zero (the mass then
coasts out a little faster), ``"elastogap"`` (Modelica's ElastoGap, the default)
also starts the force at zero at first contact instead of jumping to c v.

What to expect (printed): for zeta = 0, 0.1, 0.3, 0.6 the simulated contact time
and restitution agree with the formulas to ~1e-9 (contact time 3.1416 ms at
zeta = 0, e = 0.729, 0.372, 0.095 for zeta = 0.1, 0.3, 0.6); for zeta = 0.3 the
"linear" law pulls (negative minimum force), "max" and "elastogap" do not, and
their exit speeds are larger (0.451 and 0.520 m/s against 0.372 m/s).

Run:  python examples/contact_rebound.py [--out DIR]
With --out, a plot of the contact force against time for the three laws is
saved to DIR/contact_rebound.png (matplotlib Agg backend, no display needed).
"""

import argparse
import math
import os

import numpy as np

import vibrolib as vl

M, K, V0, GAP = 1.0, 1e6, 1.0, 1e-3


def bounce(law, zeta):
    """Build mass -> contact -> wall, assemble and simulate one bounce."""
    bit = vl.Mass("bit", m=M)
    contact = vl.KelvinVoigtContact("contact", k=K, c=2 * zeta * math.sqrt(K * M), g=GAP,
                                    law=law)
    wall = vl.Fixed("wall")
    system = vl.System("rebound", components=[bit, contact, wall], connections=[
        vl.connect(bit.flange_b, contact.flange_a),     # the mass hits with flange_b
        vl.connect(contact.flange_b, wall.flange)])
    model = vl.assemble(system)
    # start at the origin, moving towards the wall; touch at GAP / V0 = 1 ms
    return vl.simulate(model, 6e-3, init={"bit.s": 0.0, "bit.v": V0}, rtol=1e-12,
                       atol=1e-15)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    w = math.sqrt(K / M)
    print(f"mass {M:g} kg at {V0:g} m/s onto k = {K:g} N/m, linear law")
    print(" zeta  contact time [ms]  (exact)   restitution  (exact)")
    for zeta in (0.0, 0.1, 0.3, 0.6):
        res = bounce("linear", zeta)
        # the event log holds the touch and separation instants and the states
        touch = next(e for e in res.events if e.guard == "touch")
        sep = next(e for e in res.events if e.guard == "separate")
        e_sim = -sep.state_after["bit.v"] / V0
        t_exact = math.pi / (w * math.sqrt(1 - zeta ** 2))
        e_exact = math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
        print(f" {zeta:4.1f}  {(sep.t - touch.t) * 1e3:.9f}  ({t_exact * 1e3:.9f})  "
              f"{e_sim:.9f}  ({e_exact:.9f})")

    print("\nzeta = 0.3, the three laws:")
    runs = {}
    for law in ("linear", "max", "elastogap"):
        res = runs[law] = bounce(law, 0.3)
        F = res["contact.F"]
        touch = next(e for e in res.events if e.guard == "touch")
        after = np.flatnonzero(res.t == touch.t)[-1]           # value just after touch
        print(f"  {law:9s}: exit speed {-res.final('bit.v'):.4f} m/s, force just after "
              f"touch {F[after]:8.2f} N, min force {F.min():9.3g} N, "
              f"modes: {' -> '.join(e.mode_after for e in res.events)}")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for law, res in runs.items():
            ax.plot(res.t * 1e3, res["contact.F"], label=law)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set(xlim=(0.9, 4.3), xlabel="t [ms]", ylabel="contact force F [N]",
               title="Mass on a Kelvin-Voigt contact, zeta = 0.3")
        ax.legend()
        fig.tight_layout()
        path = os.path.join(args.out, "contact_rebound.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
