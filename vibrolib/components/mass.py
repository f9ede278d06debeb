"""Mass: a rigid body sliding along one axis; Rod: a massless rigid one."""

from .base import Parameter, Variable, der
from .ports import PartialRigid


class Mass(PartialRigid):
    """Rigid body with two flanges, a distance ``L`` apart (default 0: a point mass).

    Parameters
    ----------
    m : float
        Mass [kg], m > 0.
    L : float
        Length [m], L >= 0 (default 0, a point mass): ``flange_a.s = s - L/2``,
        ``flange_b.s = s + L/2``, as Modelica's Mass.

    Variables: ``s`` position of the centre [m], ``v`` velocity [m/s] (both states).
    Ports: ``flange_a``, ``flange_b``.  ``m * der(v) = flange_a.f + flange_b.f``:
    a positive force on either flange accelerates the mass in +x.
    """

    m = Parameter(1.0, "kg", "mass", min=0.0, min_open=True, law=True)
    v = Variable("m/s", "velocity", priority=2)

    def equations(self):
        return [self.v - der(self.s),
                self.m * der(self.v) - (self.flange_a.f + self.flange_b.f)]


class Rod(PartialRigid):
    """Massless rigid rod of length ``L`` [m]: ``flange_b.s - flange_a.s = L`` and
    ``flange_a.f + flange_b.f = 0`` (Modelica's Rod).  Ports: ``flange_a``, ``flange_b``.
    """

    def equations(self):
        return [self.flange_a.f + self.flange_b.f]
