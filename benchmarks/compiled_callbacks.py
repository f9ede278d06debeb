"""IDA with compiled C callbacks against the generated Python ones, in one process.

    python benchmarks/compiled_callbacks.py             # 3 runs per case and path
    python benchmarks/compiled_callbacks.py --repeat 5

The cases are the first two of Fig. 13 (scene B coupled, 15 Hz, k3 = 1 MN/m,
D = 22 N, 2 s; zeta from c3 and the default zeta), run through
``vibrolib.sweep.sweep`` as the figure runs them, at rtol 1e-8, atol 1e-10.
CPU time (``time.process_time``) per run, the median of ``--repeat`` runs after a
warm-up, alternating three paths (:data:`PATHS`): Python callbacks and the
Python record loop (the state before the compiled callbacks), Python callbacks in
the C record loop (``VIBROLIB_COMPILE=0`` after the loop was loaded), and the
compiled callbacks (``VIBROLIB_COMPILE=1``); the
cost of one IDA step is the run's CPU time over its steps (the whole run: IDA and
the hybrid loop).  ``error x4``: the final plug position against the same case at
rtol 1e-11 (C callbacks), relative.  Then the compile time of each mode the cases
enter (cold: an empty cache directory) and the load time of its shared object
(warm: the object on disk).  BLAS threads are pinned to one; SUNDIALS' C-level
warnings go to stderr.  Writes ``compiled_callbacks.csv`` next to this file.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from vibrolib import figures  # noqa: E402
from vibrolib.assembly import cbuild  # noqa: E402
from vibrolib.scenes import base  # noqa: E402
from vibrolib.solvers import ida, sundials  # noqa: E402
from vibrolib.sweep import sweep  # noqa: E402
from vibrolib.ui import c_stdout_to  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
RTOL, ATOL, RTOL_REF = 1e-8, 1e-10, 1e-11


_SAVED: dict = {}     # id(mode) -> its compiled callbacks, kept while Python runs
PATHS = ("Python, Python loop", "Python, C loop", "C")
"""Python callbacks and record loop (before the compiled callbacks), Python callbacks
in the C record loop, compiled callbacks in the C record loop."""


def _switch(path: str) -> None:
    """Callbacks of the next runs: "C" or "Python".  The modes' compiled callbacks
    are set aside for the Python runs and restored for the C runs (a mode that
    forgot them would print its C source again: a once-per-process cost that is
    not the run's)."""
    os.environ["VIBROLIB_COMPILE"] = "1" if path == "C" else "0"
    if sundials._RECORD:
        _SAVED["record"] = sundials._RECORD
    sundials._RECORD = False if path == "Python, Python loop" else _SAVED.get("record")
    for model in base._MODELS.values():
        for mode in model._modes.values():
            cc = mode.__dict__.pop("_ida_c", None)
            if path != "C" and cc is not None and cc.lib is not None:
                _SAVED[id(mode)] = cc
            elif path == "C" and id(mode) in _SAVED:
                mode._ida_c = _SAVED[id(mode)]


def _run(case, rtol=RTOL, atol=ATOL):
    t0 = time.process_time()
    rows = sweep("self-excited", [case], rtol=rtol, atol=atol, solver="ida", workers=1)
    cpu = time.process_time() - t0
    row = rows.iloc[0]
    if row["status"] != "ok":
        raise SystemExit(f"the run failed: {row['error']}")
    return cpu, row


def _compile_times():
    """(modes, cold compile s per mode, warm load s per mode) of the modes entered."""
    modes = [m for model in base._MODELS.values() for m in model._modes.values() if m.n]
    old = os.environ.get("VIBROLIB_CACHE_DIR")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["VIBROLIB_CACHE_DIR"] = tmp
        os.environ["VIBROLIB_COMPILE"] = "1"
        cold, warm, gen = [], [], []
        for mode in modes:
            mode.__dict__.pop("_ida_c", None)
            c0, t0 = cbuild.timings["compile_s"], time.perf_counter()
            if ida.compiled_callbacks(mode).lib is None:
                raise SystemExit(ida.compiled_callbacks(mode).reason)
            cold.append(cbuild.timings["compile_s"] - c0)
            gen.append(time.perf_counter() - t0 - cold[-1])
            mode.__dict__.pop("_ida_c", None)
            l1 = cbuild.timings["load_s"]
            ida.compiled_callbacks(mode)
            warm.append(cbuild.timings["load_s"] - l1)
    if old is None:
        os.environ.pop("VIBROLIB_CACHE_DIR", None)
    else:
        os.environ["VIBROLIB_CACHE_DIR"] = old
    return len(modes), cold, warm, gen


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    cases = [c for _, c in figures._se13_cases(figures.FULL)][:2]
    table = []
    with c_stdout_to("stderr"):
        _switch("C")
        refs = [_run(c, RTOL_REF, ATOL * 1e-3)[1]["x4"] for c in cases]
        for path in PATHS:                   # warm-up: modes compiled, objects loaded
            _switch(path)
            _run(cases[0])
        for k, case in enumerate(cases):
            cpu = {path: [] for path in PATHS}
            rows = {}
            for _ in range(args.repeat):
                for path in PATHS:
                    _switch(path)
                    t, rows[path] = _run(case)
                    cpu[path].append(t)
            for path in PATHS:
                med = statistics.median(cpu[path])
                row = rows[path]
                table.append(dict(
                    case=f"Fig. 13 #{k + 1} ({'zeta from c3' if 'zeta' in case else 'zeta'})",
                    callbacks=path, cpu_s=med, steps=int(row["steps"]),
                    us_per_step=1e6 * med / row["steps"],
                    residual_evals=int(row["residual_evals"]),
                    jacobian_evals=int(row["jacobian_evals"]), events=int(row["events"]),
                    error_x4=abs(row["x4"] - refs[k]) / abs(refs[k]),
                    speedup=statistics.median(cpu[PATHS[0]]) / med))
        n_modes, cold, warm, gen = _compile_times()
    print(f"| case | callbacks | CPU s (median of {args.repeat}) | steps | us/step "
          "| residuals | Jacobians | events | error x4 (rel., vs rtol 1e-11) | "
          "speed-up vs Python, Python loop |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        print(f"| {r['case']} | {r['callbacks']} | {r['cpu_s']:.3f} | {r['steps']} | "
              f"{r['us_per_step']:.1f} | {r['residual_evals']} | {r['jacobian_evals']} | "
              f"{r['events']} | {r['error_x4']:.2e} | {r['speedup']:.2f} |")
    print()
    print(f"{n_modes} modes: C compile (cold cache) median {statistics.median(cold):.3f} s "
          f"per mode (max {max(cold):.3f} s); load (warm) median "
          f"{1e3 * statistics.median(warm):.2f} ms per mode; printing the C source (once per "
          f"mode and process, also with a warm cache) median {statistics.median(gen):.3f} s")
    with open(os.path.join(HERE, "compiled_callbacks.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)


if __name__ == "__main__":
    sys.exit(main())
