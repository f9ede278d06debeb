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
from .base import Component, Parameter, Port, Variable, VarSym, der


class Connector:
    """Base of every connector: ``across`` variables equal in a connection set,
    ``flow`` variables summing to zero there (and zero at an unconnected port).

    A subclass names its variables in ``across`` and ``flow`` (attribute names
    of the instance, in matching order) and its ``domain`` (for messages).
    """

    across: tuple = ()
    flow: tuple = ()
    domain = "connector"

    def __init__(self, owner, name: str):
        self.owner = owner
        self.name = name

    def across_vars(self) -> list[VarSym]:
        return [getattr(self, a) for a in self.across]

    def flow_vars(self) -> list[VarSym]:
        return [getattr(self, f) for f in self.flow]

    def variables(self) -> list[VarSym]:
        return self.across_vars() + self.flow_vars()

    @property
    def path(self) -> str:
        prefix = self.owner.path
        return f"{prefix}.{self.name}" if prefix else self.name

    def __repr__(self):
        return f"<{type(self).__name__} {self.path} of {self.owner.describe()}>"


class Flange(Connector):
    """Translational connector: position ``s`` [m] (across), cut force ``f`` [N] (flow)."""

    across = ("s",)
    flow = ("f",)
    domain = "translational"

    def __init__(self, owner, name: str):
        super().__init__(owner, name)
        self.s = VarSym(f"{name}.s", owner=owner, unit="m", description="position")
        self.f = VarSym(f"{name}.f", owner=owner, unit="N",
                        description="cut force into the flange", flow=True)

    @property
    def v(self):
        """Velocity ``der(s)`` [m/s] of the flange (an expression, not a new unknown)."""
        return der(self.s)


class Connection:
    """One connection set made by :func:`connect`."""

    def __init__(self, flanges):
        self.flanges = list(flanges)

    def __repr__(self):
        return "connect(" + ", ".join(f.path for f in self.flanges) + ")"


def connect(*flanges) -> Connection:
    """Join flanges into one connection set: equal ``s``, forces summing to zero.

    A node may be one call, ``connect(a, b, c)``, or several as a Modelica user
    writes them, ``connect(a, b)``, ``connect(b, c)``: sets sharing a flange are
    merged.  Any connector class works (translational :class:`Flange`, the
    rotational flange); only flanges of one class can be joined.
    """
    if len(flanges) < 2:
        raise PortError(f"connect() needs at least two flanges, got {len(flanges)}")
    seen = []
    for i, fl in enumerate(flanges):
        if not isinstance(fl, Connector):
            what = (f"component {fl.describe()}" if isinstance(fl, Component)
                    else f"{type(fl).__name__} {fl!r}")
            hint = ""
            if isinstance(fl, Component) and fl.ports():
                hint = "; its ports are " + ", ".join(fl.ports())
            raise PortError(f"connect(): argument {i + 1} is {what}, not a translational "
                            f"Flange or another connector (a rotational flange){hint}")
        if any(fl is other for other in seen):
            raise PortError(f"connect(): flange {fl.path} appears twice; a port cannot be "
                            "connected to itself (connect it to other flanges only)")
        seen.append(fl)
    kinds = {type(fl) for fl in flanges}
    if len(kinds) > 1:
        raise PortError(incompatible_message(flanges))
    return Connection(flanges)


def incompatible_message(flanges) -> str:
    """Message for a connection set mixing connector classes."""
    parts = ", ".join(f"{fl.path} ({type(fl).__name__}, {fl.domain})" for fl in flanges)
    return (f"connect({', '.join(fl.path for fl in flanges)}) joins incompatible ports: "
            f"{parts}; only flanges of one domain can be joined: couple a rotational "
            "and a translational flange through a component such as IdealGearR2T")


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
    """Rigid element of length ``L`` [m] (default 0) with its centre at ``s``:
    ``flange_a.s = s - L/2``, ``flange_b.s = s + L/2`` (Modelica's PartialRigid)."""

    L = Parameter(0.0, "m", "length: flange_a at s - L/2, flange_b at s + L/2", min=0.0)
    s = Variable("m", "position of the centre of the element", priority=2)

    def equations(self):
        return [self.flange_a.s - (self.s - self.L / 2), self.flange_b.s - (self.s + self.L / 2)]
