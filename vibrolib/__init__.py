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
"""

from .assembly import Model, assemble
from .components import *  # noqa: F401,F403
from .components import __all__ as _components_all
from .errors import (BudgetExceededError, ChatteringError, DefaultParameterWarning,
                     InitializationError, OverDeterminedError, ParameterError, PortError,
                     PrecisionWarning, SimulationError,
                     SimulationInterrupted, SingularError, StructuralError, UnderDeterminedError,
                     VibrolibError)
from .solvers import EventRecord, Result, simulate

__version__ = "0.1.0"

__all__ = list(_components_all) + [
    "assemble", "Model", "simulate", "Result", "EventRecord", "VibrolibError",
    "ParameterError", "PortError", "PrecisionWarning", "StructuralError", "OverDeterminedError",
    "UnderDeterminedError", "SingularError", "InitializationError", "SimulationError",
    "ChatteringError", "BudgetExceededError", "SimulationInterrupted",
    "DefaultParameterWarning",
]
