"""The paper's scenes, ready to run, vary and plot.

Two scenes (SCENES.md), each a function of named parameters returning an
assembled :class:`~vibrolib.Model`:

* :func:`penetration` -- scene A, the bit on the visco-elasto-plastic medium
  (paper Fig. 2) under an impulse train, a pulse train, a swept sine or a sine;
* :func:`self_excited` -- scene B, the self-excited percussive-rotary drill
  (paper Fig. 1, our reconstruction) on a rigid anvil or on the medium.

:func:`run` simulates a scene from its initial state (rest, static
equilibrium) with its default length; :mod:`~vibrolib.scenes.metrics` measures
the run::

    from vibrolib.scenes import penetration, run, metrics
    model = penetration("pulse", F0=2.5e5)
    result = run(model, params={"k3": 2e6})
    metrics.rop(result)              # mean plug velocity, second half [m/s]
"""

from __future__ import annotations

import math

import numpy as np

import vibrolib as vl

from . import metrics
from .base import BuildOption, Scene, SceneEntry, find, model_for, registry
from .common import parameter_values
from .penetration import (EXCITATIONS, ImpulsePenetration, Penetration, PulsePenetration,
                          SinePenetration, SweepPenetration, penetration)
from .self_excited import (TUNED_10HZ, VARIANTS, CoupledSelfExcited, RigidSelfExcited,
                           SelfExcited, self_excited, tuned_set)


EXACT_POINTS_PER_PERIOD = 50
"""Output instants per fastest period of a run of the exact solver without ``t_eval``."""


def default_atol(model, value, rtol):
    """Absolute tolerances scaled to the scene: a tenth of ``rtol`` times the
    scene's magnitude of each variable's unit (:meth:`Scene.motion_scales`);
    1e-10 where the scene names none."""
    scales = model.system.motion_scales(value) if hasattr(model.system, "motion_scales") \
        else {}
    if not scales:
        return 1e-10
    out = {}
    for name, sym in zip(model.variable_names(), model.flat.variables):
        scale = scales.get(getattr(sym, "unit", ""))
        if scale and scale > 0:
            out[name] = 0.1 * rtol * scale
    return out or 1e-10


def run(model, t_end=None, params=None, *, rtol=1e-8, atol=None, t_eval="auto",
        progress=None, on_failure="raise", solver="ida", **options):
    """Simulate a scene's model from its initial state.

    Parameters
    ----------
    model : Model
        From :func:`penetration` or :func:`self_excited`.
    t_end : float, optional
        End time [s]; default: the scene's (ten excitation periods, thirty
        impact periods, a sweep up to twice the natural frequency).
    params : dict, optional
        Run-time parameter values (``{"k3": 2e6}``).
    rtol : float
        Relative tolerance.
    atol : float, dict or None
        Absolute tolerance (see :func:`vibrolib.simulate`); ``None``: scaled to the
        scene's magnitudes by :func:`default_atol` (a tenth of ``rtol`` times the
        typical displacement, velocity and force of the run).
    t_eval : array, None or "auto"
        Output instants; ``"auto"`` is the scene's choice (every solver step,
        except phase-locked samples for a sweep).  The exact solver, which
        takes no steps, reports :data:`EXACT_POINTS_PER_PERIOD` instants per
        fastest period and every event instead of every step.
    **options
        Passed on to :func:`vibrolib.simulate` (``max_wall_time``, ...).
    """
    system = model.system
    value = parameter_values(system, params)
    if atol is None:
        atol = default_atol(model, value, rtol)
    if t_end is None:
        t_end = system.default_t_end(value)
    if isinstance(t_eval, str) and t_eval == "auto":
        t_eval = system.output_times(value, t_end)
    # a cap on the step keeps IDA's first step (chosen from t_end) inside the
    # fastest time scale: long runs otherwise fail their first error test.  The
    # exact solver takes no steps: instead of IDA's steps it reports a grid of
    # EXACT_POINTS_PER_PERIOD per fastest period (and every event), which is as
    # dense as IDA's steps at rtol 1e-8 and, unlike a max_step, costs no
    # propagation per output instant (4.6x faster on 20 pulses)
    if solver == "exact" and t_eval is None and "max_step" not in options:
        spacing = 1.0 / (EXACT_POINTS_PER_PERIOD * system.highest_frequency(value, t_end))
        t_start = options.get("t_start", 0.0)
        t_eval = np.linspace(t_start, t_end, max(2, int(math.ceil((t_end - t_start)
                                                                   / spacing)) + 1))
        options["max_step"] = 0.0
    if solver != "exact":
        options.setdefault("max_step", 0.1 / system.highest_frequency(value, t_end))
    return vl.simulate(model, t_end, params=params, init=system.initial_values(params),
                       rtol=rtol, atol=atol, t_eval=t_eval, progress=progress,
                       on_failure=on_failure, solver=solver, **options)


def report(entry, choice, model, params, result, t_end, window=None, *, solver="ida",
           rtol=1e-8, atol=1e-10) -> dict:
    """What ``vibrolib simulate --json`` prints for a run (and a sweep's row holds).

    Keys: ``scene``, ``params`` (all, defaults filled in, with the choice and
    the build options), ``t_end``, ``final``, ``metrics`` (over ``window``,
    default the second half), ``t_reached`` (the last instant computed),
    ``events``, ``stats``, ``solver``, ``warnings`` where the run met a limit (a
    motion below its tolerance, a tolerance raised to the rounding floor), and
    ``error`` for a failed run.
    """
    from .base import full_parameters
    stats = result.stats.as_dict()
    out = {
        "scene": entry.name,
        "params": full_parameters(entry, choice, {}, params, model),
        "t_end": t_end,
        "final": metrics.final_values(model, result) if result.t.size else {},
        "metrics": metrics.scene_metrics(model, result, window, params) if result.t.size
        else {},
        "t_reached": float(result.t[-1]) if result.t.size else None,
        "events": len(result.events),
        "stats": {k: stats[k] for k in ("steps", "residual_evals", "jacobian_evals",
                                        "runtime_s")},
        "solver": {"name": solver, "rtol": rtol, "atol": atol},
    }
    if result.warnings:
        out["warnings"] = list(result.warnings)   # limits met: tolerances, unresolved motion
    if not result.success:
        out["error"] = result.message
    return out


__all__ = [
    "Scene", "SceneEntry", "BuildOption", "registry", "find", "model_for", "report",
    "run", "metrics", "penetration", "self_excited", "tuned_set",
    "TUNED_10HZ", "Penetration", "ImpulsePenetration", "PulsePenetration",
    "SweepPenetration", "SinePenetration", "SelfExcited", "RigidSelfExcited",
    "CoupledSelfExcited", "EXCITATIONS", "VARIANTS", "parameter_values",
]
