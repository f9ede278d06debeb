"""SpringDamper: spring and dashpot in parallel (a Kelvin-Voigt element)."""

from .base import Parameter
from .ports import PartialCompliantWithVelocity


class SpringDamper(PartialCompliantWithVelocity):
    """Linear spring parallel to a linear dashpot: ``f = k (s_rel - s_rel0) + c v_rel``.

    Parameters
    ----------
    k : float
        Stiffness [N/m], k >= 0.
    c : float
        Damping coefficient [N s/m], c >= 0.
    s_rel0 : float
        Unstretched length [m].

    Ports: ``flange_a``, ``flange_b``.  Tension positive, as for :class:`Spring`.
    """

    modelica_hint = ("Modelica's SpringDamper(c=stiffness, d=damping) is "
                     "SpringDamper(k=..., c=...) here")

    k = Parameter(1.0, "N/m", "stiffness", min=0.0, law=True)
    c = Parameter(1.0, "N s/m", "damping coefficient", min=0.0, law=True)
    s_rel0 = Parameter(0.0, "m", "unstretched length")

    def equations(self):
        return [self.f - self.k * (self.s_rel - self.s_rel0) - self.c * self.v_rel]
