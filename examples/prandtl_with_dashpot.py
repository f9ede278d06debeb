"""A Prandtl element with its own dashpot, built by composition with vl.Composite.

The paper's medium is a Prandtl element (spring k in series with a plug D) with
a dashpot c parallel to it.  ``ViscoPrandtl`` packages the three as one
component: a ``vl.Composite`` subclass declares its parameters (k, D, c: run-time
inputs under the composite's name, e.g. ``medium.k``) and wires a
``PrandtlPlug`` and a ``Dashpot`` in parallel in ``build()``; it is then used
exactly like a primitive, with ports ``flange_a`` (the loaded face) and
``flange_b`` (the rock).  ``SpringBingham`` places the dashpot elsewhere: parallel
to the plug only (a spring in series with a Bingham body), so the damping acts
only through the spring and only while the plug flows.

Scene A (m1 = 10 kg, blows I = 600 N s every 10 ms, nine blows):

What to expect (printed): the bit on ViscoPrandtl(k = 5 MN/m, D = 100 kN,
c = 2 zeta sqrt(k m1), zeta = 0.5) drives the plug 266.627 mm, identical to the
network of separate components (the composite flattens to the same equations);
one assembled model is re-run for k = 1, 2, 5 MN/m (c following zeta = 0.5)
without re-assembling: 3.7, 160.0, 266.6 mm (a harder medium takes more plug
motion, claim A2); SpringBingham with the same k, D, c gives 290.6 mm (the
dashpot only resists the flow, not the elastic rebound).

Run:  python examples/prandtl_with_dashpot.py [--out DIR]
With --out, DIR/prandtl_with_dashpot.png compares the plug positions.
"""

import argparse
import math
import os

import vibrolib as vl

M1, ZETA, I, T = 10.0, 0.5, 600.0, 0.01
K, D = 5e6, 1e5


class ViscoPrandtl(vl.Composite):
    """Spring k in series with a plug D (a unilateral PrandtlPlug), dashpot c across both.

    Parameters: ``k`` [N/m], ``D`` [N], ``c`` [N s/m].  Ports: ``flange_a`` (loaded
    face), ``flange_b`` (rock).  Inner: ``prandtl`` (``prandtl.plug.s`` is x4), ``dashpot``.
    """

    k = vl.Parameter(1e6, "N/m", "stiffness of the medium", min=0.0, min_open=True)
    D = vl.Parameter(1e5, "N", "threshold force of the plug", min=0.0, min_open=True)
    c = vl.Parameter(1e3, "N s/m", "damping of the medium", min=0.0)

    def build(self):
        prandtl = vl.PrandtlPlug("prandtl", k=self.k, D=self.D)    # bound to our parameters
        dashpot = vl.Dashpot("dashpot", c=self.c)
        return ([prandtl, dashpot],
                [vl.connect(prandtl.flange_a, dashpot.flange_a),
                 vl.connect(prandtl.flange_b, dashpot.flange_b)],
                {"flange_a": prandtl.flange_a, "flange_b": prandtl.flange_b})


class SpringBingham(vl.Composite):
    """Unilateral spring k in series with a Bingham body (plug D parallel to dashpot c)."""

    k = vl.Parameter(1e6, "N/m", "stiffness", min=0.0, min_open=True)
    D = vl.Parameter(1e5, "N", "threshold force of the plug", min=0.0, min_open=True)
    c = vl.Parameter(1e3, "N s/m", "damping of the flow", min=0.0)

    def build(self):
        spring = vl.KelvinVoigtContact("spring", k=self.k, c=0.0, g=0.0, law="linear")
        plug, dashpot = vl.Plug("plug", D=self.D), vl.Dashpot("dashpot", c=self.c)
        return ([spring, plug, dashpot],
                [vl.connect(spring.flange_b, plug.flange_a, dashpot.flange_a),
                 vl.connect(plug.flange_b, dashpot.flange_b)],
                {"flange_a": spring.flange_a, "flange_b": plug.flange_b})


def scene_a(medium_or_parts):
    """The bit and the blows on a medium given as one component (or as a list of the
    separate components of scene A, connected here)."""
    bit, rock, blow = vl.Mass("bit", m=M1), vl.Fixed("rock"), vl.ImpulseTrain("blow", I=I, T=T)
    if isinstance(medium_or_parts, list):
        prandtl, dashpot = medium_or_parts
        comps = [bit, rock, blow, prandtl, dashpot]
        conns = [vl.connect(bit.flange_b, blow.flange, prandtl.flange_a, dashpot.flange_a),
                 vl.connect(prandtl.flange_b, dashpot.flange_b, rock.flange)]
    else:
        comps = [bit, rock, blow, medium_or_parts]
        conns = [vl.connect(bit.flange_b, blow.flange, medium_or_parts.flange_a),
                 vl.connect(medium_or_parts.flange_b, rock.flange)]
    return vl.assemble(vl.System("scene_a", components=comps, connections=conns))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="save the plot into this directory")
    args = parser.parse_args()

    t_end = 0.1 - 1e-4
    c = 2 * ZETA * math.sqrt(K * M1)
    opts = dict(rtol=1e-10, atol=1e-12)
    # 1. the composite medium, assembled and simulated like any component
    model = scene_a(ViscoPrandtl("medium", k=K, D=D, c=c))
    res = vl.simulate(model, t_end, **opts)
    x4 = res.final("medium.prandtl.plug.s")
    # 2. the same medium from separate components
    parts = scene_a([vl.PrandtlPlug("medium", k=K, D=D), vl.Dashpot("dashpot", c=c)])
    x4_parts = vl.simulate(parts, t_end, **opts).final("medium.plug.s")
    print(f"scene A, nine blows of {I:g} N s: plug advance with ViscoPrandtl "
          f"{x4 * 1e3:.6f} mm, with separate components {x4_parts * 1e3:.6f} mm "
          f"(difference {abs(x4 - x4_parts):.1e} m)")
    # 3. run-time parameters: one assembled model, three media
    print("  same model, new parameters (no re-assembly):")
    for k in (1e6, 2e6, 5e6):
        r = vl.simulate(model, t_end, params={"medium.k": k,
                                              "medium.c": 2 * ZETA * math.sqrt(k * M1)}, **opts)
        advance = r.final("medium.prandtl.plug.s")
        print(f"    k = {k / 1e6:g} MN/m: plug advance {advance * 1e3:8.3f} mm in "
              f"{sum(e.guard == 'yield' for e in r.events)} slips")
    # 4. the dashpot parallel to the plug instead
    other = vl.simulate(scene_a(SpringBingham("medium", k=K, D=D, c=c)), t_end, **opts)
    print(f"  SpringBingham (dashpot parallel to the plug): plug advance "
          f"{other.final('medium.plug.s') * 1e3:.3f} mm")

    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(res.t * 1e3, res["medium.prandtl.plug.s"] * 1e3, label="ViscoPrandtl")
        ax.plot(other.t * 1e3, other["medium.plug.s"] * 1e3, label="SpringBingham")
        ax.set(xlabel="t [ms]", ylabel="plug x4 [mm]", title="Two composite media, same blows")
        ax.legend()
        fig.tight_layout()
        path = os.path.join(args.out, "prandtl_with_dashpot.png")
        fig.savefig(path, dpi=120)
        print(f"plot saved to {path}")


if __name__ == "__main__":
    main()
