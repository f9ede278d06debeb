"""Scene A: a bit driven into a visco-elasto-plastic medium (the paper's Fig. 2, Eqs. 1-3).

Network (+x points into the rock)::

    excitation F(t) --+
    static thrust W --+--> bit (m1) --+-- medium: spring k3 -- plug D --+-- rock
                                      +-- dashpot c3 ------------------+

which is, with the bit at ``x3`` and the plug at ``x4``::

    m1 x3'' + c3 x3' = -N + F(t) + W,     c3 = 2 zeta sqrt(k3 m1)
    N = k3 (x3 - x4) while the plug sticks (x4' = 0), N = D while it slips
    (x4' = x3'), N = 0 once the bit leaves the medium (x3 < x4).

``W = 0`` (the default) is the paper's Eq. (1).  The medium is a
:class:`~vibrolib.PrandtlPlug` (a spring that only pushes, in series with a
plug that only slips into the rock).  The excitation is one component, chosen
by ``excitation``:

=========  =================================  ===============================
impulse    :class:`~vibrolib.ImpulseTrain`     ``I`` at t = n/f, n = 1, 2, ...
pulse      :class:`~vibrolib.PulseTrain`       ``F0`` for n/f <= t < n/f + tau
sweep      :class:`~vibrolib.SweptSine`        ``F0 sin(2 pi (f0 t + rate t^2/2))``
sine       :class:`~vibrolib.Sine`             ``F0 sin(2 pi f t)``
=========  =================================  ===============================

Assumption: the paper does not give the bit mass; ``m1 = 10 kg`` is ours.  With
the default ``k3 = 5 MN/m`` the bit resonates on the medium at
``sqrt(k3/m1) / 2 pi = 112.5 Hz``.  A sine or a sweep pulls the bit off the
medium half of every cycle unless a thrust ``W`` larger than the force
amplitude holds it there (as in the paper's experiment: 500 N on 1-3 kN), so
their defaults carry one.

Example::

    import vibrolib as vl
    from vibrolib.scenes import penetration
    model = penetration(excitation="pulse", F0=3e5, f=20)
    params = {"k3": 2e6}
    result = vl.simulate(model, 1.0, params=params,
                         init=model.system.initial_values(params))
    result["medium.plug.s"]          # x4, the plug position [m]
"""

from __future__ import annotations

import abc
import math

import numpy as np
import sympy as sp

import vibrolib as vl

from .base import Scene
from .common import parameter_values


class Penetration(Scene):
    """Bit, medium, dashpot, thrust and rock; subclasses add the excitation.

    Parameters
    ----------
    m1 : float
        Bit mass [kg] (assumed: 10 kg).
    k3 : float
        Stiffness of the medium [N/m] (paper: 1-5 MN/m).
    D : float
        Threshold force of the plug [N] (paper: 50-300 kN).
    zeta : float
        Damping ratio of the bit on the medium [-]; ``c3 = 2 zeta sqrt(k3 m1)``
        (paper: 0.5-1.5).
    W : float
        Static thrust [N], pushing into the rock.

    Variables worth plotting: ``bit.s`` (x3), ``bit.v`` (x3'),
    ``medium.plug.s`` (x4), ``medium.spring.F`` (N, the medium force).
    """

    # the bounds keep every run within what double precision and IDA can resolve
    # (and well beyond the paper's ranges): 1e300 N/m or 1e-300 kg are refused
    m1 = vl.Parameter(10.0, "kg", "bit mass (assumed; the paper gives none)",
                      min=1e-6, max=1e6)
    k3 = vl.Parameter(5e6, "N/m", "stiffness of the medium", min=0.0, min_open=True,
                      max=1e12)
    D = vl.Parameter(1e5, "N", "threshold force of the plug", min=0.0, min_open=True,
                     max=1e12)
    zeta = vl.Parameter(0.5, "1", "damping ratio, c3 = 2 zeta sqrt(k3 m1)", min=0.0,
                        max=1e3)
    W = vl.Parameter(0.0, "N", "static thrust into the rock", min=0.0, max=1e12)

    scene = "penetration"
    summary = "scene A: a bit driven into a visco-elasto-plastic medium (paper Fig. 2)"
    choice = "excitation"
    default_choice = "impulse"
    METRICS = ("rop", "p_over_d", "slip_episodes", "peak_medium_force")

    excitation = ""
    """Name of the excitation (set by each subclass)."""

    def initial_values(self, params=None) -> dict:
        """Initial values for :func:`vibrolib.simulate`: at rest, the plug at 0 and
        the bit in static equilibrium under the thrust, ``x3 = W / k3``.

        ``params`` are the run's parameter overrides (the same dict given to
        ``simulate``).  (Fixing ``der(bit.v) = 0`` instead would find x3 by
        itself, but is singular for ``W = 0``, where the bit just touches.)
        """
        value = parameter_values(self, params)
        return {"bit.s": min(value("W"), value("D")) / value("k3"), "bit.v": 0.0,
                "medium.plug.s": 0.0}

    @abc.abstractmethod
    def source(self):
        """The excitation component (one flange, pushing the bit)."""

    def build(self):
        bit = vl.Mass("bit", m=self.m1)
        medium = vl.PrandtlPlug("medium", k=self.k3, D=self.D)
        dashpot = vl.Dashpot("dashpot", c=2 * self.zeta * sp.sqrt(self.k3 * self.m1))
        thrust = vl.Force("thrust", F=self.W)
        source = self.source()
        rock = vl.Fixed("rock")
        connections = [
            vl.connect(source.flange, thrust.flange, bit.flange_a),     # loads on the bit
            vl.connect(bit.flange_b, medium.flange_a, dashpot.flange_a),
            vl.connect(medium.flange_b, dashpot.flange_b, rock.flange),
        ]
        return [bit, medium, dashpot, thrust, source, rock], connections, {}

    # -- what the metrics need ------------------------------------------------
    @classmethod
    def output_variables(cls):
        return ["bit.s", "bit.v", "medium.plug.s", "medium.spring.F"]

    @classmethod
    def final_variables(cls):
        return {"x3": "bit.s", "v3": "bit.v", "x4": "medium.plug.s"}

    def mean_force(self, value, result=None, window=None) -> float:
        """P [N]: the time average of the excitation force, for P/D (0 for a sine)."""
        return 0.0

    def metrics(self, result, window, value) -> dict:
        """ROP [m/s], P/D, the number of plug yields and the largest medium force [N]
        over the window."""
        from . import metrics as m
        return {"rop": m.rop(result, window),
                "p_over_d": self.mean_force(value) / value("D"),
                "slip_episodes": int(m.event_times(result, "medium.plug", "yield",
                                                   window).size),
                "peak_medium_force": m.peak(result, "medium.spring.F", window)}

    def default_t_end(self, value) -> float:
        """A run long enough to show the scene [s]: ten periods."""
        return 10.0 / value("f")

    def excitation_force(self, value) -> float:
        """The largest medium force the excitation alone produces, roughly [N]."""
        return 0.0

    def motion_scales(self, value) -> dict:
        """The bit's displacement from the force that moves it (thrust or excitation,
        else the threshold D) over k3; its velocity that times omega_n; forces that
        force.  Tiny blows get tolerances as tiny as their motion (I = 1e-6 N s moves
        the bit by 1.4e-10 m: a fixed atol of 1e-10 m missed most of its contacts)."""
        force = max(value("W"), self.excitation_force(value)) or value("D")
        x = force / value("k3")
        omega = 2 * math.pi * natural_frequency(value)
        return {"m": x, "m/s": omega * x, "N": force}

    def highest_frequency(self, value, t_end) -> float:
        """Fastest time scale of the run [Hz] (for the solver's largest step)."""
        return max(natural_frequency(value), value("f"))

    def output_times(self, value, t_end):
        """Output instants; ``None``: every solver step."""
        return None


class ImpulsePenetration(Penetration):
    """Impulses ``I`` at ``t = n / f``, n = 1, 2, ... (the paper's Eq. 1)."""

    excitation = "impulse"
    I = vl.Parameter(600.0, "N s", "impulse per blow (300 kN over 2 ms)",  # noqa: E741
                     min=0.0, max=1e9)
    f = vl.Parameter(10.0, "Hz", "blow frequency", min=0.0, min_open=True, max=1e5)

    def source(self):
        return vl.ImpulseTrain("blows", I=self.I, T=1 / self.f)

    def mean_force(self, value, result=None, window=None):
        return value("I") * value("f")

    def excitation_force(self, value):
        """A blow I on the bit resting on the medium: peak force about I omega_n."""
        return value("I") * 2 * math.pi * natural_frequency(value)


class PulsePenetration(Penetration):
    """Rectangular pulses ``F0`` lasting ``tau``, starting at ``t = n / f``."""

    excitation = "pulse"
    F0 = vl.Parameter(3e5, "N", "pulse force", min=0.0, max=1e12)
    tau = vl.Parameter(0.002, "s", "pulse duration", min=0.0, min_open=True)
    f = vl.Parameter(10.0, "Hz", "pulse frequency", min=0.0, min_open=True, max=1e5)

    def source(self):
        return vl.PulseTrain("pulses", F0=self.F0, tau=self.tau, T=1 / self.f)

    def mean_force(self, value, result=None, window=None):
        return value("F0") * value("tau") * value("f")

    def excitation_force(self, value):
        """A pulse F0 of width tau: an impulse F0 tau when short, up to 2 F0 when long."""
        omega = 2 * math.pi * natural_frequency(value)
        return value("F0") * min(2.0, omega * value("tau"))


class HarmonicPenetration(Penetration):
    """Common defaults of the harmonic excitations (sine and sweep).

    The paper gives no numbers for its sweep; ours: a lightly damped medium
    (``zeta = 0.1``, a clear resonance) and a thrust ``W`` larger than the
    dynamic force at resonance, ``F0 / (2 zeta)``, so that the bit stays on the
    medium.  The medium force ``W + F0 A(f)`` (``A`` the amplification of the
    linear oscillator) then reaches ``D`` only near the resonance.
    """

    zeta = vl.Parameter(0.1, "1", "damping ratio, c3 = 2 zeta sqrt(k3 m1)", min=0.0,
                        max=1e3)
    W = vl.Parameter(6.5e4, "N", "static thrust into the rock (keeps the bit on the medium)",
                     min=0.0, max=1e12)
    F0 = vl.Parameter(1e4, "N", "force amplitude", min=0.0, max=1e12)


def _harmonic_force(self, value):
    """A harmonic force F0: up to F0 / (2 zeta) at resonance (at most 10 F0)."""
    return value("F0") * min(10.0, max(1.0, 1.0 / (2 * value("zeta") + 1e-300)))


HarmonicPenetration.excitation_force = _harmonic_force


class SweepPenetration(HarmonicPenetration):
    """Swept sine ``F0 sin(2 pi (f0 t + rate t^2 / 2))`` on a static thrust ``W``."""

    excitation = "sweep"
    f0 = vl.Parameter(20.0, "Hz", "frequency at t = 0", min=0.0, max=1e5)
    rate = vl.Parameter(1.0, "Hz/s", "sweep rate (paper: 0.25, 0.5, 1)",
                        min=0.0, min_open=True, max=1e6)

    def source(self):
        return vl.SweptSine("sweep", F0=self.F0, f0=self.f0, rate=self.rate)

    def default_t_end(self, value):
        """Up to twice the natural frequency sqrt(k3/m1) / 2 pi (at least 1 s)."""
        return max(1.0, (2 * natural_frequency(value) - value("f0")) / value("rate"))

    def highest_frequency(self, value, t_end):
        return max(natural_frequency(value), value("f0") + value("rate") * t_end)

    def output_times(self, value, t_end, per_cycle=16):
        """Output instants at fixed phases of the sweep, ``per_cycle`` per cycle.

        A long sweep takes millions of steps; these samples are enough for the
        amplitude of every cycle (:func:`~vibrolib.scenes.metrics.cycle_amplitudes`).
        """
        f0, rate = value("f0"), value("rate")
        cycles = f0 * t_end + rate * t_end ** 2 / 2
        if cycles * per_cycle > MAX_SAMPLES:
            # refuse before allocating: t_end = 1e5 s at 1 Hz/s would be 8e10 samples
            room = MAX_SAMPLES / per_cycle
            longest = 2 * room / (f0 + math.sqrt(f0 ** 2 + 2 * rate * room))
            raise vl.ParameterError(
                f"sweep: t_end = {t_end:g} s would store {cycles * per_cycle:.3g} output "
                f"samples ({per_cycle} per cycle, {cycles:.3g} cycles from {f0:g} Hz at "
                f"{rate:g} Hz/s); the limit is {MAX_SAMPLES:.0e}: valid t_end <= "
                f"{longest:.4g} s, or a faster rate")
        phase = np.arange(int(cycles * per_cycle) + 1) / per_cycle
        # f0 t + rate t^2 / 2 = phase, solved without cancellation
        times = 2 * phase / (f0 + np.sqrt(f0 ** 2 + 2 * rate * phase))
        return times[times <= t_end]


MAX_SAMPLES = 4_000_000
"""Most output instants a sweep stores (16 per cycle; about 0.6 GB of states)."""


class SinePenetration(HarmonicPenetration):
    """Harmonic force ``F0 sin(2 pi f t)`` on a static thrust ``W``."""

    excitation = "sine"
    f = vl.Parameter(15.0, "Hz", "frequency", min=0.0, min_open=True, max=1e5)

    def source(self):
        return vl.Sine("sine", F0=self.F0, f=self.f)


def natural_frequency(value) -> float:
    """``sqrt(k3 / m1) / 2 pi`` [Hz]: the bit on the medium with the plug stuck."""
    return math.sqrt(value("k3") / value("m1")) / (2 * math.pi)


EXCITATIONS = {cls.excitation: cls for cls in
               (ImpulsePenetration, PulsePenetration, SweepPenetration, SinePenetration)}


def penetration(excitation: str = "impulse", **params) -> vl.Model:
    """Scene A, assembled: a bit on a Prandtl medium under an excitation.

    Parameters
    ----------
    excitation : {"impulse", "pulse", "sweep", "sine"}
        The force on the bit.
    **params
        Defaults for any of the scene's parameters (they stay run-time inputs:
        ``vl.simulate(model, ..., params={"k3": 2e6})`` needs no re-assembly).
        Common: ``m1`` [kg] = 10, ``k3`` [N/m] = 5e6, ``D`` [N] = 1e5,
        ``zeta`` [-] = 0.5, ``W`` [N] = 0.
        impulse: ``I`` [N s] = 600, ``f`` [Hz] = 10.
        pulse: ``F0`` [N] = 3e5, ``tau`` [s] = 0.002, ``f`` [Hz] = 10.
        sweep: ``F0`` [N] = 1e4, ``f0`` [Hz] = 20, ``rate`` [Hz/s] = 1.
        sine: ``F0`` [N] = 1e4, ``f`` [Hz] = 15.
        (sweep and sine: ``zeta`` = 0.1 and ``W`` = 6.5e4 by default.)

    Returns
    -------
    Model
        ``model.system`` is the :class:`Penetration` network; simulate from
        ``init=model.system.initial_values(params)`` (rest, static equilibrium).
    """
    if excitation not in EXCITATIONS:
        raise vl.ParameterError(f"penetration: excitation = {excitation!r} is not valid; "
                                "choose one of " + ", ".join(EXCITATIONS))
    return vl.assemble(EXCITATIONS[excitation]("penetration", **params))
