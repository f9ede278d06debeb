"""The translational flange and the partial models built on it.

Sign convention (the one place it is defined; Modelica's)
-----------------------------------------------------------
A :class:`Flange` carries the **across** variable ``s`` [m], its absolute
position, and the **flow** variable ``f`` [N], the *cut force directed into the
flange*: the force that the outside exerts on the component at that flange,
positive in +x.  In a connection set all positions are equal and the forces sum
to zero; an unconnected flange carries zero force.  In the paper's scenes +x
points into the rock.

A mass therefore obeys ``m * der(v) = flange_a.f + flange_b.f``, and a spring
stretched by ``s_rel > 0`` has ``flange_b.f = f > 0``: the outside must pull its
b-end in +x, and the spring pulls whatever is attached there in -x.
"""

from __future__ import annotations

from ..errors import PortError
from .base import Component, Port, Variable, VarSym, der


class Flange:
    """Translational connector: position ``s`` [m] (across), cut force ``f`` [N] (flow)."""

    def __init__(self, owner, name: str):
        self.owner = owner
        self.name = name
        self.s = VarSym(f"{name}.s", owner=owner, unit="m", description="position")
        self.f = VarSym(f"{name}.f", owner=owner, unit="N",
                        description="cut force into the flange", flow=True)

    @property
    def v(self):
        """Velocity ``der(s)`` [m/s] of the flange (an expression, not a new unknown)."""
        return der(self.s)

    def variables(self) -> list[VarSym]:
        return [self.s, self.f]

    @property
    def path(self) -> str:
        prefix = self.owner.path
        return f"{prefix}.{self.name}" if prefix else self.name

    def __repr__(self):
        return f"<Flange {self.path} of {self.owner.describe()}>"


class Connection:
    """One connection set made by :func:`connect`."""

    def __init__(self, flanges):
        self.flanges = list(flanges)

    def __repr__(self):
        return "connect(" + ", ".join(f.path for f in self.flanges) + ")"


def connect(*flanges) -> Connection:
    """Join flanges into one connection set: equal ``s``, forces summing to zero.

    List every flange of one node in a single call: ``connect(a, b, c)``.
    """
    if len(flanges) < 2:
        raise PortError(f"connect() needs at least two flanges, got {len(flanges)}")
    seen = []
    for i, fl in enumerate(flanges):
        if not isinstance(fl, Flange):
            what = (f"component {fl.describe()}" if isinstance(fl, Component)
                    else f"{type(fl).__name__} {fl!r}")
            hint = ""
            if isinstance(fl, Component) and fl.ports():
                hint = "; its ports are " + ", ".join(fl.ports())
            raise PortError(f"connect(): argument {i + 1} is {what}, not a translational "
                            f"Flange{hint}")
        if any(fl is other for other in seen):
            raise PortError(f"connect(): flange {fl.path} appears twice; a port cannot be "
                            "connected to itself")
        seen.append(fl)
    return Connection(flanges)


# ----------------------------------------------------------------------------
# Partial models
# ----------------------------------------------------------------------------
class PartialOneFlange(Component):
    """A component with a single flange ``flange``."""

    flange = Port(Flange, "the flange")


class PartialTwoFlanges(Component):
    """A component with ``flange_a`` and ``flange_b``."""

    flange_a = Port(Flange, "left flange")
    flange_b = Port(Flange, "right flange")


class PartialCompliant(PartialTwoFlanges):
    """Massless two-flange element with relative displacement and one internal force.

    ``s_rel = flange_b.s - flange_a.s``; ``flange_b.f = f``; ``flange_a.f = -f``.
    ``f > 0`` is tension: the element pulls its two ends together.
    """

    s_rel = Variable("m", "relative displacement flange_b.s - flange_a.s")
    f = Variable("N", "force from flange_a to flange_b (tension positive)")

    def equations(self):
        return [
            self.s_rel - (self.flange_b.s - self.flange_a.s),
            self.flange_b.f - self.f,
            self.flange_a.f + self.f,
        ]


class PartialCompliantWithVelocity(PartialCompliant):
    """:class:`PartialCompliant` with the relative velocity ``v_rel = der(s_rel)``."""

    v_rel = Variable("m/s", "relative velocity der(s_rel)")

    def equations(self):
        return [self.v_rel - der(self.s_rel)]


class PartialRigid(PartialTwoFlanges):
    """Rigid element of zero length: both flanges share the position ``s``."""

    s = Variable("m", "position of the element", priority=2)

    def equations(self):
        return [self.flange_a.s - self.s, self.flange_b.s - self.s]
