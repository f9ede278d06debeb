"""Assembly: a network of components becomes an index-1 DAE.

Stages, in order: :mod:`.flatten` (names, connection sets), :mod:`.eliminate`
(aliases and explicit linear equations), :mod:`.structure` (matching and
structural errors), :mod:`.index` (Pantelides and dummy derivatives),
:mod:`.codegen` (residual, Jacobian, guards); :mod:`.model` runs them per mode.
"""

from .model import CompiledMode, Model, assemble

__all__ = ["assemble", "Model", "CompiledMode"]
