"""Solvers: the IDA wrapper, consistent initialisation and the hybrid loop."""

from .hybrid import simulate
from .result import EventRecord, Result

__all__ = ["simulate", "Result", "EventRecord"]
