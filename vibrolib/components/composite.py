"""Composite components and systems: networks of components with exposed ports."""

from __future__ import annotations

from ..errors import ParameterError, PortError
from .base import Component
from .ports import Connection, Connector


class Composite(Component):
    """A subsystem of inner components, usable exactly like a primitive.

    Build one from a script::

        medium = Composite("medium", components=[spring, plug],
                           connections=[connect(spring.flange_b, plug.flange_a)],
                           ports={"flange_a": spring.flange_a, "flange_b": plug.flange_b})

    or subclass it, declare :class:`~vibrolib.components.base.Parameter` s and
    override :meth:`build`, which returns ``(components, connections, ports)``;
    inner parameters may be given as expressions of the composite's own
    parameters (``Spring("spring", k=self.k)``), which keeps them run-time
    inputs under the composite's name.
    """

    def __init__(self, name: str, components=(), connections=(), ports=None, **values):
        super().__init__(name, **values)
        from .ports import Connection
        if isinstance(components, Component) or not hasattr(components, "__iter__"):
            raise ParameterError(f"{self.describe()}: components must be a list of "
                                 f"components, got {components!r}; write components=[...]")
        if isinstance(connections, Connection) or not hasattr(connections, "__iter__"):
            raise PortError(f"{self.describe()}: connections must be a list of connect(...) "
                            f"results, got {connections!r}; write connections=[...]")
        if ports is not None and not isinstance(ports, dict):
            raise PortError(f"{self.describe()}: ports must be a dict {{name: flange}}, got "
                            f"{ports!r}")
        comps, conns, exposed = list(components), list(connections), dict(ports or {})
        built = self.build()
        if built is not None:
            b_comps, b_conns, b_ports = built
            comps += list(b_comps)
            conns += list(b_conns)
            exposed.update(b_ports or {})
        self.children: dict[str, Component] = {}
        for comp in comps:
            if not isinstance(comp, Component):
                raise ParameterError(f"{self.describe()}: {comp!r} is not a component")
            if comp.parent is not None:
                raise ParameterError(f"{comp.describe()} already belongs to "
                                     f"{comp.parent.describe()}; create a new component")
            if comp.name in self.children:
                raise ParameterError(f"{self.describe()}: two components are named "
                                     f"'{comp.name}'; names must be unique in a network")
            if comp.name in self._declarations:
                raise ParameterError(f"{self.describe()}: component name '{comp.name}' "
                                     "clashes with a parameter of the composite")
            comp.parent = self
            self.children[comp.name] = comp
        self.connections: list[Connection] = []
        for conn in conns:
            if not isinstance(conn, Connection):
                raise PortError(f"{self.describe()}: {conn!r} is not a connection; "
                                "use connect(a, b, ...)")
            for fl in conn.flanges:
                if not self._contains(fl.owner):
                    raise PortError(f"{self.describe()}: {conn} uses flange {fl.path}, whose "
                                    "component is not part of this network; add it to "
                                    "components=[...]")
            self.connections.append(conn)
        for pname, fl in exposed.items():
            if not isinstance(fl, Connector):
                raise PortError(f"{self.describe()}: exposed port '{pname}' is {fl!r}, "
                                "not a flange (a Connector)")
            if not self._contains(fl.owner):
                raise PortError(f"{self.describe()}: exposed port '{pname}' is flange "
                                f"{fl.path}, which is not inside this composite")
            self._ports[pname] = fl

    @property
    def path(self) -> str:
        """``""`` for the root of a network, so that its children are top-level names."""
        if self.parent is None:
            return ""
        return super().path

    def build(self):
        """Override to create inner components: return (components, connections, ports)."""
        return None

    def _contains(self, comp) -> bool:
        while comp is not None:
            if comp is self:
                return True
            comp = comp.parent
        return False

    def __getattr__(self, name):
        # exposed ports and children by name: medium.flange_a, medium.spring
        d = self.__dict__
        if "_ports" in d and name in d["_ports"]:
            return d["_ports"][name]
        if "children" in d and name in d["children"]:
            return d["children"][name]
        raise AttributeError(f"{type(self).__name__} '{d.get('name', '?')}' has no "
                             f"attribute, port or component '{name}'")

    def leaves(self):
        """All primitive components below this composite, depth first."""
        for comp in self.children.values():
            if isinstance(comp, Composite):
                yield from comp.leaves()
            else:
                yield comp

    def composites(self):
        """This composite and every composite below it."""
        yield self
        for comp in self.children.values():
            if isinstance(comp, Composite):
                yield from comp.composites()


class System(Composite):
    """A top-level network: ``System("name", components=[...], connections=[...])``."""
