"""Stability matrix: scenes A and B across stiff and extreme cases (issue 8, item 11).

    python benchmarks/stability.py              # the full matrix (~20 min, plus up to
                                                # 25 min for the 10 000-blow case)
    python benchmarks/stability.py --quick      # a subset (~4 min on 2 loaded cores)
    python benchmarks/stability.py --only 'zeta|grazing' --csv out.csv
    python benchmarks/stability.py --skip '10 000'   # all but the 25-minute case

One factor at a time around a base case, plus a few corners (not a full
factorial).  Scene A's base: impulses I = 600 N s at f = 15 Hz on m1 = 10 kg,
k3 = 5 MN/m, D = 140 kN, zeta = 0.5, W = 0, rtol 1e-8 / atol 1e-10, 0.3 s
(four blows).  Scene B's base: the coupled drill at 10 Hz (tuned set), 0.5 s.

For each case: status and the first line of the diagnostic, wall time, steps,
events, the error and the energy-balance residual.

* Error, scene A: against :mod:`scene_a_exact` (closed form, event-driven,
  no vibrolib inside): ``err_x`` = max(|dx3|, |dx4|) at t_end over the motion's
  scale (max of |x3|, |x4| at the end and the elastic excursion of one blow:
  its peak for an impulse, F0 / k3 for a pulse); ``err_t`` = largest
  difference of the yield / arrest instants
  [s] (the sequences must agree, else the verdict is WRONG); the columns
  "y+a/sep" give the numbers of yield + arrest events and of separations
  (library and reference).
* Error, scene B: no independent reference exists (the friction law is not
  linear); ``err_x`` is the difference to vibrolib itself at rtol 1e-10
  (self-convergence, marked "self" in ``ref``) of the striker position and,
  coupled, of x4, each over max(its largest value, 100 atol), and the impact
  counts must agree.
* Energy, scene A: work of the excitation and the thrust against dashpot
  dissipation + plastic work D * (x4 change) + change of kinetic and elastic
  energy, relative to the input work.  The dissipation ``c3 int x3'^2 dt`` is
  integrated per solver step on the cubic Hermite interpolant of x3' (x3' and
  x3'' at both ends) by 4-point Gauss-Legendre (exact for it), so the
  quadrature error is O(h^4) of the step.  Scene B: not computed.

Verdict (``verdict`` column):

* ``correct``: reached t_end, same yield/arrest sequence as the reference and
  ``err_x <= max(1e3 * rtol, 1e-9) + 10 atol / scale`` (``scale`` the motion's
  size in metres); a motion smaller than 100 atol is correct only with a
  warning that says so (issue 8, item 6);
* ``WRONG``: reached t_end with another event sequence or a larger error (a
  silent wrong value);
* ``diagnosed``: stopped with a diagnostic (the status, the exception class
  and the message say why); ``FALSE FAILURE`` when the case lies in the
  paper's range (k3 1-5 MN/m, D 50-300 kN, zeta 0.5-1.5, f 5-25 Hz, the other
  factors at their base) and at rtol >= 1e-10, where a failure is not acceptable;
* ``budget``: the case's step or wall budget ran out (every run has both);
* ``refused``: the input was rejected before the run (ParameterError).

Timing: cases that ran in under 1 s are repeated and the median of
``--repeat`` runs (default 3) is reported; slower cases run once (this is a
stability matrix, not a benchmark of speed).  SUNDIALS's warnings are written
on the C-level stdout; they are sent to stderr while a case runs, so the table
on stdout stays clean.  CSV: ``benchmarks/stability.csv`` unless ``--csv``.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import re
import sys
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from scene_a_exact import SceneAExact  # noqa: E402

BASE_A = dict(m1=10.0, k3=5e6, D=1.4e5, zeta=0.5, W=0.0, I=600.0, f=15.0)
BASE_PULSE = dict(m1=10.0, k3=5e6, D=1.4e5, zeta=0.5, W=0.0, F0=3e5, tau=0.002, f=15.0)
PAPER = dict(k3=(1e6, 5e6), D=(5e4, 3e5), zeta=(0.5, 1.5), f=(5.0, 25.0))
"""The paper's range (SCENES.md; f: the blow frequencies of issue 8, item 2)."""
FAST = 1.0          # s: cases faster than this are timed as a median of several runs


@dataclass
class Case:
    """One run of the matrix."""

    name: str
    scene: str                      # "A" or "B"
    kind: str                       # A: "impulse" | "pulse"; B: "coupled" | "rigid"
    params: dict
    t_end: float
    rtol: float = 1e-8
    atol: float | None = None       # default rtol * 1e-2
    f_build: float = 10.0           # scene B: the tuned set's frequency
    max_steps: int = 200_000
    max_wall_time: float = 60.0
    quick: bool = False
    note: str = ""
    any_events: bool = False        # a graze below rtol: either event sequence is right
    options: dict = field(default_factory=dict)

    @property
    def atol_value(self):
        return self.rtol * 1e-2 if self.atol is None else self.atol

    def in_paper_range(self) -> bool:
        """Scene A inside the paper's k3, D, zeta range with every other factor at base."""
        if self.scene != "A":
            return False
        p = self.params
        base = BASE_A if self.kind == "impulse" else BASE_PULSE
        for key, (lo, hi) in PAPER.items():
            if not lo <= p[key] <= hi:
                return False
        others = {k: v for k, v in p.items() if k not in PAPER}
        return all(base.get(k) == v for k, v in others.items()) and self.rtol >= 1e-10


# ----------------------------------------------------------------------------- the cases
def a_case(name, t_end=0.3, quick=False, kind="impulse", note="", rtol=1e-8, atol=None,
           max_steps=200_000, max_wall_time=60.0, **changes):
    base = BASE_A if kind == "impulse" else BASE_PULSE
    return Case(name, "A", kind, {**base, **changes}, t_end, rtol=rtol, atol=atol,
                quick=quick, note=note, max_steps=max_steps, max_wall_time=max_wall_time)


def grazing_yield(rel, quick=False):
    """D placed ``rel`` above (> 0: no slip) or below (< 0: a tiny slip) the peak
    medium force of the first blow: the yield guard is touched tangentially."""
    peak = SceneAExact(**{k: BASE_A[k] for k in ("m1", "k3", "zeta", "W", "I", "f")},
                       D=1e30).peak_force_single_impulse(1.0)
    case = a_case(f"grazing yield D = peak*(1{rel:+.0e})", t_end=0.1, D=peak * (1 + rel),
                  quick=quick, note="yield guard touched tangentially")
    # a margin below rtol cannot be resolved: slip or no slip, both are right
    # if the state agrees within the tolerance
    case.any_events = abs(rel) < case.rtol
    return case


def grazing_contact(rel, quick=False):
    """After the first blow the bit separates (zeta = 0.2) and drifts back; the
    second blow's I is set so that the bit stops ``rel`` of its gap short of the
    medium (rel > 0, no contact) or passes it by ``-rel`` (a shallow contact)."""
    p = {**BASE_A, "zeta": 0.2}
    T = 1 / p["f"]
    # state just before the second blow (no second blow: t_end = 2T excludes it)
    ref = SceneAExact(**p).solve(2 * T - 1e-12)
    x, v, x4 = ref.final
    gap = x4 - x
    c = 2 * p["zeta"] * math.sqrt(p["k3"] * p["m1"])
    # open mode, no force: the bit stops after travelling (v + I/m) m / c
    I2 = p["m1"] * (gap * (1 - rel) * c / p["m1"] - v)
    case = a_case(f"grazing contact {rel:+.0e} of the gap", t_end=2 * T + 0.1, zeta=0.2,
                  quick=quick, note=f"2nd blow I = {I2:.6g} N s, gap {gap:.3g} m")
    case.params["I_schedule"] = [(T, p["I"]), (2 * T, I2)]
    return case


def cases_a():
    out = [a_case("A base", quick=True)]
    for k3 in (1e3, 1e5, 1e6, 2e6, 1e8, 1e10):
        out.append(a_case(f"k3 = {k3:.0e}", k3=k3, quick=k3 in (1e6, 1e10)))
    for zeta in (0.0, 0.9, 0.99, 1.0, 1.01, 1.1, 1.5, 3.0, 10.0):
        out.append(a_case(f"zeta = {zeta:g}", zeta=zeta, quick=zeta in (0.0, 1.0, 1.5)))
    for zeta in (0.5, 1.0, 1.01, 1.1, 1.5):
        out.append(a_case(f"pulse zeta = {zeta:g}", kind="pulse", zeta=zeta,
                          quick=zeta in (0.5, 1.0)))
    for f, t_end in ((5.0, 0.7), (25.0, 0.3)):
        for zeta in (0.99, 1.0, 1.01):
            out.append(a_case(f"f = {f:g}, zeta = {zeta:g}", t_end=t_end, f=f, zeta=zeta))
    for f, t_end in ((5.0, 0.7), (10.0, 0.35), (25.0, 0.3)):
        for zeta in (0.9, 0.99, 1.0, 1.01, 1.1):
            out.append(a_case(f"pulse f = {f:g}, zeta = {zeta:g}", kind="pulse", t_end=t_end,
                              f=f, zeta=zeta))
    for D in (1.0, 1e3, 5e4, 3e5, 1e7, 1e9):
        out.append(a_case(f"D = {D:.0e}", D=D, quick=D in (1.0, 3e5)))
    for I in (1e-6, 1e-3, 1.0, 1e4, 1e6):
        out.append(a_case(f"I = {I:.0e}", I=I, quick=I in (1e-6, 1e6)))
    for f, t_end in ((0.1, 25.0), (1.0, 2.5), (100.0, 0.05), (500.0, 0.01), (2000.0, 0.003)):
        out.append(a_case(f"f = {f:g}", t_end=t_end, f=f, quick=f in (0.1, 2000.0)))
    for m1 in (1e-6, 1e-3, 1.0, 100.0, 1e3):
        out.append(a_case(f"m1 = {m1:.0e}", m1=m1, quick=m1 in (1e-6, 1e3)))
    for rtol in (1e-4, 1e-6, 1e-10, 1e-11, 1e-12):
        out.append(a_case(f"rtol = {rtol:.0e}", rtol=rtol, quick=rtol in (1e-4, 1e-12)))
    out.append(a_case("rtol = 1e-11, zeta = 0.01", rtol=1e-11, zeta=0.01))
    out.append(a_case("W = 5e4", W=5e4, quick=True))
    out.append(a_case("pulse W = 5e4", kind="pulse", W=5e4))
    for rel in (1e-6, -1e-6, 1e-9, -1e-9):
        out.append(grazing_yield(rel, quick=rel == 1e-6))
    for rel in (1e-6, -1e-6):
        out.append(grazing_contact(rel, quick=rel == 1e-6))
    # corners
    out += [
        a_case("corner k3 = 1e10, zeta = 0", k3=1e10, zeta=0.0),
        a_case("corner k3 = 1e10, m1 = 1e-6", k3=1e10, m1=1e-6),
        a_case("corner k3 = 1e10, rtol = 1e-12", k3=1e10, rtol=1e-12),
        a_case("corner D = 1e9, I = 1e6", D=1e9, I=1e6),
        a_case("corner zeta = 10, k3 = 1e10", zeta=10.0, k3=1e10),
        a_case("corner f = 2000, zeta = 0", f=2000.0, zeta=0.0, t_end=0.003),
        a_case("corner k3 = 1e6, D = 5e4, zeta = 1", k3=1e6, D=5e4, zeta=1.0, quick=True),
        a_case("corner k3 = 1e6, D = 3e5, zeta = 1.5", k3=1e6, D=3e5, zeta=1.5),
        a_case("10 000 blows (f = 100 Hz, 100 s, rtol 1e-6)", f=100.0, t_end=100.005,
               rtol=1e-6, max_steps=20_000_000, max_wall_time=1500.0,
               note="each blow: slip, arrest, separation, contact"),
    ]
    return out


def b_case(name, kind="coupled", f=10.0, t_end=0.5, quick=False, rtol=1e-8, note="",
           max_wall_time=60.0, **params):
    return Case(name, "B", kind, params, t_end, rtol=rtol, f_build=f, quick=quick,
                note=note, max_wall_time=max_wall_time)


def cases_b():
    out = [b_case("B base (coupled, 10 Hz)", quick=True), b_case("B rigid, 10 Hz", "rigid")]
    for k_c in (1e4, 1e8, 1e10):
        out.append(b_case(f"B k_c = {k_c:.0e}", k_c=k_c, quick=k_c == 1e10))
    for f, t_end in ((5.0, 1.0), (15.0, 0.35), (50.0, 0.1)):
        out.append(b_case(f"B f = {f:g} Hz", f=f, t_end=t_end))
    for rtol in (1e-4, 1e-6, 1e-12):
        out.append(b_case(f"B rtol = {rtol:.0e}", rtol=rtol, quick=rtol == 1e-4))
    out.append(b_case("B rigid k_c = 1e10", "rigid", k_c=1e10))
    out.append(b_case("B k3 = 1e10", k3=1e10))
    return out


def all_cases(quick=False):
    cases = cases_a() + cases_b()
    return [c for c in cases if c.quick] if quick else cases


# ----------------------------------------------------------------------------- running
_MODELS = {}


def model_for(case):
    from vibrolib.scenes import penetration, self_excited
    key = (case.scene, case.kind, case.f_build if case.scene == "B" else None)
    if key not in _MODELS:
        with c_stdout_to_stderr():
            _MODELS[key] = penetration(case.kind) if case.scene == "A" else \
                self_excited(case.kind, f=case.f_build)
    return _MODELS[key]


@contextlib.contextmanager
def c_stdout_to_stderr():
    """Send file descriptor 1 (SUNDIALS's C-level warnings) to stderr meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def simulate_case(case, rtol=None, atol=None):
    """Run the library on a case; returns ``(result or None, exception or None, wall s)``."""
    import vibrolib as vl
    from vibrolib.scenes import run
    model = model_for(case)
    params = {k: v for k, v in case.params.items() if k != "I_schedule"}
    options = dict(case.options)
    if "I_schedule" in case.params:
        # two blows of different size: the scene's train carries the first; the
        # second is added by running in two legs (the library has no schedule input)
        return _two_leg_run(case, model, params)
    rtol = case.rtol if rtol is None else rtol
    atol = case.atol_value if atol is None else atol
    t0 = time.perf_counter()
    try:
        with c_stdout_to_stderr(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = run(model, case.t_end, params=params, rtol=rtol, atol=atol,
                      on_failure="return", max_steps=case.max_steps,
                      max_wall_time=case.max_wall_time, **options)
        res.warnings_seen = [str(w.message) for w in caught]
        return res, None, time.perf_counter() - t0
    except (vl.VibrolibError, ValueError, OverflowError, ZeroDivisionError) as exc:
        return None, exc, time.perf_counter() - t0


def _two_leg_run(case, model, params):
    """The grazing-contact case: blows of I1 at T and I2 at 2T, as one simulate()
    call with an impulse of size I1 and a second train component is not
    available, so the run uses ``simulate`` from the state just after 2T-: the
    library integrates [0, 2T) with I1, then restarts with its state, the
    velocity raised by (I2 / m1) and no more blows."""
    import vibrolib as vl
    from vibrolib.scenes import run
    (T, I1), (T2, I2) = case.params["I_schedule"]
    t0 = time.perf_counter()
    try:
        with c_stdout_to_stderr():
            leg1 = run(model, T2, params={**params, "I": I1}, rtol=case.rtol,
                       atol=case.atol_value, on_failure="return", max_steps=case.max_steps,
                       max_wall_time=case.max_wall_time)
            if not leg1.success:
                return leg1, None, time.perf_counter() - t0
            init = {"bit.s": leg1.final("bit.s"),
                    "bit.v": leg1.final("bit.v") + I2 / params["m1"],
                    "medium.plug.s": leg1.final("medium.plug.s")}
            # no further blows: the train's first blow lies after t_end
            leg2 = vl.simulate(model, case.t_end, t_start=T2,
                               params={**params, "I": 0.0}, init=init, rtol=case.rtol,
                               atol=case.atol_value, on_failure="return",
                               max_steps=case.max_steps, max_wall_time=case.max_wall_time,
                               max_step=0.1 / 112.5)
        leg2.legs = (leg1, leg2)
        return leg2, None, time.perf_counter() - t0
    except (vl.VibrolibError, ValueError, OverflowError) as exc:
        return None, exc, time.perf_counter() - t0


def reference_a(case):
    p = case.params
    kw = dict(m1=p["m1"], k3=p["k3"], D=p["D"], zeta=p["zeta"], W=p["W"], f=p["f"],
              excitation=case.kind)
    if case.kind == "impulse":
        kw["I"] = p["I"]
    else:
        kw.update(F0=p["F0"], tau=p["tau"])
    if "I_schedule" in p:
        return _reference_two_blows(case, kw)
    ref = SceneAExact(**kw).solve(case.t_end)
    ref.scale = _motion_scale(kw, ref)
    return ref


def _reference_two_blows(case, kw):
    (T, I1), (T2, I2) = case.params["I_schedule"]
    first = SceneAExact(**{**kw, "I": I1}).solve(T2)
    x, v, x4 = first.final
    second = SceneAExact(**{**kw, "I": 0.0}, x0=x, v0=v + I2 / kw["m1"], x40=x4)
    sol = second.solve(case.t_end - T2)
    sol.events = first.events + [(t + T2, k) for t, k in sol.events]
    sol.work_in = first.work_in      # (not used: energy is not checked for two legs)
    sol.scale = _motion_scale(kw, sol)
    return sol


def _motion_scale(kw, ref):
    """The size of the motion [m]: the elastic excursion of one blow (impulses: its
    peak with the plug held; pulses: the static deflection F0 / k3) or the final
    x3, x4 if larger."""
    if kw["excitation"] == "impulse":
        peak = SceneAExact(**{**kw, "D": 1e300}).peak_force_single_impulse(1.0) / kw["k3"]
    else:
        peak = kw["F0"] / kw["k3"]
    return max(abs(ref.final[0]), abs(ref.final[2]), peak, 1e-300)


def compare_a(case, res, ref):
    """``(err_x, err_t, events_match, lib (yield, arrest, touch), ref (...))``."""
    x3, x4 = res.final("bit.s"), res.final("medium.plug.s")
    err_x = max(abs(x3 - ref.final[0]), abs(x4 - ref.final[2])) / ref.scale
    t_end = case.t_end
    lib = [(e.t, e.guard) for e in _events(res) if e.guard in ("yield", "arrest")
           and e.t < t_end]
    rf = [(t, k) for t, k in ref.events if k in ("yield", "arrest")]
    match = len(lib) == len(rf) and all(a[1] == b[1] for a, b in zip(lib, rf))
    err_t = max((abs(a[0] - b[0]) for a, b in zip(lib, rf)), default=0.0) if match else None
    seps = sum(1 for e in _events(res) if e.guard == "separate" and e.t < t_end)
    ref_seps = sum(1 for _, k in ref.events if k == "separate")
    return err_x, err_t, match, (len(lib), seps), (len(rf), ref_seps)


def _events(res):
    legs = getattr(res, "legs", None)
    if legs:
        return [e for leg in legs for e in leg.events]
    return res.events


# ----------------------------------------------------------------------------- energy
_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)


def dissipation(res, c):
    """``c int v^2 dt`` of the bit over the run [J]: per step, the cubic Hermite
    interpolant of v (v and v' at both ends) integrated by 4-point Gauss-Legendre."""
    from vibrolib.components.base import path_of
    total = 0.0
    for seg in res.segments:
        t, Y, YP = seg.arrays()
        if t.size < 2:
            continue
        i = [path_of(s) for s in seg.mode.y_syms].index("bit.v")
        v, a = Y[i], YP[i]
        h = np.diff(t)
        keep = h > 0
        h, v0, v1, a0, a1 = h[keep], v[:-1][keep], v[1:][keep], a[:-1][keep], a[1:][keep]
        acc = 0.0
        for xg, wg in zip(_GL_X, _GL_W):
            s = (xg + 1) / 2
            h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
            h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
            vs = h00 * v0 + h10 * h * a0 + h01 * v1 + h11 * h * a1
            acc = acc + wg / 2 * vs * vs * h
        total += c * float(np.sum(acc))
    return total


def energy_residual_a(case, res):
    """(input work - dashpot - plastic - d kinetic - d elastic) / input work."""
    p = case.params
    if "I_schedule" in p:
        return None
    m, k, D, W = p["m1"], p["k3"], p["D"], p["W"]
    c = 2 * p["zeta"] * math.sqrt(k * m)
    t_last = res.t[-1]
    work, rise_x = 0.0, None
    for e in res.events:
        if e.t >= case.t_end:
            continue
        if e.component == "blows":
            work += p["I"] * (e.state_before["bit.v"] + e.state_after["bit.v"]) / 2
        elif e.component == "pulses" and e.guard == "rise":
            rise_x = e.state_before["bit.s"]
        elif e.component == "pulses" and e.guard == "fall" and rise_x is not None:
            work += p["F0"] * (e.state_before["bit.s"] - rise_x)
            rise_x = None
    x3, v3 = res["bit.s"], res["bit.v"]
    if rise_x is not None:
        work += p["F0"] * (x3[-1] - rise_x)
    work += W * (x3[-1] - x3[0])
    N = res["medium.spring.F"]
    x4 = res["medium.plug.s"]
    stored = 0.5 * m * (v3[-1] ** 2 - v3[0] ** 2) + (N[-1] ** 2 - N[0] ** 2) / (2 * k)
    plastic = D * (x4[-1] - x4[0])
    diss = dissipation(res, c)
    if not work > 0 or t_last <= 0:
        return None
    return (work - diss - plastic - stored) / work


# ----------------------------------------------------------------------------- scene B
def compare_b(case, res):
    ref, exc, _ = simulate_case(case, rtol=1e-10, atol=1e-12)
    if exc is not None or ref is None or not ref.success:
        why = str(exc) if exc is not None else (ref.message if ref is not None else "")
        return None, None, "self-ref failed: " + first_line(why)[:200]
    names = ["striker.s"] + (["medium.plug.s"] if case.kind == "coupled" else [])
    err = 0.0
    for n in names:
        # a variable that does not move (the plug at 50 Hz: 1e-26 m) is compared
        # on the scale of the absolute tolerance, not of its own round-off
        scale = max(np.max(np.abs(ref[n])), 100 * case.atol_value)
        err = max(err, abs(res.final(n) - ref.final(n)) / scale)
    imp = sum(1 for e in res.events if e.component == "contact" and e.guard == "touch")
    imp_ref = sum(1 for e in ref.events if e.component == "contact" and e.guard == "touch")
    return err, (imp, imp_ref), "self"


# ----------------------------------------------------------------------------- one case
def first_line(text):
    return (text or "").strip().splitlines()[0] if text else ""


def tolerance(case):
    return max(1e3 * case.rtol, 1e-9)


def run_case(case, repeat=3, reference=True):
    """Run one case; a dict with every column of the table."""
    res, exc, wall = simulate_case(case)
    row = dict(name=case.name, scene=case.scene, kind=case.kind, rtol=case.rtol,
               atol=case.atol_value, t_end=case.t_end, paper=case.in_paper_range(),
               wall_s=wall, timing="1 run", steps=None, events=None, status=None,
               error_class="", message="", err_x=None, err_t=None, events_lib="",
               events_ref="", energy=None, ref="", verdict="", tol=tolerance(case),
               note=case.note)
    if exc is not None:
        row.update(status="refused", error_class=type(exc).__name__,
                   message=first_line(str(exc)), verdict="refused")
        return row
    row.update(status=res.status, steps=res.stats.steps, events=len(_events(res)),
               message=first_line(res.message),
               error_class=type(res.error).__name__ if res.error is not None else "")
    if res.success and wall < FAST and repeat > 1:
        walls = [wall] + [simulate_case(case)[2] for _ in range(repeat - 1)]
        row.update(wall_s=float(np.median(walls)), timing=f"median of {repeat}")
    budget = res.error is not None and type(res.error).__name__ == "BudgetExceededError"
    if not res.success:
        if budget:
            row["verdict"] = "budget"
        elif row["paper"]:
            row["verdict"] = "FALSE FAILURE"
        else:
            row["verdict"] = "diagnosed"
    if not reference:
        return row
    if case.scene == "A":
        ref = reference_a(case)
        row["ref"] = "exact"
        lib_n, ref_n = None, None
        if res.success:
            err_x, err_t, match, lib_n, ref_n = compare_a(case, res, ref)
            row.update(err_x=err_x, err_t=err_t, energy=energy_residual_a(case, res),
                       scale=ref.scale)
            # the error allowed: relative to the motion, plus what atol allows
            allowed = row["tol"] + 10 * case.atol_value / ref.scale
            ok = (match or case.any_events) and err_x <= allowed
            row["verdict"] = "correct" if ok else "WRONG"
            seen = " ".join(getattr(res, "warnings_seen", []))
            if ref.scale < 100 * case.atol_value:
                # motion this small is not resolved at this atol: correct only with a
                # warning that says so (issue 8, item 6)
                warned = bool(re.search(r"atol|toleran", seen))
                row["verdict"] = "correct" if warned else "WRONG"
                row["note"] = (row["note"] + "; " if row["note"] else "") + \
                    f"motion {ref.scale:.2g} m < 100 atol, " + ("warned" if warned else
                                                                "no warning")
        else:
            ref_n = (sum(1 for _, k in ref.events if k in ("yield", "arrest")),
                     sum(1 for _, k in ref.events if k == "separate"))
        if lib_n:
            row["events_lib"] = f"{lib_n[0]}/{lib_n[1]}"
        row["events_ref"] = f"{ref_n[0]}/{ref_n[1]}"
    elif res.success:
        err, imps, kind = compare_b(case, res)
        row["ref"] = kind
        if err is not None:
            row.update(err_x=err, events_lib=str(imps[0]), events_ref=str(imps[1]))
            ok = imps[0] == imps[1] and err <= max(1e3 * case.rtol, 1e-6)
            row["verdict"] = "correct" if ok else "WRONG"
        else:
            row["verdict"] = "ran (no reference)"
    return row


# ----------------------------------------------------------------------------- output
COLUMNS = ["name", "verdict", "status", "error_class", "wall_s", "timing", "steps", "events",
           "err_x", "err_t", "energy", "scale", "events_lib", "events_ref", "ref", "rtol", "atol",
           "t_end", "paper", "tol", "message", "note"]


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def markdown(rows):
    cols = ["name", "verdict", "wall_s", "steps", "events", "err_x", "err_t", "energy",
            "events_lib", "events_ref", "message"]
    head = {"wall_s": "wall [s]", "err_x": "err x", "err_t": "err t [s]",
            "energy": "energy res.", "events_lib": "y+a/sep lib",
            "events_ref": "y+a/sep ref", "message": "status: diagnostic"}
    lines = ["| " + " | ".join(head.get(c, c) for c in cols) + " |",
             "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for c in cols:
            v = r[c]
            if c == "message":
                v = f"{r['status']}: {r['error_class'] + ': ' if r['error_class'] else ''}" \
                    f"{r['message'][:110]}"
            cells.append(fmt(v).replace("|", "/"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def summary(rows):
    counts = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    return ", ".join(f"{v}: {n}" for v, n in sorted(counts.items()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the quick subset")
    ap.add_argument("--only", help="regular expression on the case names")
    ap.add_argument("--skip", help="regular expression: cases not to run")
    ap.add_argument("--repeat", type=int, default=3, help="runs of a fast case (median)")
    ap.add_argument("--csv", default=os.path.join(HERE, "stability.csv"))
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    cases = all_cases(args.quick)
    if args.only:
        cases = [c for c in cases if re.search(args.only, c.name)]
    if args.skip:
        cases = [c for c in cases if not re.search(args.skip, c.name)]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# vibrolib stability matrix: {len(cases)} cases, load average {load:.2f}; "
          f"cases under {FAST:g} s: median of {args.repeat} runs, slower: one run\n")
    rows = []
    with open(args.csv, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for case in cases:
            t0 = time.perf_counter()
            row = run_case(case, args.repeat)
            rows.append(row)
            writer.writerow({k: fmt(v) if isinstance(v, float) else v for k, v in row.items()})
            fh.flush()
            print(f"  {case.name}: {row['verdict']} ({time.perf_counter() - t0:.1f} s)",
                  file=sys.stderr, flush=True)
    print(markdown(rows))
    print(f"\nSummary: {summary(rows)}")
    print(f"CSV: {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
