"""Mass: a rigid body sliding along one axis."""

from .base import Parameter, Variable, der
from .ports import PartialRigid


class Mass(PartialRigid):
    """Point mass with two flanges at the same position.

    Parameters
    ----------
    m : float
        Mass [kg], m > 0.

    Variables: ``s`` position [m], ``v`` velocity [m/s] (both states).
    Ports: ``flange_a``, ``flange_b``.  ``m * der(v) = flange_a.f + flange_b.f``:
    a positive force on either flange accelerates the mass in +x.
    """

    m = Parameter(1.0, "kg", "mass", min=0.0, min_open=True, law=True)
    v = Variable("m/s", "velocity", priority=2)

    def equations(self):
        return [self.v - der(self.s),
                self.m * der(self.v) - (self.flange_a.f + self.flange_b.f)]
