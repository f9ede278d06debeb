"""Exact solver against IDA on scene A (issue 9: at least 100x faster than IDA at
rtol 1e-8, with an error below 1e-12).

    python benchmarks/exact_vs_ida.py            # 5 repetitions, about a minute
    python benchmarks/exact_vs_ida.py --repeat 3

The case: impulses of 600 N s at 15 Hz on k3 = 5 MN/m, D = 140 kN, zeta = 0.5,
m1 = 10 kg, W = 0, 2 s from rest (29 blows, 145 events), outputs on 2001 evenly
spaced instants.  Reference: the event-driven closed form of
``tests/references/scene_a.py`` (no vibrolib, no ODE solver; switching instants by
Brent's method to ~1e-16 s).  Errors: largest |x3 - ref| and |x4 - ref| on the
output grid relative to max |ref|, and the largest event-time difference [s].

Times are CPU seconds of the process (``time.process_time``), medians of the
repetitions, measured in the same run; ``loop`` is the share of the exact run
spent outside the integrator (the hybrid loop: event handling, projection,
mode settling, bookkeeping).  BLAS threads are pinned to one (small matrices:
threads only cost on a shared machine).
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
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

import vibrolib as vl  # noqa: E402,F401
from references.scene_a import SceneAExact  # noqa: E402
from vibrolib.scenes import penetration, run  # noqa: E402
from vibrolib.solvers import exact as exact_module  # noqa: E402

PARAMS = dict(I=600.0, f=15.0, k3=5e6, D=1.4e5, zeta=0.5)
M1, T_END = 10.0, 2.0


def reference():
    T = 1.0 / PARAMS["f"]
    c = 2 * PARAMS["zeta"] * np.sqrt(PARAMS["k3"] * M1)
    blows = [(T + (n - 1) * T, PARAMS["I"]) for n in range(1, 31)]
    return SceneAExact(M1, PARAMS["k3"], PARAMS["D"], c).run(T_END, impulses=blows)


def errors(res, ref, grid):
    t = res.t
    idx = np.searchsorted(t, grid, side="right") - 1
    X, _, X4 = ref.evaluate(grid)
    e3 = np.abs(res["bit.s"][idx] - X).max() / np.abs(X).max()
    e4 = np.abs(res["medium.plug.s"][idx] - X4).max() / np.abs(X4).max()
    got = np.array([e.t for e in res.events if e.kind == "guard"])
    want = np.array([tt for tt, n in ref.events if n != "impulse"])
    dt = np.abs(got - want).max() if got.size == want.size else float("nan")
    return e3, e4, dt


class _Clock:
    """CPU time spent inside the exact integrator's methods."""

    def __init__(self):
        self.total = 0.0
        for name in ("start", "step", "interpolate_many", "reinitialize", "impulse_jump"):
            self._wrap(name)

    def _wrap(self, name):
        cls = exact_module.ExactSolver
        raw = cls.__dict__[name]
        fn = raw.__func__ if isinstance(raw, staticmethod) else raw
        clock = self

        def timed(*args, **kwargs):
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                clock.total += time.process_time() - t0

        setattr(cls, name, staticmethod(timed) if isinstance(raw, staticmethod) else timed)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    model = penetration("impulse", **PARAMS)
    grid = np.linspace(0.0, T_END, 2001)
    ref = reference()
    configs = [("ida", dict(rtol=1e-8)), ("ida", dict(rtol=1e-10, atol=1e-13)),
               ("exact", dict(rtol=1e-8, max_step=0.0))]
    clock = _Clock()
    rows = []
    for solver, opts in configs:
        run(model, 0.2, solver=solver, t_eval=grid[grid <= 0.2], **opts)      # warm-up
        times, inside = [], []
        for _ in range(args.repeat):
            clock.total = 0.0
            t0 = time.process_time()
            res = run(model, T_END, solver=solver, t_eval=grid, **opts)
            times.append(time.process_time() - t0)
            inside.append(clock.total)
        e3, e4, dt = errors(res, ref, grid)
        rows.append((solver, opts["rtol"], float(np.median(times)), float(np.median(inside)),
                     e3, e4, dt, len(res.events), res.stats.steps))
    base = rows[0][2]
    print(f"scene A, impulses {PARAMS}, {T_END} s, {len(grid)} outputs; "
          f"median of {args.repeat} (CPU s)")
    print(f"{'solver':7} {'rtol':>7} {'time [s]':>9} {'vs ida 1e-8':>11} {'loop %':>7} "
          f"{'err x3':>9} {'err x4':>9} {'err t_ev [s]':>12} {'events':>6} {'steps':>6}")
    for solver, rtol, tm, ins, e3, e4, dt, nev, steps in rows:
        loop = f"{100 * (1 - ins / tm):6.0f}" if solver == "exact" else "      -"
        print(f"{solver:7} {rtol:7.0e} {tm:9.4f} {base / tm:10.1f}x {loop} "
              f"{e3:9.2e} {e4:9.2e} {dt:12.2e} {nev:6d} {steps:6d}")


if __name__ == "__main__":
    main()
