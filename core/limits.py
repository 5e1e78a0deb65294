"""Per-joint limits: position, velocity, acceleration and jerk (SI: rad, s).

:data:`PLAUSIBLE` is the range stx accepts for a velocity, acceleration or
jerk limit a user gives in a ``--limits`` file (``--speed-scale`` has its own
range, :data:`MIN_SPEED_SCALE`). The floors, 0.01 rad/s, rad/s^2 and rad/s^3, are
slower than any robot joint is limited to, and keep retiming tractable: the
retimer checks the motion at 1 kHz, and at the floors 22 waypoints of an
ordinary arm motion already last 6 minutes (a velocity of 1e-300 rad/s made
it try to allocate terabytes). The ceilings, 100 rad/s (955 rpm at the
joint), 10^4 rad/s^2 and 10^6 rad/s^3, are beyond the fastest robot or human
joints (stx's human arm model goes to 20 rad/s, 400 rad/s^2, 2e4 rad/s^3)
and keep the squares and cubes the retimer forms far from overflowing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import LimitError, ValidationError
from .validation import check_finite_array

#: (lowest, highest) limit stx accepts from a user, per quantity, SI units
PLAUSIBLE = {"velocity": (1e-2, 1e2), "acceleration": (1e-2, 1e4), "jerk": (1e-2, 1e6)}
UNITS = {"velocity": "rad/s", "acceleration": "rad/s^2", "jerk": "rad/s^3"}


#: The slowest ``speed_scale`` (:meth:`JointLimits.scaled`): the same motion 100 times
#: as long. Slower still, a demonstration's retiming would run for hours and its samples
#: take gigabytes (a scale of 1e-300 tried to allocate terabytes). The command line's
#: ``--speed-scale`` options take the same range.
MIN_SPEED_SCALE = 0.01


def plausible_range(quantity: str) -> str:
    """``PLAUSIBLE[quantity]`` in words, e.g. "[0.01, 100] rad/s"."""
    low, high = PLAUSIBLE[quantity]
    return f"[{low:g}, {high:g}] {UNITS[quantity]}"


def is_plausible(quantity: str, value: float) -> bool:
    """Whether ``value`` lies within ``PLAUSIBLE[quantity]``."""
    low, high = PLAUSIBLE[quantity]
    return low <= value <= high


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Limits of a platform's joints.

    Parameters
    ----------
    joint_names : sequence of str, length dof
    lower, upper : array-like, shape (dof,)
        Position limits, radians; lower < upper.
    velocity : array-like, shape (dof,)
        Maximum speed, rad/s, positive.
    acceleration : array-like, shape (dof,)
        Maximum acceleration, rad/s^2, positive.
    jerk : array-like, shape (dof,)
        Maximum jerk, rad/s^3, positive.
    """

    joint_names: tuple
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def __post_init__(self):
        names = tuple(str(n) for n in self.joint_names)
        if len(set(names)) != len(names) or not names:
            raise ValidationError(f"joint names must be unique and non-empty: {list(names)}")
        object.__setattr__(self, "joint_names", names)
        dof = len(names)
        for attr in ("lower", "upper", "velocity", "acceleration", "jerk"):
            object.__setattr__(self, attr, check_finite_array(getattr(self, attr), attr, (dof,)))
        bad = self.lower >= self.upper
        if bad.any():
            i = int(np.argmax(bad))
            raise ValidationError(f"joint {names[i]!r}: lower limit {self.lower[i]:.6g} rad "
                                  f"is not below upper limit {self.upper[i]:.6g} rad")
        for attr in ("velocity", "acceleration", "jerk"):
            values = getattr(self, attr)
            if (values <= 0).any():
                i = int(np.argmax(values <= 0))
                raise ValidationError(f"joint {names[i]!r}: {attr} limit must be positive, "
                                      f"got {values[i]:.6g}")

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def scaled(self, speed_scale: float) -> "JointLimits":
        """Velocity, acceleration and jerk scaled by ``speed_scale`` in [MIN_SPEED_SCALE, 1].

        Velocity scales by f, acceleration by f^2 and jerk by f^3, which is
        what slowing the same motion down in time by 1/f does.
        """
        f = float(speed_scale)
        if not MIN_SPEED_SCALE <= f <= 1:
            raise ValidationError(f"speed scale must be in [{MIN_SPEED_SCALE:g}, 1] (at "
                                  f"{MIN_SPEED_SCALE:g} the motion takes "
                                  f"{1 / MIN_SPEED_SCALE:g} times as long), got {speed_scale!r}")
        return JointLimits(self.joint_names, self.lower, self.upper,
                           self.velocity * f, self.acceleration * f ** 2, self.jerk * f ** 3)

    def with_overrides(self, overrides: dict) -> "JointLimits":
        """Replace limits per joint: ``{joint: {"velocity": .., "acceleration": .., "jerk": ..,
        "lower": .., "upper": ..}}``, any subset."""
        values = {a: np.array(getattr(self, a)) for a in
                  ("lower", "upper", "velocity", "acceleration", "jerk")}
        for joint, spec in overrides.items():
            if joint not in self.joint_names:
                raise ValidationError(f"no joint {joint!r}; joints are {list(self.joint_names)}")
            if not isinstance(spec, dict):
                raise ValidationError(f"limits of joint {joint!r} must be an object")
            for key, value in spec.items():
                if key not in values:
                    raise ValidationError(f"joint {joint!r}: unknown limit {key!r}")
                try:
                    values[key][self.joint_names.index(joint)] = float(value)
                except (TypeError, ValueError):
                    raise ValidationError(f"joint {joint!r}: {key} must be a number, "
                                          f"got {value!r}") from None
        return JointLimits(self.joint_names, **values)

    def outside(self, q, tol: float = 1e-9) -> np.ndarray:
        """Mask (n, dof): where joint positions ``q`` (n, dof) rad leave the limits by more
        than ``tol`` rad."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        return (q < self.lower - tol) | (q > self.upper + tol)

    def check_positions(self, q, tol: float = 1e-9, what: str = "waypoint") -> None:
        """Raise LimitError naming the first sample and joint of ``q`` (n, dof) outside the limits."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.shape[-1] != len(self.joint_names):
            raise ValidationError(f"{what}s have {q.shape[-1]} joints, the limits "
                                  f"{len(self.joint_names)} ({', '.join(self.joint_names)})")
        if not np.isfinite(q).all():
            i, j = (int(v) for v in np.argwhere(~np.isfinite(q))[0])
            raise ValidationError(f"{what} {i} has joint {self.joint_names[j]!r} at {q[i, j]}")
        bad = self.outside(q, tol)
        if bad.any():
            i, j = (int(v) for v in np.argwhere(bad)[0])
            raise LimitError(
                f"{what} {i} is outside the limits of joint {self.joint_names[j]!r}: "
                f"{q[i, j]:.6g} rad not in [{self.lower[j]:.6g}, {self.upper[j]:.6g}]")

    def to_dict(self) -> dict:
        return {name: {"lower": float(self.lower[i]), "upper": float(self.upper[i]),
                       "velocity": float(self.velocity[i]),
                       "acceleration": float(self.acceleration[i]), "jerk": float(self.jerk[i])}
                for i, name in enumerate(self.joint_names)}
