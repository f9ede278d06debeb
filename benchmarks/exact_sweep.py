"""Scene A under linear sweeps through ``solver="exact"``: the Taylor path against the
ladder path it replaced, run time and error.

    python benchmarks/exact_sweep.py                 # the short case, 3 runs each
    python benchmarks/exact_sweep.py --full          # and one full-resolution sweep
    python benchmarks/exact_sweep.py --full --ladder-repeat 1   # the slow path once
    python benchmarks/exact_sweep.py --cases short,fig3 --ladder-repeat 0 \
        --baseline DIR                               # against another version

Cases (Figs. 3-6's job, ``vibrolib.figures.job_sweep``: ``SWEEP`` parameters, W =
65 kN, F0 = 10 kN, D = 100 kN, zeta = 0.1, output instants 16 per cycle of the
sweep, rtol 1e-8, ``max_step=0``):

* ``short``: k3 = 5 MN/m, 4 Hz/s from 100 to 130 Hz (7.5 s through the resonance at
  112.5 Hz, ~1250 switches);
* ``fig3`` (``--cases``): k3 = 5 MN/m, 1 Hz/s from 100 to 130 Hz (30 s, ~5000
  switches: the resonance stretch of Figs. 3-6's sweeps);
* ``full`` (``--full``): k3 = 5 MN/m, 1 Hz/s from 40 to 200 Hz (160 s, one of the
  paper's sweeps at full resolution);
* ``slow`` (``--cases``): k3 = 5 MN/m, 0.25 Hz/s from 40 to 200 Hz (640 s, ~20 800
  switches: the slowest job of ``vibrolib figures``).

Each case runs the Taylor path twice, alternating: with the compiled window
(``vibrolib.solvers.exact_kernel``, the default where a C compiler is found) and
with its numpy window (``ExactSolver._use_kernel = False``, bit-identical to the
code before the kernel); the ``numpy`` columns are the latter's CPU time, its
ratio to the compiled one, the deviation between the two and the numpy window's
from the ladder.

``--baseline DIR`` runs the Taylor path of another checkout (``git archive COMMIT |
tar -x -C DIR``) in a subprocess, one run alternating with each of this version's
(the machine's load then weighs on both alike); its columns are its CPU time, us
per switch, its ratio to this version and the deviation between the two (as for
the ladder).

Each case runs with the Taylor path (the default) and with the ladder path
(``ExactSolver._sweep_fast = False``: refinement rounds of 63 points on the
Faddeeva closed form, then regula falsi), in the same process, medians of the
CPU times (``time.process_time``, BLAS pinned to one thread).  ``error`` is the
difference between the two paths: the largest deviation of x3 and x4 on the
output instants relative to their largest magnitude, and the largest difference
of the switching instants [s] (the same switches in the same order is checked).
Prints a markdown table; writes ``exact_sweep.csv`` next to this script.

Result on 2026-12-17, the compiled window (``--cases short,full,slow --repeat 3
--ladder-repeat 0 --baseline DIR`` with commit c4939fe, the code before it, exported
apart; two cores shared with other jobs, load average 2.2-2.7: absolute times above
an idle machine's, ratios from the same run; whole runs, so the hybrid loop's share,
unchanged, is in all of them):

=====  ====================  ========  =========  =========  ===========  =====  ========
case   sweep                 switches  compiled   us/switch  numpy win.   ratio  baseline
=====  ====================  ========  =========  =========  ===========  =====  ========
short  4 Hz/s, 100-130 Hz        1252     1.16 s        924       1.87 s   1.62    1.77 s
full   1 Hz/s, 40-200 Hz         5194     6.87 s       1324      11.85 s   1.72   11.74 s
slow   0.25 Hz/s, 40-200 Hz     20774    25.01 s       1204      37.45 s   1.50   39.36 s
=====  ====================  ========  =========  =========  ===========  =====  ========

Deviation of the compiled window from the numpy window (and from the baseline,
the same): x3, x4 4.8e-14 (short), 3.8e-13 (full), 8.9e-13 (slow); switching
instants 8.0e-15 s, 1.8e-13 s and 5.9e-12 s, the same switches in the same order.
Both are the runs' sensitivity to rounding: summing ``x_sw`` by its recurrence
inside the numpy window alone (no kernel) moves x3, x4 4.1e-13 (full) and 5.6e-13
(slow), its largest switching-time change on ``slow`` is the same 5.9e-12 s, at the
same near-tangent crossing (330.05 s), and of the 20 774 switches of ``slow``
20 756 agree with the numpy window's to 4 ulps of their instant with the kernel,
20 764 without.  Against the ladder path (short): compiled 4.4e-13 and 2.3e-14 s,
numpy window 4.8e-13 and 1.5e-14 s.

Result on 2026-12-16, after the cheaper Taylor scan (``--cases short,fig3
--ladder-repeat 0 --baseline`` with commit 2d0d6e7 exported apart; two cores
shared with other jobs, load average 3.5-3.8: absolute times ~2x an idle
machine's, ratios from the same run; the whole run, so the hybrid loop's share,
~0.85 ms per switch, unchanged, is in both):

=====  ==================  ========  =========  =========  ============  ======
case   sweep               switches  us/switch  ladder us  baseline us   ratio
=====  ==================  ========  =========  =========  ============  ======
short  4 Hz/s, 100-130 Hz      1252       1388       6684          2313    1.67
fig3   1 Hz/s, 100-130 Hz      5008       1330          -          1976    1.49
=====  ==================  ========  =========  =========  ============  ======

Deviation from the baseline: x3, x4 5.6e-14 and 5.1e-14, switching instants
3.6e-15 s and 8.2e-14 s; from the ladder (short) 4.8e-13 and 1.5e-14 s (the
baseline's own: 4.2e-13 and 1.5e-14 s).

Earlier result on 2026-12-16 (``--full --ladder-repeat 1``; two cores shared with other
jobs, load average 5-8 during most of it, so the absolute times are ~2x those of
an idle machine; the ratios are from the same run):

=====  ==================  ========  ========  =========  ========  =========  =====
case   sweep               switches  Taylor s  us/switch  ladder s  us/switch  ratio
=====  ==================  ========  ========  =========  ========  =========  =====
short  4 Hz/s, 100-130 Hz      1252      4.19       3345     10.42       8320   2.49
full   1 Hz/s, 40-200 Hz       5194     27.74       5341     54.41      10476   1.96
=====  ==================  ========  ========  =========  ========  =========  =====

The ladder path measured here already has the cheaper Faddeeva evaluation of this
change (one integral per eigenvalue instead of two).  Against the code before the
change (commit 6ed2dac, exported apart), ``figures.job_sweep`` of the short case
took 9.0-9.8 s CPU against 2.85-3.0 s (load average 3.4, same minute): 3.2x.

Deviation between the paths: x3, x4 1.3e-13 (short) and 1.1e-11 (full), switching
instants 5.5e-14 s and 6.3e-13 s.  In the full sweep it is 1e-15 before the first
slip (59 s; one segment of 59 s), grows over the 2600 slips of 59-83 s (each plug
step fixed by an arrest instant that agrees to rounding) and stays at 1.05e-11
after them.  Against scipy's DOP853 at rtol 1e-13 over 40-60 Hz (20 s, no
switch) both paths are off by 6.7e-13 and 6.4e-13 in x3.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from vibrolib import figures  # noqa: E402
from vibrolib.scenes import SweepPenetration, model_for, parameter_values, run  # noqa: E402
from vibrolib.solvers.exact import ExactSolver  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = {"short": (5e6, 4.0, 100.0, 130.0), "fig3": (5e6, 1.0, 100.0, 130.0),
         "full": (5e6, 1.0, 40.0, 200.0), "slow": (5e6, 0.25, 40.0, 200.0)}


def one_run(k3, rate, f0, f1, fast, kernel=True):
    """One sweep as ``figures.job_sweep`` runs it: (CPU s, Result, output instants);
    ``kernel`` False: the Taylor path's numpy window instead of the compiled one."""
    ExactSolver._sweep_fast = fast
    ExactSolver._use_kernel = kernel
    model = model_for(SweepPenetration)
    params = dict(k3=k3, rate=rate, f0=f0, zeta=figures.SWEEP["zeta"],
                  W=figures.SWEEP["W"], F0=figures.SWEEP["F0"], D=figures.SWEEP["D"])
    t_end = (f1 - f0) / rate
    times = model.system.output_times(parameter_values(model.system, params), t_end,
                                      per_cycle=16)
    try:
        t0 = time.process_time()
        res = run(model, t_end, params=params, rtol=figures.SWEEP_TOL[0],
                  atol=figures.SWEEP_TOL[1], t_eval=times, solver="exact", max_step=0.0)
        cpu = time.process_time() - t0
    finally:
        ExactSolver._sweep_fast = True
        ExactSolver._use_kernel = True
    return cpu, res, times


def switches(res):
    return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]


def compare(a, b, times):
    """(states' relative deviation, largest switching-time difference [s])."""
    ea, eb = switches(a), switches(b)
    if [e[1:] for e in ea] != [e[1:] for e in eb]:
        return float("nan"), float("nan")
    dt = max((abs(x[0] - y[0]) for x, y in zip(ea, eb)), default=0.0)
    worst = 0.0
    for name in ("bit.s", "medium.plug.s"):
        ia = np.searchsorted(a.t, times, side="right") - 1
        ib = np.searchsorted(b.t, times, side="right") - 1
        va, vb = a[name][ia], b[name][ib]
        worst = max(worst, float(np.max(np.abs(va - vb)) / np.max(np.abs(vb))))
    return worst, dt


class Sampled:
    """What :func:`compare` reads of a result, from a baseline worker's file."""

    def __init__(self, data):
        self.t = data["t"]
        self._values = {"bit.s": data["x3"], "medium.plug.s": data["x4"]}
        self.events = [_Event(t, c, g) for t, c, g in zip(data["ev_t"], data["ev_comp"],
                                                          data["ev_guard"])]

    def __getitem__(self, name):
        return self._values[name]


class _Event:
    kind = "guard"

    def __init__(self, t, component, guard):
        self.t, self.component, self.guard = float(t), str(component), str(guard)


def worker(name, out):
    """One Taylor run of case ``name`` with the vibrolib found first on the path (a
    baseline checkout through PYTHONPATH); its CPU time, switches and states go to
    ``out`` (an .npz file: nothing on stdout, where SUNDIALS may write)."""
    one_run(5e6, 4.0, 100.0, 100.5, True)            # warm-up: assembly, caches
    cpu, res, times = one_run(*CASES[name], True)
    sw = switches(res)
    np.savez(out, cpu=cpu, t=res.t, x3=res["bit.s"], x4=res["medium.plug.s"],
             ev_t=np.array([e[0] for e in sw]), ev_comp=np.array([e[1] for e in sw]),
             ev_guard=np.array([e[2] for e in sw]))


def baseline_run(path, name):
    """(CPU s, Sampled) of one Taylor run of ``name`` by the checkout at ``path``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.npz")
        env = dict(os.environ, PYTHONPATH=os.path.abspath(path))
        subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", name, out],
                       env=env, check=True, stdout=subprocess.DEVNULL)
        with np.load(out) as data:
            return float(data["cpu"]), Sampled(dict(data))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ladder-repeat", type=int, default=None,
                    help="runs of the ladder path on the long cases, fig3 and full "
                         "(default: --repeat; 0: none); short: always --repeat")
    ap.add_argument("--full", action="store_true", help="also the 160 s sweep")
    ap.add_argument("--cases", default=None,
                    help="comma-separated cases (short, fig3, full); default: short "
                         "(and full with --full)")
    ap.add_argument("--baseline", metavar="DIR", default=None,
                    help="a checkout of another version (e.g. `git archive` of a commit "
                         "unpacked in DIR): its Taylor path runs in a subprocess, "
                         "alternating with this one's, for its own columns")
    ap.add_argument("--worker", nargs=2, metavar=("CASE", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(*args.worker)
    lrep = args.repeat if args.ladder_repeat is None else args.ladder_repeat
    names = (args.cases.split(",") if args.cases else
             ["short"] + (["full"] if args.full else []))
    one_run(5e6, 4.0, 100.0, 100.5, True)            # warm-up: assembly, caches
    one_run(5e6, 4.0, 100.0, 100.5, False)
    rows = []
    nan = float("nan")
    for name in names:
        case = CASES[name]
        fast, plain, base = [], [], []
        for _ in range(args.repeat):
            # alternating: the machine's load weighs on both alike
            fast.append(one_run(*case, True))
            plain.append(one_run(*case, True, kernel=False))
            if args.baseline:
                base.append(baseline_run(args.baseline, name))
        nl = args.repeat if name == "short" else lrep
        ladder = [one_run(*case, False) for _ in range(nl)]
        tf = float(np.median([c for c, *_ in fast]))
        tp = float(np.median([c for c, *_ in plain]))
        tl = float(np.median([c for c, *_ in ladder])) if ladder else nan
        tb = float(np.median([c for c, _ in base])) if base else nan
        res_f, times = fast[-1][1], fast[-1][2]
        ne = len(switches(res_f))
        err, dt = compare(res_f, ladder[-1][1], times) if ladder else (nan, nan)
        perr, pdt = compare(plain[-1][1], ladder[-1][1], times) if ladder else (nan, nan)
        kerr, kdt = compare(res_f, plain[-1][1], times)
        berr, bdt = compare(res_f, base[-1][1], times) if base else (nan, nan)
        rows.append(dict(case=name, k3=case[0], rate=case[1], f0=case[2], f1=case[3],
                         switches=ne, outputs=len(times), taylor_s=tf, ladder_s=tl,
                         taylor_us_per_switch=1e6 * tf / ne,
                         ladder_us_per_switch=1e6 * tl / ne, speedup=tl / tf,
                         state_dev=err, time_dev_s=dt,
                         numpy_s=tp, numpy_us_per_switch=1e6 * tp / ne,
                         numpy_ratio=tp / tf, numpy_state_dev=perr, numpy_time_dev_s=pdt,
                         kernel_vs_numpy_state_dev=kerr, kernel_vs_numpy_time_dev_s=kdt,
                         baseline_s=tb, baseline_us_per_switch=1e6 * tb / ne,
                         baseline_ratio=tb / tf, baseline_state_dev=berr,
                         baseline_time_dev_s=bdt,
                         runs=f"{args.repeat}/{args.repeat}/{len(ladder)}/{len(base)}"))
    print("| case | sweep | switches | Taylor CPU s | us/switch | numpy window CPU s "
          "| numpy / Taylor | Taylor vs numpy: x3, x4 dev. | switch-time dev. [s] "
          "| ladder CPU s | ladder / Taylor | vs ladder: Taylor x3, x4 dev. | switch "
          "dev. [s] | numpy x3, x4 dev. | switch dev. [s] | baseline CPU s "
          "| baseline / Taylor | x3, x4 dev. | switch-time dev. [s] "
          "| runs (Taylor/numpy/ladder/baseline) |")
    print("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    for r in rows:
        print(f"| {r['case']} | {r['rate']:g} Hz/s, {r['f0']:g}-{r['f1']:g} Hz | "
              f"{r['switches']} | {r['taylor_s']:.2f} | {r['taylor_us_per_switch']:.0f} | "
              f"{r['numpy_s']:.2f} | {r['numpy_ratio']:.2f} | "
              f"{r['kernel_vs_numpy_state_dev']:.1e} | "
              f"{r['kernel_vs_numpy_time_dev_s']:.1e} | "
              f"{r['ladder_s']:.2f} | {r['speedup']:.2f} | {r['state_dev']:.1e} | "
              f"{r['time_dev_s']:.1e} | {r['numpy_state_dev']:.1e} | "
              f"{r['numpy_time_dev_s']:.1e} | "
              f"{r['baseline_s']:.2f} | "
              f"{r['baseline_ratio']:.2f} | {r['baseline_state_dev']:.1e} | "
              f"{r['baseline_time_dev_s']:.1e} | {r['runs']} |")
    with open(os.path.join(HERE, "exact_sweep.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    sys.exit(main())
