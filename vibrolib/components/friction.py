"""DryFriction: stick-slip friction between two flanges."""

from __future__ import annotations

import sympy as sp

from ..errors import ParameterError
from .base import FALLING, RISING, Guard, Mode, Option, Parameter, Variable, der
from .ports import PartialTwoFlanges


class DryFriction(PartialTwoFlanges):
    """Dry friction of a body (``flange_a``) on a support (``flange_b``).

    ``s = flange_a.s - flange_b.s`` [m] is the sliding displacement, ``v`` [m/s]
    its rate and ``f`` [N] the friction force resisting +x sliding
    (``flange_a.f = f``, ``flange_b.f = -f``).

    Modes
    -----
    stuck
        Zero relative *acceleration* (``der(v) = 0``), not zero velocity, so the
        velocity stays a state; the force is whatever holds the body.  Leaves
        when ``f`` reaches ``Fs`` (to ``slip_pos``) or ``-Fs`` (to ``slip_neg``).
    slip_pos, slip_neg
        ``f = +-Fkin(|v|)``; back to ``stuck`` when ``v`` returns to zero (the
        mode fixed point then decides whether it sticks or slips back).

    The sliding force is ``Fkin = Fk`` (``law="coulomb"``) or falls with speed,
    ``Fkin = Fk + (Fs - Fk) exp(-|v| / v_s)`` (``law="exponential"``, default).

    Parameters
    ----------
    Fs : float
        Static (breakaway) friction force [N], Fs > 0.
    Fk : float
        Kinetic friction force [N], 0 <= Fk <= Fs.
    v_s : float
        Velocity scale of the falling characteristic [m/s], v_s > 0.
    """

    Fs = Parameter(1.0, "N", "static friction force", min=0.0, min_open=True,
                   law=True)
    Fk = Parameter(0.8, "N", "kinetic friction force", min=0.0, law=True)
    v_s = Parameter(0.01, "m/s", "velocity scale of the falling characteristic",
                    min=0.0, min_open=True, law=True)
    law = Option("exponential", "sliding force law", choices=("exponential", "coulomb"))
    s = Variable("m", "sliding displacement flange_a.s - flange_b.s")
    v = Variable("m/s", "sliding velocity der(s)")
    f = Variable("N", "friction force resisting +x sliding")

    @classmethod
    def from_coefficients(cls, name, mu_s, mu_k, normal_force, **values):
        """Friction forces from coefficients and a normal force [N]: Fs = mu_s N, Fk = mu_k N."""
        for label, mu in (("mu_s", mu_s), ("mu_k", mu_k), ("normal_force", normal_force)):
            if not (isinstance(mu, (int, float)) and mu > 0):
                raise ParameterError(f"DryFriction '{name}': {label} = {mu!r} must be a "
                                     "positive number")
        return cls(name, Fs=mu_s * normal_force, Fk=mu_k * normal_force, **values)

    def law_parameters(self):
        needed = ["Fs", "Fk"]
        return needed + ["v_s"] if self.law == "exponential" else needed

    def validate(self, value):
        if value("Fk") > value("Fs"):
            raise ParameterError(f"{self.describe()}: parameter Fk = {value('Fk'):g} N exceeds "
                                 f"Fs = {value('Fs'):g} N; the kinetic force must be <= the "
                                 "static force")

    def sliding_force(self, speed):
        """``Fkin(|v|)`` as an expression of the speed ``|v|``."""
        if self.law == "coulomb":
            return self.Fk + 0 * speed
        return self.Fk + (self.Fs - self.Fk) * sp.exp(-speed / self.v_s)

    def equations(self):
        return [self.s - (self.flange_a.s - self.flange_b.s), self.v - der(self.s),
                self.flange_a.f - self.f, self.flange_b.f + self.f]

    def modes(self):
        return {
            "stuck": Mode([der(self.v)],
                          [Guard("breakaway", self.f - self.Fs, RISING, "slip_pos"),
                           Guard("breakaway_neg", self.f + self.Fs, FALLING, "slip_neg")]),
            "slip_pos": Mode([self.f - self.sliding_force(self.v)],
                             [Guard("stop", self.v, FALLING, "stuck")]),
            "slip_neg": Mode([self.f + self.sliding_force(-self.v)],
                             [Guard("stop", self.v, RISING, "stuck")]),
        }

    def initial_mode(self, value):
        v = value(self.v)
        if v > 0:
            return "slip_pos"
        if v < 0:
            return "slip_neg"
        return "stuck"

    def singular_hint(self, mode):
        return ("a prescribed motion drives the friction element directly: the network "
                "is singular when it sticks (its force is undetermined); put a compliant "
                "element (Spring) between the drive and the friction element")
