"""How far a robot's tool path strays from the path it was asked to follow."""

from __future__ import annotations

import numpy as np

from .errors import ValidationError

#: Largest joint step (rad) between the samples of a program's joint moves.
DENSE_STEP = 0.002


def segment_fractions(pieces) -> np.ndarray:
    """``0/k, 1/k, ..., (k-1)/k`` for every ``k`` of ``pieces`` (ints >= 1), one after
    the other: shape (sum(pieces),), where each segment's new points lie along it."""
    pieces = np.asarray(pieces, dtype=int)
    of_point = np.repeat(pieces, pieces)
    first = np.repeat(np.cumsum(pieces) - pieces, pieces)
    return (np.arange(of_point.size) - first) / of_point


def dense_joint_path(q, step: float = DENSE_STEP) -> tuple[np.ndarray, np.ndarray]:
    """A program's joint moves sampled finely: ``(dense (m, dof), index (m,))``.

    ``q`` (n, dof) radians are the program's points; between two of them the
    joints move linearly (a joint move), sampled so no joint steps more than
    ``step`` rad. ``index[i]`` is the program point each dense sample starts from.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if len(q) < 2:
        return q.copy(), np.zeros(len(q), dtype=int)
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    pieces = np.maximum(np.ceil(steps / step).astype(int), 1)
    u = segment_fractions(pieces)
    dense = np.vstack([np.repeat(q[:-1], pieces, axis=0)
                       + u[:, None] * np.repeat(np.diff(q, axis=0), pieces, axis=0), q[-1:]])
    index = np.append(np.repeat(np.arange(len(q) - 1), pieces), len(q) - 1)
    return dense, index


def densify(points, spacing: float) -> np.ndarray:
    """Points (m, 3) of a polyline with extra points so no gap exceeds ``spacing`` metres."""
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return points
    gaps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    pieces = np.maximum(np.ceil(gaps / spacing).astype(int), 1)
    u = segment_fractions(pieces)
    start = np.repeat(points[:-1], pieces, axis=0)
    step = np.repeat(np.diff(points, axis=0), pieces, axis=0)
    return np.vstack([start + u[:, None] * step, points[-1:]])


def path_deviation(target, tool_path, spacing: float = 2e-4) -> np.ndarray:
    """Distance (n,) metres from each target point to the tool path.

    Parameters
    ----------
    target : array-like, shape (n, 3)
        The points the robot was asked to pass through, metres.
    tool_path : array-like, shape (m, 3)
        The tool point along the robot's motion, sampled densely enough that
        straight segments between samples follow it (metres).
    spacing : float
        The tool path is densified to this spacing; the distances are exact
        to within half of it.
    """
    from scipy.spatial import cKDTree

    target = np.asarray(target, dtype=float)
    tool = np.asarray(tool_path, dtype=float)
    if target.ndim != 2 or target.shape[1] != 3 or tool.ndim != 2 or tool.shape[1] != 3 \
            or not len(target) or not len(tool):
        raise ValidationError(f"deviation needs (n, 3) and (m, 3) points, got {target.shape} "
                              f"and {tool.shape}")
    return cKDTree(densify(tool, spacing)).query(target)[0]
