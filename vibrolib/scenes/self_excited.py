"""Scene B: the self-excited percussive-rotary drill (the paper's Fig. 1), reconstructed.

The paper names the parts of Fig. 1 but takes its equations from an earlier
paper; the network below is *our reconstruction* (SCENES.md), built from
components so that it is easy to vary.  Two axes: x, tangential (rotation),
where the bit sticks and slips; z, axial, where the striker hits the bit.  The
bit moves on both, so it is two masses ``m1``, one per axis::

    x:  drive (v t) --k1-- bit_x --dry friction (Fs, Fk, v_s)-- ground
                             |
                             k2
                             |
    lever lam (massless), pinned to the drive on x and to the housing on z:
        striker.s - housing.s = lam (lever input - drive.s)
                             |
    z:  housing --c2-- striker (m2) --contact k_c, c_c, gap g--> bit_z

While the bit sticks, the drive winds up ``k1``; when the friction breaks
away the bit slips forward, stretches ``k2`` and the lever throws the striker
across the gap onto ``bit_z`` (a Kelvin-Voigt contact that never pulls).  One
impact per stick-slip cycle; the tuned sets of SCENES.md give 5, 10 and 15 Hz.

Variants
--------
rigid
    Fig. 1 alone: ``bit_z`` is a rigid anvil and the housing is fixed.
coupled (default)
    The paper's Section 5: ``bit_z`` is the bit of scene A (a mass ``m1`` on a
    Prandtl medium ``k3``, ``D``, a dashpot ``c3 = 2 zeta sqrt(k3 m1)`` and a
    static thrust ``W``); the contact force is its excitation, and the housing
    follows the plug, ``housing.s = x4`` (the drilling machine advances with
    the hole: a position sensor on the plug drives a position source).

The target frequency ``f`` picks the defaults by the scaling rule of SCENES.md
from the 10 Hz set: with ``a = f / 10`` and masses and forces fixed,
stiffnesses scale by ``a^2``, dampings by ``a``, velocities by ``1/a`` and
lengths by ``1/a^2``.  Every parameter can still be given explicitly.

Assumptions of the coupled medium.  SCENES.md starts from a lab-scale medium
(``k3 = 1 MN/m``, ``zeta = 0.2`` on ``m1``, ``D = 60 N``, ``W = 20 N``) and
allows other values where the claims need them.  Ours, and why:

* ``k3 = 3 MN/m`` instead of 1: on the softer medium the bit reaches the
  yield force only after the striker has left it; on the stiffer one the plug
  starts slipping while the striker is still in contact (B3);
* ``D = 40 N`` instead of 60: the 15 Hz blows (about 95 N peak) then move the
  plug too (with 60 N they do not), and the rebound after a slip, from ``D``
  down past ``W``, no longer lifts the bit off the medium (with 60 N and
  ``zeta = 0.2`` the medium force falls to 0 after every blow, against B2);
* ``zeta = 0.5`` (the paper's underdamped value) instead of 0.2: the slip
  then ends within 0.5 ms of the striker's departure (with 0.2 it goes on
  for another 1 ms, as long as the contact itself) and the medium force stays
  above 16 N between the blows (9.5 N with 0.2);
* ``W = 20 N`` as given: the thrust keeps the medium loaded between the blows.

With these, the impacts come at 4.98, 9.93 and 14.86 Hz for f = 5, 10, 15 Hz,
one per stick-slip cycle.
"""

from __future__ import annotations

import abc

import sympy as sp

import vibrolib as vl

from .base import BuildOption, Scene
from .common import parameter_values

TUNED_10HZ = {"k1": 4457.95, "k2": 1114.49, "c2": 0.5341, "v": 0.126255, "v_s": 0.042085,
              "g": 0.2125e-3, "k_c": 1.41151e6, "c_c": 190.09}
"""The tuned set of SCENES.md for 10 Hz (SI units)."""

SCALING = {"k1": 2, "k2": 2, "k_c": 2, "c2": 1, "c_c": 1, "v": -1, "v_s": -1, "g": -2}
"""Exponent of ``a = f / 10`` in the scaling of each tuned parameter."""


F_RANGE = (0.1, 1000.0)
"""Valid target frequencies [Hz] of the scaling rule (tuned at 5-15 Hz; beyond these
bounds the scaled stiffnesses and gaps leave what a run can resolve)."""


def tuned_set(f: float) -> dict:
    """The parameters tuned for one impact per stick-slip cycle at ``f`` [Hz]."""
    if not (isinstance(f, (int, float)) and F_RANGE[0] <= f <= F_RANGE[1]):
        raise vl.ParameterError(f"self-excited: parameter f = {f!r} is out of range; valid: "
                                f"{F_RANGE[0]:g} .. {F_RANGE[1]:g} [Hz]")
    a = f / 10.0
    return {name: value * a ** SCALING[name] for name, value in TUNED_10HZ.items()}


class SelfExcited(Scene):
    """The machine of Fig. 1 on an anvil; subclasses say what the anvil is.

    Parameters
    ----------
    m1, m2 : float
        Bit mass (on each axis) and striker mass [kg].
    lam : float
        Lever ratio [-].
    Fs, Fk, v_s : float
        Static and kinetic friction force [N] and velocity scale [m/s] of
        ``Fkin(|w|) = Fk + (Fs - Fk) exp(-|w| / v_s)``.
    k1, k2 : float
        Main and secondary spring [N/m].
    c2 : float
        Striker dashpot to the housing [N s/m].
    v : float
        Drive velocity [m/s].
    g, k_c, c_c : float
        Gap [m], stiffness [N/m] and damping [N s/m] of the contact.
    f : float (option)
        Target impact frequency [Hz]; it selects the defaults of k1, k2, c2,
        v, v_s, g, k_c, c_c (:func:`tuned_set`), nothing else.
    """

    # bounds: far beyond the lab scale, within what a run can resolve
    m1 = vl.Parameter(1.0, "kg", "bit mass (each axis)", min=1e-6, max=1e6)
    m2 = vl.Parameter(0.16, "kg", "striker mass", min=1e-6, max=1e6)
    lam = vl.Parameter(1.0, "1", "lever ratio", min=-1e3, max=1e3)
    Fs = vl.Parameter(20.0, "N", "static friction force", min=0.0, min_open=True, max=1e12)
    Fk = vl.Parameter(15.0, "N", "kinetic friction force", min=0.0, max=1e12)
    v_s = vl.Parameter(TUNED_10HZ["v_s"], "m/s", "velocity scale of the friction law",
                       min=0.0, min_open=True, max=1e3)
    k1 = vl.Parameter(TUNED_10HZ["k1"], "N/m", "main spring, drive to bit", min=0.0,
                      max=1e12)
    k2 = vl.Parameter(TUNED_10HZ["k2"], "N/m", "secondary spring, bit to lever", min=0.0,
                      max=1e12)
    c2 = vl.Parameter(TUNED_10HZ["c2"], "N s/m", "striker dashpot to the housing", min=0.0,
                      max=1e9)
    v = vl.Parameter(TUNED_10HZ["v"], "m/s", "drive velocity", min=-1e3, max=1e3)
    g = vl.Parameter(TUNED_10HZ["g"], "m", "gap between striker and bit", min=0.0, max=1.0)
    k_c = vl.Parameter(TUNED_10HZ["k_c"], "N/m", "contact stiffness", min=0.0, min_open=True,
                       max=1e12)
    c_c = vl.Parameter(TUNED_10HZ["c_c"], "N s/m", "contact damping", min=0.0, max=1e9)
    f = vl.Option(10.0, "target impact frequency [Hz]: selects the tuned set")
    friction_law = vl.Option("exponential", "sliding law of the bit's friction (SCENES.md: "
                             "the falling exponential; 'coulomb' makes every mode linear, "
                             "a test network for solver='exact', not the paper's machine)",
                             choices=("exponential", "coulomb"))

    scene = "self-excited"
    summary = "scene B: the self-excited percussive-rotary drill (paper Fig. 1, reconstructed)"
    choice = "variant"
    default_choice = "coupled"
    build_options = {"f": BuildOption(
        "Hz", *F_RANGE, "target impact frequency: selects k1 k2 c2 v v_s g k_c c_c by the "
        "scaling rule (a = f/10: stiffness a^2, damping a, velocity 1/a, length 1/a^2); 5, "
        "10, 15 Hz give the table of SCENES.md")}
    METRICS = ("rop", "p_over_d", "slip_episodes", "impacts", "impact_frequency",
               "peak_contact_force", "mean_contact_force", "min_medium_force")

    variant = ""
    """Name of the variant (set by each subclass)."""

    def __init__(self, name: str = "self_excited", f: float = 10.0, **params):
        super().__init__(name, f=f, **{**tuned_set(f), **params})

    @abc.abstractmethod
    def anvil(self):
        """``(components, connections, bit_z flange, housing flange)`` of the z axis."""

    def build(self):
        # x axis: drive, main spring, bit, friction on the rock
        drive = vl.ConstantVelocityDrive("drive", v=self.v)
        main_spring = vl.Spring("main_spring", k=self.k1)
        bit_x = vl.Mass("bit_x", m=self.m1)
        friction = vl.DryFriction("friction", Fs=self.Fs, Fk=self.Fk, v_s=self.v_s,
                                  law=self.friction_law)
        ground = vl.Fixed("ground")
        # the decoupling mechanism: secondary spring and lever, from x to z
        secondary_spring = vl.Spring("secondary_spring", k=self.k2)
        lever = vl.Lever("lever", lam=self.lam)
        # z axis: striker, its dashpot, the contact with the bit
        striker = vl.Mass("striker", m=self.m2)
        striker_damper = vl.Dashpot("striker_damper", c=self.c2)
        contact = vl.KelvinVoigtContact("contact", k=self.k_c, c=self.c_c, g=self.g,
                                        law="max")
        anvil_parts, anvil_links, bit_z, housing = self.anvil()
        components = [drive, main_spring, bit_x, friction, ground, secondary_spring, lever,
                      striker, striker_damper, contact] + anvil_parts
        connections = [
            vl.connect(drive.flange, main_spring.flange_a, lever.support_a),
            vl.connect(main_spring.flange_b, bit_x.flange_a, friction.flange_a,
                       secondary_spring.flange_a),
            vl.connect(friction.flange_b, ground.flange),
            vl.connect(secondary_spring.flange_b, lever.flange_a),
            vl.connect(lever.flange_b, striker.flange_a, striker_damper.flange_a),
            vl.connect(lever.support_b, striker_damper.flange_b, housing),
            vl.connect(striker.flange_b, contact.flange_a),
            vl.connect(contact.flange_b, bit_z),
        ] + anvil_links
        return components, connections, {}

    def initial_values(self, params=None) -> dict:
        """Initial values for :func:`vibrolib.simulate`: everything at rest at 0."""
        return {"bit_x.s": 0.0, "bit_x.v": 0.0, "striker.v": 0.0}

    def default_t_end(self, value) -> float:
        """Thirty impact periods [s]: the limit cycle is settled in the second half."""
        return 30.0 / self.f

    def highest_frequency(self, value, t_end) -> float:
        """Fastest time scale of the run [Hz] (for the solver's largest step)."""
        return 10.0 * self.f

    def parameter_note(self, name):
        return " (scaled with f)" if name in SCALING else ""

    @classmethod
    def output_variables(cls):
        return ["bit_x.s", "bit_x.v", "friction.f", "striker.s", "striker.v", "contact.F"]

    @classmethod
    def final_variables(cls):
        return {"striker.s": "striker.s", "striker.v": "striker.v", "bit_x.s": "bit_x.s",
                "bit_x.v": "bit_x.v"}

    def mean_force(self, value, result=None, window=None):
        """P [N]: the mean contact force over the window (``None`` without a run)."""
        from . import metrics as m
        return None if result is None else m.time_average(result, "contact.F", window)

    def metrics(self, result, window, value) -> dict:
        """Impacts, their frequency and forces; the medium's metrics are ``None`` (rigid)."""
        from . import metrics as m
        return {"rop": None, "p_over_d": None, "slip_episodes": None,
                "impacts": int(m.event_times(result, "contact", "touch", window).size),
                "impact_frequency": m.impact_frequency(result, window),
                "peak_contact_force": m.peak(result, "contact.F", window),
                "mean_contact_force": self.mean_force(value, result, window),
                "min_medium_force": None}


class RigidSelfExcited(SelfExcited):
    """Fig. 1 alone: the striker hits a rigid anvil; the housing is fixed."""

    variant = "rigid"

    def anvil(self):
        anvil, housing = vl.Fixed("anvil"), vl.Fixed("housing")
        return [anvil, housing], [], anvil.flange, housing.flange


class CoupledSelfExcited(SelfExcited):
    """Fig. 1 driving scene A: the bit on the medium, the housing following the plug.

    Extra parameters: ``k3`` [N/m], ``zeta`` [-], ``D`` [N], ``W`` [N], as in
    :class:`~vibrolib.scenes.penetration.Penetration` but at lab scale.
    """

    variant = "coupled"
    k3 = vl.Parameter(3e6, "N/m", "stiffness of the medium", min=0.0, min_open=True,
                      max=1e12)
    zeta = vl.Parameter(0.5, "1", "damping ratio of bit_z, c3 = 2 zeta sqrt(k3 m1)",
                        min=0.0, max=1e3)
    D = vl.Parameter(40.0, "N", "threshold force of the plug", min=0.0, min_open=True,
                     max=1e12)
    W = vl.Parameter(20.0, "N", "static thrust on the bit", min=0.0, max=1e12)

    def anvil(self):
        bit_z = vl.Mass("bit_z", m=self.m1)
        medium = vl.PrandtlPlug("medium", k=self.k3, D=self.D)
        dashpot = vl.Dashpot("dashpot", c=2 * self.zeta * sp.sqrt(self.k3 * self.m1))
        thrust = vl.Force("thrust", F=self.W)
        rock = vl.Fixed("rock")
        # the housing advances with the hole: its position is the plug's, x4
        housing = vl.PrescribedPosition("housing", position=medium.plug.s)
        links = [vl.connect(bit_z.flange_b, medium.flange_a, dashpot.flange_a, thrust.flange),
                 vl.connect(medium.flange_b, dashpot.flange_b, rock.flange)]
        return ([bit_z, medium, dashpot, thrust, rock, housing], links, bit_z.flange_a,
                housing.flange)

    @classmethod
    def output_variables(cls):
        return super().output_variables() + ["bit_z.s", "bit_z.v", "medium.plug.s",
                                             "medium.spring.F"]

    @classmethod
    def final_variables(cls):
        return {"x3": "bit_z.s", "v3": "bit_z.v", "x4": "medium.plug.s",
                **super().final_variables()}

    def metrics(self, result, window, value) -> dict:
        """Those of the machine, and the medium's: ROP, P/D, yields, least medium force."""
        from . import metrics as m
        out = super().metrics(result, window, value)
        mean_force = out["mean_contact_force"]
        out.update(rop=m.rop(result, window),
                   p_over_d=None if mean_force is None else mean_force / value("D"),
                   slip_episodes=int(m.event_times(result, "medium.plug", "yield",
                                                   window).size),
                   min_medium_force=m.minimum(result, "medium.spring.F", window))
        return out

    def initial_values(self, params=None) -> dict:
        """At rest; the bit in static equilibrium on the medium, ``x3 = W / k3``."""
        value = parameter_values(self, params)
        return {**super().initial_values(params), "bit_z.v": 0.0, "medium.plug.s": 0.0,
                "bit_z.s": min(value("W"), value("D")) / value("k3")}


VARIANTS = {cls.variant: cls for cls in (RigidSelfExcited, CoupledSelfExcited)}


def self_excited(variant: str = "coupled", f: float = 10.0, **params) -> vl.Model:
    """Scene B, assembled: the self-excited drill on a rigid anvil or on the medium.

    Parameters
    ----------
    variant : {"coupled", "rigid"}
        On scene A's medium (default) or on a rigid anvil (Fig. 1 alone).
    f : float
        Target impact frequency [Hz] (default 10): selects the tuned set by the
        scaling rule; 5, 10 and 15 Hz reproduce the table of SCENES.md.
    **params
        Any parameter, overriding the tuned value: ``m1`` [kg] = 1, ``m2`` [kg]
        = 0.16, ``lam`` [-] = 1, ``Fs`` [N] = 20, ``Fk`` [N] = 15, and at 10 Hz
        ``k1`` [N/m] = 4457.95, ``k2`` [N/m] = 1114.49, ``c2`` [N s/m] = 0.5341,
        ``v`` [m/s] = 0.126255, ``v_s`` [m/s] = 0.042085, ``g`` [m] = 2.125e-4,
        ``k_c`` [N/m] = 1.41151e6, ``c_c`` [N s/m] = 190.09; coupled also ``k3``
        [N/m] = 3e6, ``zeta`` [-] = 0.5, ``D`` [N] = 40, ``W`` [N] = 20 (see the
        module docstring for why these differ from SCENES.md's starting point).

    Returns
    -------
    Model
        ``model.system`` is the network; simulate from
        ``init=model.system.initial_values(params)``.
    """
    if variant not in VARIANTS:
        raise vl.ParameterError(f"self-excited: variant = {variant!r} is not valid; choose "
                                "one of " + ", ".join(VARIANTS))
    return vl.assemble(VARIANTS[variant]("self_excited", f=f, **params))
