"""Sensors: named variables for a position, velocity, force or power.

A sensor adds no physics; alias elimination removes its equations, and its
value is computed on demand from the solution.
"""

from .base import Variable, der
from .ports import PartialOneFlange, PartialTwoFlanges


class PositionSensor(PartialOneFlange):
    """``s`` [m]: position of the flange it is connected to."""

    s = Variable("m", "measured position")

    def equations(self):
        return [self.s - self.flange.s, self.flange.f]


class VelocitySensor(PartialOneFlange):
    """``v`` [m/s]: velocity of the flange it is connected to."""

    v = Variable("m/s", "measured velocity")

    def equations(self):
        return [self.v - der(self.flange.s), self.flange.f]


class ForceSensor(PartialTwoFlanges):
    """``f`` [N]: force transmitted from flange_a to flange_b (put it in line)."""

    f = Variable("N", "measured force (flange_a.f)")

    def equations(self):
        return [self.flange_a.s - self.flange_b.s, self.flange_a.f + self.flange_b.f,
                self.f - self.flange_a.f]


class PowerSensor(PartialTwoFlanges):
    """``power`` [W]: power flowing in through flange_a (put it in line)."""

    power = Variable("W", "measured power flange_a.f * der(flange_a.s)")

    def equations(self):
        return [self.flange_a.s - self.flange_b.s, self.flange_a.f + self.flange_b.f,
                self.power - self.flange_a.f * der(self.flange_a.s)]


class AccelerationSensor(PartialOneFlange):
    """``a`` [m/s2]: acceleration of the flange it is connected to (``v`` [m/s] its
    velocity, named on the way)."""

    v = Variable("m/s", "measured velocity")
    a = Variable("m/s2", "measured acceleration")

    def equations(self):
        return [self.v - der(self.flange.s), self.a - der(self.v), self.flange.f]


class MultiSensor(PartialTwoFlanges):
    """In line between two flanges: ``f`` [N] the force through it (``flange_a.f``),
    ``v`` [m/s] the velocity of flange_a and ``power = f v`` [W] flowing in at
    flange_a (Modelica's MultiSensor)."""

    f = Variable("N", "measured force (flange_a.f)")
    v = Variable("m/s", "measured velocity der(flange_a.s)")
    power = Variable("W", "measured power f v", output=True)

    def equations(self):
        return [self.flange_a.s - self.flange_b.s, self.flange_a.f + self.flange_b.f,
                self.f - self.flange_a.f, self.v - der(self.flange_a.s),
                self.power - self.f * self.v]
