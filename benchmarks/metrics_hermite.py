"""Scene B's force metrics read from the stored points against the Hermite cubics.

    python benchmarks/metrics_hermite.py            # 5 timed repeats
    python benchmarks/metrics_hermite.py --repeat 9

Error: scene B coupled (10 Hz), 1 s, window the second half, IDA at rtol 1e-6
and 1e-8, against an rtol 1e-11 run on its own steps; ``peak`` is
``peak_contact_force``, ``mean`` ``mean_contact_force`` [N], ``p/d`` ``p_over_d``.
``sampled`` are the metrics before (the largest stored value, the trapezoidal
rule over the stored points inside the window divided by their span),
``hermite`` the metrics now (vibrolib.scenes.metrics); ``solver`` is the
solver's own error, the sampled metric of the rtol 1e-11 run at the rtol 1e-8
run's instants (the sampling then the same), as ``--estimate-error`` reports it.

Cost: the metrics of one Fig. 13 run (coupled, 15 Hz, 2 s, rtol 1e-8, atol
1e-10: the figure's settings), CPU time (``time.process_time``) of
``scene_metrics`` (every metric of the scene) with the sampled and with the
Hermite reads, medians of ``repeat`` calls, each on a result whose cache of
variables is emptied first; the first Hermite call (it generates the rate
functions of each mode, once per model) is listed apart.  The run itself is
listed for scale.  BLAS threads pinned to one.  The error table is also
written to ``benchmarks/metrics_hermite.csv``.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from vibrolib.scenes import metrics, run, self_excited  # noqa: E402
from vibrolib.ui import c_stdout_to  # noqa: E402

NAMES = {"peak": "peak_contact_force", "mean": "mean_contact_force", "p/d": "p_over_d"}
CSV = os.path.join(os.path.dirname(os.path.abspath(__file__)), "metrics_hermite.csv")


def sampled(res, window, D):
    """The three metrics as read before: from the stored points inside the window."""
    t = res.t
    keep = (t >= window[0]) & (t <= window[1])
    f, tt = res["contact.F"][keep], t[keep]
    mean = float(np.trapezoid(f, tt) / (tt[-1] - tt[0]))
    return {"peak": float(f.max()), "mean": mean, "p/d": mean / D}


def hermite(model, res):
    out = metrics.scene_metrics(model, res)
    return {k: out[v] for k, v in NAMES.items()}


def _inside(result, name, window):
    """The output instants within the window and the values of ``name`` there."""
    t1, t2 = metrics.default_window(result, window)
    times, values = result.t, result[name]
    keep = (times >= t1) & (times <= t2)
    return times[keep], values[keep]


def sampled_metrics(model, res):
    """``scene_metrics`` with the sampled reads (the functions before, swapped in)."""
    saved = metrics.peak, metrics.minimum, metrics.time_average

    def peak(result, name, window=None):
        return float(np.max(_inside(result, name, window)[1]))

    def minimum(result, name, window=None):
        return float(np.min(_inside(result, name, window)[1]))

    def time_average(result, name, window=None):
        t, v = _inside(result, name, window)
        return float(np.trapezoid(v, t) / (t[-1] - t[0]))
    metrics.peak, metrics.minimum, metrics.time_average = peak, minimum, time_average
    try:
        return metrics.scene_metrics(model, res)
    finally:
        metrics.peak, metrics.minimum, metrics.time_average = saved


def error_table():
    model = self_excited("coupled")
    ref = run(model, 1.0, rtol=1e-11)
    window = metrics.default_window(ref)
    want_s, want_h = sampled(ref, window, 40.0), hermite(model, ref)
    rows = []
    for rtol in (1e-6, 1e-8):
        res = run(model, 1.0, rtol=rtol)
        same = run(model, 1.0, rtol=1e-11, t_eval=np.unique(res.t))
        got_s, got_h = sampled(res, window, 40.0), hermite(model, res)
        solver = sampled(same, window, 40.0)
        for key in NAMES:
            rows.append((rtol, key, abs(got_s[key] - want_s[key]),
                         abs(got_h[key] - want_h[key]), abs(got_s[key] - solver[key]),
                         abs(want_h[key])))
    with open(CSV, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["rtol", "metric", "sampled_error", "hermite_error", "solver_error",
                    "value"])
        w.writerows(rows)
    lines = ["| rtol | metric | sampled: error | hermite: error | solver's error | value |",
             "|---|---|---|---|---|---|"]
    for rtol, key, es, eh, ev, v in rows:
        lines.append(f"| {rtol:g} | {key} | {es:.2e} | {eh:.2e} | {ev:.2e} | {v:.6g} |")
    return lines


def cost_table(repeat):
    model = self_excited("coupled", f=15.0)
    t0 = time.process_time()
    res = run(model, 2.0, rtol=1e-8, atol=1e-10)
    t_run = time.process_time() - t0

    def timed(fn):
        res._cache.clear()
        t0 = time.process_time()
        fn(model, res)
        return time.process_time() - t0
    first = timed(metrics.scene_metrics)
    old = statistics.median(timed(sampled_metrics) for _ in range(repeat))
    new = statistics.median(timed(metrics.scene_metrics) for _ in range(repeat))
    return ["", f"Fig. 13 run: coupled 15 Hz, 2 s, {res.t.size} instants, "
            f"{len(res.segments)} segments; the run {t_run:.2f} s CPU", "",
            "| metrics of the run | CPU [ms] | ratio to sampled |", "|---|---|---|",
            f"| sampled (before) | {1e3 * old:.1f} | 1 |",
            f"| hermite (now) | {1e3 * new:.1f} | {new / old:.2f} |",
            f"| hermite, first call (rate functions generated) | {1e3 * first:.1f} | "
            f"{first / old:.2f} |"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    # SUNDIALS' C-level warnings to stderr; the tables alone on stdout
    with c_stdout_to("stderr"):
        lines = error_table() + cost_table(args.repeat)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
