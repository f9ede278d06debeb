"""Plug and PrandtlPlug: the paper's rigid-plastic and elasto-plastic medium.

The plug is the "weightless plug held in the borehole by a permanent force"
(paper, Section 2): it sticks until the force pushing it reaches the threshold
``D``, then slips with that force until its velocity falls back to zero.
"""

from __future__ import annotations

from .base import FALLING, RISING, Guard, Mode, Option, Parameter, Variable, der
from .composite import Composite
from .ports import PartialTwoFlanges, connect


class Plug(PartialTwoFlanges):
    """Rigid-plastic dry-friction slider of threshold ``D``.

    ``flange_a`` is the plug, ``flange_b`` its support (the rock).  ``s`` is the
    plug's slip ``flange_a.s - flange_b.s`` [m], ``v = der(s)`` [m/s], and ``f``
    [N] the force pushing the plug in +x (``flange_a.f = f``,
    ``flange_b.f = -f``).

    Modes
    -----
    stuck
        ``v = 0``; leaves to ``slipping`` when ``f`` rises to ``D`` (and, if
        two-sided, to ``slipping_back`` when ``f`` falls to ``-D``).
    slipping
        ``f = D``; back to ``stuck`` when ``v`` falls to 0.
    slipping_back (two-sided only)
        ``f = -D``; back to ``stuck`` when ``v`` rises to 0.

    Parameters
    ----------
    D : float
        Threshold force [N], D > 0.
    two_sided : bool
        Slip in both directions (default: only in +x, as in the paper).
    """

    D = Parameter(1.0, "N", "threshold force", min=0.0, min_open=True, law=True)
    two_sided = Option(False, "slip in -x as well")
    # priority 1: while stuck the plug's position is a state of its own (der = 0
    # holds it exactly), not rebuilt from the positions around it
    s = Variable("m", "slip flange_a.s - flange_b.s", priority=1)
    v = Variable("m/s", "slip velocity der(s)")
    f = Variable("N", "force pushing the plug in +x")

    def equations(self):
        return [self.s - (self.flange_a.s - self.flange_b.s), self.v - der(self.s),
                self.flange_a.f - self.f, self.flange_b.f + self.f]

    def modes(self):
        stuck = [Guard("yield", self.f - self.D, RISING, "slipping")]
        modes = {
            "stuck": Mode([self.v], stuck),
            "slipping": Mode([self.f - self.D], [Guard("arrest", self.v, FALLING, "stuck")]),
        }
        if self.two_sided:
            stuck.append(Guard("yield_back", self.f + self.D, FALLING, "slipping_back"))
            modes["slipping_back"] = Mode([self.f + self.D],
                                          [Guard("arrest_back", self.v, RISING, "stuck")])
        return modes

    def initial_mode(self, value):
        v = value(self.v)
        if v > 0:
            return "slipping"
        if v < 0 and self.two_sided:
            return "slipping_back"
        return "stuck"

    def singular_hint(self, mode):
        return ("a prescribed motion moves the plug directly: the network is singular "
                "when the plug sticks (the drive moves what the plug holds still); put a "
                "compliant element (Spring) between the drive and the plug")


class PrandtlPlug(Composite):
    """Elasto-plastic medium: a spring ``k`` in series with a :class:`Plug` ``D``.

    The paper's medium (Fig. 2, Eqs. 2-3).  ``flange_a`` is the loaded face
    (the bit), ``flange_b`` the rock.  With ``unilateral=True`` (default) the
    spring only pushes, as in the paper's Eq. 2 (``N = 0`` once the bit leaves
    the medium): it is a :class:`~vibrolib.components.contact.KelvinVoigtContact`
    with no damping and no gap; otherwise a :class:`~vibrolib.components.spring.Spring`.

    Parameters
    ----------
    k : float
        Stiffness of the medium [N/m], k > 0.
    D : float
        Threshold force of the plug [N], D > 0.
    unilateral : bool
        The spring cannot pull (default True).
    two_sided : bool
        The plug slips both ways (default False).

    Inner components: ``spring`` and ``plug`` (``medium.plug.s`` is the plug's
    displacement x4; ``medium.spring`` carries the contact force).
    """

    k = Parameter(1e6, "N/m", "stiffness of the medium", min=0.0, min_open=True,
                  law=True)
    D = Parameter(1e5, "N", "threshold force", min=0.0, min_open=True, law=True)
    unilateral = Option(True, "the spring cannot pull")
    two_sided = Option(False, "the plug slips both ways")

    def build(self):
        from .contact import KelvinVoigtContact
        from .spring import Spring
        if self.unilateral:
            spring = KelvinVoigtContact("spring", k=self.k, c=0.0, g=0.0, law="linear")
        else:
            spring = Spring("spring", k=self.k)
        plug = Plug("plug", D=self.D, two_sided=self.two_sided)
        return ([spring, plug], [connect(spring.flange_b, plug.flange_a)],
                {"flange_a": spring.flange_a, "flange_b": plug.flange_b})
