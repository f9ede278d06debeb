"""Declarations every component is built from.

A component is a small class that declares

* **parameters** (:class:`Parameter`): numbers with a default, a unit and a valid
  range; each becomes a sympy symbol, so its value is a run-time input;
* **options** (:class:`Option`): structural choices fixed at construction
  (they change which equations exist);
* **ports** (:class:`Port`): connectors such as the translational
  :class:`~vibrolib.components.ports.Flange`;
* **variables** (:class:`Variable`) and **inputs** (:class:`Input`,
  piecewise-constant signals changed by time events);
* **equations**, returned by ``equations()`` as sympy expressions equal to zero
  (or ``sympy.Eq``).  As in Modelica's ``extends``, the equations of every class
  in the inheritance chain are collected, so a spring built on
  :class:`~vibrolib.components.ports.PartialCompliant` writes its force law only;
* optionally **modes** (``modes()``: a dict of :class:`Mode`, each with its own
  equations and :class:`Guard` s) with an ``initial_mode()`` rule, and **time
  events** (``time_events()``: a list of :class:`TimeEvent`).

Components never call the solver.  Derivatives are written ``der(x)``; time is
the symbol ``t``.
"""

from __future__ import annotations

import math
import os
import re
import sys
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable

import sympy as sp

from ..errors import DefaultParameterWarning, ParameterError, did_you_mean
from ..symbols import (DerSym, InputSym, ParamSym, VarSym, VibSymbol,  # noqa: F401
                       der, fast_diff, path_of, t, time_derivative)


# ----------------------------------------------------------------------------
# Declarations
# ----------------------------------------------------------------------------
class Declaration:
    """Base of the class-level declarations collected by :class:`Component`."""

    name: str = ""

    def __set_name__(self, owner, name):
        self.name = name


class Parameter(Declaration):
    """A numeric parameter with a default, a unit and a valid range.

    Parameters
    ----------
    default : float
        Value used when the user gives none.
    unit : str
        Unit, e.g. ``"N/m"``.
    description : str
        One line on what it is.
    min, max : float, optional
        Bounds; ``min_open``/``max_open`` make them strict.
    law : bool
        A parameter of the component's law (stiffness, damping, mass,
        threshold): left out, its default is used with a
        :class:`~vibrolib.errors.DefaultParameterWarning`.
    """

    def __init__(self, default: float, unit: str = "", description: str = "",
                 min: float | None = None, max: float | None = None,
                 min_open: bool = False, max_open: bool = False, law: bool = False):
        self.default = default
        self.law = law
        self.unit = unit
        self.description = description
        self.min, self.max = min, max
        self.min_open, self.max_open = min_open, max_open

    def valid_range(self) -> str:
        parts = []
        if self.min is not None:
            parts.append(f"{'>' if self.min_open else '>='} {self.min:g}")
        if self.max is not None:
            parts.append(f"{'<' if self.max_open else '<='} {self.max:g}")
        return " and ".join(parts) if parts else "finite"

    def check(self, value: float, where: str) -> float:
        """Return ``value`` as float or raise :class:`ParameterError` naming ``where``."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            rng = self.valid_range()
            raise ParameterError(
                f"{where}: value {value!r} is not a number; expected a finite number"
                + ("" if rng == "finite" else f" {rng}")
                + (f" [{self.unit}]" if self.unit else "")) from None
        rng = self.valid_range()
        expected = "a finite number" + ("" if rng == "finite" else f" {rng}") \
            + (f" [{self.unit}]" if self.unit else "")
        if not math.isfinite(v):
            raise ParameterError(f"{where} = {v} is not finite; expected {expected}")
        bad = ((self.min is not None and (v < self.min or (self.min_open and v == self.min)))
               or (self.max is not None and (v > self.max or (self.max_open and v == self.max))))
        if bad:
            raise ParameterError(
                f"{where} = {v:g} is out of range; valid: {self.valid_range()} [{self.unit}]")
        return v

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return obj._param_exprs[self.name]


class Option(Declaration):
    """A structural choice fixed at construction (not a run-time input)."""

    def __init__(self, default, description: str = "", choices: tuple | None = None):
        self.default = default
        self.description = description
        self.choices = choices

    def check(self, value, where: str):
        if self.choices is not None and value not in self.choices:
            raise ParameterError(
                f"{where} = {value!r} is not valid; choose one of "
                + ", ".join(repr(c) for c in self.choices))
        if isinstance(self.default, bool) and not isinstance(value, bool):
            raise ParameterError(f"{where} = {value!r} is not valid; expected True or False")
        return value

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return obj._options[self.name]


class Variable(Declaration):
    """An unknown of the component (a function of time).

    ``priority`` guides state selection in index reduction: variables with a
    higher priority are kept as states (a mass's position and velocity).
    ``output=True`` marks a result that no other equation needs (a heat flow): it
    is always solved for and computed on demand, never integrated.
    """

    def __init__(self, unit: str = "", description: str = "", start: float = 0.0,
                 priority: int = 0, output: bool = False):
        self.unit = unit
        self.description = description
        self.start = start
        self.priority = priority
        self.output = output

    def make(self, owner) -> VarSym:
        return VarSym(self.name, owner=owner, unit=self.unit, description=self.description,
                      start=self.start, priority=self.priority, output=self.output)

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return obj._vars[self.name]


class Input(Declaration):
    """A piecewise-constant signal whose value only time events change."""

    def __init__(self, initial: float = 0.0, unit: str = "", description: str = ""):
        self.initial = initial
        self.unit = unit
        self.description = description

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return obj._inputs[self.name]


class Port(Declaration):
    """A connector of a given class (e.g. :class:`~vibrolib.components.ports.Flange`)."""

    def __init__(self, cls, description: str = ""):
        self.cls = cls
        self.description = description

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return obj._ports[self.name]


# ----------------------------------------------------------------------------
# Hybrid declarations
# ----------------------------------------------------------------------------
RISING, FALLING = 1, -1


@dataclass
class Guard:
    """A mode switch: when ``expr`` crosses zero in ``direction`` go to ``target``.

    ``direction`` is ``+1`` (rising: from negative to positive) or ``-1``
    (falling).  ``reset`` maps state variables to expressions evaluated on the
    values just before the event.
    """

    name: str
    expr: Any
    direction: int
    target: str
    reset: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.direction not in (RISING, FALLING):
            raise ValueError(f"guard {self.name!r}: direction must be +1 or -1")
        self.expr = sp.sympify(self.expr)


@dataclass
class Mode:
    """The equations that hold in one discrete mode, and the guards that leave it."""

    equations: list
    guards: list = field(default_factory=list)


@dataclass
class TimeEvent:
    """Events at ``start + n * period`` (n = 0, 1, ...; ``count`` of them, or endless).

    At each instant the event sets inputs (``set_inputs``: input symbol ->
    value), applies impulses (``impulse``: input symbol -> impulse [N s]; the
    input enters the equations as a force) and may switch the component to
    ``target`` mode.  ``start`` and ``period`` may be expressions of parameters.
    """

    name: str
    start: Any
    period: Any = None
    count: int | None = None
    set_inputs: dict = field(default_factory=dict)
    impulse: dict = field(default_factory=dict)
    target: str | None = None


# ----------------------------------------------------------------------------
# Component
# ----------------------------------------------------------------------------
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class Component:
    """Base class of every component.

    Subclasses declare :class:`Parameter`, :class:`Option`, :class:`Port`,
    :class:`Variable` and :class:`Input` attributes and write ``equations()``.
    Create one with ``Spring("spring", k=1e6)``: the first argument is its name
    in the network, the keywords are parameter and option values.  A parameter
    value may also be a sympy expression of other parameters (for example the
    parameter of an enclosing composite), which keeps it a run-time input.
    """

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        decls: dict[str, Declaration] = {}
        for klass in reversed(cls.__mro__):
            for key, value in vars(klass).items():
                if isinstance(value, Declaration):
                    decls[key] = value
        cls._declarations = decls

    _declarations: dict = {}

    default_mode: str | None = None
    """Hybrid components: the mode :meth:`initial_mode` falls back to (and the mode a
    model is first compiled in).  ``None`` means the first key of :meth:`modes`;
    set it whenever the first mode is not the natural rest state."""

    singular_hint: Callable[[str], str] | None = None
    """Hybrid components, optional: a method ``singular_hint(mode) -> str`` giving
    the advice prepended to a :class:`~vibrolib.errors.SingularError` whose
    equations come from this component's mode ``mode`` (e.g. "put a Spring
    between the drive and the friction element").  ``None``: no advice."""

    def __init__(self, name: str, *args, **values):
        kind = type(self).__name__
        if args:
            settable = [k for k, d in self._declarations.items()
                        if isinstance(d, (Parameter, Option))]
            raise ParameterError(
                f"{kind} '{name}': parameters must be given by keyword, e.g. "
                f"{kind}('{name}', {settable[0] if settable else 'k'}={args[0]!r}); "
                f"its parameters are: {', '.join(settable) or 'none'}")
        if not isinstance(name, str) or not _NAME.match(name):
            raise ParameterError(
                f"{kind}: name {name!r} is not valid; use a Python identifier "
                "such as 'bit' or 'spring_1'")
        self.name = name
        self.parent = None
        self._param_exprs: dict[str, Any] = {}
        self._param_syms: dict[str, ParamSym] = {}
        self._param_values: dict[str, float] = {}
        self._param_bound: dict[str, Any] = {}
        self._options: dict[str, Any] = {}
        self._ports: dict[str, Any] = {}
        self._vars: dict[str, VarSym] = {}
        self._inputs: dict[str, InputSym] = {}
        settable = {k for k, d in self._declarations.items()
                    if isinstance(d, (Parameter, Option))}
        for key in values:
            if key not in settable:
                valid = ", ".join(sorted(settable)) or "none"
                hint = f"; {self.modelica_hint}" if self.modelica_hint else ""
                raise ParameterError(
                    f"{kind} '{name}': unknown parameter '{key}'{did_you_mean(key, settable)}; "
                    f"valid parameters: {valid}{hint}")
        for key, decl in self._declarations.items():
            where = f"{kind} '{name}': parameter {key}"
            if isinstance(decl, Parameter):
                sym = ParamSym(key, owner=self, unit=decl.unit, description=decl.description)
                sym.decl = decl
                self._param_syms[key] = sym
                value = values.get(key, decl.default)
                if isinstance(value, sp.Basic) and not value.is_number:
                    bad = [s for s in value.free_symbols if not isinstance(s, ParamSym)]
                    if bad:
                        raise ParameterError(
                            f"{where}: expression {value} uses {bad[0]}, which is not a "
                            "parameter; a parameter may depend on other parameters only")
                    self._param_bound[key] = value
                    self._param_exprs[key] = value
                else:
                    self._param_values[key] = decl.check(value, where)
                    self._param_exprs[key] = sym
            elif isinstance(decl, Option):
                self._options[key] = decl.check(values.get(key, decl.default),
                                                f"{kind} '{name}': option {key}")
            elif isinstance(decl, Port):
                self._ports[key] = decl.cls(self, key)
            elif isinstance(decl, Variable):
                self._vars[key] = decl.make(self)
            elif isinstance(decl, Input):
                sym = InputSym(key, owner=self, unit=decl.unit, description=decl.description)
                sym.initial = decl.initial
                self._inputs[key] = sym
        self.validate(self.value)
        self._warn_defaults(values)

    def law_parameters(self) -> list[str]:
        """Names of the parameters the law of this instance needs (those declared
        with ``law=True``; a subclass may narrow them by its options)."""
        return [k for k, d in self._declarations.items()
                if isinstance(d, Parameter) and d.law]

    modelica_hint = ""
    """Appended to the default-parameter warning and to unknown-parameter errors:
    how Modelica's names map onto this component's."""

    def _warn_defaults(self, values):
        for key in self.law_parameters():
            if key in values:
                continue
            decl = self._declarations[key]
            unit = f" {decl.unit}" if decl.unit else ""
            warnings.warn(
                f"{self.describe()}: law parameter {key} ({decl.description}) not given; "
                f"using the default {key} = {decl.default:g}{unit}. Pass {key}=... to set "
                f"it{'; ' + self.modelica_hint if self.modelica_hint else ''}",
                DefaultParameterWarning, stacklevel=_user_stacklevel())

    # -- naming ---------------------------------------------------------------
    @property
    def path(self) -> str:
        """Hierarchical name (``medium.spring``); top-level systems have ``""``."""
        if self.parent is None:
            return self.name
        prefix = self.parent.path
        return f"{prefix}.{self.name}" if prefix else self.name

    def describe(self) -> str:
        """``Spring 'medium.spring'``: how messages name this component."""
        return f"{type(self).__name__} '{self.path or self.name}'"

    def __repr__(self):
        return f"<{self.describe()}>"

    # -- parameters -----------------------------------------------------------
    def value(self, name: str) -> float:
        """Current numeric value of a parameter (bound expressions evaluated)."""
        if name in self._param_values:
            return self._param_values[name]
        if name in self._param_bound:
            expr = self._param_bound[name]
            return float(expr.xreplace({s: s.owner.value(s.local) for s in expr.free_symbols}))
        raise ParameterError(f"{self.describe()}: no parameter '{name}'"
                             f"{did_you_mean(name, self._param_syms)}")

    def value_getter(self, symbol_value: Callable[[Any], float]) -> Callable[[str], float]:
        """``value(name)`` for this component given numeric values of parameter symbols."""
        def value(name):
            expr = self._param_exprs[name]
            if isinstance(expr, ParamSym):
                return symbol_value(expr)
            return float(expr.xreplace({s: symbol_value(s) for s in expr.free_symbols}))
        return value

    def parameters(self) -> dict[str, ParamSym]:
        """Free parameter symbols of this component (bound ones excluded)."""
        return {k: s for k, s in self._param_syms.items() if k not in self._param_bound}

    def variables(self) -> list[VarSym]:
        """All variables of this component, its ports' included."""
        out = list(self._vars.values())
        for port in self._ports.values():
            out.extend(port.variables())
        return out

    def inputs(self) -> list[InputSym]:
        return list(self._inputs.values())

    def ports(self) -> dict:
        return dict(self._ports)

    # -- physics (overridden) ---------------------------------------------------
    def validate(self, value: Callable[[str], float]) -> None:
        """Cross-parameter checks; raise :class:`ParameterError` naming the parameter.

        ``value(name)`` gives the numeric value of a parameter; it is called at
        construction and again with the values of each run.
        """

    def equations(self) -> list:
        """Equations of this class (those of base classes are added automatically)."""
        return []

    def all_equations(self) -> list:
        """Equations of the whole inheritance chain, as expressions equal to zero."""
        out = []
        seen = set()
        for klass in reversed(type(self).__mro__):
            fn = vars(klass).get("equations")
            if fn is None or fn in seen:
                continue
            seen.add(fn)
            out.extend(to_residual(e) for e in fn(self))
        return out

    def modes(self) -> dict[str, Mode] | None:
        """Discrete modes (``None`` for a component without modes)."""
        return None

    def initial_mode(self, value: Callable[[Any], float]) -> str:
        """Pick the initial mode; ``value(expr)`` evaluates an expression at t0.

        The default is :meth:`default_mode_name`; hybrid components override it
        with their rule (a contact starts ``closed`` if it already penetrates).
        """
        return self.default_mode_name()

    def default_mode_name(self) -> str:
        """:attr:`default_mode`, or the first mode of :meth:`modes` if it is ``None``
        ("" for a component without modes)."""
        modes = self.modes()
        if not modes:
            return ""
        if self.default_mode is None:
            return next(iter(modes))
        if self.default_mode not in modes:
            raise ParameterError(f"{self.describe()}: default_mode = {self.default_mode!r} "
                                 "is not one of its modes: " + ", ".join(modes))
        return self.default_mode

    def time_events(self) -> list[TimeEvent]:
        """Time events (impulses, pulse edges) of this component."""
        return []


_COMPONENTS_DIR = os.path.dirname(os.path.abspath(__file__))


def _user_stacklevel() -> int:
    """Stack level of the first caller outside vibrolib/components (the user's line
    that created the component), for ``warnings.warn``."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and os.path.dirname(
            os.path.abspath(frame.f_code.co_filename)).startswith(_COMPONENTS_DIR):
        frame = frame.f_back
        level += 1
    return level


def to_residual(eq) -> sp.Expr:
    """``lhs - rhs`` for an ``Eq``; the expression itself otherwise."""
    if isinstance(eq, sp.Equality):
        return eq.lhs - eq.rhs
    return sp.sympify(eq)


def check_expression(expr, where: str) -> sp.Expr:
    """Validate a user expression (time, parameters and variables only)."""
    try:
        expr = sp.sympify(expr)
    except (sp.SympifyError, TypeError):
        raise ParameterError(f"{where}: {expr!r} is not a number or sympy expression") from None
    for s in expr.free_symbols:
        if s is t or isinstance(s, VibSymbol):
            continue
        raise ParameterError(
            f"{where}: expression {expr} uses symbol '{s}', which is neither time "
            "vibrolib.t nor a parameter or variable of a component")
    if expr.is_number and not math.isfinite(float(expr)):
        raise ParameterError(f"{where} = {expr} is not finite")
    jumps = [f for f in expr.atoms(sp.Function)
             if isinstance(f, (sp.Heaviside, sp.sign, sp.Piecewise, sp.floor, sp.ceiling))
             and t in f.free_symbols
             and not any(isinstance(s, VarSym) or isinstance(s, DerSym)
                         for s in f.free_symbols)]
    if jumps:
        raise ParameterError(
            f"{where}: {jumps[0]} jumps at an instant of time, which the integrator would "
            "step over without an event (and a jump in a prescribed position is an "
            "infinite velocity); use a source whose edges are time events: PulseTrain "
            "(rectangular pulses), ImpulseTrain, or a Force switched by a PulseTrain")
    return expr
