"""Work-precision: error against run time for each solver and tolerance.

::

    vibrolib work-precision penetration --set excitation=impulse --set f=15 \\
        --rtols 1e-4,1e-6,1e-8,1e-10 --solvers ida,exact --reference exact --out wp

Each solver runs the scene at each tolerance ``repeat`` times (median CPU
time, ``time.process_time``); every run is compared with one reference run on
a common output grid:

* ``err_x3``, ``err_x4``: largest difference of the bit's and the plug's
  positions (``bit.s``, ``medium.plug.s``) relative to the reference's largest
  magnitude;
* ``err_events_s``: largest difference of the event instants [s] (``inf`` when
  the sequence of events differs);
* ``err_rop``: relative difference of the rate of penetration (the mean plug
  velocity over the second half).

``reference="exact"`` is the exact solver at rtol 1e-12 (it applies to scene A,
whose every mode is linear); ``"tight"`` is IDA at ``min(rtols) / 100``
(at least 1e-13).  The table is printed and written to ``work_precision.csv``
with a log-log plot ``work_precision.png`` (error of x3 and x4 against CPU time).
"""

from __future__ import annotations

import csv
import math
import os
import statistics
import time

import numpy as np

from .errors import ParameterError

DEFAULT_RTOLS = (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)
POSITIONS = ("bit.s", "medium.plug.s")
COLUMNS = ("solver", "rtol", "cpu_s", "cpu_min_s", "cpu_max_s", "steps", "events", "err_x3",
           "err_x4", "err_events_s", "err_rop")


def _build(scene_name, params):
    """The scene's model with ``params`` (names as in ``simulate --set``) built in."""
    import vibrolib as vl
    from .scenes import find
    entry = find(scene_name)
    choice, options, values = entry.resolve(dict(params or {}))
    cls = entry.scene_class(choice)
    return vl.assemble(cls(scene_name.replace("-", "_"), **options, **values))


def _atol(rtol):
    # positions O(1e-3 .. 1) m and velocities O(1 .. 10) m/s: the CLI's 1e-10 at 1e-8
    return 1e-2 * rtol


def _on_grid(res, name, grid):
    """``name`` at each instant of ``grid``: the last output at or before it (after
    an event, the state after it)."""
    idx = np.clip(np.searchsorted(res.t, grid, side="right") - 1, 0, None)
    return res[name][idx]


def largest_difference(res, ref, grid, name) -> tuple[float, float]:
    """``(max |res - ref|, max |ref|)`` of variable ``name`` over ``grid`` [its unit]."""
    want = _on_grid(ref, name, grid)
    return (float(np.abs(_on_grid(res, name, grid) - want).max()),
            float(np.abs(want).max()))


def event_time_error(res, ref) -> float:
    """Largest difference of the event instants [s]; ``inf`` when the sequences of
    (component, guard) differ, 0 for no events."""
    got = [(e.component, e.guard) for e in res.events]
    want = [(e.component, e.guard) for e in ref.events]
    if got != want:
        return math.inf
    dt = [abs(a.t - b.t) for a, b in zip(res.events, ref.events)]
    return float(max(dt)) if dt else 0.0


def _errors(res, ref, grid, names):
    from .scenes import metrics
    out = {}
    for key, name in zip(("err_x3", "err_x4"), names):
        diff, scale = largest_difference(res, ref, grid, name)
        out[key] = diff / (scale or 1.0)
    out["err_events_s"] = event_time_error(res, ref)
    r, r_ref = metrics.rop(res), metrics.rop(ref)
    out["err_rop"] = (abs(r - r_ref) / abs(r_ref) if r is not None and r_ref
                      else math.nan)
    return out


# ----------------------------------------------------------------------------- one run's errors
EXACT_NOTE = ("the exact solver's result depends on rtol and atol only through its guard bands "
              "at restarts: these differences measure that dependence alone, not its rounding "
              "error (scene A against an independent closed form: tests/test_scene_a_exact.py)")


SAMPLING_REFINE = 4
"""How much finer than a run's output instants :func:`estimate_errors` samples its
reference to estimate the sampling error of the metrics."""


def refined(grid, factor=SAMPLING_REFINE):
    """``grid`` with every interval split into ``factor`` equal parts (the original
    instants kept exactly; sorted, each instant once)."""
    grid = np.asarray(grid, float)
    if grid.size < 2:
        return grid
    parts = grid[:-1, None] + np.diff(grid)[:, None] * (np.arange(factor) / factor)
    parts[:, 0] = grid[:-1]
    # (instants closer than a rounding unit, as events beside output instants, would
    # give repeated points)
    return np.unique(np.append(parts.ravel(), grid[-1]))


def error_reference(model, solver, rtol) -> tuple[str, str, float]:
    """The reference run that estimates the error of a run: ``(label, solver, rtol)``.

    The exact solver where it applies to ``model`` and the run is not already
    exact (label ``"exact"``); otherwise the run's own solver at ``rtol / 100``
    (label ``"rtol=..."``).  Raises :class:`~vibrolib.ParameterError` when
    ``rtol / 100`` is below 1e-14 (no tighter run is possible).
    """
    from .solvers import integrator
    ref_rtol = rtol / 100
    if solver != "exact" and "exact" in integrator.names():
        try:
            integrator.integrator_class("exact").check_model(model)
        except ParameterError:
            pass                    # a non-linear mode: the tighter run of the same solver
        else:
            return "exact", "exact", max(ref_rtol, 1e-14)
    if ref_rtol < 1e-14:
        raise ParameterError(f"estimating the error at rtol = {rtol:g} needs a reference at "
                             f"rtol / 100 = {ref_rtol:g}, below the 1e-14 a run can reach; "
                             "valid: rtol >= 1e-12 (or a network the exact solver takes)")
    return f"rtol={ref_rtol:g}", solver, ref_rtol


def _difference(a, b):
    if a is None or b is None:
        return None
    if isinstance(a, (list, tuple)):
        return None
    return abs(a - b)


def estimate_errors(model, result, t_end, *, params=None, solver="ida", rtol=1e-8, atol=None,
                    window=None) -> dict:
    """The error of every reported number of a scene's run, against a reference run.

    The reference (:func:`error_reference`) is the exact solver where it applies,
    else the same solver at ``rtol / 100`` (``atol / 100``).  It is evaluated at
    the run's own output instants, so that each number is compared with the
    same number computed from the reference: the differences are the solver's
    errors, not the sampling's.

    Returns
    -------
    dict
        ``reference`` (``"exact"`` or ``"rtol=1e-10"``), ``reference_solver``,
        ``reference_rtol``; ``metrics``: ``{name: |run - reference|}`` for every
        metric of the scene (``None`` where either is undefined); ``final``:
        the same for the final values (``x3`` ... [m, m/s]); ``trajectory``:
        the largest difference of each of those variables over the run's
        output instants; ``events_s``: the largest difference of the event
        instants [s] (``None`` when the sequences of events differ);
        ``events_match``; ``sampling``: for every metric, how much the
        reference's value moves from the run's output instants to
        ``sampling_refine`` (:data:`SAMPLING_REFINE`) times finer ones: the
        error of reading the run between its instants, which the solver's does
        not include (peaks, minima and means are read from the cubic Hermite
        pieces through the values and rates at the instants,
        :mod:`vibrolib.scenes.hermite`, error ``O(h^4)``: at the solver's own
        steps far below its error, on a coarse ``t_eval`` not; a variable
        without a rate falls back to straight lines, ``O(h^2)``; ``None`` where
        a metric is undefined); a ``note`` for the exact solver; ``error`` if the
        reference run failed.
    """
    from .scenes import metrics, run
    label, ref_solver, ref_rtol = error_reference(model, solver, rtol)
    if isinstance(atol, dict):
        ref_atol = {k: v / 100 for k, v in atol.items()}
    else:
        ref_atol = None if atol is None else atol / 100
    out = {"reference": label, "reference_solver": ref_solver, "reference_rtol": ref_rtol}
    if solver == "exact":
        out["note"] = EXACT_NOTE
    if result.t.size == 0:
        out["error"] = "the run computed nothing to compare"
        return out
    grid = np.unique(result.t)
    options = {"max_step": 0.0} if ref_solver == "exact" else {}
    ref = run(model, t_end, params=params, rtol=ref_rtol, atol=ref_atol, t_eval=grid,
              solver=ref_solver, on_failure="return", **options)
    if not ref.success:
        out["error"] = f"the reference run failed: {ref.message}"
        return out
    mine = metrics.scene_metrics(model, result, window, params)
    theirs = metrics.scene_metrics(model, ref, window, params)
    out["metrics"] = {k: _difference(v, theirs.get(k)) for k, v in mine.items()
                      if k != "window"}
    out["sampling_refine"] = SAMPLING_REFINE
    fine = run(model, t_end, params=params, rtol=ref_rtol, atol=ref_atol,
               t_eval=refined(grid[grid <= ref.t[-1]]), solver=ref_solver,
               on_failure="return", **options)
    if fine.success:
        dense = metrics.scene_metrics(model, fine, window, params)
        out["sampling"] = {k: _difference(theirs.get(k), dense.get(k)) for k in out["metrics"]}
    else:
        out["sampling"] = {k: None for k in out["metrics"]}
    finals = model.system.final_variables()
    # a run that stopped early has no final values to compare (its metrics are None)
    out["final"] = {k: abs(result.final(name) - ref.final(name)) if result.success else None
                    for k, name in finals.items()}
    reached = grid[grid <= ref.t[-1]]
    out["trajectory"] = {k: largest_difference(result, ref, reached, name)[0]
                         for k, name in finals.items()}
    dt = event_time_error(result, ref)
    out["events_match"] = math.isfinite(dt)
    out["events_s"] = dt if math.isfinite(dt) else None
    return out


def run_work_precision(scene_name, params=None, rtols=DEFAULT_RTOLS, solvers=("ida", "exact"),
                       reference="exact", out_dir=None, t_end=None, repeat=3, points=2001,
                       verbose=True):
    """Run the work-precision study; returns the rows (dicts with :data:`COLUMNS`).

    Parameters
    ----------
    scene_name : str
        ``"penetration"`` or ``"self-excited"``.
    params : dict, optional
        Scene settings, including the choice (``{"excitation": "sweep", "F0": 2e4}``).
    rtols : sequence of float
        Relative tolerances (the absolute tolerance is ``1e-2 rtol``).
    solvers : sequence of str
        Registered integrators (``vibrolib.solvers.integrator.names()``).
    reference : {"exact", "tight"}
    out_dir : str, optional
        Where ``work_precision.csv`` and ``work_precision.png`` go (nothing written
        if ``None``).
    t_end : float, optional
        End time [s] (default: the scene's).
    repeat : int
        Runs per configuration (the median time is reported).
    points : int
        Instants of the output grid the positions are compared on.
    """
    from .scenes import run
    from .scenes.common import parameter_values
    from .solvers import integrator
    rtols = [float(r) for r in rtols]
    if not rtols or any(not (1e-14 <= r <= 0.1) for r in rtols):
        raise ParameterError(f"rtols = {rtols}: each must be within [1e-14, 0.1]")
    unknown = [s for s in solvers if s not in integrator.names()]
    if unknown:
        raise ParameterError(f"unknown solver(s) {', '.join(unknown)}; valid solvers: "
                             + ", ".join(integrator.names()))
    if reference not in ("exact", "tight"):
        raise ParameterError(f"reference = {reference!r}: choose 'exact' or 'tight'")
    if not (isinstance(repeat, int) and repeat >= 1):
        raise ParameterError(f"repeat = {repeat!r} must be a whole number >= 1")
    model = _build(scene_name, params)
    value = parameter_values(model.system)
    t_end = float(t_end) if t_end is not None else model.system.default_t_end(value)
    grid = np.linspace(0.0, t_end, int(points))
    names = [n for n in POSITIONS if n in model.flat.names]
    if len(names) < 2:
        raise ParameterError(f"scene {scene_name}: work-precision compares {POSITIONS}, "
                             "which this scene does not have")
    ref_label = reference
    if reference == "exact":
        try:
            ref = run(model, t_end, rtol=1e-12, atol=1e-14, t_eval=grid, solver="exact",
                      max_step=0.0)
        except ParameterError as exc:
            raise ParameterError(f"reference 'exact' does not apply: {exc}; use "
                                 "--reference tight") from None
    else:
        tight = max(1e-13, min(rtols) / 100)
        ref_label = f"ida rtol {tight:g}"
        ref = run(model, t_end, rtol=tight, atol=_atol(tight), t_eval=grid)
    rows = []
    for solver in solvers:
        for rtol in rtols:
            options = {"max_step": 0.0} if solver == "exact" else {}
            times, res = [], None
            for _ in range(repeat):
                t0 = time.process_time()
                res = run(model, t_end, rtol=rtol, atol=_atol(rtol), t_eval=grid,
                          solver=solver, on_failure="return", **options)
                times.append(time.process_time() - t0)
            row = {"solver": solver, "rtol": rtol, "cpu_s": statistics.median(times),
                   "cpu_min_s": min(times), "cpu_max_s": max(times),
                   "steps": res.stats.steps, "events": len(res.events)}
            if res.success:
                row.update(_errors(res, ref, grid, names))
            else:
                row.update(err_x3=math.nan, err_x4=math.nan, err_events_s=math.nan,
                           err_rop=math.nan)
            rows.append(row)
            if verbose:
                if len(rows) == 1:
                    print(header())
                print(_format(row), flush=True)
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "work_precision.csv"), "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS)
            w.writeheader()
            for row in rows:
                w.writerow(row)
        _plot(rows, os.path.join(out_dir, "work_precision.png"),
              f"{scene_name} {params or {}}, {t_end:g} s; reference: {ref_label}")
    return rows


def header() -> str:
    return (f"{'solver':7} {'rtol':>7} {'cpu [s]':>9} {'steps':>7} {'events':>6} "
            f"{'err x3':>9} {'err x4':>9} {'err t_ev [s]':>12} {'err ROP':>9}")


def _format(row) -> str:
    return (f"{row['solver']:7} {row['rtol']:7.0e} {row['cpu_s']:9.4f} {row['steps']:7d} "
            f"{row['events']:6d} {row['err_x3']:9.2e} {row['err_x4']:9.2e} "
            f"{row['err_events_s']:12.2e} {row['err_rop']:9.2e}")


def _plot(rows, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    floor = 1e-17      # an error of exactly zero sits on the axis
    for solver in dict.fromkeys(r["solver"] for r in rows):
        sel = [r for r in rows if r["solver"] == solver]
        t = [r["cpu_s"] for r in sel]
        err = [max(floor, max(r["err_x3"], r["err_x4"])) for r in sel]
        ax.loglog(t, err, "o-", label=solver)
        for r, ti, ei in zip(sel, t, err):
            ax.annotate(f"{r['rtol']:.0e}", (ti, ei), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xlabel("CPU time per run [s] (median)")
    ax.set_ylabel("error of x3, x4 (relative, largest)")
    ax.set_title(title, fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ----------------------------------------------------------------------------- command line
def add_parser(subparsers):
    """Add the ``work-precision`` subcommand to the CLI's subparsers."""
    p = subparsers.add_parser("work-precision",
                              help="error against run time for each solver and tolerance")
    p.add_argument("scene", help="penetration or self-excited")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter value (repeatable); also excitation=..., variant=...")
    p.add_argument("--rtols", default=",".join(f"{r:g}" for r in DEFAULT_RTOLS),
                   metavar="LIST", help="comma-separated relative tolerances")
    p.add_argument("--solvers", default="ida,exact", metavar="LIST",
                   help="comma-separated integrators (ida,exact)")
    p.add_argument("--reference", default="exact", choices=("exact", "tight"),
                   help="exact solver at rtol 1e-12, or IDA at min(rtols)/100")
    p.add_argument("--t-end", type=float, default=None, metavar="S", help="end time [s]")
    p.add_argument("--repeat", type=int, default=3, metavar="N",
                   help="runs per configuration (median time; default 3)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write work_precision.csv and work_precision.png there")
    p.add_argument("--debug", action="store_true", default=False, help="show tracebacks")
    p.set_defaults(func=cmd_work_precision)
    return p


def cmd_work_precision(args) -> int:
    from .cli import EXIT_OK, _scene, parse_pairs
    from .ui import UsageError, c_stdout_to
    _scene(args.scene)
    settings = parse_pairs(args.set)
    try:
        rtols = [float(x) for x in args.rtols.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"--rtols {args.rtols!r}: expected numbers, e.g. 1e-6,1e-8") from None
    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()]
    try:
        # SUNDIALS writes warnings on the C stdout: the table alone goes to stdout
        with c_stdout_to("stderr"):
            rows = run_work_precision(args.scene, settings,
                                      rtols, solvers, args.reference, args.out, args.t_end,
                                      args.repeat, verbose=False)
    except ParameterError as exc:
        raise UsageError(str(exc)) from None
    print(header())
    for row in rows:
        print(_format(row))
    if args.out:
        print(os.path.join(args.out, "work_precision.csv"))
        print(os.path.join(args.out, "work_precision.png"))
    return EXIT_OK
