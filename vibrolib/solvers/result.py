"""The result of a simulation: trajectories by name, statistics and the event log."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..symbols import VarSym, VibSymbol, path_of
from ..errors import ParameterError, did_you_mean


class StateValues:
    """The states (differential variables) of a mode at one instant, for the event
    log: their values are copied now, the ``{name: value}`` dict is built when first
    asked for (the log of a long run has many records, few are ever read)."""

    __slots__ = ("names", "values", "_dict")

    def __init__(self, mode, y):
        names, idx, every = _state_index(mode)
        y = np.asarray(y, dtype=float)
        self.names = names
        self.values = y.tolist() if every else y[idx].tolist()
        self._dict = None

    def as_dict(self) -> dict:
        if self._dict is None:
            self._dict = dict(zip(self.names, self.values))
        return self._dict


_FIELDS = ("t", "component", "guard", "mode_before", "mode_after", "state_before",
           "state_after", "kind")


class _States:
    """An EventRecord's ``state_before``/``state_after``: a dict, built from the
    record's :class:`StateValues` (kept in ``slot``) on first access."""

    def __init__(self, slot):
        self.slot = slot

    def __get__(self, record, owner=None):
        if record is None:
            return self
        value = getattr(record, self.slot)
        if isinstance(value, StateValues):
            value = value.as_dict()
            setattr(record, self.slot, value)
        return value

    def __set__(self, record, value):
        setattr(record, self.slot, value)


class EventRecord:
    """One event: a mode switch, a time event or an impulse.

    ``state_before`` and ``state_after`` map the names of the states (the
    differential variables of the modes before and after) to their values.
    (Either may be given as a :class:`StateValues`; the dict is then built on
    first access, once, and shared by the records given the same object.)
    """

    __slots__ = ("t", "component", "guard", "mode_before", "mode_after", "_before",
                 "_after", "kind")

    def __init__(self, t: float, component: str, guard: str, mode_before: str,
                 mode_after: str, state_before, state_after, kind: str = "guard"):
        self.t = t
        self.component = component
        self.guard = guard
        self.mode_before = mode_before
        self.mode_after = mode_after
        self._before = state_before
        self._after = state_after
        self.kind = kind

    state_before = _States("_before")
    state_after = _States("_after")

    def _fields(self):
        return tuple(getattr(self, f) for f in _FIELDS)

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._fields() == other._fields()

    __hash__ = None     # (mutable, as the dataclass it replaces)

    def __repr__(self):
        return "EventRecord(" + ", ".join(f"{f}={getattr(self, f)!r}" for f in _FIELDS) + ")"

    def __getstate__(self):
        return self._fields()

    def __setstate__(self, state):
        for f, v in zip(_FIELDS, state):
            setattr(self, f, v)


class Segment:
    """Output between two events, in the variable layout of one compiled mode.

    The instants are a list of floats (:attr:`t`); the states are kept in the
    blocks they came in (a 2-D array of rows per :meth:`add_many`, one row per
    :meth:`add`), not as a list of rows: a sweep stores millions of instants, and
    a row view costs a Python object each (about 0.3 us and 100 bytes)."""

    def __init__(self, mode, p):
        self.mode = mode
        self.p = p.copy()
        self.t: list = []
        self._y: list = []      # blocks of rows (2-D), together len(self.t) rows
        self._yp: list = []
        self._arrays = None     # (t, Y, YP) built by arrays(), until the next change

    def add(self, t, y, yp):
        """Store one instant (the arrays are kept, not copied: pass fresh ones)."""
        self._arrays = None
        self.t.append(float(t))
        self._y.append(np.asarray(y, dtype=float).reshape(1, -1))
        self._yp.append(np.asarray(yp, dtype=float).reshape(1, -1))

    def add_many(self, times, ys, yps):
        """Store several instants at once: ``ys``, ``yps`` one row per instant (a fresh
        2-D array is kept as it is, not copied; a list of rows is stacked)."""
        times = times.tolist() if isinstance(times, np.ndarray) else [float(t) for t in times]
        if not times:
            return
        self._arrays = None
        self.t.extend(times)
        n = self.mode.n
        self._y.append(ys if _is_rows(ys) else np.asarray(ys, dtype=float).reshape(-1, n))
        self._yp.append(yps if _is_rows(yps) else np.asarray(yps, dtype=float).reshape(-1, n))

    def rows(self):
        """``(Y, YP)``: the stored states and derivatives as two 2-D arrays, one row per
        instant (the block itself if there is one, else a concatenation)."""
        if not self._y:
            n = self.mode.n
            return np.zeros((0, n)), np.zeros((0, n))
        if len(self._y) == 1:
            return self._y[0], self._yp[0]
        return np.concatenate(self._y), np.concatenate(self._yp)

    def flat_y(self) -> np.ndarray:
        """The stored states one row after the other in one 1-D array."""
        return self.rows()[0].reshape(-1)

    def drop_after(self, t):
        """Remove the instants after ``t`` (a step taken again from ``t``)."""
        k = len(self.t)
        while k and self.t[k - 1] > t:
            k -= 1
        if k == len(self.t):
            return
        self._arrays = None
        del self.t[k:]
        for blocks in (self._y, self._yp):
            kept = 0
            for i, block in enumerate(blocks):
                if kept + block.shape[0] >= k:
                    blocks[i] = block[:k - kept]
                    del blocks[i + 1:]
                    break
                kept += block.shape[0]
            if blocks and blocks[-1].shape[0] == 0:
                blocks.pop()

    def arrays(self):
        """``(t, Y, YP)``: the instants and the states, one column per instant
        (built once and kept until the rows change: every variable read of a result
        asks again)."""
        if self._arrays is not None and self._arrays[0].size == len(self.t):
            return self._arrays
        n = self.mode.n
        t = np.asarray(self.t, dtype=float)
        if not self.t:
            return t, np.zeros((n, 0)), np.zeros((n, 0))
        Y, YP = self.rows()
        out = (t, Y.T, YP.T)
        self._arrays = out
        return out


def _is_rows(a) -> bool:
    return isinstance(a, np.ndarray) and a.ndim == 2 and a.dtype == float


@dataclass
class Stats:
    steps: int = 0
    residual_evals: int = 0
    jacobian_evals: int = 0
    events: int = 0
    restarts: int = 0
    modes_compiled: int = 0
    compile_time_s: float = 0.0
    runtime_s: float = 0.0
    #: IDA's callbacks: "C" (compiled) or "Python (<why>)"; several modes' joined by "; "
    callbacks: str = ""

    def as_dict(self):
        return dict(self.__dict__)


class Result:
    """Simulation output.

    ``result["bit.s"]`` is the trajectory of any variable of the network over
    ``result.t`` (eliminated variables are computed on demand); at an event the
    instant appears twice, with the values just before and just after.
    ``result["friction.mode"]`` is the mode of a hybrid component as integer codes
    (``result.mode_codes("friction")`` maps them to names).
    ``result.events`` is the event log, ``result.stats`` the solver statistics,
    ``result.success`` tells whether the run reached its end; a failed run keeps
    everything computed up to the failure and says why in ``result.message``.
    """

    def __init__(self, model, p, t_start, t_end):
        self.model = model
        self.p = p
        self.t_start, self.t_end = t_start, t_end
        self.segments: list[Segment] = []
        self.events: list[EventRecord] = []
        self.stats = Stats()
        self.success = True
        self.status = "ok"
        self.message = "the run reached t_end"
        self.error = None
        self.warnings: list[str] = []     # limits met (e.g. tolerances raised to a floor)
        self._cache: dict = {}

    # -- time axis ----------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        if "__t" not in self._cache:
            parts = [np.asarray(s.t, dtype=float) for s in self.segments]
            self._cache["__t"] = np.concatenate(parts) if parts else np.zeros(0)
        return self._cache["__t"]

    def _symbol(self, name):
        if isinstance(name, VibSymbol):
            return name
        try:
            return self.model.flat.lookup(name)
        except ParameterError:
            raise KeyError(f"no variable named '{name}'"
                           f"{did_you_mean(name, self.model.flat.names)}") from None

    def __getitem__(self, name) -> np.ndarray:
        if isinstance(name, str) and name.endswith(".mode") \
                and self._hybrid_component(name[:-5]) is not None:
            return self._mode_trajectory(name[:-5])
        sym = self._symbol(name)
        key = sym
        if key not in self._cache:
            if sym in self.model.p_index:
                k = self.model.p_index[sym]
                parts = [np.full(len(seg.t), seg.p[k]) for seg in self.segments]
                self._cache[key] = np.concatenate(parts) if parts else np.zeros(0)
            else:
                self._cache[key] = self._over_segments(lambda mode: mode.evaluator([sym]))
        return self._cache[key]

    def _groups(self):
        """``(total, [(segment, T, Y, YP, where, members)])``: the output of the
        ``members`` (segments, in order) of each mode and parameter set in one block
        of columns, and where its instants go in the whole ``t`` (built on the first
        read, after the run; each segment's :meth:`Segment.arrays` then are views
        into its group's block, not copies)."""
        got = self._cache.get("__groups")
        if got is not None:
            return got
        index: dict = {}
        total = 0
        for seg in self.segments:
            k = len(seg.t)
            if k:
                index.setdefault((id(seg.mode), seg.p.tobytes()), (seg, []))[1].append(
                    (total, seg))
                total += k
        groups = []
        for seg0, members in index.values():
            if len(members) == 1:
                at, seg = members[0]
                T, Y, YP = seg.arrays()
                groups.append((seg, T, Y, YP, slice(at, at + T.size), [seg]))
                continue
            n = seg0.mode.n
            T = np.array([x for _, seg in members for x in seg.t], dtype=float)
            Y = np.concatenate([b for _, seg in members for b in seg._y]).reshape(
                T.size, n).T
            YP = np.concatenate([b for _, seg in members for b in seg._yp]).reshape(
                T.size, n).T
            a = 0
            for _, seg in members:
                b = a + len(seg.t)
                seg._arrays = (T[a:b], Y[:, a:b], YP[:, a:b])
                a = b
            where = np.concatenate([np.arange(at, at + len(seg.t)) for at, seg in members])
            groups.append((seg0, T, Y, YP, where, [seg for _, seg in members]))
        got = self._cache["__groups"] = (total, groups)
        return got

    def _over_segments(self, function_of):
        """One function of the states (``function_of(mode)`` gives it per compiled mode:
        ``f(t, Y, YP, p)`` -> rows) over every output instant, in order.  Segments of
        the same mode and parameters are evaluated at once (a run of thousands of
        events has thousands of segments but few modes: :meth:`_groups`)."""
        total, groups = self._groups()
        out = np.empty(total)
        for seg, T, Y, YP, where, _ in groups:
            out[where] = function_of(seg.mode)(T, Y, YP, seg.p)[0]
        return out

    # -- modes of the hybrid components ----------------------------------------------
    def _hybrid_component(self, path):
        for comp in self.model.flat.hybrid:
            if comp.path == path:
                return comp
        return None

    def mode_codes(self, component) -> dict:
        """``{code: mode name}`` of a hybrid component (by path, e.g. ``"friction"``):
        the codes of ``result["friction.mode"]``, in the order of its ``modes()``."""
        comp = self._hybrid_component(component)
        if comp is None:
            hybrid = ", ".join(c.path for c in self.model.flat.hybrid) or "none"
            raise KeyError(f"'{component}' is not a hybrid component of this model; its "
                           f"hybrid components are: {hybrid}")
        return dict(enumerate(self.model.flat.mode_tables[comp]))

    def _mode_trajectory(self, path):
        """Integer mode codes of one component over ``t`` (each event instant twice:
        the mode before and the mode after)."""
        key = ("__mode", path)
        if key not in self._cache:
            comp = self._hybrid_component(path)
            codes = {name: code for code, name in self.mode_codes(path).items()}
            parts = []
            for seg in self.segments:
                if not seg.t:
                    continue
                mode = dict(zip(seg.mode.model.hybrid, seg.mode.key))[comp]
                parts.append(np.full(len(seg.t), codes[mode], dtype=np.int64))
            self._cache[key] = np.concatenate(parts) if parts else np.zeros(0, np.int64)
        return self._cache[key]

    def evaluate(self, expr) -> np.ndarray:
        """Any sympy expression of the network's symbols (e.g. a power) over ``t``."""
        return self._over_segments(lambda mode: mode.expression_evaluator([expr]))

    def names(self) -> list[str]:
        """Names of all variables that can be read."""
        return sorted(n for n, s in self.model.flat.names.items() if isinstance(s, VarSym))

    def final(self, name) -> float:
        """Value at the end of the run (the left limit: events at t_end not applied)."""
        values = self[name]
        if values.size == 0:
            raise ValueError("the result holds no output")
        return float(values[-1])

    def modes_at_end(self) -> dict:
        if not self.segments:
            return {}
        mode = self.segments[-1].mode
        return {c.path: m for c, m in zip(mode.model.hybrid, mode.key)}

    def to_dataframe(self, names=None):
        """A pandas DataFrame with ``t`` and the named variables (pandas required)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe() needs pandas: pip install pandas") from None
        names = list(names) if names is not None else self.names()
        return pd.DataFrame({"t": self.t, **{n: self[n] for n in names}})

    def to_csv(self, path, names=None):
        """Write ``t`` and the named variables (default: all) as CSV."""
        names = list(names) if names is not None else self.names()
        cols = [self.t] + [self[n] for n in names]
        data = np.column_stack(cols) if cols[0].size else np.zeros((0, len(cols)))
        np.savetxt(path, data, delimiter=",", header=",".join(["t"] + names), comments="",
                   fmt="%.17g")

    def __repr__(self):
        return (f"<Result {self.status}: t in [{self.t_start:g}, "
                f"{self.t[-1] if self.t.size else self.t_start:g}] of {self.t_end:g} s, "
                f"{self.t.size} points, {len(self.events)} events>")


def _state_index(mode):
    """``(names, indices, every)`` of the differential variables of ``mode`` (once per
    mode: names are built from the component tree); ``every``: all unknowns are."""
    named = mode.__dict__.get("_state_index")
    if named is None:
        idx = np.flatnonzero(mode.differential)
        named = mode._state_index = ([path_of(mode.y_syms[i]) for i in idx], idx,
                                     idx.size == mode.n)
    return named
