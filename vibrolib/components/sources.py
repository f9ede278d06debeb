"""Sources: drives and prescribed positions, and the force sources.

Every force source acts on its ``flange`` with the force ``F`` (positive in +x):
the flange equation is ``flange.f = -F`` (the reaction is taken by the ground).
"""

from __future__ import annotations

import sympy as sp

from ..errors import ParameterError
from .base import Input, Parameter, TimeEvent, check_expression, t
from .ports import PartialOneFlange


class ConstantVelocityDrive(PartialOneFlange):
    """Drive moving its flange at constant velocity: ``s = s0 + v * t``.

    Parameters
    ----------
    v : float
        Velocity [m/s].
    s0 : float
        Position at t = 0 [m].

    Ports: ``flange``.  It is not affected by what it drives.
    """

    v = Parameter(1.0, "m/s", "velocity")
    s0 = Parameter(0.0, "m", "position at t = 0")

    def equations(self):
        return [self.flange.s - (self.s0 + self.v * t)]


class PrescribedPosition(PartialOneFlange):
    """Flange position given by an expression of time, parameters and variables.

    ``PrescribedPosition("housing", position=plug.flange_a.s)`` makes the
    housing follow the plug (a sensor-to-source link).  Ports: ``flange``.
    """

    def __init__(self, name: str, position=0, **values):
        super().__init__(name, **values)
        self.position = check_expression(position, f"{self.describe()}: position")

    def equations(self):
        return [self.flange.s - self.position]


class PrescribedForce(PartialOneFlange):
    """Force on the flange given by an expression of time, parameters and variables.

    Ports: ``flange``.  A positive force pushes the flange in +x.
    """

    def __init__(self, name: str, force=0, **values):
        super().__init__(name, **values)
        self.force = check_expression(force, f"{self.describe()}: force")

    def equations(self):
        return [self.flange.f + self.force]


class Force(PartialOneFlange):
    """Constant force ``F`` [N] on the flange (e.g. the static thrust W)."""

    F = Parameter(0.0, "N", "force, positive in +x")

    def equations(self):
        return [self.flange.f + self.F]


class Sine(PartialOneFlange):
    """Harmonic force ``F0 * sin(2 pi f t + phase)``.

    Parameters: ``F0`` [N], ``f`` [Hz] (>= 0), ``phase`` [rad].
    """

    F0 = Parameter(1.0, "N", "amplitude")
    f = Parameter(1.0, "Hz", "frequency", min=0.0)
    phase = Parameter(0.0, "rad", "phase at t = 0")

    def equations(self):
        return [self.flange.f + self.F0 * sp.sin(2 * sp.pi * self.f * t + self.phase)]


class SweptSine(PartialOneFlange):
    """Linear sweep ``F0 * sin(2 pi (f0 t + rate t^2 / 2))``: frequency f0 + rate t.

    Parameters: ``F0`` [N], ``f0`` [Hz] start frequency, ``rate`` [Hz/s].
    """

    F0 = Parameter(1.0, "N", "amplitude")
    f0 = Parameter(0.0, "Hz", "frequency at t = 0", min=0.0)
    rate = Parameter(1.0, "Hz/s", "sweep rate")

    def equations(self):
        return [self.flange.f
                + self.F0 * sp.sin(2 * sp.pi * (self.f0 * t + self.rate * t ** 2 / 2))]

    def frequency(self, time):
        """Instantaneous frequency [Hz] at ``time`` (current parameter values)."""
        return self.value("f0") + self.value("rate") * time


class PulseTrain(PartialOneFlange):
    """Rectangular pulses: ``F0`` for ``n T + phase <= t < n T + phase + tau``, n = 1, 2, ...

    Parameters: ``F0`` [N], ``tau`` [s] pulse width (0 < tau < T), ``T`` [s]
    period, ``phase`` [s] shift of every pulse.  The edges are time events, hit
    exactly.
    """

    F0 = Parameter(1.0, "N", "pulse amplitude")
    tau = Parameter(0.002, "s", "pulse width", min=0.0, min_open=True)
    T = Parameter(0.1, "s", "period", min=0.0, min_open=True)
    phase = Parameter(0.0, "s", "shift of the pulse train", min=0.0)
    gate = Input(0.0, "1", "1 while a pulse is on")

    def validate(self, value):
        if value("tau") >= value("T"):
            raise ParameterError(
                f"{self.describe()}: parameter tau = {value('tau'):g} s must be shorter "
                f"than the period T = {value('T'):g} s")

    def equations(self):
        return [self.flange.f + self.F0 * self.gate]

    def time_events(self):
        return [TimeEvent("rise", start=self.T + self.phase, period=self.T,
                          set_inputs={self.gate: 1.0}),
                TimeEvent("fall", start=self.T + self.phase + self.tau, period=self.T,
                          set_inputs={self.gate: 0.0})]


class ImpulseTrain(PartialOneFlange):
    """Impulses ``I * sum_n delta(t - n T - phase)``, n = 1, 2, ...

    Each impulse is a jump of the velocities of whatever the flange drives
    (``I / m`` for a single mass; the equivalent mass through a lever), found
    from the network's momentum balance at the instant.  Parameters: ``I``
    [N s], ``T`` [s] period, ``phase`` [s].
    """

    I = Parameter(1.0, "N s", "impulse per blow")  # noqa: E741
    T = Parameter(0.1, "s", "period", min=0.0, min_open=True)
    phase = Parameter(0.0, "s", "shift of the impulse train", min=0.0)
    u = Input(0.0, "N", "impulsive force (zero between the blows)")

    def equations(self):
        return [self.flange.f + self.u]

    def time_events(self):
        return [TimeEvent("impulse", start=self.T + self.phase, period=self.T,
                          impulse={self.u: self.I})]
