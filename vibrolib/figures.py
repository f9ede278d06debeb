"""The paper's simulated figures 3 to 15, rendered from the scenes.

``vibrolib figures --out DIR [--quick]`` (or :func:`render_all`) writes
``fig03.png`` ... ``fig15.png``.  Each figure is computed from the scenes of
:mod:`vibrolib.scenes` in *jobs* (one simulation each, run in up to two worker
processes), then drawn with matplotlib's Agg backend (by the same workers).
What each figure shows and how it maps to the paper is in the README and in
:data:`FIGURES`.

``quick=True`` keeps every figure but coarsens it: faster sweeps over a
narrower band, fewer points on the ROP curves, shorter runs; the titles say
so.  The full version sweeps at the paper's 0.25, 0.5 and 1 Hz/s.

Solvers: scene A's networks are linear in every mode (a spring that only
pushes, a plug that sticks or slips, constant, pulse and swept forcing), so
Figs. 3 to 11 use the exact solver (closed form, switches isolated to machine
precision; its rtol and atol only size the guard bands at restarts).  Scene B
(Figs. 12 to 15) has an exponential friction law, which the exact solver
refuses: IDA at rtol 1e-8.  Each figure names its solver and tolerances in its
footer, in its PNG metadata (``Description``) and in the list of files the
command prints (:meth:`Figure.accuracy`).

The exact solver needs an output grid (it takes no steps): the time series of
Figs. 7 to 9 are sampled every :data:`HISTORY_DT`, the sweeps of Figs. 3 to 6
at 16 fixed phases per excitation cycle; events are added to both.
"""

from __future__ import annotations

import math
import os
import queue
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

import numpy as np

from .ui import ProgressBar, UsageError, c_stdout_to, mute_c_stdout

RUN_TOL = (1e-8, 1e-10)     # rtol, atol of every run
SWEEP_TOL = RUN_TOL         # the sweeps (Figs. 3-6): exact, as cheap at 1e-8 as at 1e-6
EXACT, IDA = "exact", "ida"
SCENE_A_SOLVER = EXACT      # Figs. 3-11: every mode of scene A is linear
SCENE_B_SOLVER = IDA        # Figs. 12-15: the friction law is non-linear
HISTORY_DT = 1e-5           # output spacing of the time series of Figs. 7-9 [s]


def accuracy_note(solver, tol=RUN_TOL) -> str:
    """What made a figure: the solver and its tolerances, in words."""
    if solver == EXACT:
        # short: the footer is one line of 8 inches with the figure's own notes
        return f"exact solver, closed form (rtol {tol[0]:g}, atol {tol[1]:g}: guard bands only)"
    return f"{solver.upper()} rtol {tol[0]:g}, atol {tol[1]:g}"


def _default(scene_class, name) -> float:
    """A scene parameter's default (the figures use the scenes' own bit masses)."""
    return scene_class.declared_parameters()[name].default


def _m1_a() -> float:
    from .scenes import SweepPenetration
    return _default(SweepPenetration, "m1")


def _m1_b() -> float:
    from .scenes import CoupledSelfExcited
    return _default(CoupledSelfExcited, "m1")


@dataclass(frozen=True)
class Settings:
    """The numbers that differ between the full and the quick figures."""

    quick: bool
    sweep_rates: tuple          # Figs. 3-4 [Hz/s]
    sweep_band: tuple           # Figs. 3-4 [Hz]
    k3_rate: float              # Figs. 5-6 [Hz/s]
    k3_band: tuple              # Figs. 5-6 [Hz]
    rop_points: int             # Figs. 10-11: P/D values per curve
    rop_blows: int              # Figs. 10-11: blows per run
    se_k3: tuple                # Fig. 13 [N/m]
    se_D: tuple                 # Fig. 13 [N]
    se_lam: tuple               # Fig. 13b
    se_periods: int             # impact periods per self-excited run


FULL = Settings(False, (0.25, 0.5, 1.0), (40.0, 200.0), 1.0, (20.0, 200.0), 12, 20,
                (1e6, 2e6, 3e6, 5e6), (22.0, 25.0, 30.0, 35.0, 40.0, 50.0, 60.0),
                (0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15), 30)
QUICK = Settings(True, (10.0, 20.0, 40.0), (60.0, 180.0), 20.0, (20.0, 200.0), 6, 10,
                 (1e6, 3e6, 5e6), (25.0, 40.0, 60.0), (0.9, 1.0, 1.1), 14)

# scene A settings of the figures (SCENES.md ranges: k3 1-5 MN/m, D 50-300 kN)
SWEEP = dict(zeta=0.1, W=6.5e4, F0=1e4, D=1e5)   # the sweep scene's defaults
PULSES = dict(tau=0.002, zeta=0.5, D=1e5)
ROP_F0, ROP_K3 = 3e5, 5e6                          # Figs. 10-11: 300 kN, 5 MN/m
ROP_FREQUENCIES = (10.0, 25.0, 50.0)               # the "intensity": blows per second


# ----------------------------------------------------------------------------- jobs
_progress_queue = None


def _init_worker(q):
    global _progress_queue
    _progress_queue = q
    # the figures' output is the files: SUNDIALS' C-stdout warnings are muted
    mute_c_stdout()


def _reporter(key):
    """``progress(t, t_end)`` for :func:`vibrolib.simulate` that reports to the parent."""
    def progress(t, t_end):
        if _progress_queue is not None:
            try:
                _progress_queue.put_nowait((key, t / t_end))
            except queue.Full:  # pragma: no cover - progress is best effort
                pass
    return progress


def _grid_only(solver) -> dict:
    """Options of a run on an output grid: the exact solver then needs no ``max_step``
    (it would add an output, and a propagation, at every one)."""
    return {"max_step": 0.0} if solver == EXACT else {}


def job_sweep(key, k3, rate, f0, f1, zeta=SWEEP["zeta"], c3=None, solver=SCENE_A_SOLVER,
              tol=SWEEP_TOL):
    """Scene A under a sweep from ``f0`` to ``f1`` [Hz]: amplitudes per cycle.

    ``c3`` [N s/m], if given, fixes the dashpot instead of the damping ratio.
    Returns per-cycle frequency [Hz], first-harmonic amplitudes of psi3 = x3 -
    x4 [m] and alpha3 = x3' [m/s], x4 [m] at the cycle, and the yields.
    """
    from .scenes import SweepPenetration, metrics, model_for, parameter_values, run
    if c3 is not None:
        zeta = c3 / (2 * math.sqrt(k3 * _m1_a()))
    # one assembly per process: the values are run-time inputs
    model = model_for(SweepPenetration)
    params = dict(k3=k3, rate=rate, f0=f0, zeta=zeta, W=SWEEP["W"], F0=SWEEP["F0"],
                  D=SWEEP["D"])
    t_end = (f1 - f0) / rate
    times = model.system.output_times(parameter_values(model.system, params), t_end,
                                      per_cycle=16)
    res = run(model, t_end, params=params, rtol=tol[0], atol=tol[1],
              t_eval=times, solver=solver, progress=_reporter(key),
              **_grid_only(solver))
    t, x3, x4, v3 = _phase_samples(res, times)
    phase = f0 * t + rate * t ** 2 / 2
    mid, psi_amp = metrics.cycle_amplitudes(t, x3 - x4, phase)
    _, alpha_amp = metrics.cycle_amplitudes(t, v3, phase)
    yields = metrics.event_times(res, "medium.plug", "yield", (0.0, t_end))
    return dict(freq=f0 + rate * mid, psi=psi_amp, alpha=alpha_amp,
                x4=np.interp(mid, t, x4), yield_freq=f0 + rate * yields,
                k3=k3, zeta=zeta, rate=rate, steps=res.stats.steps,
                runtime=res.stats.runtime_s, final_x3=res.final("bit.s"),
                final_x4=res.final("medium.plug.s"))


def _phase_samples(res, times):
    """``(t, x3, x4, v3)`` at the requested sample instants only, one state each.

    Besides the samples the result holds the instants of events (stored twice,
    before and after the switch); where a sample falls on an event, the state
    before it is taken.  Every sample is the state *at* its instant
    (``tests/test_output_samples.py``), so none is dropped.
    """
    t = res.t
    keep = np.flatnonzero(np.isin(t, times))
    _, first = np.unique(t[keep], return_index=True)
    keep = keep[first]
    return t[keep], res["bit.s"][keep], res["medium.plug.s"][keep], res["bit.v"][keep]


def job_history(key, excitation, t_end, names, solver=SCENE_A_SOLVER, dt=HISTORY_DT,
                **params):
    """Time series of a scene A run: on a grid of spacing ``dt`` [s] and at every
    event (IDA: every solver step instead, ``dt=None``)."""
    from .scenes import EXCITATIONS, model_for, run
    model = model_for(EXCITATIONS[excitation])
    grid = None if dt is None else np.linspace(0.0, t_end, int(round(t_end / dt)) + 1)
    res = run(model, t_end, params=params, rtol=RUN_TOL[0], atol=RUN_TOL[1], t_eval=grid,
              solver=solver, progress=_reporter(key), **(_grid_only(solver) if dt else {}))
    return dict(t=res.t, **{n: res[n] for n in names})


def job_self_excited(key, f, periods, names=(), **params):
    """A run of the coupled self-excited scene: metrics and optional time series."""
    from .scenes import VARIANTS, metrics, model_for, run
    model = model_for(VARIANTS["coupled"], {"f": f})
    res = run(model, periods / f, params=params, rtol=RUN_TOL[0], atol=RUN_TOL[1],
              solver=SCENE_B_SOLVER, progress=_reporter(key))
    out = dict(metrics=metrics.scene_metrics(model, res, None, params),
               touches=metrics.event_times(res, "contact", "touch", (0, res.t_end)),
               yields=metrics.event_times(res, "medium.plug", "yield", (0, res.t_end)),
               arrests=metrics.event_times(res, "medium.plug", "arrest", (0, res.t_end)))
    if names:
        out.update(t=res.t, **{n: res[n] for n in names})
        out["drive.s"] = params.get("v", model.system.value("v")) * res.t
    return out


# ----------------------------------------------------------------------------- figures
class Figure:
    """One figure: the jobs it needs and how to draw it from their results."""

    number = 0
    title = ""
    paper = ""          # what the paper's figure shows
    solver = SCENE_A_SOLVER     # the integrator of every run of the figure
    tol = RUN_TOL               # its (rtol, atol)

    def accuracy(self) -> str:
        """Which solver and tolerances made the figure (footer, PNG metadata, log)."""
        return accuracy_note(self.solver, self.tol)

    def jobs(self, s: Settings) -> dict:
        """``{key: (function, kwargs)}``; equal keys are computed once."""
        return {}

    def sweeps(self, s: Settings) -> dict:
        """``{key: (scene, cases)}``: parameter studies run by :func:`vibrolib.sweep`
        (their rows, a DataFrame, are ``data[key]``); equal keys are computed once."""
        return {}

    def draw(self, fig, data: dict, s: Settings):
        raise NotImplementedError


def _sweep_key(k3, rate, band, c3=None):
    return f"sweep k3={k3:g} rate={rate:g} band={band[0]:g}-{band[1]:g} c3={c3}"


def _sweep_jobs(k3s, rates, band, c3=None):
    return {_sweep_key(k3, r, band, c3): (job_sweep, dict(k3=k3, rate=r, f0=band[0],
                                                          f1=band[1], c3=c3))
            for k3 in k3s for r in rates}


def _linear_amplitude(freq, k3, zeta, m1=None, F0=SWEEP["F0"]):
    """Steady-state amplitudes of the linear oscillator (plug stuck, in contact):
    psi = F0 / k3 A(r), alpha = 2 pi f psi, A = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)."""
    m1 = _m1_a() if m1 is None else m1
    r = freq / (math.sqrt(k3 / m1) / (2 * math.pi))
    psi = F0 / k3 / np.sqrt((1 - r ** 2) ** 2 + (2 * zeta * r) ** 2)
    return psi, 2 * np.pi * freq * psi


def _quick_note(s, text):
    return f" (quick: {text})" if s.quick else ""


def _twin_legend(ax, twin, **kw):
    """One legend for the curves of an axis and of its twin."""
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = twin.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, **kw)


def _footer(fig, text):
    fig.text(0.01, 0.005, text, fontsize=6.5, color="0.35", ha="left", va="bottom")


SWEEP_FOOTER = ("amplitudes: first harmonic per excitation cycle; dashed: linear steady state "
                "(plug stuck, closed form)")


class Fig03(Figure):
    number = 3
    title = "Amplitude-frequency response under a sweep"
    paper = ("Fig. 3: amplitude of the displacement (thin) and of the velocity (thick) of the "
             "bit against frequency, sweep-sine test")

    def jobs(self, s):
        return _sweep_jobs([5e6], s.sweep_rates, s.sweep_band)

    def draw(self, fig, data, s):
        ax = fig.add_subplot(111)
        ax2 = ax.twinx()
        colors = ["C0", "C1", "C2"]
        for c, rate in zip(colors, s.sweep_rates):
            d = data[_sweep_key(5e6, rate, s.sweep_band)]
            ax.plot(d["freq"], 1e3 * d["psi"], color=c, lw=0.8,
                    label=f"displacement psi3, {rate:g} Hz/s")
            ax2.plot(d["freq"], d["alpha"], color=c, lw=2.2, alpha=0.8,
                     label=f"velocity alpha3, {rate:g} Hz/s")
        f = np.linspace(*s.sweep_band, 400)
        psi, alpha = _linear_amplitude(f, 5e6, SWEEP["zeta"])
        ax.plot(f, 1e3 * psi, "k--", lw=0.7, label="linear, displacement")
        ax2.plot(f, alpha, "k:", lw=1.2, label="linear, velocity")
        ax.set_xlabel("excitation frequency f0 + rate t [Hz]")
        ax.set_ylabel("displacement amplitude of psi3 = x3 - x4 [mm]")
        ax2.set_ylabel("velocity amplitude of alpha3 = x3' [m/s]")
        _twin_legend(ax, ax2, fontsize=7, loc="upper right")
        ax.set_title("Fig. 3  Amplitude-frequency response, sweep sine\n"
                     f"k3 = 5 MN/m, m1 = {_m1_a():g} kg, zeta = {SWEEP['zeta']}, F0 = "
                     f"{SWEEP['F0'] / 1e3:g} kN on W = {SWEEP['W'] / 1e3:g} kN, D = "
                     f"{SWEEP['D'] / 1e3:g} kN"
                     + _quick_note(s, f"{'/'.join(f'{r:g}' for r in s.sweep_rates)} Hz/s over "
                                      f"{s.sweep_band[0]:g}-{s.sweep_band[1]:g} Hz"),
                     fontsize=9)
        _footer(fig, self.accuracy() + "; " + SWEEP_FOOTER)


class Fig04(Figure):
    number = 4
    title = "Velocity amplitude and plug displacement under a sweep"
    paper = ("Fig. 4: velocity of vibration and displacement of the dry friction element: "
             "after the resonance no more slip")

    def jobs(self, s):
        return _sweep_jobs([5e6], s.sweep_rates, s.sweep_band)

    def draw(self, fig, data, s):
        ax = fig.add_subplot(111)
        ax2 = ax.twinx()
        f_n = math.sqrt(5e6 / _m1_a()) / (2 * math.pi)
        for c, rate in zip(["C0", "C1", "C2"], s.sweep_rates):
            d = data[_sweep_key(5e6, rate, s.sweep_band)]
            ax.plot(d["freq"], d["alpha"], color=c, lw=1.0,
                    label=f"velocity amplitude, {rate:g} Hz/s")
            ax2.plot(d["freq"], d["x4"], color=c, lw=2.2, ls="--",
                     label=f"plug x4, {rate:g} Hz/s")
        ax.axvline(f_n, color="0.5", lw=0.8, ls=":")
        low = ax.get_ylim()[0]
        ax.text(f_n, low + 0.02 * (ax.get_ylim()[1] - low), f" resonance {f_n:.1f} Hz",
                fontsize=7, va="bottom", color="0.3")
        ax.set_xlabel("excitation frequency [Hz]")
        ax.set_ylabel("velocity amplitude of alpha3 = x3' [m/s]")
        ax2.set_ylabel("plug displacement x4 [m]")
        _twin_legend(ax, ax2, fontsize=7, loc="upper left")
        ax.set_title("Fig. 4  Velocity of vibration and plug displacement: the plug slips "
                     "only around the resonance\nk3 = 5 MN/m, zeta = 0.1"
                     + _quick_note(s, f"{'/'.join(f'{r:g}' for r in s.sweep_rates)} Hz/s over "
                                      f"{s.sweep_band[0]:g}-{s.sweep_band[1]:g} Hz"),
                     fontsize=9)
        _footer(fig, self.accuracy() + "; velocity amplitude: first harmonic per excitation "
                     "cycle")


K3_SWEEP = (1e6, 2e6, 5e6)


def _c3_fixed() -> float:
    """The dashpot of zeta = 0.1 at 5 MN/m [N s/m] (Fig. 6b keeps it for every k3)."""
    return 2 * SWEEP["zeta"] * math.sqrt(5e6 * _m1_a())


class Fig05(Figure):
    number = 5
    title = "Velocity amplitude for several k3"
    paper = "Fig. 5: amplitude of vibratory velocity with varying stiffness k3"

    def jobs(self, s):
        return _sweep_jobs(K3_SWEEP, [s.k3_rate], s.k3_band)

    def draw(self, fig, data, s):
        ax = fig.add_subplot(111)
        for c, k3 in zip(["C0", "C1", "C2"], K3_SWEEP):
            d = data[_sweep_key(k3, s.k3_rate, s.k3_band)]
            ax.plot(d["freq"], d["alpha"], color=c, lw=1.2, label=f"k3 = {k3 / 1e6:g} MN/m")
            f = np.linspace(*s.k3_band, 400)
            ax.plot(f, _linear_amplitude(f, k3, SWEEP["zeta"])[1], color=c, lw=0.7, ls="--")
        ax.set_xlabel("excitation frequency [Hz]")
        ax.set_ylabel("velocity amplitude of alpha3 = x3' [m/s]")
        ax.legend(fontsize=8, title="dashed: linear steady state", title_fontsize=7)
        ax.set_title(f"Fig. 5  Amplitude of the vibration velocity for several k3\nzeta = "
                     f"{SWEEP['zeta']}, sweep {s.k3_rate:g} Hz/s"
                     + _quick_note(s, f"{s.k3_rate:g} Hz/s instead of 1 Hz/s"), fontsize=9)
        _footer(fig, self.accuracy() + "; " + SWEEP_FOOTER)


class Fig06(Figure):
    number = 6
    title = "Plug displacement for several k3"
    paper = ("Fig. 6: displacement of the dry friction element with varying k3: a soft "
             "medium gives a small plug displacement")

    def jobs(self, s):
        out = _sweep_jobs(K3_SWEEP, [s.k3_rate], s.k3_band)
        out.update(_sweep_jobs(K3_SWEEP[:-1], [s.k3_rate], s.k3_band, c3=_c3_fixed()))
        return out

    def draw(self, fig, data, s):
        axes = fig.subplots(1, 2, sharey=True)
        for ax, c3, label in ((axes[0], None, f"(a) same damping ratio zeta = {SWEEP['zeta']}"),
                              (axes[1], _c3_fixed(),
                               f"(b) same dashpot c3 = {_c3_fixed():.0f} N s/m")):
            for c, ls, k3 in zip(["C0", "C1", "C2"], ["-", "--", "-"], K3_SWEEP):
                key = _sweep_key(k3, s.k3_rate, s.k3_band, c3 if k3 != 5e6 else None)
                d = data[key]
                ax.plot(d["freq"], d["x4"], color=c, ls=ls, lw=1.8,
                        label=f"k3 = {k3 / 1e6:g} MN/m (zeta = {d['zeta']:.3g})")
            ax.set_xlabel("excitation frequency [Hz]")
            ax.set_title(label, fontsize=8)
            ax.legend(fontsize=7, loc="center right")
        axes[0].set_ylabel("plug displacement x4 [m]")
        fig.suptitle("Fig. 6  Plug displacement during the sweep for several k3, "
                     f"{s.k3_rate:g} Hz/s" + _quick_note(s, f"{s.k3_rate:g} Hz/s instead of "
                                                           "1 Hz/s"), fontsize=9)
        _footer(fig, self.accuracy())


def _pulse_params(k3, F0, f):
    return dict(k3=k3, F0=F0, f=f, **PULSES)


class Fig07(Figure):
    number = 7
    title = "Typical motion under impact loading"
    paper = "Fig. 7: typical motion under impact loading; x4 advances stepwise"
    F = 20.0

    def jobs(self, s):
        return {"fig7": (job_history, dict(excitation="pulse", t_end=12 / self.F,
                                           names=["bit.s", "medium.plug.s",
                                                  "medium.spring.F", "pulses.gate"],
                                           **_pulse_params(5e6, 3e5, self.F)))}

    def draw(self, fig, data, s):
        d = data["fig7"]
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        ax1.plot(d["t"], 1e3 * d["bit.s"], label="bit x3")
        ax1.plot(d["t"], 1e3 * d["medium.plug.s"], lw=2, label="plug x4")
        ax1.set_ylabel("position [mm]")
        ax1.legend(fontsize=8)
        ax2.plot(d["t"], 1e-3 * 3e5 * d["pulses.gate"], color="C3", lw=0.8,
                 label="pulse force F(t)")
        ax2.plot(d["t"], 1e-3 * d["medium.spring.F"], color="C2", label="medium force N")
        ax2.axhline(PULSES["D"] / 1e3, color="0.4", ls=":", lw=0.8, label="threshold D")
        ax2.set_ylabel("force [kN]")
        ax2.set_xlabel("time t [s]")
        ax2.legend(fontsize=8)
        ax1.set_title(f"Fig. 7  Motion under impact loading: x4 advances stepwise\nk3 = 5 MN/m, "
                      f"D = 100 kN, zeta = 0.5, pulses 300 kN x 2 ms at {self.F:g} Hz",
                      fontsize=9)
        _footer(fig, self.accuracy())


class _PulseFamily(Figure):
    K3 = 1e6
    FORCES = (1.5e5, 2e5, 2.5e5)
    F = 10.0

    def jobs(self, s):
        return {f"fig{self.number} F0={F0:g}": (
            job_history, dict(excitation="pulse", t_end=3.5 / self.F,
                              names=["bit.s", "medium.plug.s"],
                              **_pulse_params(self.K3, F0, self.F)))
            for F0 in self.FORCES}

    def draw(self, fig, data, s):
        ax = fig.add_subplot(111)
        for c, F0 in zip(["C0", "C1", "C2"], self.FORCES):
            d = data[f"fig{self.number} F0={F0:g}"]
            ax.plot(d["t"], 1e3 * d["bit.s"], color=c, lw=1, label=f"x3, F0 = {F0 / 1e3:g} kN")
            ax.plot(d["t"], 1e3 * d["medium.plug.s"], color=c, lw=2.5, ls="--",
                    label=f"x4, F0 = {F0 / 1e3:g} kN")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("bit x3 and plug x4 [mm]")
        ax.legend(fontsize=7, ncol=2)
        ax.set_title(self.heading, fontsize=9)
        _footer(fig, self.accuracy())


class Fig08(_PulseFamily):
    number = 8
    title = "Very soft medium: the plug stays put"
    paper = "Fig. 8: very soft medium, zeta = 0.5: x4 stays put for impact forces 150-250 kN"
    K3 = 1e6
    heading = ("Fig. 8  Very soft medium (k3 = 1 MN/m), zeta = 0.5: the bit oscillates, the "
               "plug stays put\nD = 100 kN, pulses 150-250 kN x 2 ms at 10 Hz")


class Fig09(_PulseFamily):
    number = 9
    title = "Harder medium: slip starts"
    paper = "Fig. 9: bit displacement and initiation of slip of the plug, zeta = 0.5"
    K3 = 2e6
    heading = ("Fig. 9  Harder medium (k3 = 2 MN/m), zeta = 0.5: slip starts at the strongest "
               "pulses\nD = 100 kN, pulses 150-250 kN x 2 ms at 10 Hz")


class _RopFigure(Figure):
    ZETA = 0.5

    def grid(self, s):
        return np.geomspace(0.02, 1.0, s.rop_points)

    def sweeps(self, s):
        base = dict(excitation="pulse", k3=ROP_K3, F0=ROP_F0, tau=PULSES["tau"],
                    zeta=self.ZETA)
        cases = [dict(base, f=f, D=ROP_F0 * PULSES["tau"] * f / x, t_end=s.rop_blows / f)
                 for f in ROP_FREQUENCIES for x in self.grid(s)]
        # the no-slip peak force (D out of reach) over four whole blows
        peaks = [dict(base, f=f, D=1e12, t_end=4 / f, window_start=0.0, window_end=4 / f)
                 for f in ROP_FREQUENCIES]
        return {f"rop zeta={self.ZETA}": ("penetration", cases),
                f"rop zeta={self.ZETA} peak": ("penetration", peaks)}

    def draw(self, fig, data, s):
        ax = fig.add_subplot(111)
        rows, peaks = data[f"rop zeta={self.ZETA}"], data[f"rop zeta={self.ZETA} peak"]
        for c, f in zip(["C0", "C1", "C2"], ROP_FREQUENCIES):
            pts = rows[rows["f"] == f]
            ax.plot(pts["p_over_d"], pts["rop"], "o-", color=c, ms=3,
                    label=f"{f:g} blows/s (P = {ROP_F0 * PULSES['tau'] * f / 1e3:g} kN)")
            peak = float(peaks.loc[peaks["f"] == f, "peak_medium_force"].iloc[0])
            ax.axvline(ROP_F0 * PULSES["tau"] * f / peak, color=c, ls=":", lw=0.8)
        ax.axvline(0.2, color="0.5", lw=0.6)
        ax.text(0.2, 0.0, " P/D = 0.2", fontsize=7, color="0.3")
        ax.set_xscale("log")
        ax.set_xlabel("P/D: mean impact force over the threshold force")
        ax.set_ylabel("rate of penetration ROP [m/s]")
        ax.legend(fontsize=8, title="dotted: onset P / N_peak (no-slip peak force)",
                  title_fontsize=7)
        ax.set_title(self.heading + f"\nk3 = 5 MN/m, pulses 300 kN x 2 ms, m1 = "
                     f"{_m1_a():g} kg, P/D varied through D"
                     + _quick_note(s, f"{s.rop_points} points, {s.rop_blows} blows per run"),
                     fontsize=9)
        _footer(fig, self.accuracy() + f"; ROP over the second half of {s.rop_blows} blows; "
                     "computed by vibrolib.sweep")


class Fig10(_RopFigure):
    number = 10
    title = "ROP against P/D, underdamped"
    paper = "Fig. 10: relief of the drive for different intensity of vibration, k3 = 5 MN/m"
    ZETA = 0.5
    heading = "Fig. 10  Relief of the drive: ROP against P/D, underdamped (zeta = 0.5)"


class Fig11(_RopFigure):
    number = 11
    title = "ROP against P/D, overdamped"
    paper = "Fig. 11: the same, overdamped (zeta = 1.5)"
    ZETA = 1.5
    heading = "Fig. 11  Relief of the drive: ROP against P/D, overdamped (zeta = 1.5)"


SE_NAMES = ["bit_z.s", "bit_z.v", "medium.plug.s", "contact.F", "bit_x.s", "bit_x.v",
            "striker.s", "striker.v", "medium.spring.F"]


class Fig12(Figure):
    number = 12
    solver = SCENE_B_SOLVER
    title = "Self-excited drilling: bit, plug and impact force"
    paper = ("Fig. 12: (a) bit motion and plug motion, the bit always in contact; (b) the "
             "impact force")

    def jobs(self, s):
        return {"se f=10": (job_self_excited, dict(f=10.0, periods=s.se_periods,
                                                   names=SE_NAMES))}

    def draw(self, fig, data, s):
        d = data["se f=10"]
        t = d["t"]
        ax1, ax2, ax3 = fig.subplots(3, 1)
        ax1.plot(t, 1e3 * d["bit_z.s"], label="bit x3")
        ax1.plot(t, 1e3 * d["medium.plug.s"], lw=2, label="plug x4")
        ax1.set_ylabel("position [mm]")
        ax1.set_xlabel("time t [s]")
        ax1.legend(fontsize=8)
        ax2.plot(t, d["contact.F"], color="C3", lw=0.8, label="impact force (contact)")
        ax2.plot(t, d["medium.spring.F"], color="C2", lw=0.8, label="medium force N")
        ax2.set_ylabel("force [N]")
        ax2.set_xlabel("time t [s]")
        ax2.legend(fontsize=8, loc="upper right")
        # one impact, enlarged
        k = len(d["touches"]) // 2
        t0 = d["touches"][k]
        sel = (t >= t0 - 0.5e-3) & (t <= t0 + 3e-3)
        ms = 1e3 * (t[sel] - t0)
        ax3.plot(ms, d["contact.F"][sel], color="C3", label="impact force [N]")
        ax3.plot(ms, d["medium.spring.F"][sel], color="C2", label="medium force N [N]")
        ax3b = ax3.twinx()
        ax3b.plot(ms, 1e6 * (d["medium.plug.s"][sel] - d["medium.plug.s"][sel][0]), color="C1",
                  lw=2, label="plug advance [um]")
        ax3.set_xlabel(f"time after the impact at t = {t0:.4f} s [ms]")
        ax3.set_ylabel("force [N]")
        ax3b.set_ylabel("plug advance x4 [um]")
        _twin_legend(ax3, ax3b, fontsize=7, loc="center right")
        m = d["metrics"]
        ax1.set_title(f"Fig. 12  Self-excited drilling at 10 Hz (coupled): impacts "
                      f"{m['impact_frequency']:.3f} Hz, ROP {1e3 * m['rop']:.3g} mm/s, min N "
                      f"{m['min_medium_force']:.1f} N > 0\nk3 = 3 MN/m, zeta = 0.5, D = 40 N, "
                      "W = 20 N" + _quick_note(s, f"{s.se_periods} periods"), fontsize=9)
        fig.subplots_adjust(hspace=0.55)
        _footer(fig, self.accuracy() + "; metrics over the second half")


def _se_c3() -> float:
    """The coupled default's dashpot [N s/m]: zeta 0.5 at 3 MN/m."""
    return 2 * 0.5 * math.sqrt(3e6 * _m1_b())


def _se13_cases(s):
    """``[(tag, case)]`` of Fig. 13, in the order of the sweep's rows."""
    periods = dict(variant="coupled", f=15.0, t_end=s.se_periods / 15.0)
    out = []
    for k3 in s.se_k3:
        for D in s.se_D:
            out.append((("c3", k3, D), dict(periods, k3=k3, D=D,
                                            zeta=_se_c3() / (2 * math.sqrt(k3 * _m1_b())))))
            out.append((("zeta", k3, D), dict(periods, k3=k3, D=D)))
    out += [(("lam", lam), dict(periods, lam=lam)) for lam in s.se_lam]
    return out


def _se13_runs(s):
    """``(cases, row_of)``: Fig. 13's distinct runs and, per tag, the row of its run.

    Cases that are the same run are run once: at k3 = 3 MN/m the coupled
    default's dashpot is zeta = 0.5 (the default), so each ``("c3", 3e6, D)`` is
    ``("zeta", 3e6, D)``, and ``("lam", 1.0)`` is ``("zeta", 3e6, 40.0)`` (8 of 63
    runs).  Cases are compared on their values with the scene's defaults filled
    in, to 12 significant digits (a dashpot computed back from zeta may differ from
    the default in the last digit)."""
    from .scenes import CoupledSelfExcited
    declared = CoupledSelfExcited.declared_parameters()
    cases, row_of, seen = [], {}, {}
    for tag, case in _se13_cases(s):
        full = {k: v for k, v in case.items()}
        for name in ("k3", "D", "zeta", "lam"):
            full.setdefault(name, declared[name].default)
        key = tuple(sorted((k, float(f"{v:.12g}") if isinstance(v, float) else v)
                           for k, v in full.items()))
        if key not in seen:
            seen[key] = len(cases)
            cases.append(case)
        row_of[tag] = seen[key]
    return cases, row_of


class Fig13(Figure):
    number = 13
    solver = SCENE_B_SOLVER
    title = "Self-excited drilling: ROP against P/D"
    paper = "Fig. 13: ROP against P/D for several k3 at 15 Hz; harder media drill faster"

    def sweeps(self, s):
        return {"se13": ("self-excited", _se13_runs(s)[0])}

    def draw(self, fig, data, s):
        rows = data["se13"]
        row = {tag: rows.iloc[i] for tag, i in _se13_runs(s)[1].items()}
        ax1, ax2 = fig.subplots(1, 2)
        for c, k3 in zip(["C0", "C1", "C2", "C3"], s.se_k3):
            for kind, ls, label in (("c3", "-", f"k3 = {k3 / 1e6:g} MN/m"), ("zeta", ":", None)):
                pts = [row[(kind, k3, D)] for D in s.se_D]
                ax1.plot([p["p_over_d"] for p in pts], [1e3 * p["rop"] for p in pts], ls,
                         color=c, marker="o" if kind == "c3" else None, ms=3, label=label)
        ax1.set_xlabel("P/D (P: mean impact force; D varied)")
        ax1.set_ylabel("rate of penetration ROP [mm/s]")
        ax1.legend(fontsize=7, title=f"solid: same dashpot c3 = {_se_c3():.0f} N s/m\n"
                                     "dotted: same zeta = 0.5", title_fontsize=6)
        ax1.set_title(f"(a) D = {min(s.se_D):g}-{max(s.se_D):g} N", fontsize=8)
        pts = [row[("lam", lam)] for lam in s.se_lam]
        ax2.plot([p["p_over_d"] for p in pts], [1e3 * p["rop"] for p in pts], "s-", color="C4",
                 ms=3)
        for lam, p in zip(s.se_lam, pts):
            ax2.annotate(f"lam {lam:g}", (p["p_over_d"], 1e3 * p["rop"]), fontsize=6,
                         textcoords="offset points", xytext=(3, -8))
        ax2.set_xlabel("P/D (intensity varied by the lever ratio lam)")
        ax2.set_title("(b) one medium: k3 = 3 MN/m, zeta = 0.5, D = 40 N", fontsize=8)
        fig.suptitle("Fig. 13  Self-excited drilling at 15 Hz: ROP against P/D; W = 20 N"
                     + _quick_note(s, f"{len(s.se_k3)} media, {len(s.se_D)} "
                                      f"thresholds, {s.se_periods} periods"), fontsize=9)
        fig.subplots_adjust(wspace=0.3)
        _footer(fig, self.accuracy() + "; metrics over the second half of each run; computed "
                     "by vibrolib.sweep")


def _phase(ax, x, v, t, split, xlabel, ylabel):
    early = t < split
    ax.plot(x[early], v[early], color="0.7", lw=0.6, label="transient (first half)")
    ax.plot(x[~early], v[~early], color="C0", lw=1.0, label="limit cycle (second half)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)


class Fig14(Figure):
    number = 14
    solver = SCENE_B_SOLVER
    title = "Phase portrait of the bit at 10 Hz"
    paper = "Fig. 14: phase portrait of the bit motion, 10 Hz, during penetration"

    def jobs(self, s):
        return {"se f=10": (job_self_excited, dict(f=10.0, periods=s.se_periods,
                                                   names=SE_NAMES))}

    def draw(self, fig, data, s):
        d = data["se f=10"]
        t = d["t"]
        ax1, ax2 = fig.subplots(1, 2)
        _phase(ax1, 1e3 * (d["drive.s"] - d["bit_x.s"]), d["bit_x.v"], t, t[-1] / 2,
               "main spring deflection v t - x [mm]", "tangential bit velocity x' [m/s]")
        ax1.set_title("(a) tangential: stick-slip", fontsize=8)
        _phase(ax2, 1e6 * (d["bit_z.s"] - d["medium.plug.s"]), d["bit_z.v"], t, t[-1] / 2,
               "bit on the medium psi3 = x3 - x4 [um]", "axial bit velocity x3' [m/s]")
        ax2.set_title("(b) axial: impacts and penetration", fontsize=8)
        fig.suptitle("Fig. 14  Phase portrait of the bit at 10 Hz while drilling (coupled)"
                     + _quick_note(s, f"{s.se_periods} periods"), fontsize=9)
        fig.subplots_adjust(wspace=0.35)
        _footer(fig, self.accuracy())


class Fig15(Figure):
    number = 15
    solver = SCENE_B_SOLVER
    title = "Phase portrait of the striker at 15 Hz"
    paper = "Fig. 15: phase portrait of the striker motion, 15 Hz"

    def jobs(self, s):
        return {"se f=15": (job_self_excited, dict(f=15.0, periods=s.se_periods,
                                                   names=SE_NAMES))}

    def draw(self, fig, data, s):
        d = data["se f=15"]
        t = d["t"]
        ax = fig.add_subplot(111)
        rel = d["striker.s"] - d["medium.plug.s"]
        _phase(ax, 1e3 * rel, d["striker.v"], t, t[-1] / 2,
               "striker position relative to the housing, z - x4 [mm]",
               "striker velocity z' [m/s]")
        ax.set_title("Fig. 15  Phase portrait of the striker at 15 Hz while drilling (coupled)"
                     + _quick_note(s, f"{s.se_periods} periods")
                     + "\nthe impacts are the steep drops of velocity at the right", fontsize=9)
        _footer(fig, self.accuracy())


FIGURES = {cls.number: cls() for cls in (Fig03, Fig04, Fig05, Fig06, Fig07, Fig08, Fig09,
                                         Fig10, Fig11, Fig12, Fig13, Fig14, Fig15)}
"""The figures by the paper's number."""


# ----------------------------------------------------------------------------- driver
def _weight(fn, kwargs) -> float:
    """Rough cost of a job (for the progress bar)."""
    if fn is job_sweep:
        t_end = (kwargs["f1"] - kwargs["f0"]) / kwargs["rate"]
        return t_end * (kwargs["f0"] + kwargs["f1"]) / 2 / 300.0
    if fn is job_self_excited:
        return 2.0
    return 0.5


def _study(scene, cases, solver, workers, executor, quiet):
    """The rows of one parameter study; a failed case stops the figures (no gap)."""
    from .errors import SimulationError
    from .sweep import sweep
    with c_stdout_to("devnull"):
        rows = sweep(scene, cases, rtol=RUN_TOL[0], atol=RUN_TOL[1], solver=solver,
                     workers=workers, executor=executor, progress=not quiet)
    failed = rows[rows["status"] != "ok"]
    if len(failed):
        raise SimulationError(f"figures: {len(failed)} of {len(rows)} runs of {scene} failed; "
                              f"the first: {failed['error'].iloc[0]}")
    return rows


def _run_job(key, fn, kwargs):
    return key, fn(key, **kwargs)


def _select(only) -> list:
    """The figure numbers of ``only`` (all if ``None``), checked."""
    numbers = sorted(FIGURES)
    if only is None:
        return numbers
    try:
        wanted = [int(x) for x in (only.split(",") if isinstance(only, str) else only)]
    except ValueError:
        raise UsageError(f"--only {only!r}: expected figure numbers such as 3,4,12") from None
    bad = [n for n in wanted if n not in FIGURES]
    if bad:
        raise UsageError(f"--only: no figure {bad[0]}; valid: "
                         + ", ".join(str(n) for n in numbers))
    return sorted(set(wanted))


def render_all(out_dir="figures", quick=False, jobs=None, quiet=False, only=None,
               progress_stream=None, scheduler=None) -> list[str]:
    """Compute and write the figures; returns the paths written.

    ``jobs`` worker processes (default: up to 2); ``only``: figure numbers
    (e.g. ``"3,4,12"`` or ``[3, 4]``); ``scheduler``: a Dask scheduler's
    address (or a ``dask.distributed.Client``) for the parameter studies of
    Figs. 10, 11 and 13, which run through :func:`vibrolib.sweep`.

    Locally, one pool of ``jobs`` processes (forked where the platform
    allows) runs the figures' jobs and the cases of the studies: each worker
    assembles a scene once for all of them, instead of once per job and per
    study.  Which solver made each figure: :meth:`Figure.accuracy` (also in
    each PNG's ``Description``).
    """
    # (imported before the pool forks its workers: they draw the figures too)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    settings = QUICK if quick else FULL
    numbers = _select(only)
    tasks, studies = {}, {}
    for n in numbers:
        tasks.update(FIGURES[n].jobs(settings))
        studies.update({key: (scene, cases, FIGURES[n].solver)
                        for key, (scene, cases) in FIGURES[n].sweeps(settings).items()})
    jobs = min(2, os.cpu_count() or 1) if jobs is None else jobs
    weights = {k: _weight(fn, kw) for k, (fn, kw) in tasks.items()}
    total = sum(weights.values()) or 1.0
    done_fraction = {k: 0.0 for k in tasks}
    bar = ProgressBar("figures", enabled=not quiet, stream=progress_stream)
    results = {}

    def report(label=""):
        fraction = sum(weights[k] * done_fraction[k] for k in tasks) / total
        bar.update(fraction, f"{len(results)}/{len(tasks)} runs {label}")

    # the heaviest jobs first, so that two workers finish together
    order = sorted(tasks, key=lambda k: -weights[k])
    if jobs <= 1:
        global _progress_queue
        study_rows = {key: _study(scene, cases, solver, 1, scheduler, quiet)
                      for key, (scene, cases, solver) in studies.items()}
        q = queue.Queue()
        _progress_queue = q
        try:
            with c_stdout_to("devnull"):        # as in the workers
                for key in order:
                    fn, kwargs = tasks[key]
                    results[key] = fn(key, **kwargs)
                    done_fraction[key] = 1.0
                    while not q.empty():
                        q.get_nowait()
                    report()
        finally:
            _progress_queue = None
    else:
        import multiprocessing as mp

        from .sweep import _stop_pool
        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
        q = (ctx or mp).Queue()
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker,
                                   initargs=(q,))
        try:
            # the jobs first (the longest runs), then the studies' cases queue behind
            # them on the same workers
            pending = {pool.submit(_run_job, key, *tasks[key]) for key in order}
            study_rows = {key: _study(scene, cases, solver, jobs, scheduler or pool, quiet)
                          for key, (scene, cases, solver) in studies.items()}
            while pending:
                finished, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                for fut in finished:
                    key, value = fut.result()
                    results[key] = value
                    done_fraction[key] = 1.0
                while True:
                    try:
                        key, fraction = q.get_nowait()
                    except queue.Empty:
                        break
                    if done_fraction.get(key, 1.0) < 1.0:
                        done_fraction[key] = fraction
                report()
            results.update(study_rows)
            # drawn on the workers too (Agg rendering and PNG encoding, about 0.5 s a
            # figure): each gets the data of its own runs and studies only
            drawn = [pool.submit(_draw, n, _data_of(n, settings, results), settings,
                                 out_dir) for n in numbers]
            written = [fut.result() for fut in drawn]
        except BaseException:
            _stop_pool(pool)           # Ctrl-C or a failed study: no queued job runs on
            raise
        pool.shutdown(wait=True)
        bar.close()
        return written
    bar.close()
    results.update(study_rows)
    return [_draw(n, results, settings, out_dir) for n in numbers]


def _data_of(n, settings, results) -> dict:
    """The results figure ``n`` is drawn from: those of its jobs and studies."""
    figure = FIGURES[n]
    return {key: results[key] for key in (*figure.jobs(settings), *figure.sweeps(settings))}


def _draw(n, data, settings, out_dir) -> str:
    """Draw figure ``n`` from ``data`` and write ``out_dir/figNN.png``; returns the path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure = FIGURES[n]
    os.makedirs(out_dir, exist_ok=True)
    fig = plt.figure(figsize=(8.0, 5.2 if n not in (12,) else 8.0), dpi=110)
    try:
        figure.draw(fig, data, settings)
        path = os.path.join(out_dir, f"fig{n:02d}.png")
        fig.savefig(path, metadata={"Title": f"Fig. {n}: {figure.title}",
                                    "Description": figure.accuracy()})
    finally:
        plt.close(fig)
    return path
