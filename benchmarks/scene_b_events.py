"""The cost of scene B's events: re-initialisation by Newton's method, planned or not.

    python benchmarks/scene_b_events.py                   # 5 of Fig. 13's cases, 3 repeats
    python benchmarks/scene_b_events.py --cases all --repeat 3
    python benchmarks/scene_b_events.py --before /tmp/vibrolib-before   # and an older tree

Fig. 13's runs (scene B coupled, 15 Hz, 2 s, about 200 events each, every one a
re-initialisation in a non-linear slip mode: Newton's method), through
``vibrolib.sweep.sweep`` as the figure runs them, at rtol 1e-8, atol 1e-10, with
IDA's compiled callbacks.  CPU time (``time.process_time``) per run, the median of
``--repeat`` runs after a warm-up, alternating the paths of
:mod:`vibrolib.solvers.initialization` (:data:`PATHS`):

* ``general``: ``PLANNED = False``, re-initialisation as before its plans (the
  generated Python residual and Jacobian, every Newton matrix equilibrated,
  checked and factored);
* ``plan, Python``: the per-mode plan with the Python functions (``COMPILED =
  False``: what a machine without a C compiler gets, beside its Python IDA
  callbacks);
* ``plan, C fns``: the plan with the mode's compiled ``vl_res_arrays`` and
  ``vl_jac_parts`` in the Python iteration (``C_NEWTON = False``);
* ``plan, C``: the same functions in the C iteration (:mod:`vibrolib.solvers.cnewton`,
  the default).

``--before DIR`` runs the same cases with the vibrolib tree in ``DIR`` (e.g.
``git archive <commit> | tar -x -C DIR``) in a child process, in turn with the
paths above (each repeat times every path here, then the child), so that the
ratio to the code before is measured in the same run; ``general`` differs from
it in the per-restart changes of ``ida.py`` and ``sundials.py`` and the leaner
bookkeeping of ``newton`` and ``_factor`` (the same arithmetic).

First the cost per re-initialisation alone: every re-initialisation of one run
recorded, then solved again by each path in turn (``--replay-only`` stops there).
Errors, per path, against the same case at rtol 1e-11, atol 1e-13 (``plan, C``; the
code before the LU floor of :func:`~vibrolib.solvers.initialization.newton` stopped
cases 22 and 33 there in a re-initialisation, "Newton's method made no progress"):
``x4`` (the plug's final position, absolute: some cases barely move it), and the
largest difference of the
event instants (``-`` where the event sequences differ).  Then the agreement of
the re-initialised states of ``plan, C`` with ``general`` at every event of one
run (the same inputs given to both): the largest difference in units of Newton's
error weights ``rtol |x| + atol``.  BLAS threads are pinned to one; SUNDIALS'
C-level warnings go to stderr.  Writes ``scene_b_events.csv`` (or ``--csv``) next to
this file.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

HERE = os.path.dirname(os.path.abspath(__file__))
RTOL, ATOL, RTOL_REF, ATOL_REF = 1e-8, 1e-10, 1e-11, 1e-13
PATHS = ("general", "plan, Python", "plan, C fns", "plan, C")


def _cases(which: str):
    from vibrolib import figures
    cases = figures._se13_runs(figures.FULL)[0]
    if which == "all":
        return list(range(len(cases))), cases
    picks = [int(i) for i in which.split(",")] if which else \
        list(range(0, len(cases), max(1, len(cases) // 5)))[:5]
    return picks, cases


def _timed(case) -> float:
    """CPU seconds of one case as Fig. 13 runs it (a sweep of one case)."""
    from vibrolib.sweep import sweep
    t0 = time.process_time()
    rows = sweep("self-excited", [case], rtol=RTOL, atol=ATOL, solver="ida", workers=1)
    cpu = time.process_time() - t0
    if rows.iloc[0]["status"] != "ok":
        raise SystemExit(f"the run failed: {rows.iloc[0]['error']}")
    return cpu


_MODELS: dict = {}


def _model(case):
    """The scene's model for a case's structure (assembled once)."""
    from vibrolib.scenes import self_excited
    key = (case["variant"], case["f"])
    if key not in _MODELS:
        _MODELS[key] = self_excited(case["variant"], f=case["f"])
    return _MODELS[key]


def _outcome(case, rtol=RTOL, atol=ATOL):
    """``(x4, event instants)`` of one case (a run of the scene, not timed)."""
    from vibrolib.scenes import run
    params = {k: v for k, v in case.items() if k not in ("variant", "f", "t_end")}
    model = _model(case)
    res = run(model, case["t_end"], params=params, rtol=rtol, atol=atol, solver="ida")
    if not res.success:
        raise SystemExit(f"the run failed: {res.message}")
    return float(res.final("medium.plug.s")), [(e.t, e.component, e.guard)
                                                for e in res.events]


def _set_path(path: str) -> None:
    from vibrolib.solvers import initialization as ini
    ini.PLANNED = path != "general"
    ini.COMPILED = path in ("plan, C fns", "plan, C")
    ini.C_NEWTON = path == "plan, C"


def _child(args) -> None:
    """``--child``: serve the parent with the vibrolib on ``sys.path`` (an older tree):
    first ``{"x4": {index: x4}, "events": {index: [...]}}`` of the cases, then per
    line read (a case index) that case's CPU seconds, one JSON line each, on the
    file descriptor ``args.child`` (stdout carries SUNDIALS' C-level warnings)."""
    picks, cases = _cases(args.cases)
    from vibrolib.ui import c_stdout_to
    out = os.fdopen(int(args.child), "w")
    with c_stdout_to("stderr"):
        res = {"x4": {}, "events": {}}
        for i in picks:
            res["x4"][i], res["events"][i] = _outcome(cases[i])
            _timed(cases[i])                                   # warm-up
        out.write(json.dumps(res) + "\n")
        out.flush()
        for line in sys.stdin:
            out.write(json.dumps(_timed(cases[int(line)])) + "\n")
            out.flush()


class _Before:
    """The older tree's child process (:func:`_child`), timing a case on request."""

    def __init__(self, tree, picks, repeat):
        read, write = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.path.abspath(tree))
        self.proc = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--child", str(write),
             "--cases", ",".join(map(str, picks)), "--repeat", str(repeat)],
            env=env, cwd=tree, stdin=subprocess.PIPE, stdout=sys.stderr, text=True,
            pass_fds=(write,))
        os.close(write)
        self.out = os.fdopen(read)
        self.outcomes = json.loads(self.out.readline())

    def timed(self, i) -> float:
        self.proc.stdin.write(f"{i}\n")
        self.proc.stdin.flush()
        return json.loads(self.out.readline())

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def _errors(outcome, ref):
    x4, events = outcome
    x4_ref, events_ref = ref
    err_x4 = abs(x4 - x4_ref)
    same = len(events) == len(events_ref) and all(
        (a[1], a[2]) == (b[1], b[2]) for a, b in zip(events, events_ref))
    err_t = max(abs(a[0] - b[0]) for a, b in zip(events, events_ref)) if same else None
    return err_x4, err_t


def _agreement(case):
    """Largest difference of ``plan, C`` from ``general`` over every re-initialisation
    of one run, in Newton's error weights, the number of events compared, and how
    many of them the C iteration handed back to the Python one."""
    import numpy as np
    from vibrolib.solvers import initialization as ini
    real = ini.reinitialize
    worst, count = [0.0], [0]

    def both(mode, t, y, yp, p, rtol=1e-10, atol=1e-12, hold=None):
        _set_path("plan, C")
        a = real(mode, t, y, yp, p, rtol, atol, hold)
        ini.PLANNED = False
        b = real(mode, t, y, yp, p, rtol, atol, hold)
        ini.PLANNED = True
        for u, v in zip(a, b):
            worst[0] = max(worst[0], float(np.max(np.abs(u - v) / (rtol * np.abs(v) + atol),
                                                  initial=0.0)))
        count[0] += 1
        return a

    ini.reinitialize = both
    try:
        _outcome(case)
    finally:
        ini.reinitialize = real
    back = sum(plan.handed_back for mode in _model(case)._modes.values()
               for plan in mode.__dict__.get("_reinit_plans", {}).values())
    return worst[0], count[0], back


def _replay(case, repeat):
    """``{path: (median, min)}`` CPU microseconds per re-initialisation: every
    re-initialisation of one run of ``case``, recorded, then solved again by each
    path in turn, ``repeat`` rounds (the event cost alone, without the run's noise)."""
    import numpy as np
    from vibrolib.solvers import initialization as ini
    real, calls = ini.reinitialize, []

    def record(mode, t, y, yp, p, rtol=1e-10, atol=1e-12, hold=None):
        calls.append((mode, t, np.array(y), np.array(yp), np.array(p), rtol, atol))
        return real(mode, t, y, yp, p, rtol, atol, hold)

    ini.reinitialize = record
    try:
        _outcome(case)
    finally:
        ini.reinitialize = real
    times = {path: [] for path in PATHS}
    for _ in range(repeat):
        for path in PATHS:
            _set_path(path)
            t0 = time.process_time()
            for c in calls:
                real(*c)
            times[path].append((time.process_time() - t0) / len(calls) * 1e6)
    _set_path("plan, C")
    return {p: (statistics.median(v), min(v)) for p, v in times.items()}, len(calls)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cases", default="", help="indices into Fig. 13's runs, or 'all' "
                    "(default: 5 spread over them)")
    ap.add_argument("--before", default=None, help="a vibrolib tree to time as well")
    ap.add_argument("--paths", default=",".join(PATHS).replace(", ", "_"),
                    help="the paths to time, comma-separated, '_' for ', ' "
                    "(default: all; 'plan_C' with --before: the change in one number)")
    ap.add_argument("--csv", default="scene_b_events.csv",
                    help="the table's file name, next to this script")
    ap.add_argument("--replay-only", action="store_true",
                    help="only the cost per re-initialisation (replayed events)")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        _child(args)
        return
    from vibrolib.ui import c_stdout_to
    picks, cases = _cases(args.cases)
    with c_stdout_to("stderr"):
        replay, n_calls = _replay(cases[picks[0]], max(7, args.repeat))
    print(f"CPU per re-initialisation, the {n_calls} of case {picks[0]} replayed "
          f"({max(7, args.repeat)} rounds):")
    print(f"{'path':<14} {'median [us]':>11} {'min [us]':>9} {'ratio':>6}")
    for p, (med_us, min_us) in replay.items():
        print(f"{p:<14} {med_us:>11.1f} {min_us:>9.1f} {med_us / replay['general'][0]:>6.2f}")
    if args.replay_only:
        return
    paths_here = [p.replace("_", ", ") for p in args.paths.split(",")]
    if any(p not in PATHS for p in paths_here):
        raise SystemExit(f"--paths: choose among {', '.join(PATHS)} (with '_' for ', ')")
    if "plan, C" not in paths_here:
        paths_here.append("plan, C")         # (the agreement below needs it)
    cpu = {path: {i: [] for i in picks} for path in paths_here}
    errors = {}
    child = None
    with c_stdout_to("stderr"):
        refs = {i: _outcome(cases[i], RTOL_REF, ATOL_REF) for i in picks}
        x4_of, events_of = {}, {}
        for path in paths_here:
            _set_path(path)
            for i in picks:
                out = _outcome(cases[i])
                errors[path, i] = _errors(out, refs[i])
                if path == "plan, C":
                    x4_of[i], events_of[i] = out
        if args.before:
            # the older tree in a child process, timed in turn with the paths here
            child = _Before(args.before, picks, args.repeat)
            cpu["before"] = {i: [] for i in picks}
        for path in paths_here:                                 # warm-up
            _set_path(path)
            for i in picks:
                _timed(cases[i])
        for _ in range(args.repeat):
            for path in paths_here:
                _set_path(path)
                for i in picks:
                    cpu[path][i].append(_timed(cases[i]))
            if child is not None:
                for i in picks:
                    cpu["before"][i].append(child.timed(i))
        _set_path("plan, C")
        agree, n_agree, n_back = _agreement(cases[picks[0]])
    before = None
    if child is not None:
        child.close()
        before = child.outcomes
        for i in picks:
            errors["before", i] = _errors((before["x4"][str(i)],
                                           [tuple(e) for e in before["events"][str(i)]]),
                                          refs[i])
    paths = list(cpu)
    base = "before" if before is not None else "general"
    med = {p: {i: statistics.median(cpu[p][i]) for i in picks} for p in paths}
    total = {p: sum(med[p].values()) / len(picks) for p in paths}
    rows = []
    print(f"scene B, Fig. 13's cases {picks} (of {len(cases)}), rtol {RTOL:g}, atol {ATOL:g}; "
          f"CPU per run, median of {args.repeat}; errors against rtol {RTOL_REF:g}")
    head = f"{'path':<14} {'case':>4} {'CPU [s]':>9} {'ratio':>6} {'err x4 [m]':>10} {'err t_ev [s]':>12}"
    print(head)
    for p in paths:
        for i in picks:
            ex4, et = errors[p, i]
            ratio = med[p][i] / med[base][i]
            print(f"{p:<14} {i:>4} {med[p][i]:>9.3f} {ratio:>6.2f} {ex4:>10.2e} "
                  f"{'-' if et is None else f'{et:.2e}':>12}")
            rows.append(dict(path=p, case=i, cpu_s=round(med[p][i], 4),
                             ratio_to_baseline=round(ratio, 3), err_x4=f"{ex4:.3e}",
                             err_event_t=("" if et is None else f"{et:.3e}"),
                             runs=len(cpu[p][i])))
    print("mean CPU per run: " + ", ".join(
        f"{p} {total[p]:.3f} s ({total[p] / total[base]:.2f} x {base})" for p in paths))
    print(f"re-initialised states, plan with C against general, {n_agree} events of case "
          f"{picks[0]}: largest difference {agree:.3g} of Newton's error weights "
          f"(handed back to the Python iteration, in the whole benchmark: {n_back})")
    if before is not None:
        dx4 = max(abs(x4_of[i] - before["x4"][str(i)]) for i in picks)
        dt = [max((abs(a[0] - b[0]) for a, b in zip(events_of[i], before["events"][str(i)])),
                  default=0.0) if len(events_of[i]) == len(before["events"][str(i)])
              else None for i in picks]
        print(f"plan, C against before: largest |x4 difference| {dx4:.3g} m, event instants "
              + ("differ in number" if None in dt else f"largest difference {max(dt):.3g} s"))
    with open(os.path.join(HERE, args.csv), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
