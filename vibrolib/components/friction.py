"""DryFriction: stick-slip friction between two flanges."""

from __future__ import annotations

import sympy as sp

from ..errors import ParameterError
from .base import FALLING, RISING, Guard, Mode, Option, Parameter, Variable, der
from .ports import PartialTwoFlanges


class DryFriction(PartialTwoFlanges):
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
    law = Option("exponential", "sliding force law",
                 choices=("exponential", "coulomb", "table"))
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

    def __init__(self, name: str, table=None, **values):
        self.table = None if table is None else self._check_table(name, table)
        super().__init__(name, **values)
        if (self.law == "table") != (self.table is not None):
            raise ParameterError(f"{self.describe()}: a table of (speed, force) points goes "
                                 "with law='table' and only with it; give both or neither")

    @staticmethod
    def _check_table(name, table):
        import numpy as np
        try:
            arr = np.asarray(table, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2 \
                or not np.all(np.isfinite(arr)):
            raise ParameterError(f"DryFriction '{name}': table must be a list of at least two "
                                 f"finite (speed, force) points, got {table!r}")
        if arr[0, 0] != 0 or not np.all(np.diff(arr[:, 0]) > 0) or np.any(arr[:, 1] < 0):
            raise ParameterError(f"DryFriction '{name}': table speeds must start at 0 and "
                                 "increase strictly, and its forces must be >= 0 [m/s, N]")
        return arr

    def law_parameters(self):
        if self.law == "table":
            return ["Fs"]
        needed = ["Fs", "Fk"]
        return needed + ["v_s"] if self.law == "exponential" else needed

    def validate(self, value):
        if self.law == "table":
            if self.table is not None and self.table[0, 1] > value("Fs"):
                raise ParameterError(
                    f"{self.describe()}: parameter Fs = {value('Fs'):g} N is below the "
                    f"table's force at zero speed, {self.table[0, 1]:g} N; the breakaway "
                    "force must be >= it")
            return
        if value("Fk") > value("Fs"):
            raise ParameterError(f"{self.describe()}: parameter Fk = {value('Fk'):g} N exceeds "
                                 f"Fs = {value('Fs'):g} N; the kinetic force must be <= the "
                                 "static force")

    def sliding_force(self, speed):
        """``Fkin(|v|)`` as an expression of the speed ``|v|``."""
        if self.law == "coulomb":
            return self.Fk + 0 * speed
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
        return self.Fk + (self.Fs - self.Fk) * sp.exp(-speed / self.v_s)

    def equations(self):
        return [self.s - (self.flange_a.s - self.flange_b.s), self.v - der(self.s),
                self.flange_a.f - self.f, self.flange_b.f + self.f]

    def modes(self):
        return {
            "stuck": Mode([der(self.v)],
                          [Guard("breakaway", self.f - self.Fs, RISING, "slip_pos"),
                           Guard("breakaway_neg", self.f + self.Fs, FALLING, "slip_neg")]),
            "slip_pos": Mode([self.f - self.sliding_force(self.v)],
                             [Guard("stop", self.v, FALLING, "stuck")]),
            "slip_neg": Mode([self.f + self.sliding_force(-self.v)],
                             [Guard("stop", self.v, RISING, "stuck")]),
        }

    def initial_mode(self, value):
        v = value(self.v)
        if v > 0:
            return "slip_pos"
        if v < 0:
            return "slip_neg"
        return "stuck"

    def singular_hint(self, mode):
        return ("a prescribed motion drives the friction element directly: the network "
                "is singular when it sticks (its force is undetermined); put a compliant "
                "element (Spring) between the drive and the friction element")
