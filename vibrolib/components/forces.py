"""Speed-dependent forces on one flange (support fixed), after Modelica's
Translational.Sources: linear and quadratic in speed, a regularised Coulomb force
(SignForce) and an eddy-current brake with its heat output.

Sign convention as for every force source: ``F`` [N] is the force pushing the
flange in +x (``flange.f = -F``); a braking force has ``F`` opposite to the
velocity ``v = der(flange.s)`` [m/s].
"""

from __future__ import annotations

import sympy as sp

from .base import FALLING, RISING, Guard, Mode, Option, Parameter, Variable, der
from .ports import PartialOneFlange


class _SpeedForce(PartialOneFlange):
    v = Variable("m/s", "velocity of the flange der(flange.s)")
    F = Variable("N", "force on the flange, positive in +x")

    def law(self):
        raise NotImplementedError

    def equations(self):
        law = self.law()            # None: the law is per mode
        return [self.v - der(self.flange.s), self.flange.f + self.F] \
            + ([] if law is None else [self.F - law])


class LinearSpeedDependentForce(_SpeedForce):
    """``F = f_nominal |v| / v_nominal`` (``force_direction=True``: the same direction
    both ways) or ``F = f_nominal v / v_nominal`` (``False``).  A negative
    ``f_nominal`` is a load (Modelica's LinearSpeedDependentForce).

    Parameters: ``f_nominal`` [N], ``v_nominal`` [m/s] > 0.
    """

    f_nominal = Parameter(1.0, "N", "force at v_nominal (negative: a load)", law=True)
    v_nominal = Parameter(1.0, "m/s", "nominal speed", min=0.0, min_open=True, law=True)
    force_direction = Option(True, "the same direction of force both ways")

    def law(self):
        ratio = self.v / self.v_nominal
        return self.f_nominal * (sp.Abs(ratio) if self.force_direction else ratio)


class QuadraticSpeedDependentForce(_SpeedForce):
    """``F = f_nominal (v / v_nominal)^2`` (``force_direction=True``) or
    ``F = f_nominal v |v| / v_nominal^2`` (``False``: it changes sign with v).

    Parameters: ``f_nominal`` [N] (negative: a load), ``v_nominal`` [m/s] > 0.
    """

    f_nominal = Parameter(1.0, "N", "force at v_nominal (negative: a load)", law=True)
    v_nominal = Parameter(1.0, "m/s", "nominal speed", min=0.0, min_open=True, law=True)
    force_direction = Option(True, "the same direction of force both ways")

    def law(self):
        ratio = self.v / self.v_nominal
        return self.f_nominal * (ratio ** 2 if self.force_direction else ratio * sp.Abs(ratio))


class SignForce(_SpeedForce):
    """Regularised Coulomb force ``F = f_nominal sgn_reg(v)``: ``f_nominal`` < 0 brakes
    both ways (a Coulomb friction ``|f_nominal|``), > 0 drives (Modelica's SignForce).

    ``reg`` selects the regularisation of the sign below ``v0``:

    ``"exp"`` (Modelica's default)
        ``2 / (1 + exp(-v / (0.01 v0))) - 1`` = ``tanh(v / (0.02 v0))``.
    ``"tanh"``
        ``tanh(v / v0)``.
    ``"linear"``
        ``v / v0`` for ``|v| < v0``, ``sign(v)`` beyond; the corners are mode
        switches (``ramp``, ``pos``, ``neg``), located exactly.

    Parameters: ``f_nominal`` [N], ``v0`` [m/s] > 0.  ``gain``: an expression
    multiplying ``f_nominal`` (default 1), e.g. ``cos(atan(slope.y))`` for the
    rolling resistance of a wheel on a slope given by a signal.
    """

    f_nominal = Parameter(1.0, "N", "force (negative: braking both ways)", law=True)
    v0 = Parameter(0.1, "m/s", "regularisation speed", min=0.0, min_open=True, law=True)
    reg = Option("exp", "regularisation", choices=("exp", "tanh", "linear"))

    def __init__(self, name: str, gain=1, **values):
        from .base import check_expression
        self.gain = check_expression(gain, f"SignForce '{name}': gain")
        super().__init__(name, **values)

    def law(self):
        fn = self.f_nominal * self.gain
        if self.reg == "exp":
            return fn * sp.tanh(self.v / (sp.Rational(1, 50) * self.v0))
        if self.reg == "tanh":
            return fn * sp.tanh(self.v / self.v0)
        return None

    def modes(self):
        if self.reg != "linear":
            return None
        fn, v, v0 = self.f_nominal * self.gain, self.v, self.v0
        return {
            "ramp": Mode([self.F - fn * v / v0],
                         [Guard("saturate", v - v0, RISING, "pos"),
                          Guard("saturate_neg", v + v0, FALLING, "neg")]),
            "pos": Mode([self.F - fn], [Guard("enter", v - v0, FALLING, "ramp")]),
            "neg": Mode([self.F + fn], [Guard("enter", v + v0, RISING, "ramp")]),
        }

    def initial_mode(self, value):
        v, v0 = value(self.v), value(self.v0)
        return "pos" if v > v0 else "neg" if v < -v0 else "ramp"


class EddyCurrentForce(_SpeedForce):
    """Eddy-current brake: ``F = -2 f_nominal e^2 r / (1 + r^2)``,
    ``r = v / (v_nominal (1 + alpha (T - T_ref)))`` (maximum braking force
    ``f_nominal e^2`` at ``r = 1``), and the heat it makes, ``lossPower = -F v >= 0``
    [W] (Modelica's EddyCurrentForce).

    Parameters: ``f_nominal`` [N] > 0, ``v_nominal`` [m/s] > 0 (at ``T_ref``),
    ``alpha`` [1/K] temperature coefficient of the fin's resistance (default 0),
    ``T_ref`` [K] (default 293.15), ``C_th`` [J/K] heat capacity of the fin (used
    with ``thermal=True``).  ``excitation``: an expression (a number, a signal's
    ``y``; default 1).  Option ``thermal``: ``False`` (default) keeps the fin at
    ``T = T_ref``; ``True`` heats it, ``C_th der(T) = lossPower`` (Modelica's heat
    port connected to a HeatCapacitor), ``T`` [K] a state starting at ``T_ref``
    unless ``init`` says otherwise.
    """

    f_nominal = Parameter(1.0, "N", "maximum braking force", min=0.0, min_open=True,
                          law=True)
    v_nominal = Parameter(1.0, "m/s", "speed of the maximum force at T_ref", min=0.0,
                          min_open=True, law=True)
    alpha = Parameter(0.0, "1/K", "temperature coefficient of the resistance")
    T_ref = Parameter(293.15, "K", "reference temperature", min=0.0, min_open=True)
    C_th = Parameter(1.0, "J/K", "heat capacity of the fin (thermal=True)", min=0.0,
                     min_open=True)
    thermal = Option(False, "heat the fin with the loss power")
    lossPower = Variable("W", "heat flow generated, -F v", output=True)
    T = Variable("K", "temperature of the fin", start=293.15, priority=1)

    def __init__(self, name: str, excitation=1, **values):
        from .base import check_expression
        super().__init__(name, **values)
        self.excitation = check_expression(excitation, f"{self.describe()}: excitation")

    def law(self):
        r = self.v / (self.v_nominal * (1 + self.alpha * (self.T - self.T_ref)))
        return -2 * self.f_nominal * self.excitation ** 2 * r / (1 + r ** 2)

    def equations(self):
        heat = [self.C_th * der(self.T) - self.lossPower] if self.thermal \
            else [self.T - self.T_ref]
        return [self.lossPower + self.F * self.v] + heat


class InverseSpeedDependentForce(_SpeedForce):
    """Force inversely proportional to speed (Modelica's InverseSpeedDependentForce):
    for ``|v| >= v0``, ``F = f_nominal v_nominal / |v|`` (``force_direction=True``) or
    ``f_nominal v_nominal / v`` (``False``); below ``v0`` regularised as Modelica
    does, ``F = f_nominal v_nominal / v0`` or ``F = f_nominal v / v0`` (the latter
    jumps at ``|v| = v0`` unless ``v_nominal = v0``, as in Modelica).  The switches
    at ``|v| = v0`` are mode changes (``low``, ``pos``, ``neg``), located exactly.

    Parameters: ``f_nominal`` [N] (negative: a load), ``v_nominal`` [m/s] > 0,
    ``v0`` [m/s] > 0.
    """

    f_nominal = Parameter(1.0, "N", "force at v_nominal (negative: a load)", law=True)
    v_nominal = Parameter(1.0, "m/s", "nominal speed", min=0.0, min_open=True, law=True)
    v0 = Parameter(0.1, "m/s", "regularisation speed", min=0.0, min_open=True, law=True)
    force_direction = Option(True, "the same direction of force both ways")

    def law(self):
        return None

    def modes(self):
        fn, vn, v, v0 = self.f_nominal, self.v_nominal, self.v, self.v0
        same = self.force_direction
        return {
            "low": Mode([self.F - (fn * vn / v0 if same else fn * v / v0)],
                        [Guard("fast", v - v0, RISING, "pos"),
                         Guard("fast_neg", v + v0, FALLING, "neg")]),
            "pos": Mode([self.F - fn * vn / v], [Guard("slow", v - v0, FALLING, "low")]),
            "neg": Mode([self.F - (-fn * vn / v if same else fn * vn / v)],
                        [Guard("slow", v + v0, RISING, "low")]),
        }

    def initial_mode(self, value):
        v, v0 = value(self.v), value(self.v0)
        return "pos" if v >= v0 else "neg" if v <= -v0 else "low"
