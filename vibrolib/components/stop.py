"""MassWithStopAndFriction: a sliding mass with Stribeck friction and two hard stops."""

from __future__ import annotations

import sympy as sp

from ..errors import InitializationError, ParameterError
from .base import FALLING, RISING, Guard, Mode, Parameter, Variable, der
from .ports import PartialRigid


class MassWithStopAndFriction(PartialRigid):
    """A mass of length ``L`` sliding on a fixed support with Stribeck friction,
    between hard stops at ``smin`` (its left end) and ``smax`` (its right end);
    Modelica's Translational.Components.MassWithStopAndFriction.

    ``s`` [m] is the centre (``flange_a.s = s - L/2``, ``flange_b.s = s + L/2``),
    ``v`` [m/s] its velocity, ``a`` [m/s2] its acceleration, and ``f`` [N] the
    force of the support on the mass, positive against +x motion:
    ``m a = flange_a.f + flange_b.f - f``.  Sliding, ``f = F_prop v +
    sign(v) (F_Coulomb + F_Stribeck exp(-fexp |v|))``.  ``lossPower = f v`` [W]
    (without the kinetic energy a stop destroys at its instant).

    Modes
    -----
    stuck
        ``a = 0``; ``f`` is whatever holds the mass.  It breaks away when ``|f|``
        reaches ``f0_max = peak (F_Coulomb + F_Stribeck)`` (to ``slip_pos`` or
        ``slip_neg``).
    slip_pos, slip_neg
        The Stribeck law; back to ``stuck`` when ``v`` returns to zero (the mode
        fixed point then decides whether it sticks or slides back).  Reaching its
        stop (``s = smax - L/2`` sliding forward, ``s = smin + L/2`` backward),
        the mass stops dead: ``s`` is reset to the stop and ``v`` to 0 (a plastic
        impact, Modelica's ``reinit(s, ...)``, ``reinit(v, 0)``).
    stop_max, stop_min
        At a stop: ``a = 0`` and ``f`` takes the stop's reaction as well; the mass
        leaves only away from the stop, when the force pulling it away exceeds
        ``f0_max`` (Modelica's ``stopped`` with ``mode = Stuck``).

    Parameters
    ----------
    m : float
        Mass [kg], m > 0.
    L : float
        Length [m], L >= 0.
    smax, smin : float
        Right stop for the right end, left stop for the left end [m],
        smax - smin >= L.
    F_prop : float
        Viscous friction coefficient [N s/m], >= 0.
    F_Coulomb : float
        Coulomb friction force [N], >= 0.
    F_Stribeck : float
        Stribeck force at v = 0 above the Coulomb force [N], >= 0;
        F_Coulomb + F_Stribeck > 0.
    fexp : float
        Exponential decay of the Stribeck force [s/m], >= 0.
    peak : float
        Breakaway factor [-], >= 1: the mass starts to slide when the holding force
        exceeds ``peak (F_Coulomb + F_Stribeck)``; default 1.001 as Modelica's
        ``f0_max = 1.001 f0`` in this class.

    Unlike Modelica, vibrolib puts the mass exactly on each switch (stick, stop,
    breakaway) by root finding, so no ``v_small`` is needed.  Start it inside its
    stops: ``smin + L/2 <= s <= smax - L/2``, not moving into a stop it rests at.
    """

    modelica_hint = ("Modelica's MassWithStopAndFriction(m, L, smax, smin, F_prop, "
                     "F_Coulomb, F_Stribeck, fexp) has the same names here")

    m = Parameter(1.0, "kg", "mass", min=0.0, min_open=True, law=True)
    smax = Parameter(25.0, "m", "right stop for the right end of the mass", law=True)
    smin = Parameter(-25.0, "m", "left stop for the left end of the mass", law=True)
    F_prop = Parameter(1.0, "N s/m", "velocity dependent friction", min=0.0, law=True)
    F_Coulomb = Parameter(5.0, "N", "Coulomb friction force", min=0.0, law=True)
    F_Stribeck = Parameter(10.0, "N", "Stribeck effect", min=0.0, law=True)
    fexp = Parameter(2.0, "s/m", "exponential decay of the Stribeck effect", min=0.0,
                     law=True)
    peak = Parameter(1.001, "", "breakaway force / (F_Coulomb + F_Stribeck)", min=1.0)
    v = Variable("m/s", "velocity der(s)", priority=2)
    a = Variable("m/s2", "acceleration der(v)")
    f = Variable("N", "friction force of the support, positive against +x motion")
    lossPower = Variable("W", "power dissipated by friction f v", output=True)

    def validate(self, value):
        if value("smax") - value("smin") < value("L"):
            raise ParameterError(
                f"{self.describe()}: the stops smin = {value('smin'):g} m and smax = "
                f"{value('smax'):g} m are closer than the length L = {value('L'):g} m; "
                "smax - smin must be >= L")
        if value("F_Coulomb") + value("F_Stribeck") <= 0:
            raise ParameterError(
                f"{self.describe()}: F_Coulomb + F_Stribeck = 0 N; the breakaway force "
                "must be > 0 (for a mass without dry friction use a Mass with "
                "KelvinVoigtContact stops)")

    def equations(self):
        return [self.v - der(self.s), self.a - der(self.v),
                self.m * self.a - (self.flange_a.f + self.flange_b.f - self.f),
                self.lossPower - self.f * self.v]

    def stops(self):
        """Positions of the centre at the right and the left stop [m]."""
        return self.smax - self.L / 2, self.smin + self.L / 2

    def sliding_force(self, speed):
        """``F_prop |v| + F_Coulomb + F_Stribeck exp(-fexp |v|)`` of the speed ``|v|``."""
        return self.F_prop * speed + self.F_Coulomb + self.F_Stribeck * sp.exp(-self.fexp
                                                                               * speed)

    def modes(self):
        v, f, s = self.v, self.f, self.s
        f0_max = self.peak * (self.F_Coulomb + self.F_Stribeck)
        right, left = self.stops()
        forward = Guard("breakaway", f - f0_max, RISING, "slip_pos")
        backward = Guard("breakaway_neg", f + f0_max, FALLING, "slip_neg")
        return {
            "stuck": Mode([self.a], [forward, backward]),
            "slip_pos": Mode([f - self.sliding_force(v)],
                             [Guard("stop", v, FALLING, "stuck"),
                              Guard("hit_max", s - right, RISING, "stop_max",
                                    reset={s: right, v: 0})]),
            "slip_neg": Mode([f + self.sliding_force(-v)],
                             [Guard("stop", v, RISING, "stuck"),
                              Guard("hit_min", s - left, FALLING, "stop_min",
                                    reset={s: left, v: 0})]),
            "stop_max": Mode([self.a], [backward]),
            "stop_min": Mode([self.a], [forward]),
        }

    default_mode = "stuck"

    def initial_mode(self, value):
        s, v = value(self.s), value(self.v)
        right, left = (value(e) for e in self.stops())
        if s > right or s < left or (s == right and v > 0) or (s == left and v < 0):
            raise InitializationError(
                f"{self.describe()}: starts at s = {s:g} m, v = {v:g} m/s, outside its "
                f"stops or moving into one; valid: {left:g} <= s <= {right:g} m "
                "(smin + L/2 <= s <= smax - L/2), with v <= 0 at the right stop and "
                "v >= 0 at the left one")
        if v > 0:
            return "slip_pos"
        if v < 0:
            return "slip_neg"
        if s == right:
            return "stop_max"
        if s == left:
            return "stop_min"
        return "stuck"
