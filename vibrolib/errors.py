"""Exception types of vibrolib.

Every error a user can cause is a :class:`VibrolibError`; its message names the
component, port, parameter or equation at fault and says what would be valid.
Failures of a running simulation are :class:`SimulationError`; they carry the
partial :class:`~vibrolib.solvers.result.Result` computed up to the failure in
their ``result`` attribute, so that nothing computed is lost.
"""

from __future__ import annotations

import difflib


class VibrolibError(Exception):
    """Base class of every error raised by vibrolib on purpose."""


class DefaultParameterWarning(UserWarning):
    """A component's law parameter (stiffness, damping, mass, threshold) was not
    given and its default was used.  Pass the parameter to silence it; turn it into
    an error with ``warnings.simplefilter("error", vibrolib.DefaultParameterWarning)``
    (in tests: ``pytest -W error::vibrolib.DefaultParameterWarning``; the
    interpreter's own ``-W`` cannot name it, it runs before site-packages load)."""


class ParameterError(VibrolibError, ValueError):
    """A parameter or option has an unknown name or an invalid value."""


class PortError(VibrolibError, ValueError):
    """A port is connected wrongly (to itself, twice, or to an incompatible port)."""


class StructuralError(VibrolibError):
    """The network's equations are not a regular DAE (base class)."""


class UnderDeterminedError(StructuralError):
    """More unknowns than independent equations."""


class OverDeterminedError(StructuralError):
    """More equations than unknowns: redundant or conflicting constraints."""


class SingularError(StructuralError):
    """As many equations as unknowns, but no equation-to-variable assignment exists."""


class InitializationError(VibrolibError):
    """Consistent initial values cannot be found (over-specified or singular)."""


class SimulationError(VibrolibError):
    """A simulation failed or was interrupted; ``result`` holds what was computed."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


class ChatteringError(SimulationError):
    """Too many mode switches in too short a time (chattering or Zeno behaviour)."""


class BudgetExceededError(SimulationError):
    """A wall-clock or step budget ran out."""


class SimulationInterrupted(SimulationError):
    """The run was interrupted (Ctrl-C)."""


class PrecisionWarning(UserWarning):
    """A tolerance was raised to what double precision can deliver (see the message)."""


def did_you_mean(name: str, valid) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest valid name, or ``""``.

    A name that differs only in case (``K`` for ``k``) is matched first.
    """
    valid = list(valid)
    same_case = [v for v in valid if v.lower() == str(name).lower()]
    if same_case:
        return f" (did you mean '{same_case[0]}'?)"
    close = difflib.get_close_matches(str(name), valid, n=1, cutoff=0.6)
    if not close:
        lowered = {v.lower(): v for v in valid}
        close = [lowered[c] for c in difflib.get_close_matches(str(name).lower(), list(lowered),
                                                               n=1, cutoff=0.6)]
    return f" (did you mean '{close[0]}'?)" if close else ""
