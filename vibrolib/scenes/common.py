"""Helpers shared by the scenes: parameter tables and values."""

from __future__ import annotations

import vibrolib as vl


def scene_parameters(system_class) -> dict:
    """The :class:`~vibrolib.Parameter` declarations of a scene class, by name."""
    return {name: decl for name, decl in system_class._declarations.items()
            if isinstance(decl, vl.Parameter)}


def parameter_values(system, params=None):
    """``value(name)``: a scene parameter's value, ``params`` overriding the built ones."""
    params = dict(params or {})

    def value(name):
        return float(params[name]) if name in params else system.value(name)
    return value
