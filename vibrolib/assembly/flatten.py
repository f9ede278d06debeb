"""Stage 1: flatten a network into named variables, parameters and equations.

The hierarchy is walked once; every symbol gets its hierarchical name
(``bit.s``, ``medium.spring.f``), every connection set gives its equations
(equal positions, forces summing to zero) and every unconnected flange ``f = 0``.
Mode equations, guards and time events stay attached to their components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from ..components.base import Component
from ..components.composite import Composite
from ..components.ports import Connector, incompatible_message
from ..errors import ParameterError, PortError
from ..symbols import DerSym, InputSym, ParamSym, VarSym, VibSymbol, path_of, t


@dataclass(frozen=True)
class Origin:
    """Where an equation comes from, for error messages and for the stages that need
    to know what an equation is.

    ``kind`` says what built it: ``"equation"`` (a component's own equation, the
    default), ``"mode"`` (an equation of a hybrid component's mode),
    ``"unconnected"`` (``f = 0`` at a free flange; ``flange`` is that
    :class:`~vibrolib.components.ports.Flange`) or ``"connection"`` (a
    connection set; ``component`` is then the text ``connect(a, b, ...)``).
    Code tests ``kind`` and ``flange``; ``label`` is text for people only.
    """

    component: object
    label: str
    expr: object = None
    kind: str = "equation"
    flange: object = None

    def describe(self) -> str:
        where = self.component.describe() if isinstance(self.component, Component) \
            else str(self.component)
        if self.expr is None:
            return f"{where}: {self.label}"
        return f"{where}: {self.label} {local_text(self.expr, self.component)} = 0"


def local_text(expr, component=None) -> str:
    """Print ``expr`` with names local to ``component`` where they belong to it."""
    if expr is None:
        return ""
    repl = {}
    for s in expr.free_symbols:
        if isinstance(s, VibSymbol):
            owner = s.owner
            name = s.local if (owner is component and component is not None) else path_of(s)
            repl[s] = sp.Symbol(name)
    return str(expr.xreplace(repl))


@dataclass
class Equation:
    """An equation ``expr = 0`` with the origins it was built from."""

    expr: sp.Expr
    origins: tuple

    def describe(self) -> str:
        return "; ".join(o.describe() for o in self.origins)


class FlatModel:
    """The flattened network: symbols with names, static equations, hybrid parts."""

    def __init__(self, root: Composite):
        if not isinstance(root, Composite):
            raise ParameterError(f"assemble() needs a System or Composite, got {root!r}")
        if root.parent is not None:
            raise ParameterError(f"{root.describe()} is part of {root.parent.describe()}; "
                                 "assemble the top-level system")
        self.root = root
        self.leaves: list[Component] = list(root.leaves())
        self.composites: list[Composite] = list(root.composites())
        self.static: list[Equation] = []
        self.variables: list[VarSym] = []
        self.params: dict[ParamSym, float] = {}
        self.inputs: list[InputSym] = []
        self.names: dict[str, VibSymbol] = {}
        self.hybrid: list[Component] = []
        self.mode_tables: dict[Component, dict] = {}
        self.time_events: list[tuple[Component, object]] = []

        for comp in self.composites + self.leaves:
            for key, sym in comp.parameters().items():
                self.params[sym] = comp.value(key)
                self.names[path_of(sym)] = sym
        for comp in self.leaves:
            for var in comp.variables():
                self.variables.append(var)
                self.names[path_of(var)] = var
            for inp in comp.inputs():
                self.inputs.append(inp)
                self.names[path_of(inp)] = inp
            for i, expr in enumerate(comp.all_equations()):
                self.static.append(Equation(expr, (Origin(comp, f"equation {i + 1}:", expr),)))
            modes = comp.modes()
            if modes:
                self._check_modes(comp, modes)
                self.hybrid.append(comp)
                self.mode_tables[comp] = modes
            for ev in comp.time_events():
                self.time_events.append((comp, ev))
        for comp in self.composites:
            for i, expr in enumerate(comp.all_equations()):
                self.static.append(Equation(expr, (Origin(comp, f"equation {i + 1}:", expr),)))
            for pname, fl in comp.ports().items():
                if comp.path:  # exposed port names are aliases: medium.flange_a.s
                    for attr in fl.across + fl.flow:
                        self.names.setdefault(f"{comp.path}.{pname}.{attr}", getattr(fl, attr))
        self._connection_equations()
        self._check_symbols()

    # -- connections ------------------------------------------------------------
    def _connection_equations(self):
        """Connection sets as the connected components of the graph of every
        connect() of every composite (scipy.sparse.csgraph):
        ``connect(a, b)`` and ``connect(b, c)`` make one node, exactly as
        ``connect(a, b, c)`` (the equations do not depend on how it was written).
        Each set equates its across variables and sums its flow variables to zero,
        for any connector class; an unconnected port gets ``flow = 0``."""
        flanges: list[Connector] = [fl for comp in self.leaves for fl in comp.ports().values()]
        index = {id(fl): i for i, fl in enumerate(flanges)}
        rows, cols = [], []
        for comp in self.composites:
            for conn in comp.connections:
                first = index[id(conn.flanges[0])]
                for fl in conn.flanges[1:]:
                    rows.append(first)
                    cols.append(index[id(fl)])
        n = len(flanges)
        graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
        _, labels = connected_components(graph, directed=False)
        sets: dict[int, list[Connector]] = {}
        for i, label in enumerate(labels):      # in the order of the flanges
            sets.setdefault(int(label), []).append(flanges[i])
        for members in sets.values():
            if len({type(fl) for fl in members}) > 1:
                # each connect() is of one class, so only merging can mix them
                raise PortError(incompatible_message(members))
            if len(members) == 1:
                fl = members[0]
                for f in fl.flow:
                    self.static.append(Equation(getattr(fl, f), (Origin(
                        fl.owner, f"unconnected flange {fl.name}: {f} = 0",
                        kind="unconnected", flange=fl),)))
                continue
            label = "connect(" + ", ".join(m.path for m in members) + ")"
            ref = members[0]
            for a_name, f_name in zip(ref.across, ref.flow):
                what = "positions" if a_name == "s" else f"{a_name}"
                for fl in members[1:]:
                    self.static.append(Equation(getattr(fl, a_name) - getattr(ref, a_name),
                                                (Origin(label, f"equal {what}",
                                                        kind="connection"),)))
                self.static.append(Equation(sp.Add(*[getattr(fl, f_name) for fl in members]),
                                            (Origin(label, "forces sum to zero" if f_name == "f"
                                                    else f"{f_name} sum to zero",
                                                    kind="connection"),)))

    # -- checks -------------------------------------------------------------------
    def _check_modes(self, comp, modes):
        if not isinstance(modes, dict) or not modes:
            raise ParameterError(f"{comp.describe()}: modes() must return a non-empty dict")
        for mname, mode in modes.items():
            for g in mode.guards:
                if g.target not in modes:
                    raise ParameterError(
                        f"{comp.describe()}: guard '{g.name}' of mode '{mname}' targets "
                        f"unknown mode '{g.target}'; modes are " + ", ".join(modes))

    def _check_symbols(self):
        known = set(self.variables) | set(self.params) | set(self.inputs)
        bound = set()
        for comp in self.composites + self.leaves:
            bound.update(comp._param_syms.values())
        eqs = list(self.static)
        for comp, modes in self.mode_tables.items():
            for mname, mode in modes.items():
                for e in mode.equations:
                    eqs.append(Equation(sp.sympify(e), (Origin(comp, f"mode {mname}:",
                                                               kind="mode"),)))
        for eq in eqs:
            for s in eq.expr.free_symbols:
                base = s.base if isinstance(s, DerSym) else s
                if base in known or base is t or base in bound:
                    continue
                owner = getattr(base, "owner", None)
                raise ParameterError(
                    f"{eq.describe()} uses {path_of(base) if owner else base}, which belongs "
                    f"to {owner.describe() if owner else 'no component'} outside this network;"
                    " add that component to the system")

    # -- per mode -------------------------------------------------------------------
    def mode_equations(self, assignment: dict, zeros=frozenset()) -> list[Equation]:
        """Static equations plus the equations of each component's current mode, with
        the parameters in ``zeros`` folded to 0 (structural zeros)."""
        out = list(self.static)
        for comp in self.hybrid:
            mname = assignment[comp]
            for i, e in enumerate(self.mode_tables[comp][mname].equations):
                expr = sp.sympify(e)
                if isinstance(e, sp.Equality):
                    expr = e.lhs - e.rhs
                out.append(Equation(expr, (Origin(comp, f"mode '{mname}' equation {i + 1}:",
                                                  expr, kind="mode"),)))
        if zeros:
            fold = {z: sp.S.Zero for z in zeros}
            out = [Equation(eq.expr.xreplace(fold), eq.origins) for eq in out]
        return out

    def guards(self, assignment: dict):
        """(component, guard) pairs active in a mode assignment."""
        out = []
        for comp in self.hybrid:
            for g in self.mode_tables[comp][assignment[comp]].guards:
                out.append((comp, g))
        return out

    def lookup(self, name: str) -> VibSymbol:
        """Symbol by hierarchical name; ``der(name)`` gives its time derivative."""
        if name in self.names:
            return self.names[name]
        name = name.strip()
        if name.startswith("der(") and name.endswith(")"):
            inner = self.lookup(name[4:-1])
            if isinstance(inner, (VarSym, DerSym)):
                from ..symbols import der
                return der(inner)
        from ..errors import did_you_mean
        raise ParameterError(f"no variable or parameter named '{name}'"
                             f"{did_you_mean(name, self.names)}")
