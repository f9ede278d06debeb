"""Spring: linear massless spring."""

from .base import Parameter
from .ports import PartialCompliant


class Spring(PartialCompliant):
    """Linear spring ``f = k * (s_rel - s_rel0)``.

    Parameters
    ----------
    k : float
        Stiffness [N/m], k >= 0.
    s_rel0 : float
        Unstretched length [m].

    Ports: ``flange_a``, ``flange_b``.  Stretched (``s_rel > s_rel0``) it pulls
    its two ends together (``f > 0``).
    """

    modelica_hint = "Modelica's Spring(c=stiffness) is Spring(k=...) here"

    k = Parameter(1.0, "N/m", "stiffness", min=0.0, law=True)
    s_rel0 = Parameter(0.0, "m", "unstretched length")

    def equations(self):
        return [self.f - self.k * (self.s_rel - self.s_rel0)]
