"""vibrolib: acausal component models of vibro-impact machines, solved with SUNDIALS IDA.

Build a network of components, assemble it into a DAE, simulate::

    import vibrolib as vl
    bit = vl.Mass("bit", m=10.0)
    spring = vl.Spring("spring", k=1e6)
    rock = vl.Fixed("rock")
    system = vl.System("oscillator", components=[bit, spring, rock],
                       connections=[vl.connect(bit.flange_b, spring.flange_a),
                                    vl.connect(spring.flange_b, rock.flange)])
    model = vl.assemble(system)
    result = vl.simulate(model, t_end=0.1, init={"bit.v": 1.0}, rtol=1e-9)
    result["bit.s"], result["spring.f"]

The components, ``assemble`` and ``simulate`` are loaded on first use (they
import sympy and scipy, about a second): ``import vibrolib`` alone is light, so
that the command line can answer Ctrl-C cleanly from its first instant.
"""

from importlib import import_module as _import_module

from .errors import (BudgetExceededError, ChatteringError, DefaultParameterWarning,
                     InitializationError, OverDeterminedError, ParameterError, PortError,
                     PrecisionWarning, SimulationError, SimulationInterrupted, SingularError,
                     StructuralError, UnderDeterminedError, VibrolibError)
from .sweep import sweep, sweep_plot


__version__ = "0.1.0"

_FROM = {"assemble": "assembly", "Model": "assembly",
         "simulate": "solvers", "Result": "solvers", "EventRecord": "solvers"}
_SUBPACKAGES = ("assembly", "components", "solvers", "scenes", "cli", "figures", "ui",
                "symbols", "work_precision")
_ERRORS = [
    "VibrolibError", "ParameterError", "PortError", "StructuralError", "OverDeterminedError",
    "UnderDeterminedError", "SingularError", "InitializationError", "SimulationError",
    "ChatteringError", "BudgetExceededError", "SimulationInterrupted", "PrecisionWarning",
    "DefaultParameterWarning",
]


def __getattr__(name):
    # PEP 562: the heavy parts are imported when first asked for
    if name in _FROM:
        value = getattr(_import_module(f".{_FROM[name]}", __name__), name)
    elif name == "__all__":
        components = _import_module(".components", __name__)
        value = list(components.__all__) + list(_FROM) + ["sweep", "sweep_plot"] + _ERRORS
    elif name in _SUBPACKAGES:
        return _import_module(f".{name}", __name__)
    else:
        components = _import_module(".components", __name__)
        if name not in components.__all__:
            raise AttributeError(f"module 'vibrolib' has no attribute {name!r}")
        value = getattr(components, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")))
