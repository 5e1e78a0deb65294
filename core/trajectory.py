"""Time-stamped joint trajectories: what IK produces and retiming refines.

Units: seconds and radians (rad/s, rad/s^2 for the derivatives).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .errors import ValidationError
from .validation import check_finite_array, check_times


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Joint positions over time for a named set of joints.

    Parameters
    ----------
    t : array-like, shape (n,)
        Strictly increasing time stamps, seconds.
    positions : array-like, shape (n, dof)
        Joint angles, radians.
    joint_names : sequence of str, length dof
        Unique joint names, in column order.
    velocities, accelerations : array-like, shape (n, dof), optional
        rad/s and rad/s^2, when known (a retimed trajectory has them).
    """

    t: np.ndarray
    positions: np.ndarray
    joint_names: tuple
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None

    def __post_init__(self):
        if isinstance(self.joint_names, str) or self.joint_names is None:  # not its letters
            raise ValidationError(f"joint_names must be a sequence of names, got "
                                  f"{self.joint_names!r}")
        names = tuple(str(n) for n in self.joint_names)
        if len(set(names)) != len(names):
            raise ValidationError(f"joint names are not unique: {list(names)}")
        if not names:
            raise ValidationError("a joint trajectory needs at least one joint")
        object.__setattr__(self, "joint_names", names)
        t = check_times(self.t, "t")
        object.__setattr__(self, "t", t)
        shape = (t.size, len(names))
        object.__setattr__(self, "positions", check_finite_array(self.positions, "positions", shape))
        for attr in ("velocities", "accelerations"):
            value = getattr(self, attr)
            if value is not None:
                object.__setattr__(self, attr, check_finite_array(value, attr, shape))

    def __len__(self) -> int:
        return self.t.size

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def replace(self, **changes) -> "JointTrajectory":
        return replace(self, **changes)

    def column(self, joint: str) -> np.ndarray:
        """Positions of one joint, shape (n,)."""
        try:
            return self.positions[:, self.joint_names.index(joint)]
        except ValueError:
            raise ValidationError(f"no joint {joint!r}; joints are {list(self.joint_names)}") from None

    def largest_step(self) -> dict | None:
        """The largest joint step between consecutive samples: ``{"value" (rad), "joint",
        "frame" (the later sample), "t" (s, its time)}``; None for fewer than 2 samples."""
        if len(self) < 2:
            return None
        steps = np.abs(np.diff(self.positions, axis=0))
        i, j = np.unravel_index(int(np.argmax(steps)), steps.shape)
        return {"value": float(steps[i, j]), "joint": self.joint_names[j], "frame": int(i + 1),
                "t": float(self.t[i + 1])}

    def reordered(self, joint_names, what: str | None = None) -> "JointTrajectory":
        """The same motion with its columns in the order of ``joint_names`` (the same
        joints, any order), derivatives too; ValidationError naming ``what`` (the joints
        wanted, e.g. ``"ur5's"``) otherwise."""
        want = tuple(joint_names)
        if sorted(self.joint_names) != sorted(want):
            raise ValidationError(f"trajectory joints {list(self.joint_names)} are not "
                                  f"{what or 'the joints'} {list(want)}")
        order = [self.joint_names.index(j) for j in want]

        def pick(a):
            return None if a is None else a[:, order]

        return JointTrajectory(self.t, self.positions[:, order], want, pick(self.velocities),
                               pick(self.accelerations))
