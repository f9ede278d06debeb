"""Signal sources: Step, Ramp, Pulse and Table, outputs ``y`` for forces and drives.

A signal has no flange; its output variable ``y`` goes into any expression of a
source (``PrescribedForce("push", force=step.y)``, ``Accelerate("acc",
a_ref=table.y)``).  Its corners are time events (as the edges of
:class:`~vibrolib.components.sources.PulseTrain`): the solver stops exactly there
and restarts, so a kink or a jump is never smeared over a step.  Between events
each signal is a polynomial of time in parameters and piecewise-constant inputs,
so its derivatives are exact (:func:`expand_signals` gives that expression, used by
:class:`~vibrolib.components.motion.Speed` and ``Move``).

Parameter names follow Modelica.Blocks.Sources (``height``, ``offset``,
``startTime`` as ``start_time``, ``duration``, ``amplitude``, ``width`` [%],
``period``).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..errors import ParameterError
from .base import Component, Input, Option, Parameter, TimeEvent, Variable, VarSym, t


class Signal(Component):
    """Base of the signal sources: the output ``y`` equals :meth:`expression`."""

    y = Variable("", "output signal")

    def expression(self):
        """The output as an expression of time, parameters and inputs."""
        raise NotImplementedError

    def equations(self):
        return [self.y - self.expression()]


def expand_signals(expr):
    """``expr`` with every signal output ``y`` replaced by its expression of time."""
    expr = sp.sympify(expr)
    repl = {s: s.owner.expression() for s in expr.free_symbols
            if isinstance(s, VarSym) and isinstance(s.owner, Signal) and s is s.owner.y}
    return expr.xreplace(repl) if repl else expr


class Step(Signal):
    """``y = offset`` before ``start_time``, ``offset + height`` from it on."""

    height = Parameter(1.0, "", "height of the step")
    offset = Parameter(0.0, "", "value before the step")
    start_time = Parameter(0.0, "s", "instant of the step")
    on = Input(0.0, "1", "1 after the step")

    def expression(self):
        return self.offset + self.height * self.on

    def time_events(self):
        return [TimeEvent("step", start=self.start_time, set_inputs={self.on: 1.0})]


class Ramp(Signal):
    """``y`` rises linearly by ``height`` over ``duration`` from ``start_time``:
    ``offset`` before, ``offset + height`` after."""

    height = Parameter(1.0, "", "height of the ramp")
    duration = Parameter(1.0, "s", "duration of the ramp", min=0.0, min_open=True)
    offset = Parameter(0.0, "", "value before the ramp")
    start_time = Parameter(0.0, "s", "start of the ramp")
    rising = Input(0.0, "1", "1 during the ramp")
    done = Input(0.0, "1", "1 after the ramp")

    def expression(self):
        ramp = (t - self.start_time) / self.duration
        return self.offset + self.height * (self.rising * ramp + self.done)

    def time_events(self):
        return [TimeEvent("start", start=self.start_time, set_inputs={self.rising: 1.0}),
                TimeEvent("end", start=self.start_time + self.duration,
                          set_inputs={self.rising: 0.0, self.done: 1.0})]


class Pulse(Signal):
    """Rectangular pulses: ``offset + amplitude`` for ``start_time + n period <= t <
    start_time + n period + width/100 period`` (n = 0, 1, ...; ``count`` pulses, or
    endless), ``offset`` otherwise (Modelica.Blocks.Sources.Pulse)."""

    amplitude = Parameter(1.0, "", "amplitude of the pulses")
    width = Parameter(50.0, "%", "width of a pulse in % of the period", min=0.0, max=100.0,
                      min_open=True, max_open=True)
    period = Parameter(1.0, "s", "period", min=0.0, min_open=True)
    offset = Parameter(0.0, "", "value between the pulses")
    start_time = Parameter(0.0, "s", "start of the first pulse")
    count = Option(None, "number of pulses (None: endless)")
    on = Input(0.0, "1", "1 while a pulse is on")

    def expression(self):
        return self.offset + self.amplitude * self.on

    def time_events(self):
        return [TimeEvent("rise", start=self.start_time, period=self.period,
                          count=self.count, set_inputs={self.on: 1.0}),
                TimeEvent("fall", start=self.start_time + self.width / 100 * self.period,
                          period=self.period, count=self.count, set_inputs={self.on: 0.0})]


class Table(Signal):
    """Linear interpolation in a table of ``(t_i, y_i)`` points; the breakpoints are
    time events.

    Parameters
    ----------
    table : sequence of (t, y)
        At least two points, times increasing [s]; a time given twice is a jump
        (as in Modelica's CombiTimeTable).  Fixed at construction, not run-time
        parameters.
    extrapolation : {"hold", "linear"}
        Outside the table: hold the first/last value (default) or continue the
        first/last segment (Modelica's CombiTimeTable ``LastTwoPoints``).

    The run must start at or after ``t = 0`` with the table's state at ``t = 0``
    (the segment that holds there); later breakpoints switch the segment.
    """

    extrapolation = Option("hold", "outside the table", choices=("hold", "linear"))
    a = Input(0.0, "", "intercept of the current segment")
    b = Input(0.0, "1/s", "slope of the current segment")

    def __init__(self, name: str, table=None, **values):
        super().__init__(name, **values)
        try:
            arr = np.asarray(table, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros((0,))
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2 \
                or not np.all(np.isfinite(arr)):
            raise ParameterError(f"{self.describe()}: table must be a list of at least two "
                                 f"finite (t, y) points, got {table!r}")
        dt = np.diff(arr[:, 0])
        if np.any(dt < 0) or np.any((dt[1:] == 0) & (dt[:-1] == 0)) or dt[0] == 0 \
                or dt[-1] == 0:
            raise ParameterError(f"{self.describe()}: the times of the table must be "
                                 "increasing (a time given twice is a jump; not three times, "
                                 f"not at either end), got {list(arr[:, 0])}")
        self.table = arr
        self._segments = self._segment_list()
        a0, b0 = self._segment_at(0.0)
        self._inputs["a"].initial = a0
        self._inputs["b"].initial = b0

    def _segment_list(self):
        """(from time, intercept, slope) of each piece, the first from -inf."""
        T, Y = self.table[:, 0], self.table[:, 1]
        pieces = []
        for i in range(len(T) - 1):
            if T[i + 1] == T[i]:
                continue                      # a jump: the next piece starts there
            slope = (Y[i + 1] - Y[i]) / (T[i + 1] - T[i])
            pieces.append((T[i], Y[i] - slope * T[i], slope))
        if self.extrapolation == "hold":
            pieces.insert(0, (-math.inf, Y[0], 0.0))
            pieces.append((T[-1], Y[-1], 0.0))
        else:
            pieces[0] = (-math.inf,) + pieces[0][1:]
        return pieces

    def _segment_at(self, time):
        current = self._segments[0]
        for piece in self._segments:
            if piece[0] <= time:
                current = piece
        return current[1], current[2]

    def interpolate(self, time):
        """The output at ``time`` [s] (numpy), for references and plots."""
        time = np.asarray(time, float)
        out = np.interp(time, self.table[:, 0], self.table[:, 1])   # right-continuous
        for i in np.flatnonzero(np.diff(self.table[:, 0]) == 0):
            out = np.where(time == self.table[i, 0], self.table[i + 1, 1], out)
        if self.extrapolation == "linear":
            for (t0, a, b), sel in ((self._segments[0], time < self.table[0, 0]),
                                    (self._segments[-1], time > self.table[-1, 0])):
                out = np.where(sel, a + b * time, out)
        return out

    def expression(self):
        return self.a + self.b * t

    def time_events(self):
        return [TimeEvent(f"breakpoint_{i}", start=float(t0),
                          set_inputs={self.a: float(a), self.b: float(b)})
                for i, (t0, a, b) in enumerate(self._segments) if t0 > 0]
