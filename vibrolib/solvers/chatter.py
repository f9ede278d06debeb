"""Chattering: more mode switches in a short window than the system can make.

A model whose guards hold on both sides of a surface, or whose switches
accumulate (Zeno behaviour), would otherwise switch forever at one instant.
The window is ten of the system's fastest time scales (its modes' eigenvalues,
its time events; :mod:`~vibrolib.solvers.timescales`), never a fraction of the
horizon, so the same model chatters or not whatever the run's length.
"""

from __future__ import annotations

import math
from collections import Counter, deque

from ..errors import ChatteringError
from .schedule import rounding


class ChatterMonitor:
    """Counts mode switches in a sliding window; too many stop the run."""

    def __init__(self, max_events: int, window: float | None, scales):
        self.max_events = max_events
        self.user_window = window
        self.scales = scales
        self.recent = deque()

    def window(self, t) -> float:
        """The window [s]: the user's, or ten of the fastest time scales."""
        if self.user_window is not None:
            return self.user_window
        fastest = self.scales.fastest
        return 10.0 * fastest if math.isfinite(fastest) else rounding(t)

    def switched(self, t, label) -> None:
        """Record a switch of the guard ``label`` at ``t``; raise when too many."""
        self.recent.append((t, label))
        window = self.window(t)
        while self.recent and self.recent[0][0] < t - window:
            self.recent.popleft()
        if len(self.recent) > self.max_events:
            counts = Counter(lbl for _, lbl in self.recent)
            worst, n = counts.most_common(1)[0]
            raise ChatteringError(
                f"chattering at t = {t:.12g} s: {len(self.recent)} mode switches within "
                f"{window:.3g} s (ten of the system's fastest time scales), most by {worst} "
                f"({n} times). The model "
                "switches faster than it can move (Zeno behaviour or a guard that holds on "
                "both sides); check that guard, or raise chatter=(max_events, window)")
