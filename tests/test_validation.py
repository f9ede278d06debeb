"""A catalogue of bad inputs (issue 5, item 1): each must raise a vibrolib exception.

Every mistake a user can make through the Python API -- a parameter out of
range, NaN or infinite, an unknown name, a wrong connection, a singular or
redundant network, a bad option of ``simulate`` -- must raise a subclass of
:class:`vibrolib.VibrolibError` at the place where it is made (construction,
``connect``, ``assemble`` or the start of ``simulate``), and its message must
name the component, port or parameter at fault and say what would be valid.
Every case is checked with ``pytest.raises(SpecificType, match=...)``, the
culprit's name in the pattern.

Cases are grouped as: parameters at construction, parameters at run time,
names, ports and connections, structure, options of ``simulate``, initial
values, component options and cross-parameter rules.
"""

import math
import re

import numpy as np
import pytest
import sympy as sp

import vibrolib as vl

from networks import both, build, oscillator

# these tests build networks for their errors only; the law parameters they leave at
# their defaults do not matter (tests/test_default_parameters.py checks the warning)
pytestmark = pytest.mark.filterwarnings("ignore::vibrolib.DefaultParameterWarning")

NAN, INF = math.nan, math.inf
re_escape = re.escape


# ----------------------------------------------------------------------------- builders
def every_component_model():
    """A valid network holding one of each component whose parameters are checked
    at run time: bit on a spring-damper, a dashpot, a contact, a friction pad, a
    pulse train and a lever to a second mass."""
    bit, anvil = vl.Mass("bit", m=2.0), vl.Mass("anvil", m=1.0)
    rock, ground_a, ground_b = vl.Fixed("rock"), vl.Fixed("ground_a"), vl.Fixed("ground_b")
    sd = vl.SpringDamper("sd", k=100.0, c=1.0)
    damper = vl.Dashpot("damper", c=0.5)
    contact = vl.KelvinVoigtContact("contact", k=1e4, c=1.0, g=0.5)
    friction = vl.DryFriction("friction", Fs=100.0, Fk=80.0)
    pulse = vl.PulseTrain("pulse", F0=1.0, tau=0.01, T=0.1)
    lever = vl.Lever("lever", lam=2.0)
    spring_b = vl.Spring("spring_b", k=50.0)
    comps = [bit, anvil, rock, ground_a, ground_b, sd, damper, contact, friction, pulse,
             lever, spring_b]
    conns = [vl.connect(rock.flange, sd.flange_a, damper.flange_a, contact.flange_b,
                        friction.flange_b, spring_b.flange_b),
             vl.connect(bit.flange_a, sd.flange_b, damper.flange_b, contact.flange_a,
                        friction.flange_a, pulse.flange),
             vl.connect(bit.flange_b, lever.flange_a),
             vl.connect(lever.flange_b, anvil.flange_a),
             vl.connect(anvil.flange_b, spring_b.flange_a),
             vl.connect(lever.support_a, ground_a.flange),
             vl.connect(lever.support_b, ground_b.flange)]
    return build(comps, conns)


@pytest.fixture(scope="module")
def osc_model():
    return oscillator()


@pytest.fixture(scope="module")
def big_model():
    return every_component_model()


# ============================================================================ parameters
# (component class, name, parameter, bad value, text of the valid range)
OUT_OF_RANGE = [
    (vl.Mass, "bit", "m", 0.0, "> 0"),
    (vl.Mass, "bit", "m", -1.0, "> 0"),
    (vl.Mass, "bit", "m", -1e-300, "> 0"),
    (vl.Spring, "spring", "k", -1.0, ">= 0"),
    (vl.Dashpot, "damper", "c", -0.5, ">= 0"),
    (vl.SpringDamper, "sd", "k", -1.0, ">= 0"),
    (vl.SpringDamper, "sd", "c", -1.0, ">= 0"),
    (vl.KelvinVoigtContact, "contact", "k", 0.0, "> 0"),
    (vl.KelvinVoigtContact, "contact", "c", -1.0, ">= 0"),
    (vl.Plug, "plug", "D", 0.0, "> 0"),
    (vl.Plug, "plug", "D", -5.0, "> 0"),
    (vl.PrandtlPlug, "medium", "k", 0.0, "> 0"),
    (vl.PrandtlPlug, "medium", "D", -1.0, "> 0"),
    (vl.DryFriction, "friction", "Fs", 0.0, "> 0"),
    (vl.DryFriction, "friction", "Fk", -0.1, ">= 0"),
    (vl.DryFriction, "friction", "v_s", 0.0, "> 0"),
    (vl.Sine, "shaker", "f", -1.0, ">= 0"),
    (vl.ImpulseTrain, "blow", "T", 0.0, "> 0"),
    (vl.ImpulseTrain, "blow", "phase", -1.0, ">= 0"),
    (vl.PulseTrain, "pulse", "tau", 0.0, "> 0"),
    (vl.PulseTrain, "pulse", "T", -0.1, "> 0"),
]


@pytest.mark.parametrize("cls, name, param, value, valid", OUT_OF_RANGE,
                         ids=[f"{c.__name__}.{p}={v:g}" for c, _, p, v, _ in OUT_OF_RANGE])
def test_out_of_range_parameter_at_construction(cls, name, param, value, valid):
    """Non-positive masses, negative stiffness and damping, zero thresholds...:
    ParameterError naming the component, the parameter and the valid range."""
    with pytest.raises(vl.ParameterError,
                       match=both(f"{cls.__name__} '{name}'", f"parameter {param}",
                                  f"valid: {valid}")):
        cls(name, **{param: value})


NON_FINITE = [(vl.Mass, "bit", "m"), (vl.Spring, "spring", "k"), (vl.Dashpot, "damper", "c"),
              (vl.SpringDamper, "sd", "s_rel0"), (vl.Fixed, "rock", "s0"),
              (vl.Force, "thrust", "F"), (vl.Sine, "shaker", "F0"),
              (vl.ConstantVelocityDrive, "drive", "v"), (vl.Lever, "lever", "lam"),
              (vl.KelvinVoigtContact, "contact", "g"), (vl.DryFriction, "friction", "Fs"),
              (vl.Plug, "plug", "D"), (vl.ImpulseTrain, "blow", "I")]


@pytest.mark.parametrize("value", [NAN, INF, -INF, np.float64("nan"), sp.oo, sp.nan],
                         ids=["nan", "inf", "-inf", "np.nan", "sympy.oo", "sympy.nan"])
@pytest.mark.parametrize("cls, name, param", NON_FINITE,
                         ids=[f"{c.__name__}.{p}" for c, _, p in NON_FINITE])
def test_non_finite_parameter_at_construction(cls, name, param, value):
    """NaN or infinite values are refused, naming the component and the parameter."""
    with pytest.raises(vl.ParameterError,
                       match=both(f"{cls.__name__} '{name}'", f"parameter {param}",
                                  "not finite")):
        cls(name, **{param: value})


@pytest.mark.parametrize("value", ["heavy", None, [1.0], 1j, sp.zoo, sp.I],
                         ids=["str", "None", "list", "complex", "zoo", "I"])
def test_non_numeric_parameter(value):
    """A value that is not a real number: ParameterError naming it and the parameter."""
    with pytest.raises(vl.ParameterError,
                       match=both("Mass 'bit'", "parameter m", "not a number", "> 0")):
        vl.Mass("bit", m=value)


def test_unbounded_parameter_message_reads_well():
    """A parameter with no bounds (a position) that is NaN: the message says a finite
    number is expected, without a garbled "finite number finite"."""
    with pytest.raises(vl.ParameterError, match=both("Fixed 'rock'", "parameter s0",
                                                      "finite")) as info:
        vl.Fixed("rock", s0=NAN)
    assert "finite number finite" not in str(info.value)


def test_parameter_given_positionally():
    """Spring("spring", 1e6): the value is not named; the error must be a vibrolib
    error that says to give parameters by keyword (not Python's bare TypeError)."""
    with pytest.raises(vl.ParameterError, match=both("Spring 'spring'", "keyword", "k")):
        vl.Spring("spring", 1e6)


@pytest.mark.parametrize("name", ["my bit", "3bit", "", 3, None, "bit.s"])
def test_invalid_component_name(name):
    with pytest.raises(vl.ParameterError, match=both("Mass", "name", "not valid",
                                                      "identifier")):
        vl.Mass(name)


# ----------------------------------------------------------------------------- run time
RUN_TIME = [
    ("bit.m", 0.0, "Mass 'bit'", "parameter m", "> 0"),
    ("bit.m", -2.0, "Mass 'bit'", "parameter m", "> 0"),
    ("bit.m", NAN, "Mass 'bit'", "parameter m", "not finite"),
    ("bit.m", INF, "Mass 'bit'", "parameter m", "not finite"),
    ("sd.k", -1.0, "SpringDamper 'sd'", "parameter k", ">= 0"),
    ("sd.c", -1.0, "SpringDamper 'sd'", "parameter c", ">= 0"),
    ("sd.c", NAN, "SpringDamper 'sd'", "parameter c", "not finite"),
    ("damper.c", -INF, "Dashpot 'damper'", "parameter c", "not finite"),
    ("contact.k", 0.0, "KelvinVoigtContact 'contact'", "parameter k", "> 0"),
    ("friction.Fs", NAN, "DryFriction 'friction'", "parameter Fs", "not finite"),
    ("friction.Fk", 200.0, "DryFriction 'friction'", "Fk = 200", "Fs = 100"),
    ("pulse.tau", 0.5, "PulseTrain 'pulse'", "tau = 0.5", "T = 0.1"),
    ("pulse.T", 0.005, "PulseTrain 'pulse'", "tau = 0.01", "T = 0.005"),
    ("lever.lam", 0.0, "Lever 'lever'", "lam = 0", "nonzero"),
    ("lever.lam", INF, "Lever 'lever'", "parameter lam", "not finite"),
    ("rock.s0", NAN, "Fixed 'rock'", "parameter s0", "not finite"),
    ("bit.m", "heavy", "Mass 'bit'", "parameter m", "not a number"),
    ("bit.m", None, "Mass 'bit'", "parameter m", "not a number"),
]


@pytest.mark.parametrize("name, value, comp, param, valid", RUN_TIME,
                         ids=[f"{n}={v}" for n, v, *_ in RUN_TIME])
def test_bad_parameter_at_run_time(big_model, name, value, comp, param, valid):
    """params={...}: the same checks as at construction, and the cross-parameter
    rules (Fk <= Fs, tau < T, lam != 0) with the run's values."""
    with pytest.raises(vl.ParameterError, match=both(comp, param, valid)):
        vl.simulate(big_model, 0.01, params={name: value})


def test_run_time_values_are_checked_before_anything_runs(big_model):
    """A bad run-time value leaves the model usable: the next run with good values works."""
    with pytest.raises(vl.ParameterError):
        vl.simulate(big_model, 0.01, params={"bit.m": -1.0})
    res = vl.simulate(big_model, 0.01)
    assert res.success


# ============================================================================ names
@pytest.mark.parametrize("cls, name, wrong, right", [
    (vl.Spring, "spring", "kk", "k"),
    (vl.Spring, "spring", "s_rel_0", "s_rel0"),
    (vl.Dashpot, "damper", "cc", "c"),
    (vl.DryFriction, "friction", "Fss", "Fs"),
    (vl.KelvinVoigtContact, "contact", "laww", "law"),
    (vl.PulseTrain, "pulse", "tua", "tau"),
    (vl.Plug, "plug", "two_side", "two_sided"),
])
def test_unknown_parameter_name_suggests(cls, name, wrong, right):
    """A misspelt parameter: ParameterError with "did you mean" and the valid names."""
    with pytest.raises(vl.ParameterError,
                       match=both(f"{cls.__name__} '{name}'", f"unknown parameter '{wrong}'",
                                  f"did you mean '{right}'", "valid parameters")):
        cls(name, **{wrong: 1.0})


@pytest.mark.parametrize("cls, name, wrong, right", [
    (vl.Spring, "spring", "K", "k"),
    (vl.DryFriction, "friction", "fs", "Fs"),
    (vl.Lever, "lever", "LAM", "lam"),
])
def test_unknown_parameter_name_wrong_case_suggests(cls, name, wrong, right):
    """A parameter name in the wrong case (K for k, fs for Fs) is the most common slip;
    the suggestion must find it (did_you_mean compares case-sensitively today)."""
    with pytest.raises(vl.ParameterError,
                       match=both(f"unknown parameter '{wrong}'", f"did you mean '{right}'")):
        cls(name, **{wrong: 1.0})


def test_unknown_parameter_lists_valid_names():
    """Mass(mass=...) is too far from 'm' for a suggestion; the valid names are listed."""
    with pytest.raises(vl.ParameterError,
                       match=r"Mass 'bit': unknown parameter 'mass'.*valid parameters: L, m$"):
        vl.Mass("bit", mass=10.0)


@pytest.mark.parametrize("name, suggestion", [("sd.kk", "sd.k"), ("bit.mm", "bit.m"),
                                              ("sd.K", "sd.k"), ("frction.Fs", "friction.Fs")])
def test_unknown_run_time_parameter_suggests(big_model, name, suggestion):
    with pytest.raises(vl.ParameterError,
                       match=both(f"unknown parameter '{re_escape(name)}'",
                                  f"did you mean '{re_escape(suggestion)}'")):
        vl.simulate(big_model, 0.01, params={name: 1.0})


def test_variable_given_as_run_time_parameter(osc_model):
    """params={"bit.v": ...}: bit.v is a variable, not a parameter; the valid
    parameter names are listed."""
    with pytest.raises(vl.ParameterError,
                       match=both(r"unknown parameter 'bit\.v'", "valid parameters",
                                  r"bit\.m", r"spring\.k")):
        vl.simulate(osc_model, 0.01, params={"bit.v": 1.0})


# ============================================================================ ports
def test_port_connected_to_itself():
    bit = vl.Mass("bit")
    with pytest.raises(vl.PortError, match=both(r"bit\.flange_a", "itself")):
        vl.connect(bit.flange_a, bit.flange_a)


def test_port_connected_to_itself_among_others():
    bit, rock = vl.Mass("bit"), vl.Fixed("rock")
    with pytest.raises(vl.PortError, match=both(r"rock\.flange", "appears twice")):
        vl.connect(rock.flange, bit.flange_a, rock.flange)


def test_port_in_two_connects_merges_the_nodes():
    """One flange in two connect() calls: Modelica style, one node (no error); see
    tests/test_connections.py for the trajectories."""
    bit, spring, rock = vl.Mass("bit"), vl.Spring("spring", k=1.0), vl.Fixed("rock")
    build([bit, spring, rock], [vl.connect(bit.flange_a, spring.flange_b),
                                vl.connect(spring.flange_b, bit.flange_a),
                                vl.connect(spring.flange_a, rock.flange)])


@pytest.mark.parametrize("other, what", [(3, "int"), (None, "NoneType"),
                                         ("rock.flange", "str"), (2.5, "float")])
def test_connect_non_flange(other, what):
    """connect(flange, 3): PortError naming the argument and its type."""
    bit = vl.Mass("bit")
    with pytest.raises(vl.PortError, match=both("argument 2", what, "not a translational "
                                                                     "Flange or another")):
        vl.connect(bit.flange_a, other)


def test_connect_component_instead_of_flange():
    bit, spring = vl.Mass("bit"), vl.Spring("spring")
    with pytest.raises(vl.PortError,
                       match=both("argument 2", "Spring 'spring'",
                                  "its ports are flange_a, flange_b")):
        vl.connect(bit.flange_a, spring)
    with pytest.raises(vl.PortError,
                       match=both("argument 1", "Mass 'bit'", "its ports are flange_a, flange_b")):
        vl.connect(bit, spring.flange_a)


def test_connect_variable_instead_of_flange():
    bit, other = vl.Mass("bit"), vl.Mass("other")
    with pytest.raises(vl.PortError, match=both("argument 2", r"other\.s", "not a")):
        vl.connect(bit.flange_a, other.s)


def test_connect_needs_two_flanges():
    with pytest.raises(vl.PortError, match="at least two flanges, got 1"):
        vl.connect(vl.Mass("bit").flange_a)


def test_connect_a_list_of_flanges():
    """connect([a, b]) instead of connect(a, b): one argument, at least two needed."""
    a, b = vl.Mass("a"), vl.Mass("b")
    with pytest.raises(vl.PortError, match="at least two flanges"):
        vl.connect([a.flange_a, b.flange_a])


class _RotationalFlange(vl.Flange):
    """A connector of another domain (a stand-in for a rotational flange)."""


class _Shaft(vl.Component):
    flange = vl.Port(_RotationalFlange, "rotational flange")

    def equations(self):
        return [self.flange.s]


def test_incompatible_ports():
    bit, shaft = vl.Mass("bit"), _Shaft("shaft")
    with pytest.raises(vl.PortError,
                       match=both(r"bit\.flange_a", r"shaft\.flange", "incompatible",
                                  "Flange", "_RotationalFlange")):
        build([bit, shaft], [vl.connect(bit.flange_a, shaft.flange)])


def test_flange_of_component_outside_the_network():
    bit, spring, rock = vl.Mass("bit"), vl.Spring("spring"), vl.Fixed("rock")
    with pytest.raises(vl.PortError, match=both(r"rock\.flange", "not part of this network",
                                                "components=")):
        vl.System("net", components=[bit, spring],
                  connections=[vl.connect(bit.flange_b, spring.flange_a),
                               vl.connect(spring.flange_b, rock.flange)])


def test_not_a_connection_in_connections():
    bit = vl.Mass("bit")
    with pytest.raises(vl.PortError, match=both("not a connection", "connect")):
        vl.System("net", components=[bit], connections=[(bit.flange_a, bit.flange_b)])


def test_single_connection_not_in_a_list():
    """connections=connect(a, b) (forgot the list): a vibrolib error saying a list of
    connections is expected, not Python's "'Connection' object is not iterable"."""
    bit, rock = vl.Mass("bit"), vl.Fixed("rock")
    with pytest.raises(vl.VibrolibError, match=both("connections", "list")):
        vl.System("net", components=[bit, rock], connections=vl.connect(bit.flange_a,
                                                                         rock.flange))


def test_single_component_not_in_a_list():
    """components=bit (forgot the list): a vibrolib error saying a list is expected."""
    with pytest.raises(vl.VibrolibError, match=both("components", "list")):
        vl.System("net", components=vl.Mass("bit"))


def test_not_a_component_in_components():
    with pytest.raises(vl.ParameterError, match=both("System 'net'", "3", "not a component")):
        vl.System("net", components=[3])


def test_component_in_two_networks():
    bit = vl.Mass("bit")
    vl.System("first", components=[bit])
    with pytest.raises(vl.ParameterError, match=both("Mass 'bit'", "already belongs",
                                                      "System 'first'")):
        vl.System("second", components=[bit])


def test_duplicate_component_names():
    with pytest.raises(vl.ParameterError, match="two components are named 'bit'"):
        vl.System("net", components=[vl.Mass("bit"), vl.Mass("bit")])


# ============================================================================ structure
def drive_on(element, flange="flange_a", extra=()):
    drive, rock = vl.ConstantVelocityDrive("drive", v=0.1), vl.Fixed("rock")
    other = "flange_b" if flange == "flange_a" else "flange_a"
    comps = [drive, element, rock] + [c for c, _ in extra]
    at_drive = [drive.flange, getattr(element, flange)] + [f for _, f in extra]
    return build(comps, [vl.connect(*at_drive),
                         vl.connect(getattr(element, other), rock.flange)])


# a message that says the network is singular when the element sticks, names the
# element and suggests a compliant element
def stuck_singular(name):
    return both(name, "(?i:singular)", "(?i:stick|stuck)", "Spring")


def test_drive_on_dry_friction_is_singular_when_stuck():
    """A constant-velocity drive straight on a DryFriction: when it sticks the friction
    force is undetermined.  Reported by assemble(), before any run, naming the
    friction element, saying it is singular when stuck, suggesting a Spring."""
    with pytest.raises(vl.StructuralError, match=stuck_singular("friction")):
        drive_on(vl.DryFriction("friction", Fs=10.0, Fk=8.0))


def test_drive_on_dry_friction_support_side():
    with pytest.raises(vl.StructuralError, match=stuck_singular("friction")):
        drive_on(vl.DryFriction("friction", Fs=10.0, Fk=8.0), flange="flange_b")


def test_drive_on_dry_friction_with_a_mass_on_the_same_node():
    """A mass on the drive's node does not help: the drive prescribes its motion."""
    body = vl.Mass("body")
    with pytest.raises(vl.StructuralError, match=stuck_singular("friction")):
        drive_on(vl.DryFriction("friction", Fs=10.0, Fk=8.0), extra=[(body, body.flange_a)])


def test_drive_on_plug_is_singular_when_stuck():
    """The same for a Plug: the drive moves it while the stuck plug holds it (today the
    message reports a contradiction 'drive.v = 0' without the plug's hint)."""
    with pytest.raises(vl.StructuralError, match=stuck_singular("plug")):
        drive_on(vl.Plug("plug", D=10.0))


def test_prescribed_position_on_two_sided_plug():
    plug = vl.Plug("plug", D=10.0, two_sided=True)
    drive, rock = vl.PrescribedPosition("drive", position=0.01 * sp.sin(vl.t)), vl.Fixed("rock")
    with pytest.raises(vl.StructuralError, match=stuck_singular("plug")):
        build([drive, plug, rock], [vl.connect(drive.flange, plug.flange_a),
                                    vl.connect(plug.flange_b, rock.flange)])


def test_drive_through_a_spring_on_friction_is_fine():
    """The suggested fix works: drive | spring | friction pad assembles and runs."""
    drive, spring = vl.ConstantVelocityDrive("drive", v=0.1), vl.Spring("spring", k=1e3)
    friction, rock, pad = vl.DryFriction("friction", Fs=10.0, Fk=8.0), vl.Fixed("rock"), \
        vl.Mass("pad", m=0.1)
    model = build([drive, spring, friction, rock, pad],
                  [vl.connect(drive.flange, spring.flange_a),
                   vl.connect(spring.flange_b, pad.flange_a, friction.flange_a),
                   vl.connect(friction.flange_b, rock.flange)])
    res = vl.simulate(model, 0.5)
    assert res.success and any(e.component == "friction" for e in res.events)


def test_two_fixed_on_one_flange():
    """Two Fixed supports on one node: redundant (or contradictory) constraints."""
    bit, a, b = vl.Mass("bit"), vl.Fixed("rock_a"), vl.Fixed("rock_b", s0=0.0)
    with pytest.raises(vl.OverDeterminedError, match=both("rock_a", "rock_b", "Remove")):
        build([bit, a, b], [vl.connect(bit.flange_a, a.flange, b.flange)])


def test_fixed_on_both_flanges_of_a_mass():
    bit, a, b = vl.Mass("bit"), vl.Fixed("rock_a"), vl.Fixed("rock_b")
    with pytest.raises(vl.OverDeterminedError, match=both("rock_a", "rock_b", "bit")):
        build([bit, a, b], [vl.connect(bit.flange_a, a.flange),
                            vl.connect(bit.flange_b, b.flange)])


def test_drive_and_fixed_on_one_mass():
    """A drive on one flange of a mass and a Fixed on the other."""
    bit, rock, drive = vl.Mass("bit"), vl.Fixed("rock"), vl.ConstantVelocityDrive("drive")
    with pytest.raises(vl.OverDeterminedError, match=both("drive", "rock", "bit")):
        build([bit, rock, drive], [vl.connect(bit.flange_a, rock.flange),
                                   vl.connect(bit.flange_b, drive.flange)])


def test_two_drives_through_a_lever():
    """Drives on both sides of a lever: its constraint makes them redundant."""
    lever = vl.Lever("lever", lam=2.0)
    d1, d2 = vl.ConstantVelocityDrive("drive_in"), vl.ConstantVelocityDrive("drive_out")
    g1, g2 = vl.Fixed("ground_a"), vl.Fixed("ground_b")
    with pytest.raises(vl.OverDeterminedError, match=both("drive_in", "drive_out", "lever")):
        build([lever, d1, d2, g1, g2], [vl.connect(lever.flange_a, d1.flange),
                                        vl.connect(lever.flange_b, d2.flange),
                                        vl.connect(lever.support_a, g1.flange),
                                        vl.connect(lever.support_b, g2.flange)])


def test_spring_with_a_free_end():
    """A force on a massless node nothing anchors: the free flange is named."""
    push, spring = vl.Force("push", F=1.0), vl.Spring("dangling")
    with pytest.raises((vl.SingularError, vl.UnderDeterminedError),
                       match=both("dangling", "push")):
        build([push, spring], [vl.connect(push.flange, spring.flange_b)])


def test_assemble_needs_a_system():
    with pytest.raises(vl.ParameterError, match=both("assemble", "System", "Mass 'bit'")):
        vl.assemble(vl.Mass("bit"))
    with pytest.raises(vl.ParameterError, match=both("assemble", "None")):
        vl.assemble(None)


@pytest.mark.parametrize("what", ["system", "none"])
def test_simulate_needs_an_assembled_model(what):
    """simulate(system) (forgot assemble) or simulate(None): a vibrolib error saying an
    assembled Model is expected -- not AttributeError 'parameter_vector'."""
    target = vl.System("net", components=[vl.Mass("bit")]) if what == "system" else None
    with pytest.raises(vl.ParameterError, match=both("simulate", "Model", "assemble")):
        vl.simulate(target, 1.0)


# ============================================================================ simulate
@pytest.mark.parametrize("t_end", [0.0, -1.0, NAN, INF, "1", None],
                         ids=["zero", "negative", "nan", "inf", "str", "None"])
def test_bad_t_end(osc_model, t_end):
    with pytest.raises(vl.ParameterError, match=both("t_end", "finite time after t_start")):
        vl.simulate(osc_model, t_end)


@pytest.mark.parametrize("t_start", [NAN, 2.0])
def test_bad_t_start(osc_model, t_start):
    with pytest.raises(vl.ParameterError, match="t_start"):
        vl.simulate(osc_model, 1.0, t_start=t_start)


@pytest.mark.parametrize("name, value, text", [
    ("rtol", 0.0, "positive"), ("rtol", -1e-6, "positive"), ("rtol", NAN, "positive"),
    ("rtol", INF, "positive"), ("rtol", "tight", "positive"), ("rtol", 0.5, "useful range"),
    ("rtol", 1e-20, "useful range"),
    ("atol", 0.0, "positive"), ("atol", -1.0, "positive"), ("atol", INF, "positive"),
    ("atol", NAN, "positive"), ("atol", None, "positive"),
])
def test_bad_tolerances(osc_model, name, value, text):
    with pytest.raises(vl.ParameterError, match=both(name, text)):
        vl.simulate(osc_model, 1.0, **{name: value})


@pytest.mark.parametrize("t_eval, text", [([0.5, 0.2], "increasing"), ([0.0, 2.0], "within"),
                                          ([-1.0, 0.5], "within"), ([[0.0, 0.5]], "1-D")])
def test_bad_t_eval(osc_model, t_eval, text):
    with pytest.raises(vl.ParameterError, match=both("t_eval", text)):
        vl.simulate(osc_model, 1.0, t_eval=t_eval)


@pytest.mark.parametrize("t_eval", [[0.0, NAN, 1.0], [0.0, INF], "abc", [0.1, "x"]],
                         ids=["nan", "inf", "str", "mixed"])
def test_non_numeric_t_eval(osc_model, t_eval):
    """t_eval with NaN is accepted silently today (np.diff(nan) < 0 is False), a
    string raises numpy's ValueError; both must be a ParameterError naming t_eval."""
    with pytest.raises(vl.ParameterError, match="t_eval"):
        vl.simulate(osc_model, 1.0, t_eval=t_eval)


@pytest.mark.parametrize("value", [-1.0, NAN, "big"])
def test_bad_max_step(osc_model, value):
    """max_step < 0 raised sksundae's ValueError, NaN an IDA failure mid-run; a bad
    option must be refused before the run, as a ParameterError naming max_step."""
    with pytest.raises(vl.ParameterError, match="max_step"):
        vl.simulate(osc_model, 1.0, max_step=value)


def test_bad_linear_solver(osc_model):
    """The message is right but the type is a bare ValueError today."""
    with pytest.raises(vl.ParameterError,
                       match=both("linear.solver", "foo", "auto", "dense", "band", "sparse")):
        vl.simulate(osc_model, 1.0, linear_solver="foo")


def test_bad_on_failure(osc_model):
    with pytest.raises(vl.ParameterError, match=both("on_failure", "raise", "return",
                                                      "ignore")):
        vl.simulate(osc_model, 1.0, on_failure="ignore")


def test_bad_solver_name(osc_model):
    with pytest.raises(vl.ParameterError, match=both("cvode", "ida")):
        vl.simulate(osc_model, 1.0, solver="cvode")


@pytest.mark.parametrize("value", [-1, "100", NAN], ids=["negative", "str", "nan"])
def test_bad_max_steps(osc_model, value):
    """max_steps must be a non-negative integer; -1 today ends the run after one step
    with a BudgetExceededError, "100" raises a TypeError mid-run, NaN silently disables
    the budget."""
    with pytest.raises(vl.ParameterError, match="max_steps"):
        vl.simulate(osc_model, 1.0, max_steps=value)


@pytest.mark.parametrize("value", [-1.0, NAN, "1"], ids=["negative", "nan", "str"])
def test_bad_max_wall_time(osc_model, value):
    """max_wall_time must be a non-negative number; NaN today silently disables the budget
    (a run meant to be bounded may hang), "1" raises a TypeError mid-run."""
    with pytest.raises(vl.ParameterError, match="max_wall_time"):
        vl.simulate(osc_model, 1.0, max_wall_time=value)


@pytest.mark.parametrize("value", [5, (-1, None), (10, -1.0), ("a", "b"), (10, NAN)],
                         ids=["int", "negative-count", "negative-window", "strings",
                              "nan-window"])
def test_bad_chatter(osc_model, value):
    """chatter=(max_events, window): an int raised a TypeError, negative or non-numeric
    values were silently accepted."""
    with pytest.raises(vl.ParameterError, match="chatter"):
        vl.simulate(osc_model, 1.0, chatter=value)


def test_params_not_a_dict(osc_model):
    """params=[...]: AttributeError 'list' object has no attribute 'items' today."""
    with pytest.raises(vl.ParameterError, match=both("params", "dict")):
        vl.simulate(osc_model, 1.0, params=[("spring.k", 2.0)])


def test_progress_not_callable(osc_model):
    """progress=3: today a TypeError once the run is over, and the result is lost."""
    with pytest.raises(vl.ParameterError, match="progress"):
        vl.simulate(osc_model, 1.0, progress=3)


# ============================================================================ initial values
def test_unknown_initial_value_name(osc_model):
    with pytest.raises(vl.InitializationError,
                       match=both(r"'bit\.vv'", r"did you mean 'bit\.v'")):
        vl.simulate(osc_model, 1.0, init={"bit.vv": 1.0})


@pytest.mark.parametrize("value, text", [(NAN, "not finite"), (INF, "not finite"),
                                         ("fast", "not a number"), (None, "not a number"),
                                         ([1.0], "not a number")])
def test_bad_initial_value(osc_model, value, text):
    with pytest.raises(vl.InitializationError, match=both(r"'bit\.v'", text)):
        vl.simulate(osc_model, 1.0, init={"bit.v": value})


def test_over_specified_initial_values(osc_model):
    """bit.s and spring.s_rel are tied by the network: fixing both is over-specified."""
    with pytest.raises(vl.InitializationError,
                       match=both("over-specified", r"spring\.s_rel = 2", "fewer")):
        vl.simulate(osc_model, 1.0, init={"bit.s": 1.0, "spring.s_rel": 2.0})


def test_initial_value_of_a_fixed_position(osc_model):
    with pytest.raises(vl.InitializationError, match=both("over-specified",
                                                           r"rock\.flange\.s")):
        vl.simulate(osc_model, 1.0, init={"rock.flange.s": 1.0})


def test_initial_value_of_a_state_and_its_derivative(osc_model):
    """der(bit.s) is bit.v: giving both over-specifies."""
    with pytest.raises(vl.InitializationError, match=both("over-specified", r"bit\.v")):
        vl.simulate(osc_model, 1.0, init={"der(bit.s)": 1.0, "bit.v": 2.0})


def test_initial_value_of_a_parameter(osc_model):
    """init={"spring.k": 3}: spring.k is a parameter; the message must say so and point
    to params= (today it calls it an over-specified initial value)."""
    with pytest.raises(vl.VibrolibError, match=both(r"spring\.k", "parameter", "params")):
        vl.simulate(osc_model, 1.0, init={"spring.k": 3.0})


def test_init_not_a_dict(osc_model):
    """init=[...]: a vibrolib error, not "cannot convert dictionary update sequence"."""
    with pytest.raises(vl.VibrolibError, match=both("init", "dict")):
        vl.simulate(osc_model, 1.0, init=[1.0, 2.0])


# ============================================================================ options, rules
@pytest.mark.parametrize("cls, name, option, value, valid", [
    (vl.KelvinVoigtContact, "contact", "law", "foo", "'elastogap', 'max', 'linear'"),
    (vl.DryFriction, "friction", "law", "viscous", "'exponential', 'coulomb'"),
    (vl.Plug, "plug", "two_sided", 1, "True or False"),
    (vl.Plug, "plug", "two_sided", "yes", "True or False"),
    (vl.PrandtlPlug, "medium", "unilateral", "no", "True or False"),
])
def test_bad_option_value(cls, name, option, value, valid):
    with pytest.raises(vl.ParameterError,
                       match=both(f"{cls.__name__} '{name}'", f"option {option}",
                                  re_escape(repr(value)), re_escape(valid))):
        cls(name, **{option: value})


def test_kinetic_friction_above_static():
    with pytest.raises(vl.ParameterError, match=both("DryFriction 'friction'", "Fk = 2",
                                                      "Fs = 1", "<=")):
        vl.DryFriction("friction", Fs=1.0, Fk=2.0)


def test_friction_coefficients():
    with pytest.raises(vl.ParameterError, match=both("DryFriction 'friction'", "Fk = 6",
                                                      "Fs = 5")):
        vl.DryFriction.from_coefficients("friction", 0.5, 0.6, 10.0)
    with pytest.raises(vl.ParameterError, match=both("DryFriction 'friction'", "mu_s",
                                                      "positive")):
        vl.DryFriction.from_coefficients("friction", -0.5, 0.4, 10.0)


@pytest.mark.parametrize("tau, T", [(0.1, 0.1), (0.2, 0.1)])
def test_pulse_width_not_below_period(tau, T):
    with pytest.raises(vl.ParameterError, match=both("PulseTrain 'pulse'", f"tau = {tau:g}",
                                                      f"T = {T:g}", "shorter")):
        vl.PulseTrain("pulse", tau=tau, T=T)


def test_zero_lever_ratio():
    with pytest.raises(vl.ParameterError, match=both("Lever 'lever'", "lam = 0", "nonzero")):
        vl.Lever("lever", lam=0.0)


def test_zero_lever_ratio_through_a_composite_parameter():
    """An inner parameter bound to an expression of the composite's: checked with the
    composite's run-time value."""
    class Geared(vl.Composite):
        ratio = vl.Parameter(2.0, "1", "gear ratio")

        def build(self):
            lever = vl.Lever("lever", lam=self.ratio)
            return [lever], [], {"flange_a": lever.flange_a, "flange_b": lever.flange_b,
                                 "support_a": lever.support_a, "support_b": lever.support_b}

    gear = Geared("gear")
    a, b = vl.Mass("a"), vl.Mass("b")
    g1, g2 = vl.Fixed("g1"), vl.Fixed("g2")
    model = build([gear, a, b, g1, g2], [vl.connect(a.flange_b, gear.flange_a),
                                          vl.connect(gear.flange_b, b.flange_a),
                                          vl.connect(gear.support_a, g1.flange),
                                          vl.connect(gear.support_b, g2.flange)])
    with pytest.raises(vl.ParameterError, match=both(r"Lever 'gear\.lever'", "lam = 0")):
        vl.simulate(model, 0.1, params={"gear.ratio": 0.0})


@pytest.mark.parametrize("force, text", [("abc", "neither time"), (sp.Symbol("x"), "x"),
                                         (NAN, "not finite"), (sp.oo, "not finite")])
def test_bad_force_expression(force, text):
    with pytest.raises(vl.ParameterError, match=both("PrescribedForce 'push'", "force", text)):
        vl.PrescribedForce("push", force=force)


def test_parameter_expression_of_a_variable():
    """A parameter bound to an expression must use parameters only."""
    other = vl.Mass("other")
    with pytest.raises(vl.ParameterError, match=both("Spring 'spring'", "parameter k",
                                                      r"other\.s", "not a parameter")):
        vl.Spring("spring", k=2 * other.s)
