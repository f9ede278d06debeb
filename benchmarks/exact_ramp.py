"""Exact solver against IDA on networks driven by a ramp (a ConstantVelocityDrive).

    python benchmarks/exact_ramp.py              # 3 repetitions, about a minute
    python benchmarks/exact_ramp.py --repeat 5

Prints a markdown table on stdout and writes ``benchmarks/exact_ramp.csv``.

Cases:

* ``stick-slip``: drive (v = 0.05 m/s) - spring (800 N/m) - block (2 kg) on Coulomb
  friction (Fs = 10 N, Fk = 6 N), 20 stick-slip cycles (8.3 s, 40 events).
  Reference: the closed form (breakaway at Fs / (k v), slip (pi + 2 phi) / w with
  tan phi = v k / (w (Fs - Fk)), stick 2 (Fs - Fk) / (k v)); error: the largest
  event-time difference [s].
* ``scene-B-coulomb``: scene B, coupled, f = 15 Hz, 1 s, with the friction law set
  to Coulomb (a test network, not the paper's: the paper's falling law makes the
  slip modes non-linear and the exact solver refuses it).  Reference: IDA at
  rtol 1e-12, atol 1e-14 (its difference to the exact solver: 4e-12 s on 0.5 s,
  tests/test_exact_ramp.py); errors: the largest event-time difference [s] and
  the largest difference of x3 (bit_z.s) on the output grid, relative to its range.

CPU seconds of the process (``time.process_time``), medians of the repetitions,
measured in the same run, after one warm-up run (compilation); ratios against IDA
at rtol 1e-8.  BLAS threads pinned to one.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import vibrolib as vl  # noqa: E402
from vibrolib.scenes import CoupledSelfExcited, run  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
# the network and its closed form, as the tests check them
from test_exact_ramp import stick_slip, stick_slip_times  # noqa: E402

CYCLES = 20


def timed(fn, repeat):
    fn()                                          # warm-up: compilation, caches
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        res = fn()
        times.append(time.process_time() - t0)
    return res, float(np.median(times))


def event_error(res, want):
    got = np.array([e.t for e in res.events if e.kind == "guard"])
    return float(np.abs(got - want).max()) if got.size == want.size else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    rows = []

    model = stick_slip()
    want = np.array([t for _, t in stick_slip_times(CYCLES)])
    t_end = want[-1] + 0.5 * (want[2] - want[1])
    grid = np.linspace(0.0, t_end, 1001)
    init = {"block.s": 0.0, "block.v": 0.0}
    for solver, opts in (("ida", dict(rtol=1e-8, atol=1e-10)),
                         ("ida", dict(rtol=1e-10, atol=1e-12)),
                         ("exact", dict(rtol=1e-8, atol=1e-10, max_step=0.0))):
        res, tm = timed(lambda: vl.simulate(model, t_end, init=init, t_eval=grid,
                                            solver=solver, **opts), args.repeat)
        rows.append(("stick-slip", solver, opts["rtol"], tm, event_error(res, want),
                     float("nan"), len(res.events), res.stats.steps))

    model = vl.assemble(CoupledSelfExcited("self_excited", f=15, friction_law="coulomb"))
    grid = np.linspace(0.0, 1.0, 2001)
    ref = run(model, 1.0, rtol=1e-12, atol=1e-14, solver="ida", t_eval=grid)
    want = np.array([e.t for e in ref.events if e.kind == "guard"])
    for solver, opts in (("ida", dict(rtol=1e-8)), ("ida", dict(rtol=1e-10)),
                         ("exact", dict(rtol=1e-8))):
        res, tm = timed(lambda: run(model, 1.0, solver=solver, t_eval=grid, **opts),
                        args.repeat)
        rows.append(("scene-B-coulomb", solver, opts["rtol"], tm, event_error(res, want),
                     float(np.abs(res["bit_z.s"] - ref["bit_z.s"]).max()
                           / np.ptp(ref["bit_z.s"])), len(res.events),
                     res.stats.steps))

    print(f"ramp-driven networks; median of {args.repeat} (CPU s), ratio against IDA rtol "
          "1e-8 of the same case\n")
    head = ["case", "solver", "rtol", "time [s]", "vs ida 1e-8", "err t_ev [s]", "err x3",
            "events", "steps"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    base, table = {}, []
    for case, solver, rtol, tm, dt, dx, nev, steps in rows:
        base.setdefault(case, tm)
        # (the exact solver's rtol only sizes guard bands: "bands 1e-08"; an event
        # error is "counts differ" where the sequences differ, never a bare time)
        cells = [case, solver, f"bands {rtol:.0e}" if solver == "exact" else f"{rtol:.0e}",
                 f"{tm:.4f}", f"{base[case] / tm:.1f}x",
                 "counts differ" if math.isnan(dt) else f"{dt:.2e}",
                 "-" if math.isnan(dx) else f"{dx:.1e}", str(nev), str(steps)]
        table.append(cells)
        print("| " + " | ".join(cells) + " |")
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "exact_ramp.csv"),
              "w") as fh:
        fh.write(",".join(head) + "\n")
        fh.writelines(",".join(c) + "\n" for c in table)

if __name__ == "__main__":
    main()
