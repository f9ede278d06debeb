"""Prescribed motion: a flange moved by an acceleration, a speed or a position signal.

The signals are expressions of time, parameters and variables (for example the
output ``y`` of a :mod:`~vibrolib.components.signals` source, or ``vibrolib.t``).
Each source is ideal: it takes whatever force the motion needs (``flange.f``),
as Modelica's Translational.Sources.Accelerate, Speed, Position and Move do
(with their support fixed).
"""

from __future__ import annotations

from .base import Variable, check_expression, der, time_derivative
from .signals import expand_signals
from .ports import PartialOneFlange


class Accelerate(PartialOneFlange):
    """The flange moves with the acceleration ``a_ref`` [m/s2] (an expression).

    ``s`` [m] and ``v`` [m/s] are states integrated from it: give their start
    values with ``init={"acc.s": ..., "acc.v": ...}`` (default 0, as Modelica's
    ``s(start=0, fixed=true)``, ``v(start=0, fixed=true)``).
    Ports: ``flange``.
    """

    s = Variable("m", "position of the flange", priority=3)
    v = Variable("m/s", "velocity of the flange", priority=3)
    a = Variable("m/s2", "acceleration of the flange")

    def __init__(self, name: str, a_ref=0, **values):
        super().__init__(name, **values)
        self.a_ref = check_expression(a_ref, f"{self.describe()}: a_ref")

    def equations(self):
        return [self.flange.s - self.s, self.v - der(self.s), self.a - der(self.v),
                self.a - self.a_ref]


class Speed(PartialOneFlange):
    """The flange moves with the speed ``v_ref`` [m/s] (an expression, treated exactly:
    Modelica's Speed with ``exact=true``).

    ``s`` [m] is a state integrated from it (start value by ``init``, default 0);
    ``a`` [m/s2] is the derivative of ``v_ref`` (zero for a piecewise-constant
    signal between its events).  Ports: ``flange``.
    """

    s = Variable("m", "position of the flange", priority=3)
    v = Variable("m/s", "velocity of the flange")
    a = Variable("m/s2", "acceleration of the flange")

    def __init__(self, name: str, v_ref=0, **values):
        super().__init__(name, **values)
        self.v_ref = check_expression(v_ref, f"{self.describe()}: v_ref")

    def equations(self):
        return [self.flange.s - self.s, self.v - der(self.s), self.v - self.v_ref,
                self.a - time_derivative(expand_signals(self.v_ref))]


class Move(PartialOneFlange):
    """The flange follows the position ``s_ref`` [m] (an expression of time): its
    velocity and acceleration are the analytic derivatives (Modelica's Move with
    consistent ``u = {s, v, a}``; :class:`~vibrolib.components.sources.PrescribedPosition`
    is the same without the named ``v`` and ``a``).  Ports: ``flange``.
    """

    s = Variable("m", "position of the flange")
    v = Variable("m/s", "velocity of the flange")
    a = Variable("m/s2", "acceleration of the flange")

    def __init__(self, name: str, s_ref=0, **values):
        super().__init__(name, **values)
        self.s_ref = check_expression(s_ref, f"{self.describe()}: s_ref")

    def equations(self):
        s_ref = expand_signals(self.s_ref)
        v_ref = time_derivative(s_ref)
        return [self.flange.s - self.s, self.s - s_ref, self.v - v_ref,
                self.a - time_derivative(v_ref)]
