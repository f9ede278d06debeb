"""Structural errors of a network (over-, under-determined and singular), one test
each: the right exception type, and a message naming the components at fault.

Errors of names, ports, connections and parameters are in test_validation.py
(the catalogue of bad inputs).
"""

import pytest

import vibrolib as vl

from networks import both, build

# these tests build networks for their errors only; the law parameters they leave at
# their defaults do not matter (tests/test_default_parameters.py checks the warning)
pytestmark = pytest.mark.filterwarnings("ignore::vibrolib.DefaultParameterWarning")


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
