"""The scene protocol: what a scene says about itself, and the registry of scenes.

A scene is one :class:`Scene` class: a :class:`~vibrolib.System` (its network,
its parameters with units and defaults) that also says how it is run and
measured.  Defining a concrete subclass with a ``scene`` name registers it:
``vibrolib scenes`` lists it, ``vibrolib simulate`` and ``vibrolib sweep`` run
it, and :func:`~vibrolib.scenes.metrics.scene_metrics` measures it, with no edit
elsewhere::

    class Oscillator(Scene):
        scene = "oscillator"
        summary = "a mass on a spring, pushed by pulses"
        m = vl.Parameter(1.0, "kg", "mass", min=1e-6, max=1e6)
        ...
        def build(self): ...              # the network, as for any System

A family of networks under one name (scene A's four excitations) declares the
name of its structural choice (``choice = "excitation"``) on a common base;
each concrete class gives its value in the attribute of that name
(``excitation = "pulse"``) and the base names the default (``default_choice``).

Numeric options fixed at construction (scene B's target frequency ``f``)
are declared in ``build_options`` with their unit and valid range; they can
be set like parameters but make a new structure (a new assembly).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field

import vibrolib as vl

from ..errors import ParameterError, did_you_mean
from .common import parameter_values, scene_parameters


@dataclass(frozen=True)
class BuildOption:
    """A numeric option of a scene fixed at construction (not a run-time input)."""

    unit: str
    low: float
    high: float
    description: str


class Scene(vl.System, metaclass=abc.ABCMeta):
    """Base class of the scenes (see the module docstring).

    Class attributes
    ----------------
    scene : str
        Name on the command line (``"penetration"``); empty: not registered.
    summary : str
        One line for ``vibrolib scenes``.
    choice : str
        Name of the structural choice of a family (``"excitation"``), or ``""``.
    default_choice : str
        Its default value.
    build_options : dict
        ``{name: BuildOption}``: numeric options fixed at construction.
    METRICS : tuple
        Names of the metrics :meth:`metrics` returns, in order.
    """

    scene = ""
    summary = ""
    choice = ""
    default_choice = ""
    build_options: dict = {}
    METRICS: tuple = ()

    # -- what a scene says about itself ------------------------------------------
    @classmethod
    def declared_parameters(cls) -> dict:
        """``{name: Parameter}`` of the scene, in declaration order (units, defaults)."""
        return scene_parameters(cls)

    @abc.abstractmethod
    def initial_values(self, params=None) -> dict:
        """Initial values for :func:`vibrolib.simulate` (``params``: the run's overrides)."""

    @abc.abstractmethod
    def default_t_end(self, value) -> float:
        """A run long enough to show the scene [s]; ``value(name)`` gives a parameter."""

    def output_times(self, value, t_end):
        """Output instants [s]; ``None`` (the default): every solver step."""
        return None

    @abc.abstractmethod
    def highest_frequency(self, value, t_end) -> float:
        """Fastest time scale of the run [Hz]: the solver's largest step is a tenth of it."""

    @classmethod
    @abc.abstractmethod
    def output_variables(cls) -> list:
        """The variables written to CSV (besides ``t``)."""

    @classmethod
    @abc.abstractmethod
    def final_variables(cls) -> dict:
        """``{short name: variable}`` reported as the final state (``{"x4": "medium.plug.s"}``)."""

    def motion_scales(self, value) -> dict:
        """Typical magnitudes of the scene's variables by unit (``{"m": ..., "m/s":
        ..., "N": ...}``), for default absolute tolerances scaled to the scene
        (:func:`~vibrolib.scenes.run` with ``atol=None``); empty: none known."""
        return {}

    @abc.abstractmethod
    def mean_force(self, value, result=None, window=None) -> float | None:
        """P [N]: the mean excitation force (for P/D), from the parameters or the run."""

    @abc.abstractmethod
    def metrics(self, result, window, value) -> dict:
        """``{name: value}`` for every name of ``METRICS``, over ``window = (t1, t2)``."""

    def parameter_note(self, name: str) -> str:
        """A note after a parameter in ``vibrolib scenes`` (e.g. "scaled with f")."""
        return ""


# ----------------------------------------------------------------------------- registry
@dataclass
class SceneEntry:
    """A scene as the command line and the sweeps see it: its classes by choice."""

    name: str
    summary: str
    choice: str
    default: str
    classes: dict = field(default_factory=dict)     # choice value -> Scene class

    @property
    def build_options(self) -> dict:
        options = {}
        for cls in self.classes.values():
            options.update(cls.build_options)
        return options

    def scene_class(self, choice: str):
        return self.classes[choice]

    def parameters(self, choice: str) -> dict:
        """``{name: Parameter}`` for one choice, in declaration order."""
        return self.classes[choice].declared_parameters()

    def settable(self, choice: str) -> list:
        """Every name ``--set`` accepts for this choice."""
        return ([self.choice] if self.choice else []) + list(
            self.classes[choice].build_options) + list(self.parameters(choice))

    def option_range(self, name: str) -> tuple:
        option = self.build_options[name]
        return option.low, option.high

    def resolve(self, values: dict) -> tuple:
        """Named values (numbers or text) -> ``(choice, options, params)``, checked.

        Raises :class:`~vibrolib.ParameterError` naming the parameter and what
        is valid: an unknown name (with the valid ones), a value that is not a
        finite number, a value out of its range.
        """
        values = dict(values)
        choice = str(values.pop(self.choice, self.default)) if self.choice else ""
        if self.choice and choice not in self.classes:
            raise ParameterError(f"invalid value for parameter {self.choice}: {choice!r}; valid "
                                 "values: " + ", ".join(self.classes))
        cls = self.classes[choice]
        declared = cls.declared_parameters()
        valid = self.settable(choice)
        where = f" ({self.choice}={choice})" if self.choice else ""
        options, params = {}, {}
        for name, raw in values.items():
            if name not in valid:
                raise ParameterError(f"unknown parameter '{name}'{did_you_mean(name, valid)} for "
                                     f"{self.name}{where}; valid parameters: " + ", ".join(valid))
            option = cls.build_options.get(name)
            try:
                number = float(raw)
            except (TypeError, ValueError):
                number = None
            if number is None or number != number or number in (float("inf"), float("-inf")):
                unit = option.unit if option is not None else declared[name].unit
                raise ParameterError(f"invalid value for parameter {name}: {raw!r} is not a "
                                     f"finite number; expected a number [{unit}]")
            if option is not None:
                if not option.low <= number <= option.high:
                    raise ParameterError(f"invalid value for parameter {name}: {raw} is out of "
                                         f"range; valid: {option.low:g} .. {option.high:g} "
                                         f"[{option.unit}]")
                options[name] = number
            else:
                try:
                    params[name] = declared[name].check(number, f"parameter {name}")
                except ParameterError as exc:
                    raise ParameterError(f"invalid value for {exc}") from None
        return choice, options, params


def _concrete(cls) -> bool:
    return not getattr(cls, "__abstractmethods__", None)


def _walk(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _walk(sub)


def registry() -> dict:
    """``{name: SceneEntry}`` of every concrete :class:`Scene` subclass defined so far.

    Built on each call from the class hierarchy, so a scene defined later (in
    a test, a notebook) is there at once.  A class is registered only if it
    names its scene or its choice itself (in its own body): a subclass that
    inherits both (a variant built for one script, e.g. another friction law)
    does not silently replace the scene the command line and the sweeps run.
    Of two classes that name the same scene and choice, the later one wins.
    """
    entries = {}
    for cls in _walk(Scene):
        if not (cls.scene and _concrete(cls)):
            continue
        if "scene" not in vars(cls) and not (cls.choice and cls.choice in vars(cls)):
            continue
        value = getattr(cls, cls.choice) if cls.choice else ""
        entry = entries.get(cls.scene)
        if entry is None:
            entry = entries[cls.scene] = SceneEntry(cls.scene, cls.summary, cls.choice,
                                                    cls.default_choice or value)
        entry.classes[value] = cls
    for entry in entries.values():
        if entry.default not in entry.classes:
            entry.default = next(iter(entry.classes))
    return entries


def find(name: str) -> SceneEntry:
    """The registered scene ``name``; :class:`~vibrolib.ParameterError` lists the valid ones."""
    scenes = registry()
    if name not in scenes:
        raise ParameterError(f"unknown scene '{name}'{did_you_mean(name, list(scenes))}; valid "
                             "scenes: " + ", ".join(scenes))
    return scenes[name]


# ----------------------------------------------------------------------------- models
_MODELS: dict = {}


def model_for(cls, options=None):
    """The assembled model of a scene class for build ``options``, assembled once.

    Parameters are left at their defaults: runs pass their values at run time
    (``simulate(params=...)``), which repeats no symbolic work.  The cache is
    per process; a worker of a sweep assembles each structure once.
    """
    options = dict(options or {})
    key = (cls, tuple(sorted(options.items())))
    model = _MODELS.get(key)
    if model is None:
        model = _MODELS[key] = vl.assemble(cls(cls.scene.replace("-", "_") or cls.__name__,
                                               **options))
    return model


def full_parameters(entry: SceneEntry, choice, options, params, model) -> dict:
    """Every parameter of a case, defaults filled in, named as in ``simulate --json``."""
    system = model.system
    value = parameter_values(system, params)
    out = {entry.choice: choice} if entry.choice else {}
    out.update({k: float(getattr(system, k)) for k in entry.scene_class(choice).build_options})
    out.update({k: value(k) for k in entry.parameters(choice)})
    return out
