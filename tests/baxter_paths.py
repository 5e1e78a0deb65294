"""Smooth Baxter motions for the IK, file and CAN tests: joint paths and their FK.

The paths are built in joint space and mapped by forward kinematics, so every
target is reachable by construction and the joint path that produced it is
known (the tests compare against it where the problem pins it down).
"""

import numpy as np

from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.swivel import arm_points, human_elbow, robot_swivel
from stx.core import CartesianPath, JointTrajectory

FREQUENCIES = np.array([0.31, 0.23, 0.19, 0.27, 0.41, 0.29, 0.37])  # Hz
AMPLITUDES = np.array([0.5, 0.3, 0.5, 0.4, 0.5, 0.3, 0.5])          # rad


def joint_motion(arm=None, n=1000, duration=10.0, scale=1.0):
    """(t (n,), q (n, 7)): sinusoids about the neutral pose, inside the limits."""
    arm = arm or BaxterRightArm()
    t = np.linspace(0.0, duration, n)
    q = np.asarray(arm.home) + scale * AMPLITUDES * np.sin(2 * np.pi * np.outer(t, FREQUENCIES) * 0.5)
    arm.limits.check_positions(q)
    return t, q


def tool_path(arm, t, q, orientations=True, landmarks=False) -> CartesianPath:
    """The tool path of joint path q (n, 7), in Baxter's base frame.

    With ``landmarks``, a human arm (0.4 m upper arm and forearm) shares
    Baxter's shoulder and wrist points and holds its elbow at the swivel
    angle Baxter's has along q, so following the human means recovering q.
    """
    pose = arm.fk(q)
    marks = {}
    if landmarks:
        s, _, w = arm_points(arm, q)
        marks = {"shoulder": s, "elbow": human_elbow(s, w, robot_swivel(arm, q), 0.4, 0.4),
                 "wrist": w}
    return CartesianPath(t, pose[:, :3, 3], pose[:, :3, :3] if orientations else None,
                         "baxter", marks)


def slow_trajectory(arm=None, n=200, duration=8.0) -> JointTrajectory:
    """A joint trajectory well within the velocity limits (for file tests)."""
    arm = arm or BaxterRightArm()
    t, q = joint_motion(arm, n, duration, scale=0.5)
    return JointTrajectory(t, q, arm.joint_names)
