"""Time-stamped Cartesian paths: what sources produce and controllers consume.

Units: seconds and metres; orientations are rotation matrices.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .errors import ValidationError
from .sim3 import Sim3
from .validation import check_finite_array, check_rotations, check_times


@dataclass(frozen=True, eq=False)
class CartesianPath:
    """A time-stamped path of one point (the end effector), in one platform's frame.

    Parameters
    ----------
    t : array-like, shape (n,)
        Strictly increasing time stamps, seconds.
    positions : array-like, shape (n, 3)
        End-effector positions, metres, in the base frame of ``frame``.
    orientations : array-like, shape (n, 3, 3), optional
        End-effector orientations as rotation matrices (columns are the tool
        axes in the base frame). None when the source has no orientation.
    frame : str
        Name of the platform whose base frame the coordinates are in.
    landmarks : mapping of str to array-like of shape (n, 3), optional
        Other named points moving with the path, metres, same frame (for a
        human arm: ``shoulder``, ``elbow``, ``wrist``).
    posture : Posture, optional
        The joints of the arm that made the path, frame by frame (a robot
        program's), for an IK that drives the same arm to follow.
    """

    t: np.ndarray
    positions: np.ndarray
    orientations: np.ndarray | None = None
    frame: str = ""
    landmarks: Mapping[str, np.ndarray] = field(default_factory=dict)
    posture: "Posture | None" = None

    def __post_init__(self):
        t = check_times(self.t, "t")
        n = t.size
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "positions",
                           check_finite_array(self.positions, "positions", (n, 3)))
        if self.orientations is not None:
            rot = check_finite_array(self.orientations, "orientations", (n, 3, 3))
            object.__setattr__(self, "orientations", check_rotations(rot, "orientations"))
        if not isinstance(self.frame, str):
            raise ValidationError(f"frame must be a platform name, got {self.frame!r}")
        marks = {}
        for name, points in dict(self.landmarks).items():
            marks[str(name)] = check_finite_array(points, f"landmark {name!r}", (n, 3))
        object.__setattr__(self, "landmarks", MappingProxyType(marks))
        if self.posture is not None:
            if not isinstance(self.posture, Posture):
                raise ValidationError("a path's posture must be a Posture")
            if len(self.posture.positions) != n:
                raise ValidationError(f"the path has {n} samples but its posture "
                                      f"{len(self.posture.positions)}")

    def __len__(self) -> int:
        return self.t.size

    @property
    def duration(self) -> float:
        """Seconds from the first to the last sample."""
        return float(self.t[-1] - self.t[0])

    def transformed(self, transform: Sim3, frame: str) -> "CartesianPath":
        """The same path mapped by ``transform`` into ``frame``."""
        return CartesianPath(
            self.t, transform.apply(self.positions),
            None if self.orientations is None else transform.apply_rotation(self.orientations),
            frame, {k: transform.apply(v) for k, v in self.landmarks.items()}, self.posture)

    def replace(self, **changes) -> "CartesianPath":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def resampled(self, t_new) -> "CartesianPath":
        """Linearly interpolated at ``t_new`` (seconds, inside the path's time span).

        Orientations are dropped when resampling; landmarks and the posture are
        interpolated.
        """
        t_new = check_times(t_new, "t_new")
        if t_new[0] < self.t[0] - 1e-12 or t_new[-1] > self.t[-1] + 1e-12:
            raise ValidationError(
                f"resampling times {t_new[0]:.6g}..{t_new[-1]:.6g} s leave the path's "
                f"span {self.t[0]:.6g}..{self.t[-1]:.6g} s")

        def interp(points):
            return np.stack([np.interp(t_new, self.t, points[:, k]) for k in range(3)], axis=1)

        posture = None if self.posture is None else self.posture.replace(positions=np.stack(
            [np.interp(t_new, self.t, column) for column in self.posture.positions.T], axis=1))
        return CartesianPath(t_new, interp(self.positions), None, self.frame,
                             {k: interp(v) for k, v in self.landmarks.items()}, posture)

    def every(self, k: int) -> "CartesianPath":
        """Every ``k``-th sample (orientations, landmarks and posture kept)."""
        return CartesianPath(
            self.t[::k], self.positions[::k],
            None if self.orientations is None else self.orientations[::k], self.frame,
            {name: v[::k] for name, v in self.landmarks.items()},
            None if self.posture is None else self.posture.replace(
                positions=self.posture.positions[::k]))


@dataclass(frozen=True, eq=False)
class Posture:
    """The joint positions an arm had at each sample of a path.

    Parameters
    ----------
    platform : str
        Name of the arm (a platform) the joints are of.
    joint_names : tuple of str, length dof
    positions : array-like, shape (n, dof)
        Joint positions, radians (metres for a prismatic joint).

    A robot program read as a source carries its joints this way; an IK
    driving the same arm (same platform name and joints) follows them with
    its spare freedom, so the program's own posture is kept where the path
    leaves it a choice.
    """

    platform: str
    joint_names: tuple
    positions: np.ndarray

    def __post_init__(self):
        names = tuple(str(name) for name in self.joint_names)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "positions",
                           check_finite_array(self.positions, "posture", (None, len(names))))

    def replace(self, **changes) -> "Posture":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def of(self, platform) -> np.ndarray | None:
        """The positions (n, dof) if they are ``platform``'s joints (its name and joint
        names), else None."""
        if self.platform == platform.name and self.joint_names == tuple(platform.joint_names):
            return self.positions
        return None
