"""The solver boundary (issue 9 item 1): solvers see a compiled model, not components.

``vibrolib/solvers`` imports nothing from ``vibrolib/components`` and nothing from
sympy: the symbol layer (``vibrolib/symbols.py``) sits below components and
assembly, and time events, impulses and diagnostics are evaluated through
functions the assembly compiled.
"""

from __future__ import annotations

import ast
import pathlib

import vibrolib

SOLVERS = pathlib.Path(vibrolib.__file__).parent / "solvers"


def imported_modules(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            yield ("." * node.level) + (node.module or "")


def test_solvers_import_neither_components_nor_sympy():
    bad = []
    for path in sorted(SOLVERS.glob("*.py")):
        for name in imported_modules(path):
            if "components" in name or name.split(".")[0] == "sympy":
                bad.append(f"{path.name}: {name}")
    assert bad == []


def test_symbols_sit_below_components_and_assembly():
    symbols = pathlib.Path(vibrolib.__file__).parent / "symbols.py"
    names = list(imported_modules(symbols))
    assert all(not n.startswith(".") for n in names), names    # no package import
    from vibrolib.components import base
    from vibrolib import symbols as layer
    assert base.der is layer.der and base.t is layer.t
