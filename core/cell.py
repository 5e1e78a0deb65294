"""The robot's cell: a box in its base frame that the arm must stay inside.

A robot's reach is not its cell: a table, a fixture or the floor it is
mounted on takes part of the space the joints could sweep. A :class:`Cell`
is an axis-aligned box in the robot's base frame (each side may be open),
like the NX100's cube interference areas. The arm is inside it when its
tool point and every joint that the joints move (elbow, wrist, ... : the
origins of :meth:`~stx.core.kinematics.SerialChain.fk_all` that move; the
base and the joints fixed to it are where the robot is mounted and are not
checked) are inside. A program is checked on the motion it really makes:
the joints interpolated between its points (:func:`dense_joint_path`).

Units: metres, base frame of the robot.

    >>> cell = Cell.parse(["z>=0", "x<=0.6"])
    >>> cell.describe()
    'x <= 0.6 m, z >= 0 m'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .deviation import DENSE_STEP, dense_joint_path
from .errors import InputError, LimitError

#: Farthest a cell side may be from the robot's base, metres: a cell is metres across.
MAX_BOUND = 1000.0
AXES = "xyz"
#: Frames per forward-kinematics call of a check (its 4x4 frames of every joint).
CHUNK = 10_000
_BOUND = re.compile(r"^\s*([xyzXYZ])\s*(>=|<=)\s*([-+0-9.eE]+)\s*$")


@dataclass(frozen=True, eq=False)
class Cell:
    """A box ``lower <= p <= upper`` (each (3,), metres, +-inf for an open side)."""

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        try:  # copies, read-only: a caller's array changed later does not move the cell
            lower = np.array(self.lower, dtype=float).reshape(3)
            upper = np.array(self.upper, dtype=float).reshape(3)
        except (TypeError, ValueError):
            raise InputError(f"a cell's lower and upper bounds are 3 numbers each (x, y, z "
                             f"metres), got {self.lower!r} and {self.upper!r}") from None
        lower.setflags(write=False)
        upper.setflags(write=False)
        if np.isnan(lower).any() or np.isnan(upper).any():
            raise InputError("a cell bound is not a number")
        if (lower > upper).any():
            k = int(np.argmax(lower > upper))
            raise InputError(f"the cell is empty: {AXES[k]} >= {lower[k]:g} and "
                             f"{AXES[k]} <= {upper[k]:g} m")
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    @classmethod
    def parse(cls, bounds: Sequence[str], source: str = "--cell") -> "Cell":
        """A cell from bounds such as ``"z>=0.02"`` or ``"x<=0.6"`` (metres); a repeated
        side keeps the tighter bound. InputError naming the bound if one does not parse."""
        if isinstance(bounds, str):  # one bound, not its characters
            bounds = [bounds]
        lower, upper = np.full(3, -np.inf), np.full(3, np.inf)
        for text in bounds:
            match = _BOUND.match(str(text))
            value = None
            if match:
                try:
                    value = float(match.group(3))
                except ValueError:
                    pass
            if value is None or not np.isfinite(value):
                raise InputError(f"{text!r} is not a bound like z>=0.02 or x<=0.6 "
                                 "(x, y or z, >= or <=, metres)", source=source)
            if abs(value) > MAX_BOUND:
                raise InputError(f"{text!r}: a cell side {value:g} m from the robot's base "
                                 f"is beyond +-{MAX_BOUND:g} m", source=source)
            k = AXES.index(match.group(1).lower())
            if match.group(2) == ">=":
                lower[k] = max(lower[k], value)
            else:
                upper[k] = min(upper[k], value)
        return cls(lower, upper)

    def describe(self) -> str:
        """The bounds as text, e.g. ``'x <= 0.6 m, z >= 0 m'``."""
        parts = []
        for k, axis in enumerate(AXES):
            if np.isfinite(self.lower[k]):
                parts.append(f"{axis} >= {self.lower[k]:g} m")
            if np.isfinite(self.upper[k]):
                parts.append(f"{axis} <= {self.upper[k]:g} m")
        return ", ".join(parts) or "no bounds"

    def to_dict(self) -> dict:
        """JSON-ready: ``{"lower": [...], "upper": [...]}``, None for an open side."""
        def side(v):
            return [float(x) if np.isfinite(x) else None for x in v]
        return {"lower": side(self.lower), "upper": side(self.upper)}

    def shrunk(self, clearance: float) -> "Cell":
        """The cell with every closed side moved ``clearance`` metres inwards
        (InputError, in the user's bounds, if it is narrower than twice that)."""
        narrow = (self.upper - self.lower) < 2 * clearance
        if narrow.any():
            k = int(np.argmax(narrow))
            raise InputError(f"the cell is {self.upper[k] - self.lower[k]:g} m wide along "
                             f"{AXES[k]} ({self.describe()}); the arm is kept {clearance * 1000:g} "
                             f"mm inside its sides, so it must be {2 * clearance * 1000:g} mm "
                             "wide at least", source="--cell")
        return Cell(self.lower + clearance, self.upper - clearance)

    def outside(self, points) -> np.ndarray:
        """Distance (...,) metres from each point (..., 3) to the box; 0 inside."""
        p = np.asarray(points, dtype=float)
        if p.shape[-1:] != (3,):
            raise InputError(f"cell points are (..., 3) metres, got shape {p.shape}")
        gap = np.maximum(np.maximum(self.lower - p, p - self.upper), 0.0)
        return np.sqrt((gap ** 2).sum(axis=-1))

    def push(self, points) -> np.ndarray:
        """The shift (3,) metres that moves the bounding box of ``points`` (n, 3) inside
        the cell along each axis it leaves it by, no further; where the box is wider
        than the cell, the shift that centres it; 0 along axes it keeps to."""
        p = np.asarray(points, dtype=float)
        if p.size == 0 or p.shape[-1] != 3:
            raise InputError(f"cell points are (n >= 1, 3) metres, got shape {p.shape}")
        p = p.reshape(-1, 3)
        low, high = p.min(axis=0), p.max(axis=0)
        below, above = self.lower - low, high - self.upper
        shift = np.where(below > 0, below, np.where(above > 0, -above, 0.0))
        both = (below > 0) & (above > 0)  # both sides closed: no inf - inf below
        shift[both] = (self.lower[both] + self.upper[both] - low[both] - high[both]) / 2
        return shift

    def contains(self, points) -> np.ndarray:
        """Whether each point (..., 3) is inside (bool (...,))."""
        return self.outside(points) == 0.0

    def depths(self, platform, q, clearance: float = 0.0) -> tuple[list, np.ndarray]:
        """``(names, depth)``: the points checked (:func:`checked_points`) and how far
        (n, points) metres each lies outside the cell shrunk by ``clearance`` at
        each of the joint angles ``q`` (n, dof; radians)."""
        names, frames = checked_points(platform)
        q = np.atleast_2d(np.asarray(q, dtype=float))
        box = self.shrunk(clearance) if clearance else self
        depth = [box.outside(platform.fk_all(q[i:i + CHUNK])[:, frames][..., :3, 3])
                 for i in range(0, len(q), CHUNK)]
        return names, np.vstack(depth) if depth else np.zeros((0, len(names)))

    def check(self, platform, q, clearance: float = 0.0) -> "CellReport":
        """Where the arm at joint angles ``q`` (n, dof; radians) leaves the cell, or
        comes closer than ``clearance`` metres to one of its sides from inside."""
        names, depth = self.depths(platform, q, clearance)
        return self.report(names, depth, platform.name, clearance)

    def report(self, names, depth, robot: str = "the robot",
               clearance: float = 0.0) -> "CellReport":
        """The :class:`CellReport` of the ``depths`` ``(names, depth (n, points))``."""
        if not len(depth):
            return CellReport(self, 0, 0, 0.0, 0, None, robot, clearance)
        per_frame = depth.max(axis=1)
        worst = int(np.argmax(per_frame))
        point = names[int(np.argmax(depth[worst]))] if per_frame[worst] > 0 else None
        return CellReport(self, len(depth), int((per_frame > 0).sum()), float(per_frame[worst]),
                          worst, point, robot, clearance)


@dataclass(frozen=True, eq=False)
class CellReport:
    """Where a joint path leaves a cell: ``outside`` of ``frames`` frames, the
    worst ``worst_distance`` metres outside at ``worst_frame`` (its point
    ``worst_point``: ``"tool"`` or a joint's name; None when all are inside).
    With a ``clearance`` (metres) the frames are measured against the cell
    shrunk by it."""

    cell: Cell
    frames: int
    outside: int
    worst_distance: float
    worst_frame: int
    worst_point: str | None
    robot: str = "the robot"
    clearance: float = 0.0

    @property
    def ok(self) -> bool:
        return self.outside == 0

    def message(self, suggest_fit: bool = False) -> str:
        """One line: how many frames take the arm out of the cell, the worst and where."""
        point = point_name(self.worst_point)
        bounds = self.cell.describe()
        if self.clearance:
            bounds += f", kept {self.clearance * 1000:g} mm inside"
        text = (f"{self.outside} of {self.frames} frames take {self.robot}'s arm out of the "
                f"cell ({bounds}): worst {self.worst_distance * 1000:.1f} mm outside, its "
                f"{point} at frame {self.worst_frame}")
        return text + ("; --fit-workspace scales and shifts the path to fit" if suggest_fit else "")

    def to_dict(self) -> dict:
        return {"cell": self.cell.to_dict(), "bounds": self.cell.describe(),
                "frames": self.frames, "outside": self.outside,
                "worst_distance": self.worst_distance, "worst_frame": self.worst_frame,
                "worst_point": self.worst_point, "clearance": self.clearance}


def point_name(name: str) -> str:
    """A checked point for messages: ``"tool point"`` or ``"joint NAME"``."""
    return "tool point" if name == "tool" else f"joint {name}"


def checked_points(platform) -> tuple[list, np.ndarray]:
    """``(names, frame indices)`` of the points a cell check looks at: every frame of
    ``platform.fk_all`` whose origin the joints move (joint names; ``"tool"`` last)."""
    limits = platform.limits
    rng = np.random.default_rng(0)
    q = np.vstack([limits.lower, limits.upper, rng.uniform(limits.lower, limits.upper,
                                                           (6, platform.dof))])
    origins = platform.fk_all(q)[..., :3, 3]  # (8, dof + 1, 3)
    moves = np.ptp(origins, axis=0).max(axis=1) > 1e-9
    moves[-1] = True  # the tool point is always checked
    frames = np.flatnonzero(moves)
    names = [*platform.joint_names, "tool"]
    return [names[k] for k in frames], frames


def check_program(platform, q, cell: Cell | None, what: str = "program point"):
    """The :class:`CellReport` of the joint moves through the points ``q`` (n, dof;
    radians), sampled every :data:`~stx.core.deviation.DENSE_STEP` rad; LimitError
    naming the point if they take the arm out of ``cell``. None if ``cell`` is None."""
    if cell is None:
        return None
    dense, index = dense_joint_path(q)
    report = cell.check(platform, dense)
    if not report.ok:
        k = int(index[report.worst_frame])
        point = point_name(report.worst_point)
        raise LimitError(f"{what} {k} or the move after it takes {platform.name}'s {point} "
                         f"{report.worst_distance * 1000:.1f} mm out of the cell "
                         f"({cell.describe()})")
    return report
