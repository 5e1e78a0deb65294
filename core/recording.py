"""What a reader returns: a demonstration in its source platform's frame."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from .errors import ValidationError
from .path import CartesianPath, Posture
from .trajectory import JointTrajectory


@dataclass(frozen=True, eq=False)
class Recording:
    """A demonstrated motion read from a file.

    Parameters
    ----------
    platform : str
        Name of the platform whose motion this is (``"human"``, ``"motoman"``).
    path : CartesianPath
        End-effector path in that platform's base frame (metres, seconds),
        with orientations and landmarks when the source has them.
    joints : JointTrajectory, optional
        The joint-space motion, when the source has it (robot programs,
        motion capture angles).
    source : str
        The file it came from.
    notes : mapping
        JSON-ready facts learned while reading (``fps``, ``glitches_repaired``,
        ``format``...), for reports. ``platform_parameters``, when present,
        are the keyword arguments that rebuild the platform model the path
        was computed with (a subject's ASF, a tool length).
    coded : tuple (Skill, MotionDictionary), optional
        When the recording is a skill file: its codes and the dictionary they
        decode with. ``path`` is then the decoded path, and a transfer decodes
        these codes (towards its goal) instead of coding the path again.
    """

    platform: str
    path: CartesianPath
    joints: JointTrajectory | None = None
    source: str = ""
    notes: Mapping[str, object] = field(default_factory=dict)
    coded: tuple | None = None

    def __post_init__(self):
        if not isinstance(self.path, CartesianPath):
            raise ValidationError("a recording's path must be a CartesianPath")
        if self.path.frame and self.path.frame != self.platform:
            raise ValidationError(f"a recording of platform {self.platform!r} has its path in "
                                  f"frame {self.path.frame!r}: give the path in the "
                                  f"platform's base frame")
        if self.joints is not None and len(self.joints) != len(self.path):
            raise ValidationError(f"recording has {len(self.path)} path samples but "
                                  f"{len(self.joints)} joint samples")
        object.__setattr__(self, "notes", MappingProxyType(dict(self.notes)))

    @classmethod
    def of_program(cls, trajectory: JointTrajectory, platform, source: str,
                   notes: Mapping) -> "Recording":
        """A robot program as a source: ``platform``'s joint motion and its tool path
        (with orientations) by forward kinematics in the platform's base frame, carrying
        the program's joints as its :class:`~stx.core.path.Posture`; the notes gain
        ``platform_parameters``, which rebuild the model."""
        poses = platform.fk(trajectory.positions)
        posture = Posture(platform.name, trajectory.joint_names, trajectory.positions)
        path = CartesianPath(trajectory.t, poses[:, :3, 3], poses[:, :3, :3], platform.name,
                             posture=posture)
        notes = {**notes, "platform_parameters": dict(platform.parameters)}
        return cls(platform.name, path, trajectory, source, notes)
