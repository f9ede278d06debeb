"""One test per user error: the right exception type, and a message naming the
component, port or parameter at fault (and, where useful, what would be valid).
"""

import pytest

import vibrolib as vl

# these tests build networks for their errors only; the law parameters they leave at
# their defaults do not matter (tests/test_default_parameters.py checks the warning)
pytestmark = pytest.mark.filterwarnings("ignore::vibrolib.DefaultParameterWarning")


def both(*names):
    """Regex matching a message that contains every one of ``names`` (any order)."""
    return "(?s)" + "".join(f"(?=.*{n})" for n in names)


# ----------------------------------------------------------------------------- builders
def build(components, connections):
    return vl.assemble(vl.System("net", components=components, connections=connections))


def tethered_bit():
    """A valid network: rock | spring | bit."""
    bit, spring, rock = vl.Mass("bit"), vl.Spring("spring"), vl.Fixed("rock")
    return bit, spring, rock, [vl.connect(rock.flange, spring.flange_a),
                               vl.connect(spring.flange_b, bit.flange_a)]


# ----------------------------------------------------------------------------- over-determined
def test_two_drives_on_one_flange():
    """Two position drives on one node: over-determined, both drives named."""
    bit = vl.Mass("bit")
    d1 = vl.ConstantVelocityDrive("drive_left", v=1.0)
    d2 = vl.PrescribedPosition("drive_right", position=0.5 * vl.t)
    with pytest.raises(vl.OverDeterminedError, match=both("drive_left", "drive_right")):
        build([bit, d1, d2], [vl.connect(bit.flange_a, d1.flange, d2.flange)])


def test_two_drives_on_one_rigid_mass():
    """Drives on the two flanges of one rigid mass conflict through the mass."""
    bit = vl.Mass("bit")
    d1 = vl.ConstantVelocityDrive("drive_left", v=1.0)
    d2 = vl.ConstantVelocityDrive("drive_right", v=2.0)
    with pytest.raises(vl.OverDeterminedError, match=both("drive_left", "drive_right")):
        build([bit, d1, d2], [vl.connect(bit.flange_a, d1.flange),
                              vl.connect(bit.flange_b, d2.flange)])


def test_drive_on_fixed_flange():
    """A drive connected straight to a Fixed support: over-determined, both named."""
    drive, rock = vl.ConstantVelocityDrive("drive", v=1.0), vl.Fixed("rock")
    with pytest.raises(vl.OverDeterminedError, match=both("drive", "rock")):
        build([drive, rock], [vl.connect(rock.flange, drive.flange)])


# ----------------------------------------------------------------------------- singular / free
def test_unconnected_spring_alone():
    """A spring with both flanges free: its position is fixed by nothing (and its two
    f = 0 ends make the force equations redundant): singular or under-determined,
    not "over-determined"; the message names the spring."""
    with pytest.raises((vl.SingularError, vl.UnderDeterminedError), match="lonely_spring"):
        build([vl.Spring("lonely_spring")], [])


def test_force_on_free_massless_node():
    """A force on a massless node that nothing anchors (a spring with a free far
    end): singular or under-determined; the message names the spring and the force."""
    push, spring = vl.Force("push", F=1.0), vl.Spring("dangling_spring")
    with pytest.raises((vl.SingularError, vl.UnderDeterminedError),
                       match=both("dangling_spring", "push")):
        build([push, spring], [vl.connect(push.flange, spring.flange_b)])


def test_lever_without_supports():
    """A lever whose supports are not connected: singular or under-determined, the
    message names the lever and its free support."""
    bit, lever = vl.Mass("bit"), vl.Lever("lever")
    with pytest.raises((vl.SingularError, vl.UnderDeterminedError),
                       match=both("lever", "support_a")):
        build([bit, lever], [vl.connect(bit.flange_b, lever.flange_a)])


# ----------------------------------------------------------------------------- ports
def test_connect_flange_to_itself():
    """connect(x, x): PortError naming the flange."""
    bit = vl.Mass("bit")
    with pytest.raises(vl.PortError, match=r"bit\.flange_a .*connected to itself"):
        vl.connect(bit.flange_a, bit.flange_a)


def test_connect_component_instead_of_flange():
    """connect(bit, ...): PortError naming the component and listing its ports."""
    bit, spring = vl.Mass("bit"), vl.Spring("spring")
    with pytest.raises(vl.PortError, match=r"Mass 'bit'.*its ports are flange_a, flange_b"):
        vl.connect(bit, spring.flange_a)


def test_connect_needs_two_flanges():
    """connect() with one flange: PortError."""
    with pytest.raises(vl.PortError, match="at least two flanges"):
        vl.connect(vl.Mass("bit").flange_a)


def test_component_missing_from_network():
    """A connection to a component not listed in components=[...]: PortError naming it."""
    bit, spring, rock = vl.Mass("bit"), vl.Spring("spring"), vl.Fixed("rock")
    with pytest.raises(vl.PortError, match=r"rock\.flange.*not part of this network"):
        vl.System("net", components=[bit, spring],
                  connections=[vl.connect(bit.flange_b, spring.flange_a),
                               vl.connect(spring.flange_b, rock.flange)])


def test_duplicate_component_names():
    """Two components with one name: ParameterError naming it."""
    with pytest.raises(vl.ParameterError, match="two components are named 'bit'"):
        vl.System("net", components=[vl.Mass("bit"), vl.Mass("bit")])


# ----------------------------------------------------------------------------- parameters
def test_unknown_parameter_at_construction():
    """Spring(kk=...): ParameterError with did-you-mean and the valid names."""
    with pytest.raises(vl.ParameterError,
                       match=r"Spring 'spring': unknown parameter 'kk' \(did you mean 'k'\?\)"
                             r".*valid parameters: k, s_rel0"):
        vl.Spring("spring", kk=1.0)


def test_unknown_parameter_at_run_time():
    """params={"spring.kk": ...}: ParameterError with did-you-mean."""
    bit, spring, rock, conns = tethered_bit()
    model = build([bit, spring, rock], conns)
    with pytest.raises(vl.ParameterError,
                       match=r"unknown parameter 'spring\.kk' \(did you mean 'spring\.k'\?\)"):
        vl.simulate(model, 1.0, params={"spring.kk": 2.0})


def test_unknown_initial_value_name():
    """init={"bit.vv": ...}: an error with did-you-mean."""
    bit, spring, rock, conns = tethered_bit()
    model = build([bit, spring, rock], conns)
    with pytest.raises(vl.VibrolibError, match=r"'bit\.vv'.*did you mean 'bit\.v'"):
        vl.simulate(model, 1.0, init={"bit.vv": 1.0})


@pytest.mark.parametrize("m", [0.0, -1.0])
def test_non_positive_mass_at_construction(m):
    """Mass(m <= 0): ParameterError naming the mass and the valid range."""
    with pytest.raises(vl.ParameterError, match=r"Mass 'bit': parameter m = .* valid: > 0"):
        vl.Mass("bit", m=m)


@pytest.mark.parametrize("m", [0.0, -1.0])
def test_non_positive_mass_at_run_time(m):
    """params={"bit.m": m <= 0}: the same ParameterError at run time."""
    bit, spring, rock, conns = tethered_bit()
    model = build([bit, spring, rock], conns)
    with pytest.raises(vl.ParameterError, match=r"Mass 'bit': parameter m = .* valid: > 0"):
        vl.simulate(model, 1.0, params={"bit.m": m})


def test_negative_stiffness():
    """Spring(k < 0): ParameterError naming the spring and the valid range."""
    with pytest.raises(vl.ParameterError, match=r"Spring 'spring': parameter k = -1 .*>= 0"):
        vl.Spring("spring", k=-1.0)


def test_zero_lever_ratio():
    """Lever(lam = 0): ParameterError naming the lever."""
    with pytest.raises(vl.ParameterError, match=r"Lever 'lever': parameter lam = 0"):
        vl.Lever("lever", lam=0.0)
