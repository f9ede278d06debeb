"""DryFriction: stick-slip friction between two flanges."""

from __future__ import annotations

import sympy as sp

from ..errors import ParameterError
from .base import FALLING, RISING, Component, Guard, Mode, Option, Parameter, Variable, der
from .ports import PartialTwoFlanges


class PartialFriction(Component):
    """Stick-slip friction law and modes, shared by the translational
    :class:`DryFriction` and the rotational
    :class:`~vibrolib.components.rotational.RotFriction`.

    A subclass declares its variables and parameters and names them in ``roles``:
    ``x`` (sliding displacement), ``rate`` (its derivative), ``force`` (the
    friction force or torque), ``static``, ``kinetic``, ``scale`` (the law's
    parameters), with ``units`` (force unit, speed unit) for messages.
    """

    roles = dict(x="s", rate="v", force="f", static="Fs", kinetic="Fk", scale="v_s")
    units = ("N", "m/s")
    law = Option("exponential", "sliding force law",
                 choices=("exponential", "coulomb", "table"))

    def _role(self, key):
        return getattr(self, self.roles[key])

    def __init__(self, name: str, table=None, **values):
        self.table = None if table is None else self._check_table(name, table)
        super().__init__(name, **values)
        if (self.law == "table") != (self.table is not None):
            raise ParameterError(f"{self.describe()}: a table of (speed, force) points goes "
                                 "with law='table' and only with it; give both or neither")

    @classmethod
    def _check_table(cls, name, table):
        import numpy as np
        try:
            arr = np.asarray(table, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2 \
                or not np.all(np.isfinite(arr)):
            raise ParameterError(f"{cls.__name__} '{name}': table must be a list of at least "
                                 f"two finite (speed, force) points, got {table!r}")
        if arr[0, 0] != 0 or not np.all(np.diff(arr[:, 0]) > 0) or np.any(arr[:, 1] < 0):
            raise ParameterError(f"{cls.__name__} '{name}': table speeds must start at 0 and "
                                 "increase strictly, and its forces must be >= 0 "
                                 f"[{cls.units[1]}, {cls.units[0]}]")
        return arr

    def law_parameters(self):
        r = self.roles
        if self.law == "table":
            return [r["static"]]
        needed = [r["static"], r["kinetic"]]
        return needed + [r["scale"]] if self.law == "exponential" else needed

    def validate(self, value):
        fs, fk, unit = self.roles["static"], self.roles["kinetic"], self.units[0]
        if self.law == "table":
            if self.table is not None and self.table[0, 1] > value(fs):
                raise ParameterError(
                    f"{self.describe()}: parameter {fs} = {value(fs):g} {unit} is below the "
                    f"table's force at zero speed, {self.table[0, 1]:g} {unit}; the breakaway "
                    "force must be >= it")
            return
        if value(fk) > value(fs):
            raise ParameterError(f"{self.describe()}: parameter {fk} = {value(fk):g} {unit} "
                                 f"exceeds {fs} = {value(fs):g} {unit}; the kinetic force must "
                                 "be <= the static force")

    def sliding_force(self, speed):
        """``Fkin(|v|)`` as an expression of the speed ``|v|``."""
        Fs, Fk = self._role("static"), self._role("kinetic")
        if self.law == "coulomb":
            return Fk + 0 * speed
        if self.law == "table":
            V, F = self.table[:, 0], self.table[:, 1]
            pieces = []
            for i in range(len(V) - 1):
                slope = (F[i + 1] - F[i]) / (V[i + 1] - V[i])
                line = float(F[i]) + float(slope) * (speed - float(V[i]))
                if i == len(V) - 2:
                    pieces.append((line, True))          # linear beyond the last point
                else:
                    pieces.append((line, speed < float(V[i + 1])))
            return sp.Piecewise(*pieces)
        return Fk + (Fs - Fk) * sp.exp(-speed / self._role("scale"))

    def modes(self):
        v, f, Fs = self._role("rate"), self._role("force"), self._role("static")
        return {
            "stuck": Mode([der(v)],
                          [Guard("breakaway", f - Fs, RISING, "slip_pos"),
                           Guard("breakaway_neg", f + Fs, FALLING, "slip_neg")]),
            "slip_pos": Mode([f - self.sliding_force(v)],
                             [Guard("stop", v, FALLING, "stuck")]),
            "slip_neg": Mode([f + self.sliding_force(-v)],
                             [Guard("stop", v, RISING, "stuck")]),
        }

    def initial_mode(self, value):
        v = value(self._role("rate"))
        if v > 0:
            return "slip_pos"
        if v < 0:
            return "slip_neg"
        return "stuck"

    def singular_hint(self, mode):
        return ("a prescribed motion drives the friction element directly: the network "
                "is singular when it sticks (its force is undetermined); put a compliant "
                "element (Spring) between the drive and the friction element")


class DryFriction(PartialFriction, PartialTwoFlanges):
    """Dry friction of a body (``flange_a``) on a support (``flange_b``).

    ``s = flange_a.s - flange_b.s`` [m] is the sliding displacement, ``v`` [m/s]
    its rate and ``f`` [N] the friction force resisting +x sliding
    (``flange_a.f = f``, ``flange_b.f = -f``).

    Modes
    -----
    stuck
        Zero relative *acceleration* (``der(v) = 0``), not zero velocity, so the
        velocity stays a state; the force is whatever holds the body.  Leaves
        when ``f`` reaches ``Fs`` (to ``slip_pos``) or ``-Fs`` (to ``slip_neg``).
    slip_pos, slip_neg
        ``f = +-Fkin(|v|)``; back to ``stuck`` when ``v`` returns to zero (the
        mode fixed point then decides whether it sticks or slips back).

    The sliding force is ``Fkin = Fk`` (``law="coulomb"``), falls with speed,
    ``Fkin = Fk + (Fs - Fk) exp(-|v| / v_s)`` (``law="exponential"``, default), or
    is a table of ``(speed, force)`` points with linear interpolation
    (``law="table"``, ``table=[(0, F0), (v1, F1), ...]``, speeds from 0 strictly
    increasing, forces >= 0, extrapolated linearly beyond the last two points
    as Modelica's tables; ``Fs`` is then the breakaway force, >= F0, and ``Fk``,
    ``v_s`` are unused).  Sticking is the same for every law.

    Parameters
    ----------
    Fs : float
        Static (breakaway) friction force [N], Fs > 0.
    Fk : float
        Kinetic friction force [N], 0 <= Fk <= Fs.
    v_s : float
        Velocity scale of the falling characteristic [m/s], v_s > 0.
    """

    Fs = Parameter(1.0, "N", "static friction force", min=0.0, min_open=True,
                   law=True)
    Fk = Parameter(0.8, "N", "kinetic friction force", min=0.0, law=True)
    v_s = Parameter(0.01, "m/s", "velocity scale of the falling characteristic",
                    min=0.0, min_open=True, law=True)
    s = Variable("m", "sliding displacement flange_a.s - flange_b.s")
    v = Variable("m/s", "sliding velocity der(s)")
    f = Variable("N", "friction force resisting +x sliding")

    @classmethod
    def from_coefficients(cls, name, mu_s, mu_k, normal_force, **values):
        """Friction forces from coefficients and a normal force [N]: Fs = mu_s N, Fk = mu_k N."""
        for label, mu in (("mu_s", mu_s), ("mu_k", mu_k), ("normal_force", normal_force)):
            if not (isinstance(mu, (int, float)) and mu > 0):
                raise ParameterError(f"DryFriction '{name}': {label} = {mu!r} must be a "
                                     "positive number")
        return cls(name, Fs=mu_s * normal_force, Fk=mu_k * normal_force, **values)

    def equations(self):
        return [self.s - (self.flange_a.s - self.flange_b.s), self.v - der(self.s),
                self.flange_a.f - self.f, self.flange_b.f + self.f]
