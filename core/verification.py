"""Checks of a joint trajectory against its platform's limits (``stx verify``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cell import Cell, CellReport
from .deviation import dense_joint_path
from .errors import LimitError, ValidationError
from .trajectory import JointTrajectory


@dataclass(frozen=True, eq=False)
class Verification:
    """The outcome of :func:`verify_trajectory`.

    Attributes
    ----------
    violations : list of dict
        Each ``{"sample", "joint", "kind", "value", "limit"}``; ``kind`` is
        ``"position"``, ``"velocity"`` (the move from the sample to the next) or
        ``"stored velocity"`` (the sample's own, when the trajectory has
        velocities); values in rad or rad/s.
    position_margin : ndarray, shape (dof,)
        Closest approach of each joint to either position limit, rad
        (negative when outside).
    velocity_fraction : ndarray, shape (dof,)
        Largest speed of each joint over its limit (1.0 = at the limit).
    tool_path : ndarray, shape (n, 3)
        Tool point at every sample, metres, base frame.
    cell : CellReport or None
        With a cell: where the joint moves between the samples (linear in the
        joints) leave it; each sample whose move does is a violation of kind
        ``"cell"`` (``joint``: the point that is out, ``value``: metres outside).
    """

    trajectory: JointTrajectory
    violations: list
    position_margin: np.ndarray
    velocity_fraction: np.ndarray
    tool_path: np.ndarray
    cell: CellReport | None = None

    @property
    def ok(self) -> bool:
        return not self.violations

    def to_dict(self, max_violations: int = 20) -> dict:
        names = self.trajectory.joint_names
        return {
            "ok": self.ok, "frames": len(self.trajectory), "duration": self.trajectory.duration,
            "violations": self.violations[:max_violations],
            "violation_count": len(self.violations),
            "margins": {n: {"position": float(self.position_margin[k]),
                            "velocity_fraction": float(self.velocity_fraction[k])}
                        for k, n in enumerate(names)},
            "tool_path": {"start": self.tool_path[0].tolist(), "end": self.tool_path[-1].tolist(),
                          "min": self.tool_path.min(axis=0).tolist(),
                          "max": self.tool_path.max(axis=0).tolist()},
            **({} if self.cell is None else {"cell": self.cell.to_dict()}),
        }


def segment_speeds(trajectory: JointTrajectory) -> np.ndarray:
    """Speed each segment implies, |dq| / dt, shape (n - 1, dof), rad/s."""
    return np.abs(np.diff(trajectory.positions, axis=0)) / np.diff(trajectory.t)[:, None]


def verify_trajectory(platform, trajectory: JointTrajectory, rel_tol: float = 1e-6,
                      cell: Cell | None = None) -> Verification:
    """Check every sample against ``platform``'s position limits and every
    segment's implied speed (and the stored velocities, when present)
    against its velocity limits, relative tolerance ``rel_tol``; with a
    ``cell``, the joint moves between the samples against it."""
    limits = platform.limits
    if tuple(trajectory.joint_names) != tuple(limits.joint_names):
        raise ValidationError(f"trajectory joints {list(trajectory.joint_names)} are not "
                              f"{platform.name}'s {list(limits.joint_names)}")
    q = trajectory.positions
    violations = []
    span = limits.upper - limits.lower
    low = q < limits.lower - rel_tol * span
    high = q > limits.upper + rel_tol * span
    for i, j in np.argwhere(low | high):
        violations.append({"sample": int(i), "joint": limits.joint_names[j], "kind": "position",
                           "value": float(q[i, j]),
                           "limit": float(limits.lower[j] if low[i, j] else limits.upper[j])})
    speeds = segment_speeds(trajectory) if len(trajectory) > 1 else np.zeros((0, limits.dof))
    fraction = _speed_violations(speeds, "velocity", limits, rel_tol, violations)
    if trajectory.velocities is not None:  # sample i is point i here, not the move after it
        fraction = np.vstack([fraction, _speed_violations(
            np.abs(trajectory.velocities), "stored velocity", limits, rel_tol, violations)])
    cell_report = None
    if cell is not None:
        cell_report = _cell_violations(platform, q, cell, violations)
    violations.sort(key=lambda v: (v["sample"], v["joint"]))
    margin = np.minimum(q - limits.lower, limits.upper - q).min(axis=0)
    return Verification(trajectory, violations, margin,
                        fraction.max(axis=0) if fraction.size else np.zeros(limits.dof),
                        platform.tool_positions(q), cell_report)


def _speed_violations(speeds: np.ndarray, kind: str, limits, rel_tol: float,
                      violations: list) -> np.ndarray:
    """``speeds`` (m, dof) rad/s over the velocity limits: appends to ``violations``
    each row and joint beyond them as a violation of ``kind`` at that sample, and
    returns the fraction of the limit, shape (m, dof)."""
    fraction = speeds / limits.velocity
    for i, j in np.argwhere(fraction > 1 + rel_tol):
        violations.append({"sample": int(i), "joint": limits.joint_names[j], "kind": kind,
                           "value": float(speeds[i, j]), "limit": float(limits.velocity[j])})
    return fraction


def _cell_violations(platform, q, cell: Cell, violations: list) -> CellReport:
    """The cell's report on the joint moves through ``q`` (n, dof); appends to
    ``violations`` the worst point of each sample whose move leaves the cell."""
    dense, index = dense_joint_path(q)
    names, depth = cell.depths(platform, dense)
    starts = np.searchsorted(index, np.arange(len(q)))  # each sample's move is contiguous
    worst_point = depth.argmax(axis=1)
    worst = depth.max(axis=1)
    per_sample = np.maximum.reduceat(worst, starts)
    for i in np.flatnonzero(per_sample > 0):
        k = starts[i] + int(np.argmax(worst[starts[i]:starts[i + 1] if i + 1 < len(q) else None]))
        violations.append({"sample": int(i), "joint": names[worst_point[k]], "kind": "cell",
                           "value": float(worst[k]), "limit": 0.0})
    return cell.report(names, depth, platform.name)


def check_writable(trajectory: JointTrajectory, platform, what: str) -> None:
    """Raise LimitError ("refusing WHAT: ...") when ``trajectory`` breaks the
    platform's position or velocity limits (the check ``stx verify`` makes)."""
    report = verify_trajectory(platform, trajectory)
    if not report.ok:
        v = report.violations[0]
        unit = "rad" if v["kind"] == "position" else "rad/s"
        raise LimitError(f"refusing {what}: {len(report.violations)} limit violations, "
                         f"first at sample {v['sample']}: joint {v['joint']} {v['kind']} "
                         f"{v['value']:.6g} {unit} beyond {v['limit']:.6g} {unit}")
