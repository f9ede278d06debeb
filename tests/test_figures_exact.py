"""Figures 3-11 through the exact solver: the same data as IDA, and each figure names
its solver.

The exact solver's numbers for a figure's own parameters are compared with IDA's
at rtol 1e-10 (an independent integration: the two share only the hybrid loop's
event logic); Fig. 8 also against the closed form of references/scene_a.py.
Short horizons: seconds each.
"""

import math

import numpy as np
import pytest

from vibrolib import figures
from vibrolib.figures import FIGURES, QUICK, job_history, job_sweep

from references.scene_a import SceneA, SceneAExact


def test_scene_a_figures_use_the_exact_solver_and_say_so():
    for n, fig in FIGURES.items():
        want = "exact" if n <= 11 else "ida"
        assert fig.solver == want, n
        note = fig.accuracy()
        assert ("exact solver" in note) == (want == "exact") and "rtol 1e-08" in note, n


def test_fig08_history_exact_against_ida_and_the_closed_form(monkeypatch):
    fig = FIGURES[8]
    (key, (fn, kwargs)), = [(k, v) for k, v in fig.jobs(QUICK).items() if "F0=250000" in k]
    kwargs = dict(kwargs, t_end=0.25, names=["bit.s", "medium.plug.s"])
    exact = fn(key, **kwargs)
    ida = fn(key, **dict(kwargs, solver="ida"))
    # the same grid (and events) on both: compare where the instants coincide, relative
    # to the bit's travel (the plug stays put in Fig. 8: x4 = 0 exactly, IDA ~1e-21 m)
    t = np.intersect1d(exact["t"], ida["t"])
    assert t.size > 0.9 * (0.25 / figures.HISTORY_DT)
    scale = np.max(np.abs(ida["bit.s"]))
    for name in ("bit.s", "medium.plug.s"):
        a = np.interp(t, exact["t"], exact[name])
        b = np.interp(t, ida["t"], ida[name])
        assert np.max(np.abs(a - b)) <= 1e-6 * scale, name
    # the closed form: pulses of F0 for tau from t = n / f (n >= 1), k3 = 1 MN/m
    p = {**figures.PULSES, "k3": fig.K3, "F0": 2.5e5, "f": fig.F}
    c = 2 * p["zeta"] * math.sqrt(p["k3"] * 10.0)
    edges = []
    for n in range(1, 3):
        edges += [(n / p["f"], p["F0"]), (n / p["f"] + p["tau"], 0.0)]
    ref = SceneAExact(10.0, p["k3"], p["D"], c).run(0.25, force_edges=edges)
    assert exact["bit.s"][-1] == pytest.approx(ref.final["x"], rel=1e-9)
    assert exact["medium.plug.s"][-1] == pytest.approx(ref.final["x4"], rel=1e-9, abs=1e-15)


@pytest.mark.slow
def test_sweep_figure_data_exact_against_ida_and_the_reference():
    # Figs. 3-6's job, through the resonance (112.5 Hz) with plug slips, 1 s
    kw = dict(k3=5e6, rate=40.0, f0=95.0, f1=135.0)
    exact = job_sweep("t", **kw)
    # IDA at rtol 1e-8 is off by 1e-6 relative in x3 after the slips: 1e-10 here
    ida = job_sweep("t", **kw, solver="ida", tol=(1e-10, 1e-12))
    # the independent reference (scipy DOP853 at rtol 1e-12 with event location)
    F0, W, D, zeta = (figures.SWEEP[k] for k in ("F0", "W", "D", "zeta"))
    ref = SceneA(10.0, kw["k3"], D, zeta, W=W, force=lambda t: F0 * math.sin(
        2 * math.pi * (kw["f0"] * t + kw["rate"] * t * t / 2))).run(1.0)
    assert exact["final_x3"] == pytest.approx(ref.final[0], rel=1e-9)
    assert exact["final_x4"] == pytest.approx(ref.final[2], rel=1e-9)
    assert exact["yield_freq"].size > 5            # the plug slips near the resonance
    assert exact["yield_freq"] == pytest.approx(ida["yield_freq"], rel=1e-6)
    assert exact["final_x3"] == pytest.approx(ida["final_x3"], rel=1e-6)
    assert exact["final_x4"] == pytest.approx(ida["final_x4"], rel=1e-6)
    # per-cycle amplitudes: the same cycles, the same values
    n = min(exact["psi"].size, ida["psi"].size)
    assert n > 30
    assert exact["psi"][:n] == pytest.approx(ida["psi"][:n], rel=1e-5)


def test_rop_figure_case_exact_against_ida():
    from vibrolib.sweep import sweep
    scene, cases = FIGURES[10].sweeps(QUICK)["rop zeta=0.5"]
    case = [c for c in cases if c["f"] == 25.0][-2]         # P/D near 1: slips every blow
    rows = {s: sweep(scene, [dict(case, t_end=8 / case["f"])], rtol=1e-10, atol=1e-12,
                     workers=1, solver=s).iloc[0] for s in ("exact", "ida")}
    assert rows["exact"]["status"] == "ok" and rows["exact"]["slip_episodes"] > 0
    assert rows["exact"]["rop"] == pytest.approx(rows["ida"]["rop"], rel=1e-6)
    assert rows["exact"]["x4"] == pytest.approx(rows["ida"]["x4"], rel=1e-6)
    assert rows["exact"]["slip_episodes"] == rows["ida"]["slip_episodes"]
    assert rows["exact"]["steps"] == 0 and rows["ida"]["steps"] > 0


@pytest.mark.parametrize("solver", ["exact", "ida"])
def test_sweep_samples_are_every_requested_instant_once(solver):
    # through the resonance with plug slips: events between and on sample instants
    from vibrolib.scenes import SweepPenetration, model_for, parameter_values, run
    model = model_for(SweepPenetration)
    params = dict(k3=5e6, rate=40.0, f0=100.0, zeta=0.1, W=6.5e4, F0=1e4, D=1e5)
    t_end = 0.5
    times = model.system.output_times(parameter_values(model.system, params), t_end,
                                      per_cycle=16)
    res = run(model, t_end, params=params, rtol=1e-10, atol=1e-12, t_eval=times,
              solver=solver, **figures._grid_only(solver))
    assert len(res.events) > 10
    t, x3, x4, v3 = figures._phase_samples(res, times)
    assert np.array_equal(t, times)
    # each sample is the state at its instant: a run that ends there agrees (the
    # sample right before each of the first events, where a later root's state
    # would show)
    before = np.searchsorted(times, [e.t for e in res.events[:4]]) - 1
    for k in before:
        end = run(model, float(times[k]), params=params, rtol=1e-10, atol=1e-12,
                  solver=solver, **figures._grid_only(solver))
        assert x3[k] == pytest.approx(end.final("bit.s"), rel=1e-7, abs=1e-12)
        assert v3[k] == pytest.approx(end.final("bit.v"), rel=1e-6, abs=1e-9)
