"""The Rethink Baxter right arm platform (7 joints s0, s1, e0, e1, w0, w1, w2)."""

from __future__ import annotations

import numpy as np

from stx.core.errors import ValidationError
from stx.core.kinematics import homogeneous, rot_z
from stx.core.kinematics import dh_chain
from stx.core.limits import JointLimits
from stx.core.platform import ChainPlatform

JOINT_NAMES = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

# Standard DH, thesis Table 4.2 (from Ju, Yang, Ma 2015, as in Corke's
# mdl_baxter): theta offset (rad), d (mm), a (mm), alpha (rad). Every rotation
# equals the URDF's; d7 is the tool length, a parameter (shared/reference/baxter.md
# section 3): 229.525 mm reaches Rethink's `hand` frame, the thesis's 280 mm a tool.
DH_TABLE_MM = (
    (0.0, 270.35, 69.0, -np.pi / 2),
    (np.pi / 2, 0.0, 0.0, np.pi / 2),
    (0.0, 364.35, 69.0, -np.pi / 2),
    (0.0, 0.0, 0.0, np.pi / 2),
    (0.0, 374.29, 10.0, -np.pi / 2),
    (0.0, 0.0, 0.0, np.pi / 2),
    (0.0, None, 0.0, 0.0),
)

# baxter_description/urdf/baxter.urdf (release 1.2.0), right arm; the same
# numbers in shared/reference/baxter.md section 1. Radians and rad/s.
LOWER = (-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059)
UPPER = (1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059)
VELOCITY = (1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0)
# stx's choice (Rethink publishes no acceleration or jerk limits): full speed
# in 0.375 s (4 rad/s^2 shoulder/elbow) and 0.5 s (8 rad/s^2 wrist), full
# acceleration in 0.1 s. Configurable per joint with --limits.
ACCELERATION = (4.0, 4.0, 4.0, 4.0, 8.0, 8.0, 8.0)
JERK = (40.0, 40.0, 40.0, 40.0, 80.0, 80.0, 80.0)

# torso -> right_arm_mount -> right_upper_shoulder (the s0 joint), URDF:
# mount xyz (0.024645, -0.219645, 0.118588) rpy (0, 0, -0.7854), then
# (0.055695, 0, 0.011038) in the mount frame.
_MOUNT = homogeneous(rot_z(-0.7854), (0.024645, -0.219645, 0.118588))
S0_IN_BASE = _MOUNT @ homogeneous(np.eye(3), (0.055695, 0.0, 0.011038))

NEUTRAL = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)  # baxter_interface move_to_neutral


class BaxterRightArm(ChainPlatform):
    """Rethink Baxter's right arm.

    Parameters
    ----------
    tool_length : float
        d7, metres from the w1/w2 axes' intersection to the tool point:
        0.229525 (`hand` frame, default), 0.254525 (electric gripper
        endpoint), 0.28 (the thesis's tool).
    frame : {"base", "s0"}
        Base frame of the platform: Baxter's ``base`` (torso) frame, or the
        frame of the s0 joint where the DH chain starts.
    """

    name = "baxter"
    aliases = ()
    joint_names = JOINT_NAMES
    description = "Rethink Baxter right arm, 7 joints (joint_recorder CSV, ROS trajectory)"
    # joint_recorder's default and the trajectory action server's loop rate
    # (shared/reference/baxter.md sections 4.1 and 5)
    controller_rate = 100.0

    def __init__(self, tool_length: float = 0.229525, frame: str = "base"):
        if frame not in ("base", "s0"):
            raise ValidationError(f"frame must be 'base' or 's0', got {frame!r}")
        if isinstance(tool_length, bool) or not isinstance(tool_length, (int, float)) \
                or not 0 <= tool_length < 1:  # a word or NaN, too
            raise ValidationError(f"tool_length must be a number in [0, 1) metres, "
                                  f"got {tool_length!r}")
        rows = [(o, tool_length if d is None else d / 1000.0, a / 1000.0, al)
                for o, d, a, al in DH_TABLE_MM]
        chain = dh_chain(JOINT_NAMES, rows, base=S0_IN_BASE if frame == "base" else None)
        limits = JointLimits(JOINT_NAMES, LOWER, UPPER, VELOCITY, ACCELERATION, JERK)
        super().__init__(chain, limits, {"tool_length": float(tool_length), "frame": frame},
                         home=np.array(NEUTRAL))

    def standard_motions(self) -> dict:
        """"sweep", "reach" and "raise" (see stx.core.registration.motions), computed once."""
        if "_standard_motions" not in self.__dict__:
            from .standard_motions import standard_motions

            self._standard_motions = standard_motions(self)
        return dict(self._standard_motions)
