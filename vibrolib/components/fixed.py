"""Fixed: a flange held at a constant position (the rock, the ground)."""

from .base import Parameter
from .ports import PartialOneFlange


class Fixed(PartialOneFlange):
    """Flange fixed at ``s0``.

    Parameters
    ----------
    s0 : float
        Position of the flange [m].

    Ports: ``flange``.  The flange takes whatever force holds it in place.
    """

    s0 = Parameter(0.0, "m", "fixed position")

    def equations(self):
        return [self.flange.s - self.s0]
