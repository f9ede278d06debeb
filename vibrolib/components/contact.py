"""KelvinVoigtContact: unilateral spring parallel to a dashpot, with a gap."""

from __future__ import annotations

from .base import FALLING, RISING, Guard, Mode, Option, Parameter, Variable
from .ports import PartialCompliantWithVelocity


class KelvinVoigtContact(PartialCompliantWithVelocity):
    """Impact contact between ``flange_a`` (the hitting body) and ``flange_b``.

    The penetration is ``delta = flange_a.s - flange_b.s - g`` [m]; the contact
    force ``F`` [N] (compression positive) pushes ``flange_b`` in +x and
    ``flange_a`` in -x, and acts only while ``delta > 0``.

    Laws (option ``law``)
    ---------------------
    ``"elastogap"`` (default; Modelica's ElastoGap)
        ``F = k delta + c delta'`` with the damper force clamped to
        ``|c delta'| <= k delta``: the force never pulls and is continuous at
        first contact.  Modes ``open``, ``closed``, ``clamped`` (``F = 2 k
        delta``, fast compression) and ``releasing`` (``F = 0`` while the bodies
        part faster than the spring recovers).
    ``"max"``
        ``F = max(0, k delta + c delta')`` while ``delta > 0``: never pulls, but
        jumps to ``c delta'`` at first contact.  Modes ``open``, ``closed``,
        ``releasing``.
    ``"linear"``
        ``F = k delta + c delta'`` while ``delta > 0`` (may pull just before
        separation; the classical linear contact with restitution
        ``exp(-zeta pi / sqrt(1 - zeta^2))``).  Modes ``open``, ``closed``.

    Parameters
    ----------
    k : float
        Contact stiffness [N/m], k > 0.
    c : float
        Contact damping [N s/m], c >= 0.
    g : float
        Gap at ``flange_a.s - flange_b.s = 0`` [m], any finite value.  ``g < 0``
        is a preloaded contact: at ``flange_a.s = flange_b.s`` the contact is
        already compressed by ``-g`` and pushes with ``-k g``.  Modelica's
        ElastoGap (contact while ``s_rel < s_rel0``, ``s_rel = flange_b.s -
        flange_a.s``, stiffness ``c``, damping ``d``) is this contact with
        ``g = -s_rel0``, ``k = c``, ``c = d`` and ``law="elastogap"``.
    """

    modelica_hint = ("Modelica's ElastoGap(c, d, s_rel0) is "
                     "KelvinVoigtContact(k=c, c=d, g=-s_rel0) here")

    k = Parameter(1e6, "N/m", "contact stiffness", min=0.0, min_open=True,
                  law=True)
    c = Parameter(0.0, "N s/m", "contact damping", min=0.0, law=True)
    g = Parameter(0.0, "m", "gap (negative: preload)")
    law = Option("elastogap", "force law", choices=("elastogap", "max", "linear"))
    delta = Variable("m", "penetration flange_a.s - flange_b.s - g")
    F = Variable("N", "contact force, compression positive")

    def equations(self):
        return [self.delta + self.s_rel + self.g, self.F + self.f]

    def modes(self):
        k, c = self.k, self.c
        delta, rate = self.delta, -self.v_rel        # rate = der(delta)
        elastic, viscous = k * delta, c * rate
        open_ = Mode([self.F], [Guard("touch", delta, RISING, "closed")])
        separate = Guard("separate", delta, FALLING, "open")
        if self.law == "linear":
            return {"open": open_,
                    "closed": Mode([self.F - elastic - viscous], [separate])}
        if self.law == "max":
            return {
                "open": open_,
                "closed": Mode([self.F - elastic - viscous],
                               [separate, Guard("release", elastic + viscous, FALLING,
                                                "releasing")]),
                "releasing": Mode([self.F],
                                  [separate, Guard("reload", elastic + viscous, RISING,
                                                   "closed")]),
            }
        return {
            "open": open_,
            "closed": Mode([self.F - elastic - viscous],
                           [separate,
                            Guard("clamp", viscous - elastic, RISING, "clamped"),
                            Guard("release", elastic + viscous, FALLING, "releasing")]),
            "clamped": Mode([self.F - 2 * elastic],
                            [separate, Guard("unclamp", viscous - elastic, FALLING, "closed")]),
            "releasing": Mode([self.F],
                              [separate, Guard("reload", elastic + viscous, RISING,
                                               "closed")]),
        }

    def initial_mode(self, value):
        return "closed" if value(self.delta) > 0 else "open"
