"""What the scenes measure: rate of penetration, impacts, forces, amplitudes.

Every metric is computed over a *window* ``(t1, t2)`` of the run, by default
its second half (after the transient).  The functions take a
:class:`~vibrolib.Result` and read its variables by name, so they work for any
network that has the same names (``medium.plug.s`` for the plug, ``contact``
for the striker's contact).
"""

from __future__ import annotations

import numpy as np

from . import hermite


def default_window(result, window=None) -> tuple[float, float]:
    """``window`` or the second half of the run ``(t_end / 2, t_end)`` [s]."""
    if window is None:
        t_start, t_end = result.t_start, result.t_end
        return (t_start + t_end) / 2, t_end
    return float(window[0]), float(window[1])


def value_at(result, name, t) -> float:
    """Value of a continuous variable at ``t`` (linear between output points)."""
    times, values = result.t, result[name]
    return float(np.interp(t, times, values))


def reached(result, t) -> bool:
    """Whether the run got to time ``t`` (a failed run stops early)."""
    return result.t.size > 0 and t <= result.t[-1] + 1e-9 * max(1.0, abs(t))


def rop(result, window=None, plug="medium.plug.s") -> float | None:
    """Rate of penetration [m/s]: mean plug velocity ``(x4(t2) - x4(t1)) / (t2 - t1)``.

    ``None`` if the run did not reach ``t2``.
    """
    t1, t2 = default_window(result, window)
    if not reached(result, t2):
        return None
    return (value_at(result, plug, t2) - value_at(result, plug, t1)) / (t2 - t1)


def event_times(result, component, guard, window=None) -> np.ndarray:
    """Instants [s] of the events of one guard of one component within the window."""
    t1, t2 = default_window(result, window)
    return np.array([e.t for e in result.events
                     if e.component == component and e.guard == guard and t1 <= e.t <= t2])


def peak(result, name, window=None) -> float | None:
    """Largest value of ``name`` over the window [its unit] (None: no output there).

    Between the stored instants ``name`` is the cubic Hermite of its values and
    rates at both ends (:mod:`~vibrolib.scenes.hermite`, never across an event):
    the error is the solver's plus the interpolation's, ``h^4 |f''''| / 384`` on a
    step ``h``, below the solver's own at the steps it takes (not on a coarse
    ``t_eval``: 9 instants per period leave 1e-4).  An event instant inside the
    window or at its end counts with both values stored there (before and
    after).  A variable without a rate in some mode
    (:func:`~vibrolib.scenes.hermite.interpolation` says ``"linear"`` or
    ``"mixed"``, with a :class:`~vibrolib.scenes.hermite.SamplingWarning`) is
    read there from the stored points and straight lines between them, with the
    sampling's error ``h^2 |f''| / 8``.
    """
    t1, t2 = default_window(result, window)
    found = hermite.extremes(result, name, t1, t2)
    return None if found is None else found[1]


def minimum(result, name, window=None) -> float | None:
    """Smallest value of ``name`` over the window [its unit] (None: no output
    there); read as :func:`peak` reads the largest."""
    t1, t2 = default_window(result, window)
    found = hermite.extremes(result, name, t1, t2)
    return None if found is None else found[0]


def time_average(result, name, window=None) -> float | None:
    """Mean of ``name`` over exactly the window ``[t1, t2]`` [its unit].

    The integral of the cubic Hermite pieces (:func:`peak`), the partial
    intervals at ``t1`` and ``t2`` included, divided by ``t2 - t1`` (by the
    length the output covers, if it does not reach over the whole window).
    Error: the solver's plus ``h^5 |f''''| / 720`` per step ``h`` (the
    trapezoidal rule with end corrections); on the ``"linear"`` fallback the
    trapezoidal rule's ``h^3 |f''| / 12`` per step.  A window of zero length, or
    one meeting the output at a single instant, gives the value there (the larger
    at an event instant); None: no output in the window.
    """
    t1, t2 = default_window(result, window)
    found = hermite.integral(result, name, t1, t2)
    if found is None or found[1] <= 0:
        point = hermite.extremes(result, name, t1, t2)
        return None if point is None else point[1]
    return found[0] / found[1]


def impact_frequency(result, window=None, contact="contact") -> float | None:
    """Impacts per second [Hz]: 1 / mean interval between the contact's touches."""
    touches = event_times(result, contact, "touch", window)
    if touches.size < 2:
        return None
    return float(1.0 / np.mean(np.diff(touches)))


def cycle_amplitudes(times, values, phase, min_points=8):
    """First-harmonic amplitude of ``values`` in each cycle of a known ``phase`` [cycles].

    For each whole cycle ``k <= phase < k + 1`` the samples are fitted, by
    least squares, with ``a + b cos(2 pi phase) + c sin(2 pi phase)``; the
    amplitude is ``sqrt(b^2 + c^2)``, exact for a sinusoid whatever its phase
    and whatever the sampling (at least ``min_points`` samples per cycle).
    Returns ``(mid-cycle times, amplitudes)``.

    All cycles at once: the sums of the normal equations per cycle by
    ``np.add.reduceat`` over the samples ordered by phase (a sweep of 640 s
    has 77 000 cycles and 1.2 million samples: one mask per cycle over all
    samples took 9e10 comparisons).  The basis of a whole cycle sampled at
    ``min_points`` or more phases is close to orthogonal (normal matrix
    condition below 10 for 8 equally spaced samples), so the normal equations
    lose no digits worth having; the values are centred per cycle first so
    that a large mean (psi3 under the static thrust) does not either.
    """
    times, values, phase = (np.asarray(a, float) for a in (times, values, phase))
    if times.size == 0:
        return np.zeros(0), np.zeros(0)
    order = np.argsort(phase, kind="stable")
    times, values, phase = times[order], values[order], phase[order]
    cycle = np.floor(phase).astype(np.int64)
    starts = np.flatnonzero(np.concatenate([[True], np.diff(cycle) != 0]))
    counts = np.diff(np.append(starts, cycle.size))
    # the last cycle is incomplete
    starts, counts = starts[:-1], counts[:-1]
    keep = counts >= min_points
    starts, counts = starts[keep], counts[keep]
    if starts.size == 0:
        return np.zeros(0), np.zeros(0)
    seg = np.repeat(np.arange(starts.size), counts)
    sel = _ranges(starts, counts)
    at = np.r_[0, np.cumsum(counts)[:-1]]       # each cycle's first sample in ``sel``

    def total(x):
        return np.add.reduceat(x, at)

    w = 2 * np.pi * phase[sel]
    c, s = np.cos(w), np.sin(w)
    v = values[sel]
    v = v - (total(v) / counts)[seg]

    n = counts.astype(float)
    sc, ss = total(c), total(s)
    N = np.empty((starts.size, 3, 3))
    N[:, 0, 0] = n
    N[:, 0, 1] = N[:, 1, 0] = sc
    N[:, 0, 2] = N[:, 2, 0] = ss
    N[:, 1, 1] = total(c * c)
    N[:, 2, 2] = total(s * s)
    N[:, 1, 2] = N[:, 2, 1] = total(c * s)
    rhs = np.stack([total(v), total(v * c), total(v * s)], axis=1)
    coef = np.linalg.solve(N, rhs[:, :, None])[:, :, 0]
    mids = total(times[sel]) / n
    return mids, np.hypot(coef[:, 1], coef[:, 2])


def _ranges(starts, counts):
    """``concatenate([arange(a, a + n) for a, n in zip(starts, counts)])``, vectorised."""
    offsets = np.repeat(starts - np.r_[0, np.cumsum(counts)[:-1]], counts)
    return np.arange(counts.sum()) + offsets


# ----------------------------------------------------------------------------- per scene
def final_values(model, result) -> dict:
    """State variables at the end of the run (left limits), by the scene's short names."""
    return {key: result.final(name) for key, name in model.system.final_variables().items()}


def output_names(model) -> list[str]:
    """The variables a scene writes to CSV (besides ``t``)."""
    return list(model.system.output_variables())


def scene_metrics(model, result, window=None, params=None) -> dict:
    """The metrics of a scene's run over the window: the scene's own
    (:meth:`~vibrolib.scenes.base.Scene.metrics`), and ``window`` [s].

    Penetration: ``rop`` [m/s], ``p_over_d`` (P: the mean excitation force,
    ``I f`` or ``F0 tau f``, 0 for sine and sweep), ``slip_episodes`` (plug
    yields).  Self-excited also: ``impacts`` (touches), ``impact_frequency``
    [Hz], ``peak_contact_force``, ``mean_contact_force`` (P) and
    ``min_medium_force`` [N]; the medium's metrics are ``None`` for the rigid
    anvil.  All ``None`` if the run stopped before the window's end.
    """
    from .common import parameter_values
    system = model.system
    t1, t2 = default_window(result, window)
    if reached(result, t2):
        out = system.metrics(result, (t1, t2), parameter_values(system, params))
    else:
        # a failed run: the window is not covered, report nothing rather than a part
        out = {key: None for key in system.METRICS}
    out["window"] = [t1, t2]
    return out
