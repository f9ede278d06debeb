"""Components: each declares its parameters, ports, variables, equations and modes.

The sign convention is defined once, in :mod:`vibrolib.components.ports`.
"""

from .base import (FALLING, RISING, Component, Guard, Input, Mode, Option, Parameter, Port,
                   TimeEvent, Variable, der, t)
from .composite import Composite, System
from .contact import KelvinVoigtContact
from .dashpot import Dashpot
from .fixed import Fixed
from .friction import DryFriction
from .forces import (EddyCurrentForce, InverseSpeedDependentForce, LinearSpeedDependentForce,
                     QuadraticSpeedDependentForce, SignForce)
from .lever import Lever
from .mass import Mass, Rod
from .motion import Accelerate, Move, Speed
from .plug import Plug, PrandtlPlug
from .ports import (Connector, Flange, PartialCompliant, PartialCompliantWithVelocity,
                    PartialOneFlange,
                    PartialRigid, PartialTwoFlanges, connect)
from .rotational import (AngleSensor, ConstantSpeed, IdealGear, IdealGearR2T, Inertia,
                         PartialRotCompliant, PartialRotCompliantWithSpeed, PartialRotOneFlange,
                         PartialRotTwoFlanges, RotDamper, RotFixed, RotFlange, RotFriction,
                         RotSpring, SpeedSensor, Torque, TorqueSensor)
from .sensors import (AccelerationSensor, ForceSensor, MultiSensor, PositionSensor,
                      PowerSensor, VelocitySensor)
from .signals import Pulse, Ramp, Signal, Step, Table, expand_signals
from .sources import (ConstantVelocityDrive, Force, ImpulseTrain, PrescribedForce,
                      PrescribedPosition, PulseTrain, Sine, SweptSine)
from .spring import Spring
from .stop import MassWithStopAndFriction
from .spring_damper import SpringDamper

__all__ = [
    "Component", "Composite", "System", "Parameter", "Option", "Port", "Variable", "Input",
    "Mode", "Guard", "TimeEvent", "RISING", "FALLING", "der", "t", "connect", "Flange",
    "PartialOneFlange", "PartialTwoFlanges", "PartialCompliant",
    "PartialCompliantWithVelocity", "PartialRigid",
    "Fixed", "Mass", "Spring", "Dashpot", "SpringDamper", "Lever",
    "ConstantVelocityDrive", "PrescribedPosition", "PrescribedForce", "Force", "Sine",
    "SweptSine", "PulseTrain", "ImpulseTrain",
    "Plug", "PrandtlPlug", "KelvinVoigtContact", "DryFriction", "MassWithStopAndFriction",
    "PositionSensor", "VelocitySensor", "ForceSensor", "PowerSensor",
    "Connector", "Rod", "Accelerate", "Speed", "Move", "AccelerationSensor", "MultiSensor",
    "Signal", "Step", "Ramp", "Pulse", "Table", "expand_signals",
    "LinearSpeedDependentForce", "QuadraticSpeedDependentForce", "SignForce",
    "EddyCurrentForce", "InverseSpeedDependentForce",
    "RotFlange", "PartialRotOneFlange", "PartialRotTwoFlanges", "PartialRotCompliant",
    "PartialRotCompliantWithSpeed", "Inertia", "RotSpring", "RotDamper", "RotFixed",
    "Torque", "ConstantSpeed", "IdealGear", "IdealGearR2T", "RotFriction",
    "AngleSensor", "SpeedSensor", "TorqueSensor",
]
