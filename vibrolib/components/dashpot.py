"""Dashpot: linear viscous damper."""

from .base import Parameter
from .ports import PartialCompliantWithVelocity


class Dashpot(PartialCompliantWithVelocity):
    """Linear damper ``f = c * v_rel``.

    Parameters
    ----------
    c : float
        Damping coefficient [N s/m], c >= 0.

    Ports: ``flange_a``, ``flange_b``.  Extending (``v_rel > 0``) it resists
    with tension ``f > 0``.
    """

    modelica_hint = "Modelica's Damper(d=damping) is Dashpot(c=...) here"

    c = Parameter(1.0, "N s/m", "damping coefficient", min=0.0, law=True)

    def equations(self):
        return [self.f - self.c * self.v_rel]
