"""Baxter files as motion sources (the ``stx_readers`` hook).

A playback CSV (``joint_recorder.py``'s, or stx's) or a trajectory JSON
becomes a :class:`~stx.core.Recording`: the right arm's joint trajectory,
and its tool path by forward kinematics in Baxter's ``base`` frame, with the
tool orientations. It carries no ``shoulder``/``elbow``/``wrist`` landmarks:
those name a human arm, whose elbow rests differently (see :mod:`.swivel`).
"""

from __future__ import annotations

from pathlib import Path

from stx.core.recording import Recording

from .playback import looks_like_playback, parse_playback
from .ros_json import looks_like_ros_json, read_ros_json


def _platform(platform):
    if platform is None:
        from .platform import BaxterRightArm

        return BaxterRightArm()
    return platform


class BaxterPlaybackReader:
    """Baxter joint trajectory CSV (joint_recorder / playback), claimed by its header."""

    name = "baxter-csv"
    platform_name = "baxter"
    extensions = (".csv",)
    options = ()

    def claims(self, path: Path, head: bytes) -> bool:
        first = head.decode("utf-8", "replace").splitlines()[:1]
        return bool(first) and looks_like_playback(first[0])

    def read(self, path, platform=None, **options) -> Recording:
        platform = _platform(platform)
        parsed = parse_playback(path)
        return Recording.of_program(parsed.right_arm(platform), platform, str(path), parsed.notes())


class BaxterTrajectoryJsonReader:
    """ROS JointTrajectory JSON of Baxter's right arm, claimed by its joint names."""

    name = "baxter-json"
    platform_name = "baxter"
    extensions = (".json",)
    options = ()

    def claims(self, path: Path, head: bytes) -> bool:
        return looks_like_ros_json(head)

    def read(self, path, platform=None, **options) -> Recording:
        platform = _platform(platform)
        trajectory = read_ros_json(path, platform)
        return Recording.of_program(trajectory, platform, str(path),
                              {"format": "baxter-json", "samples": len(trajectory)})
