"""Where a scene-A run with ``solver="exact"`` spends its time, per event.

    python benchmarks/exact_costs.py            # 5 runs
    python benchmarks/exact_costs.py --repeat 9

The case of :mod:`exact_vs_ida` (impulses of 600 N s at 15 Hz on k3 = 5 MN/m,
D = 140 kN, zeta = 0.5, 2 s, 145 events, 2001 output instants, ``max_step=0``).
Each listed method of the exact integrator and of the hybrid loop
(``vibrolib.solvers.hybrid._Run``) is wrapped with a CPU clock
(``time.process_time``) for the timed runs; the times are inclusive (``_event``
contains ``settle``, which contains ``project``, ``transfer``, ...), in
microseconds per event and as a share of the whole run, medians of the runs.
``error`` is the largest deviation of x3 and x4 on the output grid from the
independent closed form (``tests/references/scene_a.py``), relative to their
largest magnitude.  BLAS threads are pinned to one.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from exact_vs_ida import PARAMS, T_END, errors, reference  # noqa: E402
from vibrolib.scenes import penetration, run  # noqa: E402
from vibrolib.solvers import exact as exact_module  # noqa: E402
from vibrolib.solvers import chatter, guards, hybrid, result, settle, tolerances  # noqa: E402

SOLVER = ("start", "step", "interpolate_many", "reinitialize", "impulse_jump")
LOOP = {                                 # where each part of the loop lives since the split
    hybrid._Run: ("_event", "loop", "_outputs_inside", "_budgets"),
    settle.ModeSelection: ("settle", "transfer"),
    guards.GuardTools: ("values", "rates", "bands", "project", "restart_offsets",
                        "missed_crossing"),
    guards.RestartGuards: ("leaving_now", "creeping", "check_zeno", "release"),
    tolerances.Tolerances: ("remember", "weights"),
    chatter.ChatterMonitor: tuple(n for n in ("check", "record")
                                  if n in chatter.ChatterMonitor.__dict__),
}


class Clocks:
    """CPU time inside wrapped methods (inclusive), by name."""

    def __init__(self):
        self.acc = {}
        for name in SOLVER:
            self._wrap(exact_module.ExactSolver, name, "exact")
        for cls, names in LOOP.items():
            for name in names:
                self._wrap(cls, name, "loop")
        self._wrap(result.Segment, "add", "loop")
        self._wrap(result.EventRecord, "__init__", "loop")

    def _wrap(self, cls, name, side):
        raw = cls.__dict__[name]
        static = isinstance(raw, staticmethod)
        fn = raw.__func__ if static else raw
        label = f"{side}: {cls.__name__}.{name}"
        acc = self.acc.setdefault(label, [0.0, 0])

        def timed(*args, **kwargs):
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                acc[0] += time.process_time() - t0
                acc[1] += 1

        setattr(cls, name, staticmethod(timed) if static else timed)

    def reset(self):
        for v in self.acc.values():
            v[:] = [0.0, 0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    model = penetration("impulse", **PARAMS)
    grid = np.linspace(0.0, T_END, 2001)
    opts = dict(solver="exact", rtol=1e-8, max_step=0.0)
    run(model, 0.2, t_eval=grid[grid <= 0.2], **opts)                # warm-up, caches
    clocks = Clocks()
    totals, per = [], {k: [] for k in clocks.acc}
    for _ in range(args.repeat):
        clocks.reset()
        t0 = time.process_time()
        res = run(model, T_END, t_eval=grid, **opts)
        totals.append(time.process_time() - t0)
        for k, (t, _) in clocks.acc.items():
            per[k].append(t)
    ne = len(res.events)
    tot = float(np.median(totals))
    e3, e4, _ = errors(res, reference(), grid)
    solver_s = sum(float(np.median(per[f"exact: ExactSolver.{n}"])) for n in SOLVER)
    print(f"scene A, {T_END} s, {ne} events, {len(grid)} outputs, median of {args.repeat}: "
          f"{tot * 1e3:.1f} ms CPU ({1e6 * tot / ne:.0f} us per event; in the exact "
          f"integrator {100 * solver_s / tot:.0f} %), error {max(e3, e4):.2e}")
    print(f"| {'method (inclusive)':40} | us/event | share | calls/run |")
    print(f"|{'-' * 42}|---------:|------:|----------:|")
    rows = sorted(per, key=lambda k: -np.median(per[k]))
    for k in rows:
        t = float(np.median(per[k]))
        calls = clocks.acc[k][1]
        if calls:
            print(f"| {k:40} | {1e6 * t / ne:8.1f} | {100 * t / tot:4.1f}% | {calls:9d} |")


if __name__ == "__main__":
    main()
