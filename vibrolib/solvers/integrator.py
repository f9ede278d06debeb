"""The integrator interface: what the hybrid loop asks of an integrator.

The hybrid loop (:mod:`vibrolib.solvers.hybrid`) owns everything discrete:
time events, guards and their restart offsets, mode switches, resets,
impulses, re-initialisation, output instants and diagnostics.  An integrator
owns one thing: advancing the continuous state of **one compiled mode** from a
consistent state, and reporting the first root of that mode's guards.

An integrator class is constructed once per (run, mode) and restarted at every
event::

    solver = cls(mode, p, rtol, atol, linear_solver, max_step, first_step=0.0)
    solver.offsets[:] = offsets      # guard shifts at the restart (see hybrid.py)
    solver.start(t, y, yp)           # a consistent state of ``mode``
    r = solver.step(t_stop)          # one step (or more); never past t_stop
    r = solver.advance(t_out, t_stop, max_steps)   # optional (``advances``): up to
                                     # t_out, or an earlier root or stop
    T, Y, YP, r, exc = solver.record(t_stop, max_steps, t_end)  # optional (``records_steps``):
                                     # several steps, each kept (no output grid)
    r.t, r.y, r.yp, r.status         # status: SUCCESS, TSTOP_RETURN, ROOT_RETURN or < 0
    solver.root_flags(r)             # after ROOT_RETURN: one entry per root function
    solver.interpolate(t)            # the state at t inside the last advance
    solver.interpolate_many(times)   # (ys, yps) at several such instants

``root_flags`` returns one entry per root function: first the mode's guards
(``mode.guards``, nonzero where that guard fired), then optional extra roots
(IDA's guard extrema, ``mode.rate_index``), which only ask the loop to check
for a crossing that returned within one step.  An integrator that isolates
every crossing itself (the exact solver) reports guard entries only.

Register a new integrator with :func:`register`; ``simulate(..., solver=NAME)``
then uses it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import initialization

SUCCESS, TSTOP_RETURN, ROOT_RETURN = 0, 1, 2
ADVANCE_LIMIT = 3
"""Status of an ``advance`` that returned after its allowance of internal steps,
at the end of the last one: not a failure (the loop checks its budgets, then
calls again)."""


@dataclass
class StepResult:
    """What :meth:`Integrator.step` and :meth:`Integrator.interpolate` return."""

    t: float
    y: np.ndarray
    yp: np.ndarray
    status: int = SUCCESS
    message: str = ""
    roots: np.ndarray | None = None


class Integrator:
    """Base class of the integrators (see the module docstring for the contract).

    Attributes every integrator keeps: ``mode`` (the compiled mode), ``offsets``
    (guard shifts, set by the loop before ``start``), ``nres``/``njac``
    (function evaluations, for the statistics), ``first_step_retries`` (how
    often the loop restarted it with a smaller first step) and
    ``nonfinite_guard_t`` (the time a guard evaluated to NaN, or ``None``).
    """

    name = "integrator"
    #: how failure messages name it ("IDA failed at t = ...")
    label = "the integrator"
    #: whether the loop must look for crossings that return within one step
    #: (IDA checks guard signs only at step ends; an exact solver does not need it)
    needs_extremum_check = True
    #: whether a root's state is off the guard's surface by the integration error,
    #: so that the loop projects it onto the surface (IDA: yes; exact roots: no)
    needs_projection = True
    #: whether ``interpolate`` is valid behind a root just returned (IDA's is not:
    #: the loop then recomputes those output instants with a second instance)
    interpolates_behind_root = False

    @classmethod
    def check_model(cls, model) -> None:
        """Refuse, before a run, a model this integrator cannot integrate (raise
        :class:`~vibrolib.errors.ParameterError` naming the equation)."""

    @staticmethod
    def reinitialize(mode, t, y, yp, p, rtol, atol):
        """Consistent ``(y, y')`` of ``mode`` with its differential variables held
        (after an event); an integrator may solve it exactly for its modes."""
        return initialization.reinitialize(mode, t, y, yp, p, rtol, atol)

    @staticmethod
    def impulse_jump(mode, t, y, yp, p, impulses):
        """Jump of the differential variables under impulses ``{input: I}``."""
        return initialization.impulse_jump(mode, t, y, yp, p, impulses)

    def __init__(self, mode, p, rtol, atol, linear_solver="auto", max_step=0.0,
                 first_step=0.0):
        self.mode = mode
        self.p = p
        self.offsets = np.zeros(len(mode.guards))
        self.nres = 0
        self.njac = 0
        self.first_step_retries = 0
        self.nonfinite_guard_t = None
        self.counted_steps = 0        # steps already added to the run's statistics

    #: whether :meth:`interpolate` is valid anywhere inside the last advance
    dense_output = True
    #: whether :meth:`advance` integrates up to an output instant in one call (the
    #: loop then calls it instead of :meth:`step` on an output grid)
    advances = False
    #: whether :meth:`start` uses its ``scale`` argument (the loop gathers it only then)
    uses_scale = True
    #: whether :meth:`record` takes several steps per call, keeping each (the loop
    #: then calls it instead of :meth:`step` when every step is stored)
    records_steps = False
    #: whether the integrator returns (a root return with no guard flagged) where a
    #: guard shifted by ``offsets`` leaves its band on the non-firing side; the loop
    #: then advances while shifts are live instead of stepping
    reports_release = False

    @property
    def steps(self) -> int:
        """Internal steps taken so far by this instance (0 for a step-free solver)."""
        return 0

    def start(self, t0, y0, yp0, scale=None):
        """Restart at a consistent state; ``scale`` is the largest |y| seen so far
        per unknown (for tolerance floors), or ``None``."""
        raise NotImplementedError

    def step(self, tstop) -> StepResult:
        raise NotImplementedError

    def advance(self, tout, tstop, max_steps) -> StepResult:
        """Up to ``tout`` (never past ``tstop``) in as many internal steps as needed,
        at most ``max_steps`` (then status :data:`ADVANCE_LIMIT`); only where
        :attr:`advances` is true."""
        raise NotImplementedError

    def record(self, tstop, max_steps, t_end=None):
        """Up to ``max_steps`` steps towards ``tstop``, each step's end kept: ``(T, Y,
        YP, r, exc)``, the steps before the last (rows by step), the last call's
        result as :meth:`step` returns it, and an exception raised on the way (then
        ``r`` is ``None``); only where :attr:`records_steps` is true.  With the
        run's end ``t_end`` it may step through root returns the loop would dismiss
        (IDA: extremum roots of guards on their non-firing side)."""
        raise NotImplementedError

    def interpolate(self, t) -> StepResult:
        raise NotImplementedError

    def interpolate_many(self, times):
        """``(y, y')`` at several instants inside the last advance (rows by instant)."""
        rs = [self.interpolate(t) for t in times]
        return [r.y for r in rs], [r.yp for r in rs]

    def root_flags(self, r) -> np.ndarray:
        """Flags of the root functions for a ROOT_RETURN result ``r``."""
        if r.roots is None:
            return np.zeros(len(self.mode.guards))
        return np.asarray(r.roots)

    @staticmethod
    def describe_status(status: int, message: str = "") -> str:
        """A sentence for a negative status."""
        return message or f"the integrator failed (status {status})"


_REGISTRY: dict[str, type] = {}


def register(name: str, cls: type) -> None:
    """Make ``cls`` available as ``simulate(..., solver=name)``."""
    _REGISTRY[name] = cls


def integrator_class(name: str) -> type:
    """The integrator registered under ``name`` (KeyError if none)."""
    return _REGISTRY[name]


def names() -> tuple[str, ...]:
    """Names of the registered integrators."""
    return tuple(_REGISTRY)
