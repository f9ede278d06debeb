"""Scene A written by hand against scikit-sundae and scipy, against vibrolib (issue 9, item 5).

    python benchmarks/baselines.py              # rtols 1e-6, 1e-8, 1e-10, 3 runs each
    python benchmarks/baselines.py --repeat 5 --rtols 1e-6,1e-8 --csv out.csv

The case (SCENES.md scene A, the paper's Eq. 1): impulses of I = 600 N s at
f = 15 Hz on a bit of m1 = 10 kg, medium k3 = 5 MN/m, D = 140 kN, zeta = 0.5,
W = 0, from rest, 2 s (29 blows; the one at t = 2 s is not applied).

Contestants, each at rtol 1e-6, 1e-8, 1e-10 with atol = rtol * 1e-2:

* ``sksundae``: the script a user would write against scikit-sundae
  (``sksundae.ida.IDA``): per mode a numpy residual in implicit form on
  ``y = [x3, v3]`` (``x3' - v3 = 0``, ``m1 v3' + c3 v3 + N - W = 0`` with the
  medium force ``N = k3 (x3 - x4)`` stuck, ``D`` slipping, 0 open; the same
  unknowns as vibrolib's modes), its analytic 2x2 Jacobian, root functions
  for yield, arrest, separation and
  contact, IDA in its normal mode with ``tstop`` at the next blow, a restart
  (``init_step``) with consistent ``y'`` after every blow and event.  One IDA
  object per mode, made once.
* ``scipy-LSODA``, ``scipy-Radau``: ``scipy.integrate.solve_ivp`` on the ODE
  ``[x3, v3]`` per mode with its analytic Jacobian and terminal events, one
  call per stretch between events and blows.
* ``vibrolib-ida``: ``vibrolib.scenes.run(penetration("impulse", ...), 2.0,
  rtol=r, atol=r*1e-2, t_eval=[2.0])`` (its defaults otherwise; it caps the step
  at 0.1 / 112.5 Hz; the hand-written scripts set no cap).  The output is what
  the scripts give, the final state (and every event in the event log); IDA
  then integrates in its normal mode between stops.  Assembly is done once,
  before timing.
* ``vibrolib-ida/steps``: the same with the scene's default output, every
  solver step (IDA's steps taken one by one in batches of up to 500 per return
  to the loop, each step's end kept).
* ``vibrolib-exact``: ``solver="exact"`` if ``vibrolib.solvers.integrator.names()``
  lists it (issue 9, item 2), at the same rtol values; skipped otherwise (the
  hook is :func:`run_vibrolib`).

Reference: :mod:`scene_a_exact` (closed form, event-driven; no vibrolib).  Error
``err_x`` = max(|dx3|, |dx4|) at t = 2 s relative to max(|x3|, |x4|) there;
``err_t`` = largest difference of the yield and arrest instants [s] ("n/a"
when the event sequences differ).

Run time: CPU time of this process (``time.process_time``), median of
``--repeat`` runs (>= 3), integration only; the runs are interleaved (each round
runs every contestant once), so that the ratios hold on a loaded machine.  Steps: the hand-written IDA
script runs IDA in normal mode, which reports no step count: its steps are
counted in a separate, untimed run in one-step mode with the same stops (the
same step sequence).  Ratios: vibrolib's time over the sksundae script's at
equal rtol, and at equal error (the script's time interpolated at vibrolib's
error on the straight line through its (log error, log time) points; outside
their range the line is extrapolated, marked "~").  SUNDIALS warnings go to
stderr.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from scene_a_exact import SceneAExact  # noqa: E402
from stability import c_stdout_to_stderr  # noqa: E402

CASE = dict(m1=10.0, k3=5e6, D=1.4e5, zeta=0.5, W=0.0, I=600.0, f=15.0)
T_END = 2.0
OPEN, STUCK, SLIP = 0, 1, 2


class Physics:
    """Scene A's numbers and mode logic, shared by the hand-written scripts."""

    def __init__(self, m1, k3, D, zeta, W, I, f):
        self.m, self.k, self.D, self.W, self.I, self.f = m1, k3, D, W, I, f
        self.c = 2 * zeta * math.sqrt(k3 * m1)
        # guard offsets: a guard born at zero by the last switch sits on its
        # non-firing side (solve_ivp would fire at once, IDA would mask and warn)
        self.dx = 1e-14 * D / k3
        self.dD = 1e-14 * D
        self.dv = 1e-14 * I / m1

    def blows(self, t_end):
        T = 1 / self.f
        times = [T + j * T for j in range(int(t_end * self.f) + 1)]
        return [t for t in times if t < t_end]

    def force(self, mode, x, x4):
        return self.k * (x - x4) if mode == STUCK else (self.D if mode == SLIP else 0.0)

    def select(self, mode, x, v, x4):
        """The mode after a blow (velocity jump) at the state ``(x, v, x4)``."""
        psi = x - x4
        if mode == SLIP:
            return SLIP if v > 0 else STUCK
        if psi < 0 or (psi == 0 and v < 0):
            return OPEN
        if self.k * psi >= self.D * (1 - 1e-12) and v > 0:
            return SLIP
        return STUCK

    def switch(self, mode, which, x, v, x4):
        """The guard ``which`` of ``mode`` fired at ``(x, v, x4)``: the new mode and
        the state projected onto the switching surface."""
        if mode == STUCK and which == 0:            # yield
            return SLIP, x, v, x - self.D / self.k, "yield"
        if mode == STUCK:                            # separation
            return OPEN, x4, v, x4, "separate"
        if mode == SLIP:                             # arrest
            return STUCK, x, 0.0, x - self.D / self.k, "arrest"
        return STUCK, x4, v, x4, "touch"             # contact


# ----------------------------------------------------------------------------- sksundae
class SundaeScript:
    """Scene A against ``sksundae.ida.IDA`` directly (see the module docstring)."""

    def __init__(self, phys, rtol, atol):
        from sksundae.ida import IDA
        self.p = phys
        self.x4 = 0.0
        self.solvers, self.eventsfns = {}, {}
        for mode in (OPEN, STUCK, SLIP):
            ev = self.eventsfns[mode] = self._events(mode)
            self.solvers[mode] = IDA(self._residual(mode), rtol=rtol, atol=atol,
                                     linsolver="dense", jacfn=self._jacobian(mode),
                                     max_num_steps=100000,
                                     eventsfn=ev, num_events=len(ev.direction))

    def _residual(self, mode):
        p = self
        m, c, k, D, W = self.p.m, self.p.c, self.p.k, self.p.D, self.p.W

        if mode == STUCK:
            def res(t, y, yp, r):
                r[0] = yp[0] - y[1]
                r[1] = m * yp[1] + c * y[1] + k * (y[0] - p.x4) - W
        elif mode == SLIP:
            def res(t, y, yp, r):
                r[0] = yp[0] - y[1]
                r[1] = m * yp[1] + c * y[1] + D - W
        else:
            def res(t, y, yp, r):
                r[0] = yp[0] - y[1]
                r[1] = m * yp[1] + c * y[1] - W
        return res

    def _jacobian(self, mode):
        m, c = self.p.m, self.p.c
        k = self.p.k if mode == STUCK else 0.0

        def jac(t, y, yp, r, cj, J):
            J[0, 0], J[0, 1] = cj, -1.0
            J[1, 0], J[1, 1] = k, c + cj * m
        return jac

    def _events(self, mode):
        p, ph = self, self.p
        if mode == STUCK:
            def ev(t, y, yp, e):
                e[0] = ph.k * (y[0] - p.x4) - ph.D - ph.dD   # yield (rising)
                e[1] = y[0] - p.x4 + ph.dx               # separation (falling)
            ev.direction = [1, -1]
        elif mode == SLIP:
            def ev(t, y, yp, e):
                e[0] = y[1] + ph.dv                      # arrest (falling)
            ev.direction = [-1]
        else:
            def ev(t, y, yp, e):
                e[0] = y[0] - p.x4 - ph.dx               # contact (rising)
            ev.direction = [1]
        ev.terminal = [True] * len(ev.direction)
        return ev

    def _consistent(self, mode, x, v):
        ph = self.p
        N = ph.force(mode, x, self.x4)
        return np.array([x, v]), np.array([v, (ph.W - ph.c * v - N) / ph.m])

    def run(self, t_end, count_steps=False):
        ph = self.p
        t, x, v, self.x4 = 0.0, 0.0, 0.0, 0.0
        mode = STUCK
        events, steps = [], 0
        for t_stop in ph.blows(t_end) + [t_end]:
            while True:
                solver = self.solvers[mode]
                y, yp = self._consistent(mode, x, v)
                solver.init_step(t, y, yp)
                if count_steps:
                    while True:
                        r = solver.step(t_stop, method="onestep", tstop=t_stop)
                        steps += 1
                        if r.status != 0:
                            break
                else:
                    r = solver.step(t_stop, method="normal", tstop=t_stop)
                if r.status < 0:
                    raise RuntimeError(f"IDA failed at t = {r.t}: {r.message}")
                t, x, v = float(r.t), float(r.y[0]), float(r.y[1])
                if mode == SLIP:
                    self.x4 = x - ph.D / ph.k
                if r.status == 2:                        # a root
                    flags = r.i_events[-1]
                    which = int(np.flatnonzero(flags)[0])
                    mode_before = mode
                    mode, x, v, self.x4, kind = ph.switch(mode, which, x, v, self.x4)
                    events.append((t, kind))
                    _clear_event_lists(self.eventsfns[mode_before])
                    continue
                break                                    # tstop: a blow or the end
            if t_stop < t_end:
                v += ph.I / ph.m
                mode = ph.select(mode, x, v, self.x4)
        return dict(x3=x, x4=self.x4, events=events, steps=steps)


def _clear_event_lists(fn):
    """scikit-sundae appends every root to lists on the events function; a long run
    would grow them without bound (attribute names as in sksundae 1.x)."""
    for name in ("_i", "_t", "_y", "_yp"):
        lst = getattr(fn, name, None)
        if isinstance(lst, list):
            lst.clear()


# ----------------------------------------------------------------------------- scipy
class ScipyScript:
    """Scene A with ``scipy.integrate.solve_ivp`` and terminal events."""

    def __init__(self, phys, rtol, atol, method):
        self.p, self.rtol, self.atol, self.method = phys, rtol, atol, method

    def _functions(self, mode, x4):
        ph = self.p
        m, c, k, D, W = ph.m, ph.c, ph.k, ph.D, ph.W
        if mode == STUCK:
            def fun(t, y):
                return [y[1], (W - c * y[1] - k * (y[0] - x4)) / m]
            jac = np.array([[0.0, 1.0], [-k / m, -c / m]])

            def yield_(t, y):
                return k * (y[0] - x4) - D - ph.dD
            yield_.terminal, yield_.direction = True, 1

            def separate(t, y):
                return y[0] - x4 + ph.dx
            separate.terminal, separate.direction = True, -1
            events = [yield_, separate]
        elif mode == SLIP:
            def fun(t, y):
                return [y[1], (W - c * y[1] - D) / m]
            jac = np.array([[0.0, 1.0], [0.0, -c / m]])

            def arrest(t, y):
                return y[1] + ph.dv
            arrest.terminal, arrest.direction = True, -1
            events = [arrest]
        else:
            def fun(t, y):
                return [y[1], (W - c * y[1]) / m]
            jac = np.array([[0.0, 1.0], [0.0, -c / m]])

            def touch(t, y):
                return y[0] - x4 - ph.dx
            touch.terminal, touch.direction = True, 1
            events = [touch]
        return fun, jac, events

    def run(self, t_end, count_steps=False):
        ph = self.p
        t, x, v, x4 = 0.0, 0.0, 0.0, 0.0
        mode = STUCK
        events, steps = [], 0
        for t_stop in ph.blows(t_end) + [t_end]:
            while t < t_stop:
                fun, jac, evs = self._functions(mode, x4)
                sol = solve_ivp(fun, (t, t_stop), [x, v], method=self.method, rtol=self.rtol,
                                atol=self.atol, jac=lambda t, y, J=jac: J, events=evs)
                if sol.status < 0:
                    raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
                steps += len(sol.t) - 1
                if sol.status == 1:
                    hits = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
                    te, which = min(hits)
                    ye = sol.y_events[which][0]
                    t, x, v = float(te), float(ye[0]), float(ye[1])
                    if mode == SLIP:
                        x4 = x - ph.D / ph.k
                    mode, x, v, x4, kind = ph.switch(mode, which, x, v, x4)
                    events.append((t, kind))
                    continue
                t, x, v = float(sol.t[-1]), float(sol.y[0, -1]), float(sol.y[1, -1])
                if mode == SLIP:
                    x4 = x - ph.D / ph.k
            if t_stop < t_end:
                v += ph.I / ph.m
                mode = ph.select(mode, x, v, x4)
        return dict(x3=x, x4=x4, events=events, steps=steps)


# ----------------------------------------------------------------------------- vibrolib
_MODEL = []


def run_vibrolib(rtol, solver="ida", every_step=False):
    """The library's path (``solver`` "ida" or "exact"), with the scripts' output (the
    final state: ``t_eval=[T_END]``) or, ``every_step``, the scene's default output
    (every solver step, which returns to Python after each step)."""
    from vibrolib.scenes import penetration, run
    if not _MODEL:
        _MODEL.append(penetration("impulse", I=CASE["I"], f=CASE["f"], k3=CASE["k3"],
                                  D=CASE["D"], zeta=CASE["zeta"], m1=CASE["m1"]))
    grid = {} if every_step else {"t_eval": np.array([T_END])}
    res = run(_MODEL[0], T_END, rtol=rtol, atol=rtol * 1e-2, solver=solver, **grid)
    events = [(e.t, e.guard) for e in res.events if e.guard in ("yield", "arrest")
              and e.t < T_END]
    return dict(x3=res.final("bit.s"), x4=res.final("medium.plug.s"), events=events,
                steps=res.stats.steps)


def vibrolib_solvers():
    from vibrolib.solvers import integrator
    return [s for s in ("ida", "exact") if s in integrator.names()]


# ----------------------------------------------------------------------------- measuring
def errors(out, ref):
    scale = max(abs(ref.final[0]), abs(ref.final[2]))
    err_x = max(abs(out["x3"] - ref.final[0]), abs(out["x4"] - ref.final[2])) / scale
    lib = [e for e in out["events"] if e[1] in ("yield", "arrest")]
    rf = [e for e in ref.events if e[1] in ("yield", "arrest")]
    if len(lib) != len(rf) or any(a[1] != b[1] for a, b in zip(lib, rf)):
        return err_x, None
    return err_x, max(abs(a[0] - b[0]) for a, b in zip(lib, rf))


def contestant(name, rtol):
    """``(go, count)``: a timed run of contestant ``name`` at ``rtol``, and a run that
    counts its steps (the same one where the run reports them)."""
    phys = Physics(**CASE)
    atol = rtol * 1e-2
    if name == "sksundae":
        script = SundaeScript(phys, rtol, atol)
        return (lambda: script.run(T_END)), (lambda: script.run(T_END, True))
    if name.startswith("scipy-"):
        script = ScipyScript(phys, rtol, atol, name.split("-", 1)[1])
        go = lambda: script.run(T_END)  # noqa: E731
        return go, go
    solver, _, output = name.split("-", 1)[1].partition("/")
    go = lambda: run_vibrolib(rtol, solver, every_step=output == "steps")  # noqa: E731
    return go, go


def measure_all(cases, repeat, ref):
    """Time every ``(name, rtol)`` case ``repeat`` times, interleaved: round k runs
    each case once, so that a change of the machine's load during the benchmark
    falls on all contestants alike (the ratios are taken between medians)."""
    runs = {case: contestant(*case) for case in cases}
    times = {case: [] for case in cases}
    outs = {}
    with c_stdout_to_stderr(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for case, (go, _) in runs.items():
            go()                                         # warm-up (compilation, caches)
        for k in range(repeat):
            for case, (go, _) in runs.items():
                c0 = time.process_time()
                outs[case] = go()
                times[case].append(time.process_time() - c0)
            print(f"  round {k + 1} of {repeat} done", file=sys.stderr, flush=True)
        steps = {case: (count()["steps"] if count is not go else outs[case]["steps"])
                 for case, (go, count) in runs.items()}
    rows = []
    for case in cases:
        name, rtol = case
        err_x, err_t = errors(outs[case], ref)
        ts = times[case]
        med = float(np.median(ts))
        rows.append(dict(solver=name, rtol=rtol, cpu_s=med, cpu_min=min(ts), cpu_max=max(ts),
                         steps=steps[case], err_x=err_x, err_t=err_t,
                         us_per_step=1e6 * med / steps[case] if steps[case] else math.nan))
    return rows


def time_at_error(points, err):
    """Time of the sksundae script at error ``err`` on its log-log line; ``(t, extrapolated)``."""
    pts = sorted((math.log(e), math.log(t)) for t, e in points if e > 0)
    if len(pts) < 2:
        return None, True
    le = math.log(err)
    xs, ys = zip(*pts)
    inside = xs[0] <= le <= xs[-1]
    # the segment containing le, or the end segments for extrapolation
    i = next((j for j in range(len(xs) - 1) if xs[j] <= le <= xs[j + 1]),
             0 if le < xs[0] else len(xs) - 2)
    slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]) if xs[i + 1] != xs[i] else 0.0
    return math.exp(ys[i] + slope * (le - xs[i])), not inside


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rtols", default="1e-6,1e-8,1e-10")
    ap.add_argument("--csv", default=os.path.join(HERE, "baselines.csv"))
    ap.add_argument("--only", default="", help="comma-separated contestants (default: all)")
    args = ap.parse_args(argv)
    if args.repeat < 3:
        ap.error("--repeat must be >= 3 (medians)")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rtols = [float(r) for r in args.rtols.split(",")]
    ref = SceneAExact(**CASE).solve(T_END)
    names = ["sksundae", "scipy-LSODA", "scipy-Radau"] + \
        [f"vibrolib-{s}" for s in vibrolib_solvers()] + ["vibrolib-ida/steps"]
    if args.only:
        names = [n for n in names if n in args.only.split(",")]
    load = os.getloadavg()[0]
    print(f"# scene A baselines: I = 600 N s at 15 Hz, k3 = 5 MN/m, D = 140 kN, zeta = 0.5, "
          f"m1 = 10 kg, 2 s; CPU time, median of {args.repeat}; load average {load:.2f}")
    print(f"# reference: closed form, x3 = {ref.final[0]:.15g} m, x4 = {ref.final[2]:.15g} m, "
          f"{len(ref.times())} yield/arrest events")
    if "exact" not in vibrolib_solvers():
        print("# vibrolib solver 'exact' not available: skipped (hook: run_vibrolib)")
    rows = measure_all([(name, rtol) for name in names for rtol in rtols], args.repeat, ref)
    base = {r["rtol"]: r for r in rows if r["solver"] == "sksundae"}
    base_pts = [(r["cpu_s"], r["err_x"]) for r in base.values()]
    for r in rows:
        b = base.get(r["rtol"])
        r["ratio_equal_rtol"] = r["cpu_s"] / b["cpu_s"] if b else None
        t_eq, extra = time_at_error(base_pts, r["err_x"]) if r["err_x"] > 0 else (None, True)
        r["ratio_equal_error"] = r["cpu_s"] / t_eq if t_eq else None
        r["extrapolated"] = extra
    print()
    print("| solver | rtol | CPU s (median) | min-max | steps | us/step | err x | err t [s] | "
          "time / sksundae, equal rtol | time / sksundae, equal error |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        eq = "" if r["ratio_equal_error"] is None else \
            ("~" if r["extrapolated"] else "") + f"{r['ratio_equal_error']:.2f}"
        et = "n/a" if r["err_t"] is None else f"{r['err_t']:.2g}"
        print(f"| {r['solver']} | {r['rtol']:g} | {r['cpu_s']:.3f} | {r['cpu_min']:.3f}-"
              f"{r['cpu_max']:.3f} | {r['steps']} | "
              f"{'-' if math.isnan(r['us_per_step']) else format(r['us_per_step'], '.1f')} | "
              f"{r['err_x']:.2e} | {et} | {r['ratio_equal_rtol']:.2f} | {eq} |")
    with open(args.csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\nCSV: {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
