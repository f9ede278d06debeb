"""Random cases in the paper's ranges against independent references (trust).

    python benchmarks/crosscheck.py                      # 40 cases per family
    python benchmarks/crosscheck.py --cases 150 --seed 2 --families impulse,pulse
    python benchmarks/crosscheck.py --failures bad.jsonl # every failing case, in full

Where :mod:`stability` moves one factor at a time around a base case, this
draws whole cases at random (fixed seed: a run is reproducible) from the
ranges the paper gives, and compares every solver with a reference that
shares no code with vibrolib (``tests/references``):

* scene A, impulse and pulse trains (``impulse``, ``pulse``): k3 1-5 MN/m,
  D 50-300 kN, zeta 0.3-1.6 (15 % of the cases exactly 1), blows 5-60 Hz of
  150-300 kN over 2 ms, W 0 or up to 0.9 D; reference: the event-driven
  closed form ``SceneAExact`` (exact to rounding);
* scene A, sine and sweep (``sine``, ``sweep``): F0 0.05-1 D on W up to
  0.8 D, sine 0.3-1.5 of the natural frequency, sweeps from 0.5-0.9 of it at
  20-200 Hz/s, zeta 0.05-1.5 or exactly 1; reference: DOP853 at rtol 1e-12
  with event location (``SceneA``);
* scene B coupled (``scene_b``), Fig. 13's ranges: f 10 or 15 Hz, k3 1-5 MN/m,
  D 22-60 N, half the cases with lam 0.85-1.15; reference: DOP853 at rtol
  1e-12 (``references.scene_b``); IDA only (its friction law is not linear).

Scene A solvers: ``exact`` (rtol 1e-10) and ``ida`` at rtol 1e-10; pass: the
same switches in the same order and x3, x4 on a 600-point grid within 1e-10
(exact) or 1e-6 (IDA) of the motion's scale (the larger of the largest |x3|
and D / k3), the bounds issue 9 states.  Scene B: IDA at rtol 1e-8 (the
figures' tolerance) and 1e-10; pass: every kind of event the same number of
times, x4 at the end within 1e-4 (rtol 1e-8) or 1e-6 (1e-10) relative.

The table: per family and solver the cases, passes, the largest and median
error, the largest event-time difference [s] and the median CPU time per case
[s].  A failure is printed with its parameters (and with ``--failures`` written
as JSON lines).  A scene-A case where exact and IDA report the same switches
and the reference other ones is counted as "ref?", not as a failure.  A sine
or sweep case that fails against DOP853 is judged again on the 40-digit solution
of tests/references/scene_a_mp.py (:func:`precise_case`; the table says how many).
What the
first runs (2026-12-16, 150 impulse/pulse and 300 sine/sweep cases) found:

* two defects of the exact solver, fixed and kept as tests
  (tests/test_exact_found_cases.py): a sine on a medium with zeta >= 1 failed
  at t = 0, and a yield whose guard crossed and peaked inside one grid
  interval was found 0.18 ms late (x4 off by 3.6e-3: silently wrong);
* the references can miss a switch shorter than one of their steps (DOP853
  locates events on sign changes between steps): a 19 us yield at t =
  0.09777 s (sweep, k3 = 2.04 MN/m, D = 147.5 kN, zeta = 0.337, W = 47.3 kN,
  F0 = 110 kN, f0 = 60.6 Hz, 139.6 Hz/s) that exact and IDA both find; scene
  B, k3 = 1.021 MN/m, D = 53.21 N, 10 Hz: the reference's own medium force
  exceeds D by 0.042 N at t = 0.20755 s without a yield, vibrolib yields for
  0.05 ms (x4 + 4.1e-8 m) at rtol 1e-8 and 1e-10 alike;
* runs whose motion amplifies errors: a sweep where the bit leaves the medium
  and comes back 20 times (k3 = 4.77 MN/m, D = 65.6 kN, zeta = 0.117, W =
  5.4 kN, F0 = 45.8 kN, f0 = 94.2 Hz, 48.1 Hz/s, 0.3 s): each flight
  multiplies a difference of the touch instant by about 3, so IDA at rtol
  1e-10 (1.3e-10 s at the first touches) ends 3e-5 s and 2e-3 of x3 away, and
  even the exact solver 1.9e-7 from DOP853; a global error a tolerance
  cannot bound, which ``vibrolib simulate --estimate-error`` shows.  Judged
  again on the 40-digit solution (2026-12-17, the parameters as printed here,
  35 switches): exact 2.3e-12 of the motion's scale (switches within 1.2e-13
  s), IDA at rtol 1e-10 7.1e-7 (3.7e-8 s): the 1.9e-7 was DOP853's own error;
* (seed 7, 30 cases per family, the same day, later) an impulse case (k3 =
  2.761 MN/m, D = 109.9 kN, zeta = 0.426, W = 29.7 kN, 364.5 N s at 58.2 Hz)
  where the exact solver logged a yield and an arrest more, both at an
  arrest's instant: the arrest left the bit at v = 3.6e-15 m/s, the stuck
  mode's yield guard at exactly 0 with a rate of 1e-8 N/s, and its "maximum"
  of 1e-27 N 1e-19 s later was taken for a crossing (positions right to 4e-15,
  the slip count one too many); a maximum now counts only above its guard's
  rounding error (tests/test_exact_found_cases.py);
* (seed 11, 200 impulse cases) zeta = 1 exactly on a preloaded medium (k3 =
  4.636 MN/m, D = 136.0 kN, W = 92.7 kN, 466.7 N s at 12.9 Hz): rounding split
  the stuck mode's double eigenvalue into -680.85 +- 9.0e-6 i, the exact
  solver sized its grid by that "period" (a step of 3.3e4 s) and missed five
  of six yield-arrest pairs after blows (x3, x4 66 % off: silently wrong); a
  complex pair's decay now gets the first window's points like a real one
  (tests/test_exact_found_cases.py).  The same seed's pulse case 194 made the
  closed-form reference run without end: the bit back at the surface (psi =
  0+, v ~ -1e-17 m/s) when a pulse starts was taken for a separation and the
  push for a touch at the same instant, again and again; a dip within the
  rounding of psi is no separation now (tests/test_scene_a_exact.py);
* scene A's stuck plug drifts by about 1e-22 m under IDA (x4 is an unknown
  with x4' = 0): why the error scale is max(|x3|, D / k3), never |x4| alone;
* before the sweep path that needs no eigenvector basis, sweeps at zeta = 1
  were refused (43 of 150 sweep cases).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

from references import scene_b  # noqa: E402
from references.scene_a import SceneA, SceneAExact  # noqa: E402
from references.scene_a_mp import SceneASinePrecise  # noqa: E402
from vibrolib.scenes import metrics, penetration, run, self_excited  # noqa: E402
from vibrolib.ui import c_stdout_to  # noqa: E402

M1 = 10.0
FAMILIES = ("impulse", "pulse", "sine", "sweep", "scene_b")
BOUND = {"exact": 1e-10, "ida": 1e-6}
SCENE_B_GUARDS = [("contact", "touch"), ("contact", "release"), ("contact", "separate"),
                  ("friction", "breakaway"), ("friction", "stop"),
                  ("medium.plug", "yield"), ("medium.plug", "arrest")]


# ----------------------------------------------------------------------------- scene A
def draw_a(rng, family):
    """Parameters, t_end and the reference of one random scene-A case."""
    k3, D = rng.uniform(1e6, 5e6), rng.uniform(5e4, 3e5)
    if family in ("impulse", "pulse"):
        zeta = 1.0 if rng.random() < 0.15 else rng.uniform(0.3, 1.6)
        f, F0, tau = rng.uniform(5, 60), rng.uniform(1.5e5, 3e5), 0.002
        W = 0.0 if rng.random() < 0.5 else rng.uniform(0, 0.9) * D
        blows = int(rng.integers(3, 12))
        t_end = (blows + 0.5) / f
        c = 2 * zeta * math.sqrt(k3 * M1)
        ref = SceneAExact(M1, k3, D, c, W=W)
        times = [n / f for n in range(1, blows + 1)]
        if family == "impulse":
            params = dict(k3=k3, D=D, zeta=zeta, W=W, I=F0 * tau, f=f)
            ref.run(t_end, x0=min(W, D) / k3, impulses=[(t, F0 * tau) for t in times])
        else:
            params = dict(k3=k3, D=D, zeta=zeta, W=W, F0=F0, tau=tau, f=f)
            edges = sorted([(t, F0) for t in times] + [(t + tau, 0.0) for t in times])
            ref.run(t_end, x0=min(W, D) / k3, force_edges=edges)
        grid = np.linspace(0.0, t_end, 601)
        X, _, X4 = ref.evaluate(grid)
        events = [(t, n) for t, n in ref.events if n != "impulse"]
        return params, t_end, grid, X, X4, events
    zeta = 1.0 if rng.random() < 0.3 else rng.uniform(0.05, 1.5)
    fn = math.sqrt(k3 / M1) / (2 * math.pi)
    W, F0 = rng.uniform(0, 0.8) * D, rng.uniform(0.05, 1.0) * D
    if family == "sine":
        f = rng.uniform(0.3, 1.5) * fn
        params = dict(k3=k3, D=D, zeta=zeta, W=W, F0=F0, f=f)
        force = lambda t: F0 * math.sin(2 * math.pi * f * t)  # noqa: E731
        t_end = 12 / f
    else:
        f0, rate = rng.uniform(0.5, 0.9) * fn, rng.uniform(20, 200)
        params = dict(k3=k3, D=D, zeta=zeta, W=W, F0=F0, f0=f0, rate=rate)
        force = lambda t: F0 * math.sin(2 * math.pi * (f0 * t + rate * t * t / 2))  # noqa
        t_end = min(0.3, (1.2 * fn - f0) / rate)
    ref = SceneA(M1, k3, D, zeta, W=W, force=force).run(
        t_end, x0=min(W, D) / k3, t_eval=np.linspace(0.0, t_end, 601))
    grid, X, _, X4 = (np.asarray(a) for a in ref.samples)
    return params, t_end, grid, X, X4, list(ref.events)


def check_a(model, family, solver, case):
    params, t_end, grid, X, X4, want = case
    opts = {"max_step": 0.0} if solver == "exact" else {}
    t0 = time.process_time()
    try:
        res = run(model, t_end, params=params, t_eval=grid, solver=solver, rtol=1e-10, **opts)
    except Exception as exc:  # a failure is a finding, reported with the case
        return dict(ok=False, error=f"{type(exc).__name__}: {exc}"[:300], params=params,
                    t_end=t_end)
    cpu = time.process_time() - t0
    idx = np.searchsorted(res.t, grid, side="right") - 1
    # each compared value must be the run's at its grid instant (an instant within
    # the loop's rounding, 1e-13 s, after an event is the event's)
    off = np.abs(res.t[np.maximum(idx, 0)] - grid)
    if idx.min() < 0 or off.max() > 1e-13 * max(1.0, grid[-1]):
        return dict(ok=False, error=f"output instant missing: {off.max():.3g} s off",
                    params=params, t_end=t_end)
    scale = max(np.abs(X).max(), params["D"] / params["k3"])
    err = max(np.abs(res["bit.s"][idx] - X).max(), np.abs(res["medium.plug.s"][idx] - X4).max())
    err = float(err / scale)
    got = [(e.t, e.guard) for e in res.events if e.kind == "guard"]
    same = [g for _, g in got] == [n for _, n in want]
    dt = max((abs(a - b) for (a, _), (b, _) in zip(got, want)), default=0.0) if same else None
    ok = same and err <= BOUND[solver]
    out = dict(ok=ok, err=err, dt=dt, cpu=cpu, events=len(got))
    if not ok:
        out.update(params=params, t_end=t_end, got=[g for _, g in got][:20],
                   want=[n for _, n in want][:20])
    return out


# ----------------------------------------------------------------------------- scene B
def draw_b(rng):
    f = float(rng.choice([10.0, 15.0]))
    over = dict(k3=float(rng.uniform(1e6, 5e6)), D=float(rng.uniform(22, 60)))
    if rng.random() < 0.5:
        over["lam"] = float(rng.uniform(0.85, 1.15))
    t_end = int(rng.integers(5, 15)) / f
    return f, over, t_end, scene_b.solve(t_end, f, coupled=True, **over)


def check_b(rtol, case):
    f, over, t_end, ref = case
    t0 = time.process_time()
    try:
        res = run(self_excited("coupled", f=f), t_end, params=over, rtol=rtol,
                  atol=rtol * 1e-2)
    except Exception as exc:
        return dict(ok=False, error=f"{type(exc).__name__}: {exc}"[:300], params=over,
                    f=f, t_end=t_end)
    cpu = time.process_time() - t0
    dt, counts = 0.0, []
    for comp, guard in SCENE_B_GUARDS:
        a, b = metrics.event_times(res, comp, guard, (0.0, t_end)), ref.event_times(comp, guard)
        if a.size != b.size:
            counts.append([comp, guard, int(a.size), int(b.size)])
        elif a.size:
            dt = max(dt, float(np.abs(a - b).max()))
    x4, x4_ref = res.final("medium.plug.s"), ref.plug(t_end)
    err = abs(x4 - x4_ref) / max(abs(x4_ref), 1e-12)
    ok = not counts and err <= (1e-4 if rtol >= 1e-8 else 1e-6)
    out = dict(ok=ok, err=err, dt=dt if not counts else None, cpu=cpu, events=len(res.events))
    if not ok:
        out.update(params=over, f=f, t_end=t_end, counts=counts)
    return out


def precise_case(case):
    """A sine or sweep case with the 40-digit solution (tests/references/scene_a_mp.py:
    closed forms, or mpmath's Taylor-series solver under a sweep, 1.5 to 7 minutes
    for 0.3 s) as its reference, on the same grid: where a solver fails against
    DOP853 (rtol
    1e-12, guards shifted by hairs), the precise reference judges instead (seed 14,
    sine case 34: a cascade of 9 flights multiplies every difference of a touch
    instant by ~2.5; DOP853 ends 3.2e-10 of the motion's scale from the 40-digit
    solution, the exact solver 9.7e-14)."""
    params, t_end, grid, *_ = case
    f, rate = (params["f"], 0.0) if "f" in params else (params["f0"], params["rate"])
    ref = SceneASinePrecise(M1, params["k3"], params["D"], params["zeta"], params["W"],
                            params["F0"], f, rate=rate)
    ref.run(t_end, min(params["W"], params["D"]) / params["k3"])
    X, X4 = (np.asarray(a) for a in ref.evaluate(grid))
    return params, t_end, grid, X, X4, list(ref.events)


# ----------------------------------------------------------------------------- main
def _suspect_reference(exact, ida):
    """Mark the cases where exact and IDA report the same switches and the reference
    other ones: a switch shorter than one of the reference's steps that its event
    location (sign changes between steps) missed, not a fault of vibrolib's."""
    for a, b in zip(exact, ida):
        if not a["ok"] and not b["ok"] and "got" in a and a["got"] == b.get("got") \
                and a["got"] != a["want"]:
            a["reference_suspect"] = b["reference_suspect"] = True


def _passes(results) -> str:
    ok = sum(r["ok"] for r in results)
    suspect = sum(bool(r.get("reference_suspect")) for r in results)
    precise = sum(bool(r.get("precise")) for r in results)
    out = f"{ok} (+{suspect} ref?)" if suspect else str(ok)
    return out + (f" ({precise} judged on the 40-digit reference)" if precise else "")


REFERENCE_LIMIT = 120
"""Wall seconds a reference may take for one case; a case whose reference takes
longer is left out and counted.  (The closed form of tests/references/scene_a.py
once ran without end on seed 11's pulse case 194: k3 = 3.267 MN/m, D = 198.1 kN,
zeta = 1.035, W = 0, 179 kN at 12.9 Hz; its event list grew to 3.6 GB in 30 min
while both vibrolib solvers took under 1.3 s.  Fixed; the limit stays as a
guard.)"""


class _ReferenceTimeout(Exception):
    pass


def _limited(draw):
    """``draw()`` (a case and its reference), or ``None`` after REFERENCE_LIMIT s."""
    def alarm(signum, frame):
        raise _ReferenceTimeout
    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(REFERENCE_LIMIT)
    try:
        return draw()
    except _ReferenceTimeout:
        return None
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def collect(families, args):
    """Rows of the table and the failing cases, family by family."""
    rows, failures = [], []
    for family in families:
        rng = np.random.default_rng([args.seed, FAMILIES.index(family)])
        if family == "scene_b":
            configs = [("ida rtol 1e-8", lambda c: check_b(1e-8, c)),
                       ("ida rtol 1e-10", lambda c: check_b(1e-10, c))]
            cases = [_limited(lambda: draw_b(rng)) for _ in range(args.cases)]
        else:
            model = penetration(family)
            configs = [(s, (lambda c, s=s: check_a(model, family, s, c)))
                       for s in ("exact", "ida")]
            cases = [_limited(lambda: draw_a(rng, family)) for _ in range(args.cases)]
        lost = sum(c is None for c in cases)
        if lost:
            print(f"{family}: {lost} case(s) left out, their reference took more than "
                  f"{REFERENCE_LIMIT} s", file=sys.stderr)
            failures.append(dict(family=family, solver="reference", case=None,
                                 error=f"{lost} reference(s) timed out"))
        cases = [c for c in cases if c is not None]
        by_label = {label: [check(c) for c in cases] for label, check in configs}
        if family in ("sine", "sweep"):
            # a failure against DOP853 is judged again on the 40-digit solution (a
            # sweep's takes minutes: mpmath's Taylor-series solver)
            for k in sorted({k for res in by_label.values() for k, r in enumerate(res)
                             if not r["ok"]}):
                precise = _limited(lambda: precise_case(cases[k]))
                if precise is not None:
                    for label, check in configs:
                        by_label[label][k] = dict(check(precise), precise=True)
        if "exact" in by_label:
            _suspect_reference(by_label["exact"], by_label["ida"])
        for label, results in by_label.items():
            for k, r in enumerate(results):
                if not r["ok"] and not r.get("reference_suspect"):
                    failures.append(dict(family=family, solver=label, case=k, **r))
            errs = [r["err"] for r in results if "err" in r]
            dts = [r["dt"] for r in results if r.get("dt") is not None]
            cpus = [r["cpu"] for r in results if "cpu" in r]
            rows.append((family, label, len(results), _passes(results),
                         max(errs, default=math.nan), float(np.median(errs)) if errs else math.nan,
                         max(dts, default=math.nan),
                         float(np.median(cpus)) if cpus else math.nan))
    return rows, failures


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=40, help="cases per family")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--failures", help="write every failing case as a JSON line here")
    args = ap.parse_args(argv)
    families = [f for f in args.families.split(",") if f]
    unknown = set(families) - set(FAMILIES)
    if unknown:
        ap.error(f"unknown families {sorted(unknown)}; choose from {', '.join(FAMILIES)}")
    with c_stdout_to("stderr"):          # SUNDIALS' C-level warnings off the table
        rows, failures = collect(families, args)
    print(f"seed {args.seed}, {args.cases} cases per family")
    print("| family | solver | cases | pass | max error | median error | max dt [s] "
          "| median CPU [s] |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for fam, label, n, ok, emax, emed, dtmax, cpu in rows:
        print(f"| {fam} | {label} | {n} | {ok} | {emax:.2e} | {emed:.2e} | {dtmax:.2e} "
              f"| {cpu:.3f} |")
    for f in failures:
        print("FAILED", json.dumps({k: v for k, v in f.items() if k not in ("got", "want")}))
    if args.failures:
        with open(args.failures, "w") as fh:
            for f in failures:
                fh.write(json.dumps(f) + "\n")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
