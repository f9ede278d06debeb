"""The rotational domain: a flange with an angle and a torque, and its parts.

Sign convention (Modelica's, as for the translational :class:`~vibrolib.components.ports.Flange`):
a :class:`RotFlange` carries its absolute angle ``phi`` [rad] (across) and the
**cut torque directed into the flange** ``tau`` [N m] (flow), positive about
the +phi axis.  In a connection set all angles are equal and the torques sum to
zero; an unconnected flange carries zero torque.  A rotational flange cannot be
joined to a translational one (``PortError``); :class:`IdealGearR2T` couples
the two domains.

Names follow vibrolib's translational parts (stiffness ``k``, damping ``c``);
Modelica's ``c`` and ``d`` of Rotational.Components.Spring and Damper are
``k`` and ``c`` here.
"""

from __future__ import annotations

from ..errors import ParameterError
from .base import Component, Parameter, Port, Variable, VarSym, check_expression, der, t
from .friction import PartialFriction
from .ports import Connector, Flange


class RotFlange(Connector):
    """Rotational connector: angle ``phi`` [rad] (across), cut torque ``tau`` [N m] (flow)."""

    across = ("phi",)
    flow = ("tau",)
    domain = "rotational"

    def __init__(self, owner, name: str):
        super().__init__(owner, name)
        self.phi = VarSym(f"{name}.phi", owner=owner, unit="rad", description="angle")
        self.tau = VarSym(f"{name}.tau", owner=owner, unit="N m",
                          description="cut torque into the flange", flow=True)

    @property
    def w(self):
        """Angular velocity ``der(phi)`` [rad/s] (an expression, not a new unknown)."""
        return der(self.phi)


# ----------------------------------------------------------------------------
# Partial models
# ----------------------------------------------------------------------------
class PartialRotOneFlange(Component):
    """A component with a single rotational flange ``flange``."""

    flange = Port(RotFlange, "the rotational flange")


class PartialRotTwoFlanges(Component):
    """A component with rotational flanges ``flange_a`` and ``flange_b``."""

    flange_a = Port(RotFlange, "left rotational flange")
    flange_b = Port(RotFlange, "right rotational flange")


class PartialRotCompliant(PartialRotTwoFlanges):
    """Massless element with ``phi_rel = flange_b.phi - flange_a.phi`` and the torque
    ``tau`` (``flange_b.tau = tau``, ``flange_a.tau = -tau``; twisted in +phi it
    resists with ``tau > 0``)."""

    phi_rel = Variable("rad", "relative angle flange_b.phi - flange_a.phi")
    tau = Variable("N m", "torque from flange_a to flange_b")

    def equations(self):
        return [self.phi_rel - (self.flange_b.phi - self.flange_a.phi),
                self.flange_b.tau - self.tau, self.flange_a.tau + self.tau]


class PartialRotCompliantWithSpeed(PartialRotCompliant):
    """:class:`PartialRotCompliant` with ``w_rel = der(phi_rel)`` [rad/s]."""

    w_rel = Variable("rad/s", "relative angular velocity der(phi_rel)")

    def equations(self):
        return [self.w_rel - der(self.phi_rel)]


# ----------------------------------------------------------------------------
# Components
# ----------------------------------------------------------------------------
class Inertia(PartialRotTwoFlanges):
    """Rigid rotor: ``J der(w) = flange_a.tau + flange_b.tau``, both flanges at ``phi``.

    Parameters: ``J`` [kg m2] > 0.  Variables: ``phi`` [rad], ``w`` [rad/s] (states).
    """

    J = Parameter(1.0, "kg m2", "moment of inertia", min=0.0, min_open=True, law=True)
    phi = Variable("rad", "angle", priority=2)
    w = Variable("rad/s", "angular velocity", priority=2)

    def equations(self):
        return [self.flange_a.phi - self.phi, self.flange_b.phi - self.phi,
                self.w - der(self.phi),
                self.J * der(self.w) - (self.flange_a.tau + self.flange_b.tau)]


class RotSpring(PartialRotCompliant):
    """Linear torsion spring ``tau = k (phi_rel - phi_rel0)``.

    Parameters: ``k`` [N m/rad] >= 0 (Modelica's ``c``), ``phi_rel0`` [rad].
    """

    modelica_hint = "Modelica's Rotational Spring(c=stiffness) is RotSpring(k=...) here"
    k = Parameter(1.0, "N m/rad", "torsional stiffness", min=0.0, law=True)
    phi_rel0 = Parameter(0.0, "rad", "unstretched angle")

    def equations(self):
        return [self.tau - self.k * (self.phi_rel - self.phi_rel0)]


class RotDamper(PartialRotCompliantWithSpeed):
    """Linear rotational damper ``tau = c w_rel``.

    Parameters: ``c`` [N m s/rad] >= 0 (Modelica's ``d``).
    """

    modelica_hint = "Modelica's Rotational Damper(d=damping) is RotDamper(c=...) here"
    c = Parameter(1.0, "N m s/rad", "damping coefficient", min=0.0, law=True)

    def equations(self):
        return [self.tau - self.c * self.w_rel]


class RotFixed(PartialRotOneFlange):
    """Flange held at the angle ``phi0`` [rad]."""

    phi0 = Parameter(0.0, "rad", "fixed angle")

    def equations(self):
        return [self.flange.phi - self.phi0]


class Torque(PartialRotOneFlange):
    """Torque ``tau`` [N m] on the flange, positive about +phi: a number or an
    expression of time, parameters and variables (e.g. a signal's ``y``).
    ``flange.tau = -tau``; the reaction is taken by the ground."""

    def __init__(self, name: str, tau=0, **values):
        super().__init__(name, **values)
        self.tau_expr = check_expression(tau, f"{self.describe()}: tau")

    def equations(self):
        return [self.flange.tau + self.tau_expr]


class ConstantSpeed(PartialRotOneFlange):
    """Drive turning its flange at ``w`` [rad/s] from ``phi0`` [rad]: ``phi = phi0 + w t``.
    It is not affected by what it drives."""

    w = Parameter(1.0, "rad/s", "angular velocity")
    phi0 = Parameter(0.0, "rad", "angle at t = 0")

    def equations(self):
        return [self.flange.phi - (self.phi0 + self.w * t)]


class IdealGear(PartialRotTwoFlanges):
    """Ideal gear without inertia: ``flange_a.phi = ratio flange_b.phi`` and
    ``ratio flange_a.tau + flange_b.tau = 0`` (no loss: the power in at a is the
    power out at b).

    Parameters: ``ratio`` [1] (w_a / w_b), nonzero.
    """

    ratio = Parameter(1.0, "1", "transmission ratio w_a / w_b", law=True)

    def validate(self, value):
        if value("ratio") == 0:
            raise ParameterError(f"{self.describe()}: parameter ratio = 0 is not valid; the "
                                 "transmission ratio w_a / w_b must be nonzero")

    def equations(self):
        return [self.flange_a.phi - self.ratio * self.flange_b.phi,
                self.ratio * self.flange_a.tau + self.flange_b.tau]


class IdealGearR2T(Component):
    """Rack and pinion (or a wheel on the ground): rotation of ``flangeR`` to translation
    of ``flangeT``, ``flangeR.phi = ratio flangeT.s``, ``ratio flangeR.tau + flangeT.f = 0``.

    Parameters: ``ratio`` [rad/m], nonzero (a wheel of radius r: ratio = 1/r).
    Ports: ``flangeR`` (:class:`RotFlange`), ``flangeT`` (translational Flange).
    """

    ratio = Parameter(1.0, "rad/m", "angle per displacement", law=True)
    flangeR = Port(RotFlange, "rotational flange")
    flangeT = Port(Flange, "translational flange")

    def validate(self, value):
        if value("ratio") == 0:
            raise ParameterError(f"{self.describe()}: parameter ratio = 0 is not valid; the "
                                 "ratio [rad/m] must be nonzero")

    def equations(self):
        return [self.flangeR.phi - self.ratio * self.flangeT.s,
                self.ratio * self.flangeR.tau + self.flangeT.f]


class RotFriction(PartialFriction, PartialRotTwoFlanges):
    """Rotational dry friction with stick/slip, the law of
    :class:`~vibrolib.components.friction.DryFriction` on angles and torques.

    ``phi_rel = flange_a.phi - flange_b.phi`` [rad] (the body on ``flange_a``, its
    support on ``flange_b``), ``w_rel`` [rad/s], ``tau`` [N m] the friction torque
    resisting +phi sliding (``flange_a.tau = tau``, ``flange_b.tau = -tau``).
    Modes ``stuck``, ``slip_pos``, ``slip_neg``; laws ``exponential`` (default),
    ``coulomb`` and ``table`` (``table=[(w, tau), ...]``).

    Parameters: ``Ts`` [N m] > 0 breakaway torque, ``Tk`` [N m] <= Ts sliding
    torque, ``w_s`` [rad/s] > 0 speed scale of the falling law.
    """

    roles = dict(x="phi_rel", rate="w_rel", force="tau", static="Ts", kinetic="Tk",
                 scale="w_s")
    units = ("N m", "rad/s")
    Ts = Parameter(1.0, "N m", "static friction torque", min=0.0, min_open=True, law=True)
    Tk = Parameter(0.8, "N m", "kinetic friction torque", min=0.0, law=True)
    w_s = Parameter(0.01, "rad/s", "speed scale of the falling characteristic", min=0.0,
                    min_open=True, law=True)
    phi_rel = Variable("rad", "sliding angle flange_a.phi - flange_b.phi")
    w_rel = Variable("rad/s", "sliding angular velocity der(phi_rel)")
    tau = Variable("N m", "friction torque resisting +phi sliding")

    def equations(self):
        return [self.phi_rel - (self.flange_a.phi - self.flange_b.phi),
                self.w_rel - der(self.phi_rel),
                self.flange_a.tau - self.tau, self.flange_b.tau + self.tau]


class AngleSensor(PartialRotOneFlange):
    """``phi`` [rad]: angle of the flange it is connected to."""

    phi = Variable("rad", "measured angle")

    def equations(self):
        return [self.phi - self.flange.phi, self.flange.tau]


class SpeedSensor(PartialRotOneFlange):
    """``w`` [rad/s]: angular velocity of the flange it is connected to."""

    w = Variable("rad/s", "measured angular velocity")

    def equations(self):
        return [self.w - der(self.flange.phi), self.flange.tau]


class TorqueSensor(PartialRotTwoFlanges):
    """``tau`` [N m]: torque through it from flange_a to flange_b (put it in line)."""

    tau = Variable("N m", "measured torque (flange_a.tau)")

    def equations(self):
        return [self.flange_a.phi - self.flange_b.phi, self.flange_a.tau + self.flange_b.tau,
                self.tau - self.flange_a.tau]


__all__ = ["RotFlange", "PartialRotOneFlange", "PartialRotTwoFlanges", "PartialRotCompliant",
           "PartialRotCompliantWithSpeed", "Inertia", "RotSpring", "RotDamper", "RotFixed",
           "Torque", "ConstantSpeed", "IdealGear", "IdealGearR2T", "RotFriction",
           "AngleSensor", "SpeedSensor", "TorqueSensor"]
