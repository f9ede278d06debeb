"""Solvers: the IDA wrapper, consistent initialisation and the hybrid loop."""

from . import exact  # noqa: F401 (registers "exact")
from .hybrid import simulate
from .result import EventRecord, Result

__all__ = ["simulate", "Result", "EventRecord"]
