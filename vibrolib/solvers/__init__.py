"""Solvers: the IDA wrapper, consistent initialisation and the hybrid loop."""

from .hybrid import simulate
from . import exact  # noqa: F401,E402 (registers "exact", after "ida")
from .result import EventRecord, Result

__all__ = ["simulate", "Result", "EventRecord"]
