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

from dataclasses import dataclass

import vibrolib as vl

from . import metrics
from .common import parameter_values, scene_parameters
from .penetration import (EXCITATIONS, ImpulsePenetration, Penetration, PulsePenetration,
                          SinePenetration, SweepPenetration, penetration)
from .self_excited import (TUNED_10HZ, VARIANTS, CoupledSelfExcited, RigidSelfExcited,
                           SelfExcited, self_excited, tuned_set)


@dataclass(frozen=True)
class Scene:
    """A scene as the command line sees it: a builder and its structural choice."""

    name: str
    builder: object
    choice: str                 # "excitation" or "variant"
    classes: dict               # choice value -> System class
    default: str
    summary: str
    build_options: tuple = ()   # numeric build-time options (self-excited: f)

    def parameters(self, choice: str) -> dict:
        """``{name: Parameter}`` of the scene for one choice, in declaration order."""
        return scene_parameters(self.classes[choice])

    def settable(self, choice: str) -> list[str]:
        return [self.choice, *self.build_options, *self.parameters(choice)]


SCENES = {
    "penetration": Scene(
        "penetration", penetration, "excitation", EXCITATIONS, "impulse",
        "scene A: a bit driven into a visco-elasto-plastic medium (paper Fig. 2)"),
    "self-excited": Scene(
        "self-excited", self_excited, "variant", VARIANTS, "coupled",
        "scene B: the self-excited percussive-rotary drill (paper Fig. 1, reconstructed)",
        build_options=("f",)),
}


def run(model, t_end=None, params=None, *, rtol=1e-8, atol=1e-10, t_eval="auto",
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
    rtol, atol : float
        IDA's tolerances (positions are O(1e-3 .. 1) m, forces O(10 .. 1e5) N).
    t_eval : array, None or "auto"
        Output instants; ``"auto"`` is the scene's choice (every solver step,
        except phase-locked samples for a sweep).
    **options
        Passed on to :func:`vibrolib.simulate` (``max_wall_time``, ...).
    """
    system = model.system
    value = parameter_values(system, params)
    if t_end is None:
        t_end = system.default_t_end(value)
    if isinstance(t_eval, str) and t_eval == "auto":
        t_eval = system.output_times(value, t_end)
    # a cap on the step keeps IDA's first step (chosen from t_end) inside the
    # fastest time scale: long runs otherwise fail their first error test.  The
    # exact solver needs none; without an output grid it reports every max_step
    if solver != "exact" or t_eval is None:
        options.setdefault("max_step", 0.1 / system.highest_frequency(value, t_end))
    return vl.simulate(model, t_end, params=params, init=system.initial_values(params),
                       rtol=rtol, atol=atol, t_eval=t_eval, progress=progress,
                       on_failure=on_failure, solver=solver, **options)


__all__ = [
    "SCENES", "Scene", "run", "metrics", "penetration", "self_excited", "tuned_set",
    "TUNED_10HZ", "Penetration", "ImpulsePenetration", "PulsePenetration",
    "SweepPenetration", "SinePenetration", "SelfExcited", "RigidSelfExcited",
    "CoupledSelfExcited", "EXCITATIONS", "VARIANTS", "parameter_values",
]
