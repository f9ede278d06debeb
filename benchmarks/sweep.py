"""Sweep benchmark: scene A over a grid of cases, serial, on a local pool, on Dask.

    python benchmarks/sweep.py                     # 200 cases, 3 repetitions
    python benchmarks/sweep.py --cases 20 --repeats 1 --t-end 0.1

Measured on the 2-core machine on 2026-12-16 with nothing else running
(load average 0.6-2.9 from the benchmark itself), ``--cases 200 --repeats 3``::

    t_end 0.1 s  executor   wall s       range s  ratio  case s  overhead/case s
                 serial      19.21  19.11-21.96    1.00   0.089            0.007
                 pool 2      14.15  13.81-14.98    0.74   0.107            0.017
                 dask 2      19.71  19.56-21.52    1.03   0.165            0.016
    t_end 0.5 s  serial     125.62 124.17-128.90   1.00   0.609            0.019
                 pool 2      74.12  72.34-75.37    0.59   0.654            0.044
                 dask 2      96.32  93.08-97.80    0.77   0.843            0.060

(table 93.9 KiB, rows identical).  The same 0.1 s grid with other jobs on both
cores (load average 8-12) gave 1.15 (pool) and 1.90 (Dask): without a free
core the executors only add contention.

The cases: scene A (``penetration``, impulses of I at f = 15 Hz) over a grid of
k3 (1-5 MN/m) and I (200-600 N s), ``--cases`` of them (10 values of I per
k3), each run for ``--t-end`` seconds at rtol 1e-8 (the command line's
default).  The same cases run through :func:`vibrolib.sweep`:

* ``serial``: in this process (``workers=1``);
* ``pool 2``: a local pool of two spawned processes (the default executor);
* ``dask 2``: a LocalCluster of two worker processes on loopback (needs
  ``pip install ".[dask]"``; skipped otherwise).

Columns: wall time (median over ``--repeats``, with the range), its ratio to
serial (< 1: faster), the per-case overhead, the memory of the result table,
and the error: the largest difference of any metric or final value from the
serial rows (0 means the rows are equal bit for bit; every executor runs the
same model on the same values).  The per-case overhead is (wall - the sum of
the cases' own ``runtime_s`` / workers) / cases: what the executor adds to
each case (start-up of the workers, assembly and compilation of the model in
each, sending the cases and rows).  On this 2-core machine shared with other
jobs the parallel ratios are bounded below by 0.5 and are noisy; the machine's
load average is printed in the header.
"""

from __future__ import annotations

import argparse
import datetime
import os
import statistics
import sys
import time

import numpy as np


def cases(n):
    k3s = np.linspace(1e6, 5e6, max(1, n // 10))
    per = int(np.ceil(n / len(k3s)))
    out = [{"k3": float(k3), "I": float(I)} for k3 in k3s for I in np.linspace(200, 600, per)]
    return out[:n]


def run(label, table, t_end, **kw):
    import vibrolib as vl
    from vibrolib.scenes import base
    # every run starts cold, as the pool's and Dask's fresh processes do: the serial
    # repetitions would otherwise reuse the first one's assembled model
    base._MODELS.clear()
    t0 = time.perf_counter()
    rows = vl.sweep("penetration", table, fixed={"f": 15}, t_end=t_end, **kw)
    wall = time.perf_counter() - t0
    assert (rows["status"] == "ok").all(), rows["error"].dropna().iloc[:1].tolist()
    return wall, rows


def difference(rows, ref):
    cols = ["rop", "p_over_d", "slip_episodes", "peak_medium_force", "x3", "v3", "x4",
            "steps", "events"]
    a, b = rows[cols].to_numpy(float), ref[cols].to_numpy(float)
    return float(np.max(np.abs(a - b)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=0.2)
    args = parser.parse_args()
    table = cases(args.cases)
    day = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    print(f"# {len(table)} cases of scene A (impulses at 15 Hz, t_end = {args.t_end:g} s, "
          f"rtol 1e-8); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
          f"{args.repeats} repetition(s); {day}", flush=True)
    executors = [("serial", dict(workers=1), 1), ("pool 2", dict(workers=2), 2)]
    try:
        import distributed
        executors.append(("dask 2", "dask", 2))
    except ImportError:
        distributed = None
        print("# dask not installed: pip install '.[dask]' for the dask row")
    results = {}
    for label, kw, workers in executors:
        walls, rows = [], None
        for _ in range(args.repeats):
            if kw == "dask":
                with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                              processes=True, host="127.0.0.1",
                                              dashboard_address=None) as cluster, \
                        distributed.Client(cluster) as client:
                    wall, rows = run(label, table, args.t_end, executor=client)
            else:
                wall, rows = run(label, table, args.t_end, **kw)
            walls.append(wall)
            # each run as it ends: a benchmark stopped by a time limit still tells something
            print(f"# {label}: run {len(walls)} of {args.repeats}: {wall:.2f} s, load average "
                  f"{os.getloadavg()[0]:.1f}", file=sys.stderr, flush=True)
        results[label] = (walls, rows, workers)
    ref_wall = statistics.median(results["serial"][0])
    ref_rows = results["serial"][1]
    print(f"{'executor':8s} {'wall s':>8s} {'range s':>13s} {'ratio':>6s} "
          f"{'case s':>7s} {'overhead/case s':>16s} {'table KiB':>10s} {'max diff':>9s}")
    for label, (walls, rows, workers) in results.items():
        wall = statistics.median(walls)
        work = float(rows["runtime_s"].sum())
        overhead = (wall - work / workers) / len(rows)
        memory = rows.memory_usage(deep=True).sum() / 1024
        print(f"{label:8s} {wall:8.2f} {min(walls):6.2f}-{max(walls):<6.2f} "
              f"{wall / ref_wall:6.2f} {work / len(rows):7.3f} {overhead:16.3f} "
              f"{memory:10.1f} {difference(rows, ref_rows):9.2g}")


if __name__ == "__main__":
    main()
