"""The tolerances of a run and the magnitudes they are measured against.

IDA weighs the error of each unknown by ``rtol * |y| + atol``.  The loop needs
the same scale for its own decisions (a guard's band, the projection onto a
switching surface), with ``|y|`` the largest magnitude an unknown has had so
far in the run: a velocity found at a root is off by the tolerance of the
velocity's scale, not by that of zero.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import PrecisionWarning


class Tolerances:
    """``rtol``, the absolute tolerance of each unknown, and the largest magnitude
    of each unknown seen so far."""

    def __init__(self, rtol, atol_default, atol_map):
        self.rtol = rtol
        self.atol_default = atol_default
        self.atol_map = atol_map
        # the scalar: Newton's iterations use the smallest of all
        self.atol = min([atol_default, *atol_map.values()])
        # the largest magnitudes, one slot per unknown seen in any mode (a state
        # keeps its slot across modes); per mode the slots of its unknowns, so
        # that the loop's per-event questions are one indexing each
        self._slot: dict = {}
        self._mag = np.zeros(16)
        self._slots: dict = {}
        self._vectors: dict = {}

    def slots(self, mode) -> np.ndarray:
        """Indices of ``mode``'s unknowns in the magnitude store (once per mode)."""
        idx = self._slots.get(mode.key)
        if idx is None:
            for s in mode.y_syms:
                if s not in self._slot:
                    self._slot[s] = len(self._slot)
            if len(self._slot) > self._mag.size:
                self._mag = np.concatenate([self._mag, np.zeros(2 * len(self._slot))])
            idx = self._slots[mode.key] = np.array([self._slot[s] for s in mode.y_syms],
                                                   dtype=np.intp)
        return idx

    @property
    def magnitude(self) -> dict:
        """``{symbol: largest |value| seen}`` (for diagnostics; built on demand)."""
        return {s: float(self._mag[k]) for s, k in self._slot.items()}

    def atol_vector(self, mode) -> np.ndarray:
        """The absolute tolerance of each unknown of ``mode``."""
        vec = self._vectors.get(mode.key)
        if vec is None:
            vec = np.array([self.atol_map.get(s, self.atol_default) for s in mode.y_syms])
            self._vectors[mode.key] = vec
        return vec

    def scale_of(self, mode) -> np.ndarray:
        """The largest |value| seen so far of each unknown of ``mode`` (a new array)."""
        idx = self.slots(mode)          # first: it may grow (replace) the store
        return self._mag[idx]

    def weights(self, mode, y) -> np.ndarray:
        """``rtol * max(|y|, largest |y| seen) + atol`` per unknown of ``mode``."""
        return self.rtol * np.maximum(np.abs(np.asarray(y, float)), self.scale_of(mode)) \
            + self.atol_vector(mode)

    def remember(self, seg) -> None:
        """Largest |value| of every unknown of a finished segment."""
        n = seg.mode.n
        if not seg.t or n == 0:
            return
        peak = np.abs(seg.rows()[0]).max(axis=0)
        idx = self.slots(seg.mode)
        # (a NaN peak leaves the magnitude as it was: fmax takes the number; the
        # magnitudes are never NaN nor -0, so this is where(peak > old, peak, old))
        self._mag[idx] = np.fmax(self._mag[idx], peak)

    # -- what the user is told at the end of a run --------------------------------------
    def report_unresolved_motion(self, result) -> None:
        """Warn where a state never got above 100 times its absolute tolerance: its
        motion is not resolved (impulses of 1e-6 N s with atol 1e-10 m missed 18 of
        27 contacts; atol = 1 m reported a plug advance of 0 for 0.27 m)."""
        if result.segments:
            self.remember(result.segments[-1])
        seen = {}
        magnitude = self.magnitude
        for seg_mode in {id(s.mode): s.mode for s in result.segments}.values():
            atol = self.atol_vector(seg_mode)
            for j, sym in enumerate(seg_mode.y_syms):
                if not seg_mode.differential[j]:
                    continue
                peak = magnitude.get(sym, 0.0)
                # (below 1e-6 atol it is rounding noise of a state at rest)
                if 1e-6 * atol[j] < peak < 100.0 * atol[j]:
                    seen[seg_mode.names[j]] = (peak, atol[j])
        if not seen:
            return
        text = ("the motion is below the absolute tolerance: " + ", ".join(
            f"{n} reaches only {pk:.3g} with atol {a:.3g}" for n, (pk, a) in sorted(seen.items()))
            + "; its values and the switches it causes are not resolved. Give these "
            "variables a smaller absolute tolerance (atol={name: value}, about 1e-6 of "
            "their scale)")
        result.warnings.append(text)
        warnings.warn(text, PrecisionWarning, stacklevel=4)

    @staticmethod
    def report_floors(solvers, result) -> None:
        """Say where the rounding floor raised the user's atol (a limit, not a fault)."""
        raised = {}
        for s in solvers:
            for i, (user, floor) in getattr(s, "raised", {}).items():
                name = s.mode.names[i]
                if floor > raised.get(name, (0.0, 0.0))[1]:
                    raised[name] = (user, floor)
        if not raised:
            return
        text = ("atol below the rounding floor of double precision was raised: "
                + ", ".join(f"{n} from {u:.3g} to {f:.3g}" for n, (u, f) in sorted(raised.items()))
                + " (100 ulps of the largest value of each; IDA's error test cannot pass "
                "below it)")
        result.warnings.append(text)
        warnings.warn(text, PrecisionWarning, stacklevel=4)
