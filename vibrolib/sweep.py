"""Parameter studies: many runs of one scene, on a process pool or a Dask cluster.

:func:`sweep` runs a scene for every case of a grid or a table and returns
one tidy row per case (a pandas DataFrame): every parameter, named as in
``vibrolib simulate``; every metric and final value, named as in ``simulate
--json``; the status, the error message and the solver's statistics::

    import vibrolib as vl
    rows = vl.sweep("penetration", {"k3": [1e6, 2e6, 5e6], "I": [200, 400, 600]},
                    fixed={"f": 15}, t_end=2.0, workers=2, out="r.csv")
    vl.sweep_plot(rows, "I", "rop", by="k3")

A scene is assembled once per structure (per choice and build options) in
each process, its values are passed at run time.  A case that fails keeps its
row, with the error and the metrics of what was computed.  With ``out`` the
rows are written as they arrive (CSV, flushed and fsynced; a ``.parquet``
file through a journal beside it, see :mod:`vibrolib.sweep_parquet`); running
the same sweep again computes only the cases missing from the file.

Executors: ``workers=1`` runs in this process; the default is a local pool of
``workers`` spawned processes (each rebuilds the models it needs once);
``executor`` takes any :class:`concurrent.futures.Executor`, a
``dask.distributed.Client`` or a scheduler address ``"tcp://HOST:PORT"``.

This module imports nothing heavy at import time (``import vibrolib`` stays
light).  ``import vibrolib.sweep as m`` gives the function (the package
attribute), ``from vibrolib.sweep import run_case`` the module's names.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import os
import signal
from concurrent.futures import FIRST_COMPLETED, Executor, wait

from .errors import ParameterError

STATUS_COLUMNS = ["status", "error", "t_end", "t_reached", "events", "steps",
                  "residual_evals", "jacobian_evals", "runtime_s", "window_start", "window_end",
                  "solver", "rtol", "atol", "case_id"]
"""The columns after the parameters, metrics and final values of every row."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM at the command line) during a sweep.

    ``rows`` holds the finished rows (a DataFrame); with ``out`` they are in
    the file too, and the same sweep run again computes only the rest.
    """

    def __init__(self, rows, remaining: int):
        super().__init__(f"sweep interrupted: {len(rows)} rows finished, {remaining} cases "
                         "left")
        self.rows, self.remaining = rows, remaining


# ----------------------------------------------------------------------------- cases
def grid_cases(grid: dict) -> list[dict]:
    """Every combination of a grid ``{name: [values]}``; the first name varies slowest."""
    names = list(grid)
    for name in names:
        values = grid[name]
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            grid[name] = [values]
    return [dict(zip(names, combo)) for combo in itertools.product(*(grid[n] for n in names))]


def table_cases(table) -> list[dict]:
    """Rows of a table (a list of dicts, a DataFrame or a CSV file's path) as cases.

    Empty cells are left out (the scene's default applies).
    """
    if isinstance(table, (str, os.PathLike)):
        path = os.fspath(table)
        if not os.path.isfile(path):
            raise ParameterError(f"table {path!r}: no such file; give a CSV file with one "
                                 "column per parameter")
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            raise ParameterError(f"table {path!r} has no rows; give a header line of "
                                 "parameter names and one line per case")
    elif hasattr(table, "to_dict"):
        rows = table.to_dict("records")
    else:
        rows = [dict(row) for row in table]
    cases = []
    for row in rows:
        case = {}
        for key, value in row.items():
            if key is None or value is None or (isinstance(value, str) and not value.strip()):
                continue
            if isinstance(value, float) and math.isnan(value):
                continue
            case[str(key).strip()] = value.strip() if isinstance(value, str) else value
        cases.append(case)
    return cases


def _number_or_text(value):
    # an int was written as digits, a float with repr (a point, an exponent, nan or inf):
    # a row read back has the types of the computed one
    try:
        return int(value)
    except (TypeError, ValueError):
        pass
    try:
        return float(value)
    except (TypeError, ValueError):
        return value


# ----------------------------------------------------------------------------- one case
def run_case(task: dict) -> dict:
    """Run one case and return its row (in any process; never raises for the case).

    ``task``: ``scene`` (name), ``cls`` (the scene class), ``choice``,
    ``options``, ``params``, ``t_end`` (or ``None``), ``window``, ``rtol``,
    ``atol``, ``solver``, ``max_steps``, ``case_id``, ``columns``.
    """
    from .scenes import find, model_for, report, run
    from .scenes.base import SceneEntry
    from .scenes.common import parameter_values
    cls = task["cls"]
    entry = SceneEntry(task["scene"], cls.summary, cls.choice, task["choice"],
                       {task["choice"]: cls})
    try:
        entry = find(task["scene"])
    except ParameterError:
        pass                    # a scene not registered in this process: its class suffices
    row = dict.fromkeys(task["columns"])
    row.update(case_id=task["case_id"], solver=task["solver"], rtol=task["rtol"],
               atol=task["atol"])
    try:
        model = model_for(cls, task["options"])
        params = task["params"]
        t_end = task["t_end"]
        if t_end is None:
            t_end = model.system.default_t_end(parameter_values(model.system, params))
        result = run(model, t_end, params=params, rtol=task["rtol"], atol=task["atol"],
                     solver=task["solver"], on_failure="return", max_steps=task["max_steps"])
        rep = report(entry, task["choice"], model, params, result, t_end, task["window"],
                     solver=task["solver"], rtol=task["rtol"], atol=task["atol"])
    except Exception as exc:        # noqa: BLE001 - a case's failure is its row's error
        # invalid values caught at the run's start (tau >= T), or a defect: the row
        # says so and the sweep goes on
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}"
                   if not isinstance(exc, ParameterError) else str(exc))
        return row
    row.update(rep["params"])
    m = dict(rep["metrics"])
    window = m.pop("window", [None, None])
    row.update(m)
    row.update(rep["final"])
    row.update({k: v for k, v in rep["stats"].items()})
    row.update(status=result.status, error=rep.get("error"), t_end=t_end,
               t_reached=rep["t_reached"], events=rep["events"], window_start=window[0],
               window_end=window[1])
    return row


def _init_worker():
    # the parent decides about Ctrl-C (it stops the pool); the results travel back
    # to it, so SUNDIALS' C-stdout warnings are muted here
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from .ui import mute_c_stdout
    mute_c_stdout()


# ----------------------------------------------------------------------------- files
def _case_id(scene, choice, options, params, t_end, window, rtol, atol, solver,
             max_steps) -> str:
    """A stable key of a case's inputs (all parameters, defaults filled in, and settings)."""
    text = json.dumps({"scene": scene, "choice": choice, "options": options,
                       "params": params, "t_end": t_end, "window": window, "rtol": rtol,
                       "atol": atol, "solver": solver, "max_steps": max_steps},
                      sort_keys=True, default=repr)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _read_done(path, columns) -> dict:
    """Rows already in a results file, by case_id; a partial last line is cut off."""
    with open(path, "rb") as fh:
        data = fh.read()
    if data and not data.endswith(b"\n"):
        # a process killed while writing: drop the incomplete line
        with open(path, "r+b") as fh:
            fh.truncate(data.rfind(b"\n") + 1)
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames is None:
            return {}
        if list(reader.fieldnames) != list(columns):
            raise ParameterError(
                f"results file {path!r} holds other columns (another scene, other parameters "
                "or an older vibrolib); give another --out or remove the file")
        return {row["case_id"]: row for row in reader if row.get("case_id")}


class _CsvStore:
    """The rows of a results CSV file: read back, then appended as they arrive."""

    def __init__(self, path, columns):
        self.path, self.columns, self.writer = path, columns, None

    def done(self) -> dict:
        """Finished rows by case_id, in the file's order."""
        if not (os.path.exists(self.path) and os.path.getsize(self.path) > 0):
            return {}
        return {cid: _parse_row(row, self.columns)
                for cid, row in _read_done(self.path, self.columns).items()}

    def open(self):
        """Open the file for appending (a new one gets the header) before any run."""
        fresh = not (os.path.exists(self.path) and os.path.getsize(self.path) > 0)
        self.writer = _Writer(self.path, self.columns, fresh=fresh)

    def write(self, row):
        self.writer.write(row)

    def close(self, rows):
        if self.writer is not None:
            self.writer.close()
            self.writer = None


def _store(out, columns):
    """Where the rows of ``out`` go: a CSV file, or Parquet for a ``.parquet`` suffix."""
    out = os.fspath(out)
    if os.path.isdir(out):
        raise ParameterError(f"out {out!r} is a directory; give a file name, e.g. "
                             f"{os.path.join(out, 'results.csv')!r}")
    from .sweep_parquet import ParquetStore, is_parquet
    if is_parquet(out):
        return ParquetStore(out, columns)       # checks for pyarrow, before any run
    return _CsvStore(out, columns)


class _Writer:
    """Rows appended to a CSV file and flushed as they arrive."""

    def __init__(self, path, columns, fresh):
        self.fh = open(path, "a" if not fresh else "w", newline="")
        self.writer = csv.DictWriter(self.fh, fieldnames=columns)
        if fresh:
            self.writer.writeheader()
            self.fh.flush()

    def write(self, row):
        # repr of a float round-trips exactly: a re-read row equals the computed one
        self.writer.writerow({k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                              for k, v in row.items()})
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def close(self):
        self.fh.close()


# ----------------------------------------------------------------------------- executors
def _executor(executor, workers):
    """``(executor, owned, label)``: what runs the cases; owned ones are shut down after."""
    if executor is None:
        workers = workers if workers is not None else min(2, os.cpu_count() or 1)
        if workers <= 1:
            return None, False, "serial"
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                   initializer=_init_worker)
        return pool, True, f"pool of {workers}"
    if isinstance(executor, str):
        try:
            from distributed import Client
        except ImportError:
            raise ParameterError("a scheduler address needs dask: pip install "
                                 "'vibrolib[dask]'") from None
        client = Client(executor, timeout="30s")
        return _DaskExecutor(client, owned_client=True), True, f"dask {executor}"
    if hasattr(executor, "get_executor") and hasattr(executor, "scheduler_info"):
        return _DaskExecutor(executor), True, "dask"
    if isinstance(executor, Executor) or hasattr(executor, "submit"):
        return executor, False, type(executor).__name__
    raise ParameterError(f"executor must be a concurrent.futures.Executor, a "
                         f"dask.distributed.Client or a scheduler address, not {executor!r}")


class _DaskExecutor:
    """A dask.distributed Client seen as an executor (its futures are concurrent ones).

    Dask retries a case whose worker died on another worker.
    """

    def __init__(self, client, owned_client=False):
        self.client, self.owned_client = client, owned_client
        self.inner = client.get_executor(pure=False)

    def submit(self, fn, *args):
        return self.inner.submit(fn, *args)

    def shutdown(self, wait=True, cancel_futures=False):
        self.inner.shutdown(wait=wait)          # wait=False cancels what runs
        if self.owned_client:
            self.client.close()


def _stop_pool(pool):
    """End a local pool now: cancel what waits, end the workers that run."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:      # concurrent.futures has no public terminate (before 3.14)
        if proc.is_alive():
            proc.terminate()


# ----------------------------------------------------------------------------- sweep
def prepare(scene, grid_or_table=None, *, fixed=None, t_end=None, window=None, rtol=1e-8,
            atol=1e-10, solver="ida", max_steps=None):
    """The checked tasks of a sweep and the columns of its rows (before any run).

    Raises :class:`~vibrolib.ParameterError` for an unknown scene or parameter
    or a value out of range, naming the case.
    """
    from .scenes import find
    from .scenes.base import Scene, SceneEntry
    if isinstance(scene, type) and issubclass(scene, Scene):
        entry = find(scene.scene) if scene.scene else SceneEntry(
            scene.__name__, scene.summary, scene.choice, "", {"": scene})
    else:
        entry = find(str(scene))
    if grid_or_table is None:
        cases = [{}]
    elif isinstance(grid_or_table, dict):
        cases = grid_cases(dict(grid_or_table))
    else:
        cases = table_cases(grid_or_table)
    fixed = dict(fixed or {})
    tasks, param_columns, metric_columns, final_columns = [], {}, {}, {}
    for number, case in enumerate(cases, 1):
        clash = set(case) & set(fixed)
        if clash:
            raise ParameterError(f"parameter {sorted(clash)[0]} is both fixed and varied; give "
                                 "it in one place")
        values = {**fixed, **case}
        case_t_end = values.pop("t_end", t_end)
        case_window = window
        if "window_start" in values or "window_end" in values:
            try:
                case_window = (float(values.pop("window_start")),
                               float(values.pop("window_end")))
            except (KeyError, ValueError):
                raise ParameterError(f"case {number}: window_start and window_end must both be "
                                     "given, in seconds") from None
        try:
            choice, options, params = entry.resolve(values)
        except ParameterError as exc:
            raise ParameterError(f"case {number} ({_describe(case)}): {exc}") from None
        cls = entry.scene_class(choice)
        if case_t_end is not None:
            case_t_end = float(case_t_end)
            if not (math.isfinite(case_t_end) and case_t_end > 0):
                raise ParameterError(f"case {number}: t_end = {case_t_end:g} must be a "
                                     "positive time [s]")
        if entry.choice:
            param_columns[entry.choice] = None
        param_columns.update(dict.fromkeys(cls.build_options))
        param_columns.update(dict.fromkeys(cls.declared_parameters()))
        metric_columns.update(dict.fromkeys(cls.METRICS))
        final_columns.update(dict.fromkeys(cls.final_variables()))
        tasks.append(dict(scene=entry.name, cls=cls, choice=choice, options=options,
                          params=params, t_end=case_t_end, window=case_window, rtol=rtol,
                          atol=atol, solver=solver, max_steps=max_steps, number=number))
    columns = list(param_columns) + [c for c in metric_columns if c not in param_columns] \
        + [c for c in final_columns if c not in param_columns and c not in metric_columns]
    clash = set(columns) & set(STATUS_COLUMNS)
    if clash:
        raise ParameterError(f"scene {entry.name}: the name {sorted(clash)[0]} of a parameter or "
                             "metric is also a column of the sweep's rows; rename it")
    columns += STATUS_COLUMNS
    defaults = {}
    for task in tasks:
        # the key holds every parameter, defaults filled in: a changed default is a new case
        key = (task["cls"], tuple(sorted(task["options"].items())))
        if key not in defaults:
            defaults[key] = _defaults(task["cls"], task["options"])
        full = {**defaults[key], **task["params"]}
        task["case_id"] = _case_id(entry.name, task["choice"], task["options"], full,
                                   task["t_end"], task["window"], rtol, atol, solver,
                                   max_steps)
        task["columns"] = columns
    return entry, tasks, columns


def _defaults(cls, options) -> dict:
    """Every parameter's default for build ``options`` (scene B's tuned set), unassembled."""
    system = cls(cls.scene.replace("-", "_") or cls.__name__, **options)
    return {k: system.value(k) for k in cls.declared_parameters()}


def _describe(case: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in case.items()) or "defaults"


def sweep(scene, grid_or_table=None, *, fixed=None, metrics=None, executor=None, workers=None,
          t_end=None, window=None, rtol=1e-8, atol=1e-10, solver="ida", max_steps=None,
          out=None, progress=False, retries=2):
    """Run a scene for every case of a grid or a table; one row per case.

    Parameters
    ----------
    scene : str or Scene class
        A registered scene's name (``"penetration"``) or a :class:`Scene` class.
    grid_or_table : dict, list of dicts, DataFrame or path, optional
        A grid ``{name: [values]}`` (every combination; the first name varies
        slowest) or a table of cases (a list of ``{name: value}``, a DataFrame,
        or a CSV file's path, one column per parameter).  Names are those of
        ``vibrolib simulate --set`` (the choice, e.g. ``excitation``, build
        options such as ``f``, parameters); columns ``t_end``, ``window_start``
        and ``window_end`` [s] set a case's horizon and metrics window.
    fixed : dict, optional
        Values common to every case (``--set``).
    metrics : sequence of str, optional
        Keep only these metric columns (default: all of the scene's).
    executor : Executor, dask Client or str, optional
        Where the cases run (see the module docstring).
    workers : int, optional
        Size of the local pool (default up to 2); 1 runs in this process.
    t_end, window, rtol, atol, solver, max_steps
        As for ``vibrolib simulate`` (``t_end`` [s], default the scene's;
        ``window = (t1, t2)`` [s] of the metrics, default the second half).
    out : str, optional
        Results file: CSV, rows appended as they arrive; or Parquet for a
        ``.parquet`` suffix (needs pyarrow, checked before any run), rows
        journaled to ``<out>.journal.csv`` as they arrive and the Parquet file
        written from all of them at the end (also on Ctrl-C).  Cases already
        in the file (or the journal) are skipped.
    progress : bool
        A progress bar over the cases on stderr (on a terminal only).
    retries : int
        How often a case whose worker process died is tried again.

    Returns
    -------
    pandas.DataFrame
        One row per case, in the order of the cases.

    Raises
    ------
    ParameterError
        Before any run, for an unknown scene or parameter, a value out of range,
        a results file with other columns, a ``.parquet`` out without pyarrow.
    SweepInterrupted
        On Ctrl-C, with the finished rows (also in ``out``).
    """
    import pandas as pd

    from .ui import ProgressBar, c_stdout_to
    entry, tasks, columns = prepare(scene, grid_or_table, fixed=fixed, t_end=t_end,
                                    window=window, rtol=rtol, atol=atol, solver=solver,
                                    max_steps=max_steps)
    if metrics is not None:
        scene_metrics = {m for task in tasks for m in task["cls"].METRICS}
        unknown = [m for m in metrics if m not in scene_metrics]
        if unknown:
            raise ParameterError(f"unknown metric '{unknown[0]}' for {entry.name}; valid "
                                 "metrics: " + ", ".join(sorted(scene_metrics)))
        dropped = scene_metrics - set(metrics)
        columns = [c for c in columns if c not in dropped]
        for task in tasks:
            task["columns"] = columns
    store = _store(out, columns) if out is not None else None
    # every row of the file, in its order; the new ones are added as they finish
    rows = store.done() if store is not None else {}
    if store is not None:
        store.open()
    todo = [t for t in tasks if t["case_id"] not in rows]
    bar = ProgressBar(f"sweep {entry.name}", enabled=progress, total=len(todo), unit="case",
                      delay=0.5)
    counts = {"done": 0, "failed": 0}

    def finish(task, row):
        row = {k: row.get(k) for k in columns}
        rows[task["case_id"]] = row
        if store is not None:
            store.write(row)
        counts["done" if row["status"] == "ok" else "failed"] += 1
        bar.advance(1, f"{counts['done']} ok, {counts['failed']} failed")

    pool, owned, _ = _executor(executor, workers)
    state = {"pool": pool}          # a local pool whose worker died is replaced
    try:
        if pool is None:
            with c_stdout_to("stderr"):
                for task in todo:
                    row = run_case(task)
                    if row["status"] == "interrupted":
                        raise KeyboardInterrupt
                    finish(task, row)
        else:
            _run_parallel(state, owned, todo, finish, retries, bar, counts, workers)
    except KeyboardInterrupt:
        bar.close()
        pool = state.pop("pool")
        if pool is not None and owned:
            if hasattr(pool, "_processes"):
                _stop_pool(pool)
            else:
                pool.shutdown(wait=False, cancel_futures=True)
        frame = _frame(pd, tasks, rows, columns)
        raise SweepInterrupted(frame, len(tasks) - len(frame)) from None
    finally:
        bar.close()
        if store is not None:
            store.close(rows.values())
        pool = state.get("pool")
        if pool is not None and owned:
            pool.shutdown(wait=True, cancel_futures=True)
    return _frame(pd, tasks, rows, columns)


def _run_parallel(state, owned, todo, finish, retries, bar, counts, workers):
    """Submit every case, collect rows as they finish; replace a pool whose worker died."""
    from concurrent.futures.process import BrokenProcessPool
    attempts = {t["case_id"]: 0 for t in todo}
    waiting = list(todo)
    while waiting:
        pool = state["pool"]
        futures = {pool.submit(run_case, t): t for t in waiting}
        waiting = []
        while futures:
            finished, _ = wait(futures, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in finished:
                task = futures.pop(fut)
                try:
                    row = fut.result()
                except BrokenProcessPool:
                    attempts[task["case_id"]] += 1
                    if attempts[task["case_id"]] > retries:
                        finish(task, _lost_row(task, "its worker process died "
                                               f"{attempts[task['case_id']]} times"))
                    else:
                        waiting.append(task)
                    continue
                except Exception as exc:    # noqa: BLE001 - e.g. dask's KilledWorker
                    finish(task, _lost_row(task, f"{type(exc).__name__}: {exc}"))
                    continue
                if row["status"] == "interrupted":
                    raise KeyboardInterrupt
                finish(task, row)
            running = min(len(futures), workers or len(futures))
            bar.note(f"{counts['done']} ok, {counts['failed']} failed, {running} running")
        if waiting:
            if not owned:
                for task in waiting:
                    finish(task, _lost_row(task, "the executor's worker process died"))
                return
            # a worker died (killed, out of memory): a new pool for the cases left
            pool.shutdown(wait=False, cancel_futures=True)
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor
            state["pool"] = ProcessPoolExecutor(max_workers=pool._max_workers,
                                                mp_context=mp.get_context("spawn"),
                                                initializer=_init_worker)


def _lost_row(task, message):
    row = dict.fromkeys(task["columns"])
    row.update(case_id=task["case_id"], status="failed", error=message, solver=task["solver"],
               rtol=task["rtol"], atol=task["atol"], t_end=task["t_end"])
    if task["cls"].choice:
        row[task["cls"].choice] = task["choice"]
    row.update(task["options"])
    row.update(task["params"])
    return row


def _parse_row(row: dict, columns) -> dict:
    """A row read back from CSV: numbers exactly (ints as ints), empty cells as None."""
    out = {}
    for key in columns:
        text = row.get(key)
        if text is None or text == "":
            out[key] = None
        elif key in ("status", "error", "solver", "case_id"):
            out[key] = text
        else:
            out[key] = _number_or_text(text)
    return out


def _frame(pd, tasks, rows, columns):
    ordered = [rows[t["case_id"]] for t in tasks if t["case_id"] in rows]
    return pd.DataFrame(ordered, columns=columns)


# ----------------------------------------------------------------------------- plots
def sweep_plot(rows, x, y, by=None, ax=None, logx=False, **style):
    """Plot a metric against a parameter, one curve per value of another.

    Parameters
    ----------
    rows : DataFrame
        From :func:`sweep`.
    x, y : str
        Column names (a parameter, a metric: ``"p_over_d"``, ``"rop"``).
    by : str, optional
        One curve per value of this column (``"k3"``).
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    logx : bool
        Logarithmic x axis.
    **style
        Passed to ``ax.plot`` (default ``marker="o"``).

    Returns
    -------
    Axes
    """
    if ax is None:
        import matplotlib.pyplot as plt
        ax = plt.figure().add_subplot(111)
    style.setdefault("marker", "o")
    groups = [(None, rows)] if by is None else sorted(rows.groupby(by), key=lambda g: g[0])
    for value, group in groups:
        group = group.sort_values(x)
        label = None if by is None else f"{by} = {value:g}" if isinstance(value, float) \
            else f"{by} = {value}"
        ax.plot(group[x], group[y], label=label, **style)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if logx:
        ax.set_xscale("log")
    if by is not None:
        ax.legend(fontsize=8)
    return ax


__all__ = ["sweep", "sweep_plot", "prepare", "run_case", "grid_cases", "table_cases",
           "SweepInterrupted", "STATUS_COLUMNS"]
