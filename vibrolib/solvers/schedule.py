"""The time schedule of a run: the instants of the components' time events.

A time event (a blow, a pulse edge, a breakpoint of a table) is declared by its
component as a start time, an optional period and count; its numbers come from
the model at run time (``Model.time_event_numbers``), so one compiled model
serves every parameter value.
"""

from __future__ import annotations

import math

from ..errors import ParameterError


def rounding(t: float) -> float:
    """Rounding tolerance of an instant: two instants closer than this are one."""
    return 1e-13 * max(1.0, abs(t))


class TimeSchedule:
    """Instants ``start + k * period`` of one time event (``count`` of them, or
    without end; a single instant without a period)."""

    def __init__(self, index, p, model, t_start):
        self.index = index
        self.comp, self.event = model.flat.time_events[index]
        comp, event = self.comp, self.event
        self.start, self.period, _ = model.time_event_numbers(index, p)
        if self.period is not None and not self.period > 0:
            raise ParameterError(f"{comp.describe()}: time event '{event.name}' has period "
                                 f"{self.period:g} s; it must be > 0")
        self.k = 0
        if self.period is not None and self.start < t_start:
            self.k = int(math.ceil((t_start - self.start) / self.period - 1e-12))
        self.count = event.count

    def next_time(self) -> float:
        """The next instant of this event (inf when there is none)."""
        if self.count is not None and self.k >= self.count:
            return math.inf
        if self.period is None:
            return self.start if self.k == 0 else math.inf
        return self.start + self.k * self.period

    def advance(self) -> None:
        """The next instant has happened."""
        self.k += 1


def schedules_of(model, p, t_start) -> list[TimeSchedule]:
    """One schedule per time event of ``model``."""
    return [TimeSchedule(i, p, model, t_start) for i in range(len(model.flat.time_events))]


def next_stop(schedules, t_end) -> float:
    """The next time-event instant before ``t_end`` (inf if none: an instant within
    rounding of ``t_end`` is ``t_end``)."""
    t_next = min(s.next_time() for s in schedules) if schedules else math.inf
    return math.inf if t_next >= t_end - rounding(t_end) else t_next


def due(schedules, t) -> list[TimeSchedule]:
    """The schedules whose next instant is ``t`` (within rounding)."""
    return [s for s in schedules if s.next_time() <= t + rounding(t)]
