"""Independent reference of scene B, the self-excited drill (no vibrolib inside).

SCENES.md's "Scene B" written out by hand as an ODE with switches, integrated
by scipy's DOP853 with its event location (Brent's method on the dense
output).  Unknowns: the bit on x (``x``, ``vx``), the striker (``z``, ``vz``)
and, coupled, the bit on z (``b``, ``vb``) and the plug ``p`` (x4)::

    drive       d = v t
    lever       z - h = lam (y - d)         y: the lever's (massless) input end
    housing     h = 0 (rigid) or h = p (coupled: it follows the plug)
    bit_x       m1 vx' = -k1 (x - d) + k2 (y - x) - f_fr
    striker     m2 vz' = -k2 (y - x) / lam - c2 (vz - h') - F
    bit_z       m1 vb' = F + W - N - c3 vb,   c3 = 2 zeta sqrt(k3 m1)   (coupled)

The force the secondary spring puts on the lever's input, ``-k2 (y - x)``,
reaches the striker divided by ``lam`` (a massless lever stores no power).

Switches, each with its own modes (the same laws as the scene's components):

* friction: ``stuck`` (``vx = 0``; the force is what holds the bit,
  ``f_fr = -k1 (x - d) + k2 (y - x)``) until ``|f_fr|`` reaches ``Fs``;
  ``slip`` with ``f_fr = sign(vx) (Fk + (Fs - Fk) exp(-|vx| / v_s))`` until
  ``vx`` returns to 0.
* contact ("max" law), ``delta = z - b - g``: ``open`` (F = 0) until
  ``delta`` rises through 0; ``closed``, ``F = k_c delta + c_c delta'``, until
  ``delta`` falls to 0 (``open``) or the force falls to 0 (``releasing``, F = 0,
  back to ``closed`` if the force rises again).
* medium (coupled): a spring ``k3`` that only pushes, ``N = k3 (b - p)`` while
  ``b > p``; the plug ``stuck`` (``p' = 0``) until ``N`` reaches ``D``, then
  ``slipping`` (``N = D``, ``p' = vb``) until ``vb`` falls to 0.

It shares no code with vibrolib: the mode logic, the lever kinematics and the
force balance are all written here, from SCENES.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

# SCENES.md, scene B: the fixed values and the set tuned for 10 Hz (SI units)
FIXED = {"m1": 1.0, "m2": 0.16, "lam": 1.0, "Fs": 20.0, "Fk": 15.0}
TUNED_10HZ = {"k1": 4457.95, "k2": 1114.49, "c2": 0.5341, "v": 0.126255, "v_s": 0.042085,
              "g": 0.2125e-3, "k_c": 1.41151e6, "c_c": 190.09}
# SCENES.md's table per target frequency (k1, k2, c2, v, v_s, g [mm], k_c, c_c)
TABLE = {
    5.0: (1114.49, 278.62, 0.2671, 0.25251, 0.08417, 0.8502, 3.5288e5, 95.05),
    10.0: (4457.95, 1114.49, 0.5341, 0.126255, 0.042085, 0.2125, 1.41151e6, 190.09),
    15.0: (10030.4, 2507.60, 0.8012, 0.08417, 0.028057, 0.09446, 3.17591e6, 285.14),
}
TABLE_NAMES = ("k1", "k2", "c2", "v", "v_s", "g", "k_c", "c_c")
# SCENES.md's scaling from 10 Hz to f = 10 a: stiffness a^2, damping a, velocity 1/a,
# length 1/a^2
EXPONENT = {"k1": 2, "k2": 2, "k_c": 2, "c2": 1, "c_c": 1, "v": -1, "v_s": -1, "g": -2}
# the coupled medium of vibrolib.scenes.self_excited (its docstring says why)
MEDIUM = {"k3": 3e6, "zeta": 0.5, "D": 40.0, "W": 20.0}

RTOL, ATOL = 1e-12, 1e-16


def parameters(f=10.0, coupled=True, **overrides) -> dict:
    """Scene B's parameters at target frequency ``f`` [Hz], from SCENES.md's rule."""
    a = f / 10.0
    values = {**FIXED, **{n: v * a ** EXPONENT[n] for n, v in TUNED_10HZ.items()}}
    if coupled:
        values.update(MEDIUM)
    values.update(overrides)
    return values


@dataclass
class Event:
    t: float
    component: str      # "friction", "contact", "medium.plug", "medium.spring"
    guard: str          # vibrolib's guard names: touch, release, breakaway, yield, ...


@dataclass
class Segment:
    t0: float
    t1: float
    sol: object         # solve_ivp's dense output on [t0, t1]
    modes: dict


@dataclass
class SceneB:
    """Event-driven reference of scene B; ``solve(t_end)`` fills the log.

    Parameters: a dict as :func:`parameters` returns (``k3`` present means the
    coupled variant).
    """

    p: dict
    rtol: float = RTOL
    atol: float = ATOL
    events: list = field(default_factory=list)
    segments: list = field(default_factory=list)

    def __post_init__(self):
        self.coupled = "k3" in self.p
        q = self.p
        self.c3 = 2 * q["zeta"] * math.sqrt(q["k3"] * q["m1"]) if self.coupled else 0.0

    # ------------------------------------------------------------------ the forces
    def kinematics(self, t, s, modes):
        """``(d, h, h', y)``: drive, housing position and velocity, lever input."""
        q = self.p
        x, vx, z, vz, b, vb, p = s
        d = q["v"] * t
        h = p if self.coupled else 0.0
        dh = vb if (self.coupled and modes["plug"] == "slipping") else 0.0
        y = d + (z - h) / q["lam"]
        return d, h, dh, y

    def held_force(self, t, s, modes):
        """Friction force that keeps the bit on x at rest (the stuck mode's)."""
        q = self.p
        x = s[0]
        d, _, _, y = self.kinematics(t, s, modes)
        return -q["k1"] * (x - d) + q["k2"] * (y - x)

    def contact_law(self, s):
        """``k_c delta + c_c delta'`` and ``delta``."""
        q = self.p
        delta = s[2] - s[4] - q["g"]
        return q["k_c"] * delta + q["c_c"] * (s[3] - s[5]), delta

    def contact_force(self, s, modes):
        return self.contact_law(s)[0] if modes["contact"] == "closed" else 0.0

    def medium_force(self, s, modes):
        q = self.p
        if not self.coupled or modes["medium"] == "open":
            return 0.0
        if modes["plug"] == "slipping":
            return q["D"]
        return q["k3"] * (s[4] - s[6])

    def rhs(self, t, s, modes):
        q = self.p
        x, vx, z, vz, b, vb, p = s
        d, h, dh, y = self.kinematics(t, s, modes)
        F = self.contact_force(s, modes)
        if modes["friction"] == "stuck":
            ax = 0.0
        else:
            sign = 1.0 if modes["friction"] == "slip_pos" else -1.0
            f_fr = sign * (q["Fk"] + (q["Fs"] - q["Fk"]) * math.exp(-abs(vx) / q["v_s"]))
            ax = (-q["k1"] * (x - d) + q["k2"] * (y - x) - f_fr) / q["m1"]
        az = (-q["k2"] * (y - x) / q["lam"] - q["c2"] * (vz - dh) - F) / q["m2"]
        if self.coupled:
            ab = (F + q["W"] - self.medium_force(s, modes) - self.c3 * vb) / q["m1"]
            dp = vb if modes["plug"] == "slipping" else 0.0
        else:
            ab = dp = 0.0
        dx = 0.0 if modes["friction"] == "stuck" else vx
        return [dx, ax, vz, az, vb if self.coupled else 0.0, ab, dp]

    # ------------------------------------------------------------------ the guards
    def guards(self, modes):
        """``[(component, guard, function, direction, target mode)]`` of the modes."""
        q = self.p
        out = []
        fr = modes["friction"]
        if fr == "stuck":
            out += [("friction", "breakaway", lambda t, s: self.held_force(t, s, modes) - q["Fs"],
                     1, "slip_pos"),
                    ("friction", "breakaway_neg",
                     lambda t, s: self.held_force(t, s, modes) + q["Fs"], -1, "slip_neg")]
        else:
            out.append(("friction", "stop", lambda t, s: s[1],
                        -1 if fr == "slip_pos" else 1, "stuck"))
        ct = modes["contact"]
        law = lambda t, s: self.contact_law(s)[0]           # noqa: E731
        delta = lambda t, s: self.contact_law(s)[1]         # noqa: E731
        if ct == "open":
            out.append(("contact", "touch", delta, 1, "closed"))
        else:
            out.append(("contact", "separate", delta, -1, "open"))
            out.append(("contact", "release", law, -1, "releasing") if ct == "closed"
                       else ("contact", "reload", law, 1, "closed"))
        if self.coupled:
            gap = lambda t, s: s[4] - s[6]                  # noqa: E731
            if modes["medium"] == "closed":
                out.append(("medium.spring", "separate", gap, -1, "open"))
                if modes["plug"] == "stuck":
                    out.append(("medium.plug", "yield",
                                lambda t, s: q["k3"] * (s[4] - s[6]) - q["D"], 1, "slipping"))
            else:
                out.append(("medium.spring", "touch", gap, 1, "closed"))
            if modes["plug"] == "slipping":
                out.append(("medium.plug", "arrest", lambda t, s: s[5], -1, "stuck"))
        return out

    def settle(self, t, s, modes):
        """After a switch: a stuck friction or plug that cannot hold slips at once."""
        q = self.p
        if modes["friction"] == "stuck":
            held = self.held_force(t, s, modes)
            if abs(held) > q["Fs"]:
                modes["friction"] = "slip_pos" if held > 0 else "slip_neg"
        if self.coupled and modes["plug"] == "stuck" and modes["medium"] == "closed":
            # N = D with N' = k3 vb = 0 at an arrest: it re-yields only if N'' > 0
            ab = self.rhs(t, s, modes)[5]
            if q["k3"] * (s[4] - s[6]) >= q["D"] * (1 - 1e-12) and ab > 0:
                modes["plug"] = "slipping"
        return modes

    # ------------------------------------------------------------------ the run
    def initial(self):
        q = self.p
        s = np.zeros(7)
        if self.coupled:
            s[4] = min(q["W"], q["D"]) / q["k3"]      # the bit at rest on the medium
        modes = {"friction": "stuck", "contact": "open", "plug": "stuck",
                 "medium": "closed" if self.coupled else "open"}
        return s, modes

    def solve(self, t_end, max_events=100000):
        t, (s, modes) = 0.0, self.initial()
        while t < t_end and len(self.events) < max_events:
            guards = self.guards(modes)
            funcs = []
            for _, _, fn, direction, _ in guards:
                fn = (lambda f: lambda tt, ss: f(tt, ss))(fn)
                fn.terminal, fn.direction = True, direction
                funcs.append(fn)
            frozen = dict(modes)
            sol = solve_ivp(lambda tt, ss: self.rhs(tt, ss, frozen), (t, t_end), s,
                            method="DOP853", rtol=self.rtol, atol=self.atol, events=funcs,
                            dense_output=True)
            if sol.status < 0:
                raise RuntimeError(f"scene B reference failed at t = {t}: {sol.message}")
            self.segments.append(Segment(t, sol.t[-1], sol.sol, frozen))
            t, s = sol.t[-1], sol.y[:, -1].copy()
            if sol.status == 0:
                break
            fired = [k for k, te in enumerate(sol.t_events) if te.size]
            k = min(fired, key=lambda j: sol.t_events[j][0])
            component, guard, _, _, target = guards[k]
            self.events.append(Event(t, component, guard))
            key = {"friction": "friction", "contact": "contact", "medium.plug": "plug",
                   "medium.spring": "medium"}[component]
            modes = dict(modes)
            modes[key] = target
            if key == "plug" and target == "stuck":
                s[6] = s[4] - self.p["D"] / self.p["k3"]   # exactly on N = D
            modes = self.settle(t, s, modes)
        self.t_end = t
        return self

    # ------------------------------------------------------------------ what tests read
    def event_times(self, component, guard, window=None):
        t1, t2 = window or (0.0, self.t_end)
        return np.array([e.t for e in self.events
                         if e.component == component and e.guard == guard and t1 <= e.t <= t2])

    def segment(self, t):
        for seg in self.segments:
            if seg.t0 <= t <= seg.t1:
                return seg
        raise ValueError(f"t = {t} is outside the reference run [0, {self.t_end}]")

    def state(self, t):
        """``[x, vx, z, vz, b, vb, p]`` at ``t`` [SI]."""
        return self.segment(t).sol(t)

    def states(self, times):
        """The state at each of ``times`` (sorted) as a ``(7, n)`` array; at a switching
        instant the state after it."""
        times = np.asarray(times, float)
        out = np.empty((7, times.size))
        starts = np.array([seg.t0 for seg in self.segments])
        which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
        for k in np.unique(which):
            sel = which == k
            out[:, sel] = self.segments[k].sol(times[sel])
        return out

    def contact_forces(self, times):
        """Contact force [N] at each of ``times`` (sorted; after a switch at its instant)."""
        times = np.asarray(times, float)
        s = self.states(times)
        starts = np.array([seg.t0 for seg in self.segments])
        which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
        closed = np.array([seg.modes["contact"] == "closed" for seg in self.segments])[which]
        law = self.p["k_c"] * (s[2] - s[4] - self.p["g"]) + self.p["c_c"] * (s[3] - s[5])
        return np.where(closed, law, 0.0)

    def plug(self, t):
        """Plug position x4 [m] at ``t``."""
        return float(self.state(t)[6])

    def rop(self, window=None):
        """Mean plug velocity [m/s] over the window (default: the second half)."""
        t1, t2 = window or (self.t_end / 2, self.t_end)
        return (self.plug(t2) - self.plug(t1)) / (t2 - t1)

    def peak_contact_forces(self, window=None):
        """``(times, peaks)``: the largest contact force [N] of each impact, touch to
        release (a plug yield splits an impact into several segments)."""
        t1, t2 = window or (0.0, self.t_end)
        touches = self.event_times("contact", "touch", (t1, t2))
        times, peaks = [], []
        ends = np.r_[self.event_times("contact", "touch")[1:], np.inf]
        for a in touches:
            b = ends[np.searchsorted(ends, a, side="right")]      # the next touch
            best_t, best_f = a, 0.0
            for seg in self.segments:
                if seg.modes["contact"] != "closed" or seg.t1 <= seg.t0 or not a <= seg.t0 < b:
                    continue
                F = lambda t, sol=seg.sol: self.contact_law(sol(t))[0]   # noqa: E731
                grid = np.linspace(seg.t0, seg.t1, 401)
                k = int(np.argmax([F(t) for t in grid]))
                lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
                found = minimize_scalar(lambda t: -F(t), bounds=(lo, hi), method="bounded",
                                        options={"xatol": 1e-14})
                if -found.fun > best_f:
                    best_t, best_f = found.x, -found.fun
            times.append(best_t)
            peaks.append(best_f)
        return np.array(times), np.array(peaks)

def solve(t_end, f=10.0, coupled=True, **overrides) -> SceneB:
    """Scene B at target frequency ``f`` [Hz] from rest, integrated to ``t_end`` [s]."""
    if not overrides:
        return _solve_default(float(t_end), float(f), bool(coupled))
    return SceneB(parameters(f, coupled, **overrides)).solve(t_end)


@functools.lru_cache(maxsize=None)
def _solve_default(t_end, f, coupled):
    # several test modules compare with the same runs: solve each once per session
    return SceneB(parameters(f, coupled)).solve(t_end)
