"""Argument checks of :func:`~vibrolib.solvers.hybrid.simulate`.

Every argument is checked before anything is integrated, and a bad one is
refused with a :class:`~vibrolib.errors.ParameterError` that names it and says
what would be valid.  :class:`RunOptions` is what the loop then reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

DEFAULT_ATOL = 1e-10
"""Absolute tolerance of the unknowns an ``atol`` dict does not name."""


def number(name, value, positive=False, nonnegative=False, what=None) -> float:
    """``value`` as a finite float, or a ParameterError naming the argument."""
    need = what or ("a finite number > 0" if positive else "a finite number")
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{name} = {value!r} must be {need}")
    value = float(value)
    if not math.isfinite(value) or (positive and not value > 0):
        raise ParameterError(f"{name} = {value!r} must be {need}")
    if nonnegative and value < 0:
        raise ParameterError(f"{name} = {value:g} must be >= 0")
    return value


def integer(name, value) -> int:
    """``value`` as a whole number >= 1, or a ParameterError naming the argument."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(f"{name} = {value!r} must be a whole number >= 1")
    return int(value)


def absolute_tolerances(model, atol):
    """``atol`` as (default, {symbol: value}).

    A number applies to every unknown; a dict maps variable names to their own
    tolerance (the others get :data:`DEFAULT_ATOL`); an array is aligned with
    ``model.variable_names()``.
    """
    if isinstance(atol, dict):
        out = {}
        for name, value in atol.items():
            try:
                sym = model.flat.lookup(name)
            except ParameterError as exc:
                raise ParameterError(f"atol: {exc}") from None
            out[sym] = number(f"atol['{name}']", value, positive=True,
                              what="a positive number")
        return DEFAULT_ATOL, out
    if isinstance(atol, (list, tuple, np.ndarray)):
        arr = np.asarray(atol, dtype=float)
        names = model.variable_names()
        if arr.shape != (len(names),):
            raise ParameterError(f"atol as an array needs one value per variable of "
                                 f"model.variable_names() ({len(names)}), got shape "
                                 f"{arr.shape}; or give a dict {{name: atol}}")
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise ParameterError("atol: every entry must be a positive number")
        return DEFAULT_ATOL, {model.flat.lookup(n): float(v) for n, v in zip(names, arr)}
    return number("atol", atol, positive=True, what="a positive number, a dict "
                  "{name: atol} or an array aligned with model.variable_names()"), {}


def output_times(t_eval, t_start, t_end):
    """``t_eval`` as a checked increasing array inside the horizon, or ``None``."""
    if t_eval is None:
        return None
    try:
        times = np.asarray(t_eval, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"t_eval must be an array of times, got {t_eval!r}") from None
    if times.ndim != 1 or not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise ParameterError("t_eval must be a 1-D increasing array of finite times")
    same = np.flatnonzero(np.diff(times) == 0)
    if same.size:
        raise ParameterError(
            f"t_eval lists {times[same[0]]:.17g} s more than once ({same.size} "
            "duplicate instant(s)); give each output instant once, e.g. "
            "numpy.unique(t_eval)")
    if times.size and (times[0] < t_start or times[-1] > t_end):
        raise ParameterError(f"t_eval must lie within [{t_start:g}, {t_end:g}] s")
    return times


@dataclass
class RunOptions:
    """The checked arguments of one run (see ``simulate`` for their meaning)."""

    t_start: float
    t_end: float
    params: dict | None
    init: dict
    rtol: float
    atol_default: float
    atol_map: dict
    t_eval: np.ndarray | None
    max_step: float
    linear_solver: str
    chatter_max: int
    chatter_window: float | None
    max_steps: int | None
    max_wall_time: float | None
    progress: object

    @classmethod
    def check(cls, model, t_end, t_start, params, init, rtol, atol, t_eval, max_step,
              linear_solver, chatter, max_steps, max_wall_time, progress) -> "RunOptions":
        from ..assembly.model import Model
        if not isinstance(model, Model):
            hint = " (assemble it first: model = vibrolib.assemble(system))" \
                if hasattr(model, "children") else ""
            raise ParameterError(f"simulate() needs an assembled Model, got {model!r}{hint}")
        t_start = number("t_start", t_start)
        if not (isinstance(t_end, (int, float, np.floating, np.integer))
                and not isinstance(t_end, bool) and math.isfinite(t_end) and t_end > t_start):
            raise ParameterError(f"t_end = {t_end!r} must be a finite time after t_start = "
                                 f"{t_start:g} s")
        rtol = number("rtol", rtol, positive=True, what="a positive number")
        atol_default, atol_map = absolute_tolerances(model, atol)
        if rtol < 1e-14 or rtol > 1e-1:
            raise ParameterError(f"rtol = {rtol:g} is outside the useful range [1e-14, 0.1]")
        if params is not None and not isinstance(params, dict):
            raise ParameterError(f"params must be a dict {{name: value}}, got {params!r}")
        if init is not None and not isinstance(init, dict):
            raise ParameterError(f"init must be a dict {{name: value}}, got {init!r}")
        times = output_times(t_eval, t_start, float(t_end))
        max_step = number("max_step", max_step, nonnegative=True)
        if linear_solver not in ("auto", "dense", "band", "sparse"):
            raise ParameterError(f"linear_solver = {linear_solver!r} is not valid; choose one "
                                 "of 'auto', 'dense', 'band', 'sparse'")
        if not (isinstance(chatter, (tuple, list)) and len(chatter) == 2):
            raise ParameterError(f"chatter = {chatter!r} must be a pair (max_events, window "
                                 "[s] or None)")
        chatter_max = integer("chatter[0] (max_events)", chatter[0])
        # None: ten of the system's fastest time scales (see timescales.py), known
        # once the modes are entered; never a fraction of the horizon
        window = None if chatter[1] is None else \
            number("chatter[1] (window)", chatter[1], positive=True)
        max_steps = None if max_steps is None else integer("max_steps", max_steps)
        max_wall_time = None if max_wall_time is None else \
            number("max_wall_time", max_wall_time, positive=True)
        if progress is not None and not callable(progress):
            raise ParameterError(f"progress must be a callable progress(t, t_end), got "
                                 f"{progress!r}")
        return cls(t_start, float(t_end), params, dict(init or {}), rtol, atol_default,
                   atol_map, times, max_step, linear_solver, chatter_max, window, max_steps,
                   max_wall_time, progress)
