"""Lever: massless ideal lever that can join two axes."""

from ..errors import ParameterError
from .base import Parameter, Port
from .ports import Flange, PartialTwoFlanges


class Lever(PartialTwoFlanges):
    """Massless ideal lever of ratio ``lam``.

    The output displacement relative to its support is ``lam`` times the input
    displacement relative to its support::

        flange_b.s - support_b.s = lam * (flange_a.s - support_a.s)

    Forces follow from the power balance (no energy stored or lost):
    ``flange_a.f = -lam * flange_b.f``; each support takes the reaction of its
    own axis, ``support_a.f = -flange_a.f`` and ``support_b.f = -flange_b.f``.
    The two sides may lie on different axes (x and z in the paper's Fig. 1).

    Parameters
    ----------
    lam : float
        Lever ratio [-], nonzero (negative reverses the direction).

    Ports: ``flange_a`` (input), ``flange_b`` (output), ``support_a``,
    ``support_b`` (connect both, e.g. to a :class:`Fixed` or a drive).
    """

    lam = Parameter(1.0, "1", "lever ratio output/input")
    support_a = Port(Flange, "support (pivot) of the input side")
    support_b = Port(Flange, "support (pivot) of the output side")

    def validate(self, value):
        if value("lam") == 0.0:
            raise ParameterError(f"{self.describe()}: parameter lam = 0 is not valid; "
                                 "the lever ratio must be nonzero")

    def equations(self):
        a, b, sa, sb = self.flange_a, self.flange_b, self.support_a, self.support_b
        return [
            (b.s - sb.s) - self.lam * (a.s - sa.s),
            a.f + self.lam * b.f,
            sa.f + a.f,
            sb.f + b.f,
        ]
