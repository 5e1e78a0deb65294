"""stx.core: the data types, interfaces and numerics every stage shares.

Units: metres, radians, seconds (SI) everywhere inside stx; file formats
with other units (ASF lengths, INFORM pulses, millimetres) are converted at
the readers and writers only. core imports neither pluggy, click nor any
adapter.
"""

from .errors import (InputError, LimitError, PluginError, RegistrationError, StxError,
                     UnreachableError, ValidationError)
from .interfaces import Controller, Dictionary, Reader, Registrar, Skeleton
from .kinematics import RevoluteJoint, SerialChain, dh_chain, dh_transform
from .limits import JointLimits
from .path import CartesianPath, Posture
from .platform import ChainPlatform
from .recording import Recording
from .sim3 import Sim3
from .trajectory import JointTrajectory

__all__ = [
    "CartesianPath", "ChainPlatform", "Controller", "Dictionary", "InputError", "JointLimits",
    "JointTrajectory", "LimitError", "PluginError", "Posture", "Reader", "Recording",
    "Registrar", "RegistrationError", "RevoluteJoint", "SerialChain", "Sim3", "Skeleton",
    "StxError", "UnreachableError", "ValidationError", "dh_chain", "dh_transform",
]
