"""Scaling benchmark: a drill string as a chain of N lumped segments.

    python benchmarks/scaling.py            # N = 10, 100, 1000 (about 2 min)
    python benchmarks/scaling.py --quick    # N = 10, 100, fewer repetitions
    python benchmarks/scaling.py --profile  # also time the stages of the largest
                                            # assembly and cProfile it
    python benchmarks/scaling.py --sizes 10,300 --units si --dense-max 100

The model
---------
``Fixed top -- Spring k0 -- Mass m0 -- Spring k1 -- Mass m1 -- ... -- Mass m{N-1}``
(``m{N-1}`` is the bit).  Each segment is one joint of 5" drill pipe (range 2):
steel, E = 210 GPa, rho = 7850 kg/m^3, A = 3405 mm^2 (OD 127 mm, ID 108.6 mm),
length 9.144 m, lumped as m = rho*A*l = 244.4 kg and k = E*A/l = 78.2 kN/mm.  The
string therefore gets longer with N (91 m, 914 m, 9.1 km): the highest
frequency of the chain, 2*sqrt(k/m) = 1131 rad/s (180 Hz), is the same for
every N, so the work per simulated second is proportional to N.

Units are the consistent set kg, mm, ms, kN (the one explicit FE codes use):
displacements (mm) and velocities (mm/ms = m/s) are then both of order one, so
one atol fits both.  ``--units si`` runs the same string in SI (k = 7.8e7 N/m);
at the time of writing its consistent initialisation fails for N <= 75, where
``vibrolib.solvers.initialization`` tests the condition number of the unscaled
Newton matrix against 1e14 (the failure is reported in the table).

The run: at t = 0 everything is at rest in the unstretched state except the
bit, which moves at v0 = 1 m/s (a bit rebounding after a blow).  This excites
every mode of the chain.  Simulated time: t_end = 20 T_c, T_c = pi*sqrt(m/k) =
5.55 ms (the period at the cut-off frequency, within 1 % of the highest mode):
t_end = 111 ms, 1.5 periods of the lowest mode at N = 10; at N = 100 and 1000 the
wave from the bit (5.2 km/s) travels about 63 segments and never reaches the
top, so those two runs see the same physics near the bit (and the error norm of
IDA, an RMS over all unknowns, is diluted by the masses still at rest).  Output on 501 evenly
spaced times (25 per T_c); tolerances rtol = 1e-6 and 1e-9 with atol = rtol x
1 (mm for positions, m/s for velocities; in SI atol = rtol x 1e-3 for both).

Reference: the exact solution of the same lumped chain, a sum of its modes:
K (tridiagonal) and M (diagonal) -> scipy.linalg.eigh(K, M) -> omega_j, Phi
(M-orthonormal); s(t) = Phi diag(sin(omega t)/omega) Phi^T M v(0), v(t) =
Phi diag(cos(omega t)) Phi^T M v(0).  For N <= 100 it is checked against the
matrix exponential of the first-order system (printed as "reference check").

How to read the tables
----------------------
Every time is given twice: wall-clock ("wall s") and CPU time of this process
("cpu s", ``time.process_time``).  Assembly and the dense and band solvers are
single-threaded, so their CPU time is what the code costs and barely moves when
other processes share the machine, while wall time then grows; the ratios and
slopes are therefore taken from CPU time.  The script sets OMP_NUM_THREADS=1
unless it is set already: with OpenMP's default the sparse solver (SuperLU_MT)
ran 3-4 times slower on a loaded machine, in CPU time too.  The load average
and OMP_NUM_THREADS are printed in the header.

Assembly: ``vibrolib.assemble(system)`` on a freshly built System (building the
component objects is timed separately as "build"); medians, and the range of
the CPU times, over the repetitions.  "ms/seg" is CPU time divided by N; "ratio"
is ms/seg relative to the first N of the same run (1.0 = exactly linear growth,
< 1 = fixed overhead amortised, > 1 = worse than linear); "slope" is the
log-log slope d ln t / d ln N against the previous N (1 = linear, 2 = quadratic).

Simulation: ``vibrolib.simulate`` (including the consistent initialisation),
medians of the repetitions after one untimed warm-up run, for each linear
solver; "*" marks the one ``linear_solver="auto"`` picks
(``vibrolib.solvers.ida.choose_linear_solver``).  steps / res / jac are IDA's
internal steps, residual and Jacobian evaluations (``result.stats``).
"us/st/seg" is the CPU time per step and per segment (flat = linear cost per
step).  err s is max over masses and output times of |s - s_ref| / max |s_ref|;
err v the same for the velocities.  "vs auto" is the CPU time relative to the
auto-chosen solver at the same N and rtol (the baseline measured in the same
run; > 1 = slower).

Last, the acceptance checks of the issue are printed (N = 1000 assembles in
< 30 s wall time; auto picks band or sparse; CPU-time log-log slope 100 -> 1000
below 1.2), and with ``--profile`` the wall time of each assembly stage for the
largest N and a cProfile listing (cumulative and tottime) of one more assembly.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import os
import pstats
import statistics
import sys
import time
import warnings

# One OpenMP thread unless the caller says otherwise (before numpy and scikit-sundae
# load their thread pools): vibrolib runs SuperLU_MT with one thread anyway, and idle
# OpenMP workers competing for the CPUs made the sparse runs 3-4 times slower on a
# loaded two-core machine.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

import vibrolib as vl  # noqa: E402
from vibrolib.solvers.ida import choose_linear_solver  # noqa: E402

# sksundae warns on every sparse run that its finite-difference sparse Jacobian is
# not used because vibrolib gives an analytic one: expected, not a problem.
warnings.filterwarnings("ignore", message="Custom sparse Jacobian approximation")

# -- the drill string --------------------------------------------------------------
PIPE = dict(E=210e9, rho=7850.0, A=math.pi / 4 * (0.127 ** 2 - 0.1086 ** 2), l=9.144)
UNITS = {
    # name: (length unit in m, time unit in s, mass unit in kg, label)
    "kgmmms": (1e-3, 1e-3, 1.0, "kg, mm, ms, kN"),
    "si": (1.0, 1.0, 1.0, "kg, m, s, N"),
}
V0_SI = 1.0          # initial velocity of the bit [m/s]
N_TC = 20            # simulated time in cut-off periods T_c
N_OUT_PER_TC = 25    # output points per T_c
RTOLS = (1e-6, 1e-9)


def segment_values(units):
    """Mass, stiffness, v0, length scale of one segment in the chosen units."""
    L, T, Mu, _ = UNITS[units]
    area = PIPE["A"]
    m_si = PIPE["rho"] * area * PIPE["l"]
    k_si = PIPE["E"] * area / PIPE["l"]
    m = m_si / Mu
    k = k_si / (Mu / T ** 2)           # N/m = kg/s^2
    v0 = V0_SI / (L / T)
    s_scale = 1e-3 / L                 # 1 mm: the displacement scale of atol
    return m, k, v0, s_scale


def chain(N, m, k):
    top = vl.Fixed("top")
    comps, conns, prev = [top], [], top.flange
    for i in range(N):
        spring = vl.Spring(f"k{i}", k=k)
        mass = vl.Mass(f"m{i}", m=m)
        comps += [spring, mass]
        conns += [vl.connect(prev, spring.flange_a), vl.connect(spring.flange_b, mass.flange_a)]
        prev = mass.flange_b
    return vl.System(f"drill_string_{N}", components=comps, connections=conns)


# -- the exact solution of the lumped chain ----------------------------------------------
class ModalSolution:
    def __init__(self, N, m, k, v0):
        K = np.zeros((N, N))
        idx = np.arange(N)
        K[idx, idx] = 2 * k
        K[N - 1, N - 1] = k                          # the bit end is free
        K[idx[:-1], idx[:-1] + 1] = K[idx[:-1] + 1, idx[:-1]] = -k
        M = np.diag(np.full(N, m))
        lam, phi = scipy.linalg.eigh(K, M)          # phi^T M phi = I
        self.K, self.M = K, M
        self.omega = np.sqrt(lam)
        vel0 = np.zeros(N)
        vel0[-1] = v0
        self.vel0 = vel0
        self.phi = phi
        self.qd0 = phi.T @ (M @ vel0)                # modal velocities at t = 0

    def __call__(self, t):
        wt = np.outer(self.omega, t)
        s = self.phi @ (self.qd0[:, None] * np.sin(wt) / self.omega[:, None])
        v = self.phi @ (self.qd0[:, None] * np.cos(wt))
        return s, v

    def check(self, t):
        """Largest deviation from expm of the first-order system, relative."""
        N = len(self.omega)
        A = np.zeros((2 * N, 2 * N))
        A[:N, N:] = np.eye(N)
        A[N:, :N] = -np.linalg.solve(self.M, self.K)
        z0 = np.concatenate([np.zeros(N), self.vel0])
        s, v = self(np.array([t]))
        z = scipy.linalg.expm(A * t) @ z0
        return max(np.max(np.abs(z[:N] - s[:, 0])) / max(np.max(np.abs(s)), 1e-300),
                   np.max(np.abs(z[N:] - v[:, 0])) / np.max(np.abs(self.vel0)))


# -- measurements ------------------------------------------------------------------------
def median(xs):
    return statistics.median(xs)


def time_assembly(N, m, k, reps):
    builds, walls, cpus, model = [], [], [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        system = chain(N, m, k)
        t1, c1 = time.perf_counter(), time.process_time()
        model = vl.assemble(system)
        t2, c2 = time.perf_counter(), time.process_time()
        builds.append(t1 - t0)
        walls.append(t2 - t1)
        cpus.append(c2 - c1)
    return model, builds, walls, cpus


def trajectories(model, result, names):
    """Trajectories of many variables at once (one evaluator, not one per name)."""
    syms = [model.flat.lookup(n) for n in names]
    parts = []
    for seg in result.segments:
        t, Y, YP = seg.arrays()
        if t.size == 0:
            continue
        idx = [seg.mode.y_index.get(s) for s in syms]
        if all(i is not None for i in idx):
            parts.append(Y[idx, :])
        else:
            parts.append(np.asarray(seg.mode.evaluator(syms)(t, Y, YP, seg.p), dtype=float)
                         .reshape(len(syms), t.size))
    return np.concatenate(parts, axis=1)


def run_sim(model, N, t_end, t_eval, v0, rtol, atol, solver):
    t0, c0 = time.perf_counter(), time.process_time()
    res = vl.simulate(model, t_end, init={f"m{N - 1}.v": v0}, rtol=rtol, atol=atol,
                      t_eval=t_eval, linear_solver=solver)
    return res, time.perf_counter() - t0, time.process_time() - c0


def sim_errors(model, res, N, ref):
    t = res.t
    s = trajectories(model, res, [f"m{i}.s" for i in range(N)])
    v = trajectories(model, res, [f"m{i}.v" for i in range(N)])
    s_ref, v_ref = ref(t)
    err_s = np.max(np.abs(s - s_ref)) / np.max(np.abs(s_ref))
    err_v = np.max(np.abs(v - v_ref)) / np.max(np.abs(v_ref))
    return err_s, err_v


# -- the benchmark --------------------------------------------------------------------------
def revision():
    """Commit of the vibrolib checkout (and whether it has local changes), if known."""
    import subprocess
    where = os.path.dirname(os.path.abspath(vl.__file__))
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=where,
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=where,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (rev or "unknown") + (" + local changes in vibrolib/" if dirty else "")


def load():
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except (OSError, AttributeError):
        return "n/a"


STAGES = [
    ("model", "FlatModel", "model.FlatModel"),
    ("model", "eliminate", "model.eliminate"),
    ("elim", "time_derivative", "  eliminate: time_derivative"),
    ("elim", "linear_form", "  eliminate: linear_form"),
    ("model", "check_structure", "model.check_structure"),
    ("model", "reduce_index", "model.reduce_index"),
    ("model", "eliminate_algebraic", "model.eliminate_algebraic"),
    ("CompiledMode", "_layout", "CompiledMode._layout"),
    ("CompiledMode", "_generate", "CompiledMode._generate"),
    ("model", "fast_diff", "  _generate: fast_diff (Jacobian entries)"),
    ("Program", "residual_and_jacobian", "  _generate: residual_and_jacobian"),
    ("sp", "cse", "    sympy.cse"),
    ("Program", "_body", "    print CSE assignments"),
    ("Program", "_tuple", "    print output tuples"),
    ("codegen", "compile_source", "    compile() + exec()"),
    ("CompiledMode", "_explicit_derivatives", "  _generate: _explicit_derivatives"),
]


def order_of_stages():
    return [label for _, _, label in STAGES]


def stage_breakdown(system):
    """Wall time of the assembly stages (no profiler overhead), by wrapping them.

    Only names that exist are wrapped, so this survives refactoring of
    vibrolib.assembly; everything is restored afterwards.
    """
    import collections
    import functools

    import vibrolib.assembly.codegen as codegen
    import vibrolib.assembly.eliminate as elim
    import vibrolib.assembly.model as model_mod
    times, counts, undo = collections.defaultdict(float), collections.Counter(), []

    def wrap(obj, name, label):
        f = getattr(obj, name, None)
        if f is None:
            return

        @functools.wraps(f)
        def timed(*a, **kw):
            t0 = time.perf_counter()
            try:
                return f(*a, **kw)
            finally:
                times[label] += time.perf_counter() - t0
                counts[label] += 1
        setattr(obj, name, timed)
        undo.append((obj, name, f))

    owners = {"model": model_mod, "elim": elim, "CompiledMode": model_mod.CompiledMode,
              "Program": codegen.Program, "sp": codegen.sp, "codegen": codegen}
    for owner, name, label in STAGES:
        wrap(owners[owner], name, label)
    try:
        t0 = time.perf_counter()
        vl.assemble(system)
        total = time.perf_counter() - t0
    finally:
        for obj, name, f in reversed(undo):
            setattr(obj, name, f)
    return total, times, counts


def fmt_t(x):
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="N = 10, 100 and fewer repetitions")
    ap.add_argument("--sizes", help="comma-separated N (overrides the default 10,100,1000)")
    ap.add_argument("--units", choices=sorted(UNITS), default="kgmmms",
                    help="kgmmms (kg, mm, ms, kN; default) or si")
    ap.add_argument("--dense-max", type=int, default=1000,
                    help="largest N also run with the dense solver (default 1000)")
    ap.add_argument("--profile", action="store_true",
                    help="time the assembly stages of the largest N, and cProfile one more "
                         "assembly of it (cumulative and tottime)")
    args = ap.parse_args(argv)

    sizes = [10, 100] if args.quick else [10, 100, 1000]
    if args.sizes:
        sizes = [int(s) for s in args.sizes.split(",")]
    sizes = sorted(sizes)

    def asm_reps(N):
        return 2 if args.quick else (3 if N >= 1000 else 5)

    def sim_reps(N, solver):
        if args.quick:
            return 3
        return 3 if (N >= 1000 and solver == "dense") else 5

    m, k, v0, s_scale = segment_values(args.units)
    Tc = math.pi * math.sqrt(m / k)
    t_end = N_TC * Tc
    t_eval = np.linspace(0.0, t_end, N_TC * N_OUT_PER_TC + 1)
    unit_label = UNITS[args.units][3]
    tu = "ms" if args.units == "kgmmms" else "s"

    print(f"vibrolib {vl.__version__} ({revision()}) scaling benchmark: drill string of N "
          f"lumped segments (units {unit_label})")
    print(f"  segment: m = {m:.4g}, k = {k:.4g}; bit v0 = {v0:g}; "
          f"T_c = pi sqrt(m/k) = {Tc:.4g} {tu}; t_end = {N_TC} T_c = {t_end:.4g} {tu}; "
          f"{t_eval.size} output times")
    print(f"  tolerances: rtol in {RTOLS}, atol = rtol x {s_scale:g} "
          f"(1 mm); python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"scipy {scipy.__version__}")
    print(f"  load average at start: {load()} (other processes inflate wall times, "
          f"hardly CPU times); OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}")
    print()

    asm_rows, sim_rows, notes = [], [], []
    for N in sizes:
        print(f"N = {N}: assembling ...", flush=True)
        model, builds, walls, cpus = time_assembly(N, m, k, asm_reps(N))
        cm = model.mode(())
        auto = choose_linear_solver(cm, "auto")
        asm_rows.append(dict(N=N, n=cm.n, nnz=cm.nnz, band=(cm.lband, cm.uband),
                             build=median(builds), t=median(walls), cpu=median(cpus),
                             cmin=min(cpus), cmax=max(cpus), reps=len(walls), auto=auto))
        ref = ModalSolution(N, m, k, v0)
        check = ref.check(t_end) if N <= 100 else None
        modes = (2 * math.pi / ref.omega[0], 2 * math.pi / ref.omega[-1])
        asm_rows[-1].update(check=check, modes=modes)

        solvers = ["dense", "band", "sparse"] if N <= args.dense_max else ["band", "sparse"]
        for rtol in RTOLS:
            atol = rtol * s_scale
            base = None
            rows = []
            for solver in solvers:
                print(f"  simulating: {solver}, rtol {rtol:g} ...", flush=True)
                try:
                    run_sim(model, N, t_end, t_eval, v0, rtol, atol, solver)   # warm-up
                    walls, cpus = [], []
                    for _ in range(sim_reps(N, solver)):
                        res, wall, cpu = run_sim(model, N, t_end, t_eval, v0, rtol, atol,
                                                 solver)
                        walls.append(wall)
                        cpus.append(cpu)
                except vl.VibrolibError as exc:
                    first = str(exc).splitlines()[0]
                    rows.append(dict(N=N, solver=solver, rtol=rtol, failed=first,
                                     auto=solver == auto))
                    notes.append(f"N = {N}, {solver}, rtol {rtol:g}: {type(exc).__name__}: "
                                 f"{first}")
                    continue
                err_s, err_v = sim_errors(model, res, N, ref)
                st = res.stats
                row = dict(N=N, solver=solver, rtol=rtol, t=median(walls), cpu=median(cpus),
                           cmin=min(cpus), cmax=max(cpus), reps=len(walls), steps=st.steps,
                           nres=st.residual_evals, njac=st.jacobian_evals, err_s=err_s,
                           err_v=err_v, auto=solver == auto, failed=None)
                rows.append(row)
                if solver == auto:
                    base = row["cpu"]
            for row in rows:
                row["vs_auto"] = (row["cpu"] / base) if (base and not row["failed"]) else None
            sim_rows += rows
        del model

    # -- tables --------------------------------------------------------------------------
    print()
    print(f"Assembly (vibrolib.assemble; medians of the repetitions; ms/seg, ratio and slope "
          f"from CPU time; baseline N = {sizes[0]})")
    hdr = (f"{'N':>5} {'n':>5} {'nnz':>6} {'band':>5} {'auto':>6} {'build s':>8} "
           f"{'wall s':>8} {'cpu s':>8} {'cpu range s':>13} {'reps':>4} {'ms/seg':>7} "
           f"{'ratio':>6} {'slope':>6}")
    print(hdr)
    print("-" * len(hdr))
    base = asm_rows[0]["cpu"] / asm_rows[0]["N"]
    prev = None
    for r in asm_rows:
        per = r["cpu"] / r["N"]
        slope = "" if prev is None else \
            f"{math.log(r['cpu'] / prev['cpu']) / math.log(r['N'] / prev['N']):.2f}"
        print(f"{r['N']:>5} {r['n']:>5} {r['nnz']:>6} {'%d,%d' % r['band']:>5} {r['auto']:>6} "
              f"{r['build']:>8.3f} {r['t']:>8.3f} {r['cpu']:>8.3f} "
              f"{r['cmin']:>6.2f}-{r['cmax']:<6.2f} "
              f"{r['reps']:>4} {1e3 * per:>7.2f} {per / base:>6.2f} {slope:>6}")
        prev = r
    print()
    print("Reference (exact modal solution of the lumped chain)")
    for r in asm_rows:
        chk = f"{r['check']:.1e}" if r["check"] is not None else "(not run, N > 100)"
        print(f"  N = {r['N']:>4}: lowest mode period {r['modes'][0]:.4g} {tu}, highest "
              f"{r['modes'][1]:.4g} {tu}; reference check vs expm at t_end: {chk}")
    print()
    print(f"Simulation of t_end = {t_end:.4g} {tu} (incl. initialisation; medians after a "
          f"warm-up run; * = auto choice; ms/step, us/st/seg and vs auto = CPU time / CPU "
          f"time of *)")
    hdr = (f"{'N':>5} {'solver':>7} {'rtol':>6} {'wall s':>7} {'cpu s':>7} {'cpu range s':>13} "
           f"{'reps':>4} "
           f"{'steps':>6} {'res':>6} {'jac':>4} {'ms/step':>8} {'us/st/seg':>9} "
           f"{'err s':>8} {'err v':>8} {'vs auto':>7}")
    print(hdr)
    print("-" * len(hdr))
    last = None
    for r in sim_rows:
        if last is not None and r["N"] != last:
            print()
        last = r["N"]
        name = r["solver"] + ("*" if r["auto"] else " ")
        if r["failed"]:
            print(f"{r['N']:>5} {name:>7} {r['rtol']:>6.0e}  FAILED: {r['failed'][:80]}")
            continue
        ms_step = 1e3 * r["cpu"] / r["steps"]
        vs = f"{r['vs_auto']:.2f}" if r["vs_auto"] else "-"
        print(f"{r['N']:>5} {name:>7} {r['rtol']:>6.0e} {r['t']:>7.3f} {r['cpu']:>7.3f} "
              f"{r['cmin']:>6.3f}-{r['cmax']:<6.3f} {r['reps']:>4} {r['steps']:>6} "
              f"{r['nres']:>6} {r['njac']:>4} {ms_step:>8.3f} {1e3 * ms_step / r['N']:>9.2f} "
              f"{r['err_s']:>8.1e} {r['err_v']:>8.1e} {vs:>7}")
    if notes:
        print()
        print("Failures:")
        for n in notes:
            print("  " + n)

    # -- acceptance ------------------------------------------------------------------------
    big = [r for r in asm_rows if r["N"] >= 1000]
    if big:
        r = big[-1]
        print()
        print("Acceptance (issue): 1000-segment chain assembles in < 30 s, simulates with band "
              "or sparse, assembly about linear in N")
        print(f"  assembly N = {r['N']}: {r['t']:.1f} s wall, {r['cpu']:.1f} s CPU -> "
              f"{'PASS' if r['t'] < 30 else 'FAIL'} (on wall time)")
        ok = [s for s in sim_rows if s["N"] == r["N"] and s["solver"] in ("band", "sparse")
              and not s["failed"]]
        print(f"  auto solver at N = {r['N']}: {r['auto']}; band/sparse runs that succeeded: "
              f"{len(ok)} -> {'PASS' if r['auto'] in ('band', 'sparse') and ok else 'FAIL'}")
        i = asm_rows.index(r)
        if i > 0:
            p = asm_rows[i - 1]
            slope = math.log(r["cpu"] / p["cpu"]) / math.log(r["N"] / p["N"])
            print(f"  log-log slope of CPU time N = {p['N']} -> {r['N']}: {slope:.2f} "
                  f"-> {'PASS' if slope < 1.2 else 'FAIL'} (about linear: slope < 1.2)")

    if args.profile:
        N = sizes[-1]
        total, times, counts = stage_breakdown(chain(N, m, k))
        print()
        print(f"Assembly stages, N = {N} (wall time, no profiler; indented = part of the "
              "line above)")
        for label in order_of_stages():
            if label not in times:
                continue
            print(f"  {times[label]:7.3f} s {100 * times[label] / total:5.1f} %  "
                  f"x{counts[label]:<6d} {label}")
        print(f"  {total:7.3f} s 100.0 %  total")
        system = chain(N, m, k)
        prof = cProfile.Profile()
        prof.enable()
        vl.assemble(system)
        prof.disable()
        for key in ("cumulative", "tottime"):
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats(key).print_stats(30)
            print()
            print(f"Profile of assemble(N = {N}), sorted by {key}:")
            print(out.getvalue())
    print()
    print(f"load average at end: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
