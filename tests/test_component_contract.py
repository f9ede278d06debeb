"""What base.Component promises to a new component: the default mode, the hint slot,
and the structured origins the assembly stages read instead of label text."""

import pytest

import vibrolib as vl
from vibrolib import RISING, Guard, Mode

from networks import build


class Brake(vl.PartialOneFlange):
    """Two modes: ``free`` (no force) and ``held`` (the flange's force is F0 against
    +x), listed in that order; ``default_mode`` picks the second."""

    F0 = vl.Parameter(2.0, "N", "holding force")
    default_mode = "held"

    def modes(self):
        return {"free": Mode([self.flange.f], [Guard("grab", self.flange.s - 1.0, RISING,
                                                     "held")]),
                "held": Mode([self.flange.f - self.F0], [])}


def test_default_mode_is_the_declared_one_not_the_first_key():
    """m a = -F0 with the brake held from t = 0: x = v0 t - F0 t^2 / (2 m)."""
    bit, brake = vl.Mass("bit", m=1.0), Brake("brake")
    assert brake.default_mode_name() == "held" and brake.initial_mode(None) == "held"
    model = build([bit, brake], [vl.connect(bit.flange_a, brake.flange)])
    res = vl.simulate(model, 0.5, init={"bit.v": 1.0}, rtol=1e-10, atol=1e-12)
    assert res.modes_at_end()["brake"] == "held"
    assert res.final("bit.s") == pytest.approx(0.5 - 2.0 * 0.25 / 2, rel=1e-9)


def test_default_mode_falls_back_to_the_first_key():
    class Loose(Brake):
        default_mode = None
    assert Loose("brake").default_mode_name() == "free"


def test_unknown_default_mode_is_an_error_naming_the_component():
    class Typo(Brake):
        default_mode = "hold"
    with pytest.raises(vl.ParameterError, match=r"Typo 'brake': default_mode = 'hold' is "
                                                r"not one of its modes: free, held"):
        Typo("brake").initial_mode(None)


def test_components_without_a_hint_declare_none():
    assert vl.Spring("spring").singular_hint is None
    assert "compliant element" in vl.DryFriction("friction").singular_hint("stuck")


def test_origins_say_what_built_each_equation():
    """kind and flange, not label text: a free flange, a connection, a mode equation."""
    bit, brake = vl.Mass("bit"), Brake("brake")
    model = build([bit, brake], [vl.connect(bit.flange_a, brake.flange)])
    flat = model.flat
    origins = [o for eq in flat.static for o in eq.origins]
    free = [o for o in origins if o.kind == "unconnected"]
    assert [o.flange.path for o in free] == ["bit.flange_b"]
    assert {o.kind for o in origins} == {"equation", "unconnected", "connection"}
    modal = [o for eq in flat.mode_equations({brake: "held"}) for o in eq.origins
             if o.kind == "mode"]
    assert [o.component for o in modal] == [brake]
