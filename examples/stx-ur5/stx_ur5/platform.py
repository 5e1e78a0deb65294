"""The UR5 platform from Universal Robots' published DH parameters."""

import numpy as np

from stx.core import ChainPlatform, JointLimits, dh_chain

JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")

# Universal Robots, "DH parameters for calculations of kinematics and
# dynamics" (UR5 / CB3): theta offset (rad), d (m), a (m), alpha (rad).
DH_TABLE = (
    (0.0, 0.089159, 0.0, np.pi / 2),
    (0.0, 0.0, -0.425, 0.0),
    (0.0, 0.0, -0.39225, 0.0),
    (0.0, 0.10915, 0.0, np.pi / 2),
    (0.0, 0.09465, 0.0, -np.pi / 2),
    (0.0, 0.0823, 0.0, 0.0),
)
# UR5 technical specifications: every joint +-360 degrees at 180 degrees/s.
# Acceleration and jerk are this example's own conservative choice.
RANGE = 2 * np.pi
SPEED = np.pi
ACCELERATION = 3.0
JERK = 30.0


class UR5(ChainPlatform):
    """Universal Robots UR5 (CB3), tool point at the tool flange."""

    name = "ur5"
    aliases = ("universal-robots-ur5",)
    joint_names = JOINT_NAMES
    description = "Universal Robots UR5, 6 joints (example third-party plugin)"
    controller_rate = 125.0  # CB3 real-time interface
    # with every joint at zero the DH model's arm lies straight along -x: that is ahead
    ahead = (-1.0, 0.0, 0.0)

    def __init__(self):
        dof = len(JOINT_NAMES)
        limits = JointLimits(JOINT_NAMES, [-RANGE] * dof, [RANGE] * dof, [SPEED] * dof,
                             [ACCELERATION] * dof, [JERK] * dof)
        super().__init__(dh_chain(JOINT_NAMES, DH_TABLE), limits, {},
                         home=np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0]))
