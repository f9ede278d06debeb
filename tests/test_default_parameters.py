"""Law parameters without silent defaults: a component whose law needs a stiffness,
damping, mass or threshold warns once (DefaultParameterWarning) naming the component,
the parameter, the default and its unit when that parameter is left out; a Modelica
user's SpringDamper(c=111) is told that the stiffness was defaulted and how the names
map."""

import warnings

import pytest

import vibrolib as vl

pytestmark = pytest.mark.filterwarnings("error::vibrolib.DefaultParameterWarning")


def caught(make):
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        make()
    return [w for w in record if issubclass(w.category, vl.DefaultParameterWarning)]


def test_spring_damper_with_modelica_c_warns_that_k_was_defaulted():
    record = caught(lambda: vl.SpringDamper("sd", c=111.0))
    assert len(record) == 1
    text = str(record[0].message)
    assert "SpringDamper 'sd'" in text and "parameter k" in text
    assert "default k = 1 N/m" in text
    assert "Modelica's SpringDamper(c=stiffness, d=damping) is SpringDamper(k=..., c=...)" \
        in text
    assert record[0].filename == __file__       # points at the user's line


def test_modelica_d_is_an_unknown_parameter_with_the_mapping():
    with pytest.raises(vl.ParameterError, match=r"unknown parameter 'd'.*Modelica's "
                                                r"SpringDamper\(c=stiffness, d=damping\)"):
        vl.SpringDamper("sd", k=1e3, d=10.0)


@pytest.mark.parametrize("make, names", [
    (lambda: vl.Mass("m"), ["m"]),
    (lambda: vl.Spring("s"), ["k"]),
    (lambda: vl.Dashpot("d"), ["c"]),
    (lambda: vl.SpringDamper("sd"), ["k", "c"]),
    (lambda: vl.KelvinVoigtContact("kv", k=1e6), ["c"]),
    (lambda: vl.Plug("p"), ["D"]),
    (lambda: vl.PrandtlPlug("pp", D=1.0), ["k"]),
    (lambda: vl.DryFriction("f", Fs=2.0, Fk=1.0), ["v_s"]),
    (lambda: vl.DryFriction("f", Fs=2.0, law="coulomb"), ["Fk"]),
])
def test_each_defaulted_law_parameter_warns_once(make, names):
    record = caught(make)
    assert [str(w.message).split("law parameter ")[1].split(" ")[0] for w in record] == names


def test_all_law_parameters_given_no_warning():
    vl.SpringDamper("sd", k=1.0, c=1.0)
    vl.DryFriction("f", Fs=2.0, Fk=1.0, law="coulomb")     # no v_s needed for coulomb
    vl.KelvinVoigtContact("kv", k=1e6, c=0.0)
    vl.PrandtlPlug("pp", k=1e6, D=1.0)                     # its inner parts get expressions


def test_scenes_build_without_the_warning():
    from vibrolib.scenes import penetration, self_excited
    for excitation in ("impulse", "pulse", "sweep", "sine"):
        penetration(excitation)
    for variant in ("rigid", "coupled"):
        self_excited(variant, f=10)
