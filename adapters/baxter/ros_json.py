"""Baxter's trajectory JSON: a ROS ``trajectory_msgs/JointTrajectory``
(:mod:`stx.core.ros_trajectory`) with Baxter's file names (``right_s0``...), which a few
lines of Python on the robot's side turn into a ``FollowJointTrajectory`` goal for
``robot/limb/right/follow_joint_trajectory``. Writing refuses a trajectory beyond
the arm's limits; reading holds a file to at least 2 points, ``time_from_start``
increasing and at most one day.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

from stx.core import ros_trajectory
from stx.core.trajectory import JointTrajectory
from stx.core.verification import check_writable

from .playback import arm_trajectory, right_arm_names


def to_message(trajectory: JointTrajectory, platform, frame_id: str = "base") -> dict:
    """The JointTrajectory message (a dict) for the right arm; LimitError beyond the limits."""
    check = partial(_check, platform=platform)
    return ros_trajectory.to_message(arm_trajectory(trajectory, platform),
                                     right_arm_names(platform), frame_id, check=check)


def _check(as_written: JointTrajectory, platform) -> None:
    check_writable(as_written, platform, "to write the trajectory JSON")


def write_ros_json(trajectory: JointTrajectory, destination, platform, indent=None) -> Path:
    """Write the JSON file atomically; returns its path."""
    return ros_trajectory.write_ros_json(arm_trajectory(trajectory, platform), destination,
                                         right_arm_names(platform), indent,
                                         check=partial(_check, platform=platform))


def looks_like_ros_json(head: bytes) -> bool:
    """True when a file's first bytes open a JSON object naming Baxter's right-arm joints."""
    text = head.decode("utf-8", "replace").lstrip("\ufeff \t\r\n")
    return text.startswith("{") and '"joint_names"' in text and '"right_s0"' in text


def read_ros_json(path, platform) -> JointTrajectory:
    """The right arm's trajectory in a JSON file :func:`write_ros_json` writes (or ROS
    tools dump in the same shape); see :func:`stx.core.ros_trajectory.read_ros_json`."""
    return ros_trajectory.read_ros_json(path, right_arm_names(platform), platform.joint_names,
                                        arm="Baxter's right arm")
