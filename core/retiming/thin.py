"""Fewer waypoints, same path: thin a dense joint path before retiming it.

IK gives one waypoint per frame of the demonstration (120 Hz for CMU clips),
far more than the shape of the path needs. The spline through every frame
also carries the frames' small jitter into its third derivative, which the
jerk-limited retimer then has to respect. :func:`thin_waypoints` keeps the
fewest waypoints (greedily) such that the retimer's own path through them,
:class:`~.path.WaypointPath`, stays within ``tolerance`` of every dropped
waypoint.

The distance is measured conservatively: a dropped waypoint between kept
waypoints a and b is compared with the path point at the same fraction of
chord length between a and b, which is at least as far as the nearest path
point.
"""

from __future__ import annotations

import numpy as np

from .path import WaypointPath

#: Kept waypoints to start from: one every START_EVERY (and both ends).
START_EVERY = 32
#: Refinement rounds at most; each adds the worst waypoint of every failing span.
MAX_ROUNDS = 60


def thin_waypoints(waypoints, tolerance: float, lower=None, upper=None) -> np.ndarray:
    """Indices (k,) of the waypoints to keep, increasing, first and last included.

    Parameters
    ----------
    waypoints : array-like, shape (n, dof)
        Joint positions, radians.
    tolerance : float
        Largest distance (rad, Euclidean in joint space) allowed between a
        dropped waypoint and the path through the kept ones.
    lower, upper : array-like, shape (dof,), optional
        Position limits, passed on to :class:`~.path.WaypointPath` (the path is
        split where its spline would leave them), so the path measured is the
        one the retimer will move along.
    """
    q = np.asarray(waypoints, dtype=float)
    n = len(q)
    if tolerance <= 0:
        raise ValueError(f"tolerance must be positive, got {tolerance!r}")
    if n <= 2:
        return np.arange(n)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    keep = np.unique(np.r_[np.arange(0, n, START_EVERY), n - 1])
    for _ in range(MAX_ROUNDS):
        error = dropped_errors(q, chord, keep, lower, upper)
        worst = _worst_per_span(error, keep, tolerance)
        if len(worst) == 0:
            return keep
        keep = np.union1d(keep, worst)
    return np.arange(n)  # refinement did not settle: keep everything


def dropped_errors(q, chord, keep, lower=None, upper=None) -> np.ndarray:
    """Distance (n,) of each waypoint from the path through ``keep`` (0 for kept ones)."""
    path = WaypointPath(q[keep], lower, upper)
    # path.points drops repeats; map each kept waypoint to its path parameter
    knot_of_kept = np.interp(keep, keep[path.source_index], path.knots)
    span = np.searchsorted(keep, np.arange(len(q)), side="right") - 1
    span = np.clip(span, 0, len(keep) - 2)
    a, b = keep[span], keep[span + 1]
    width = chord[b] - chord[a]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(width > 0, (chord - chord[a]) / width, 0.0)
    s = knot_of_kept[span] + u * (knot_of_kept[span + 1] - knot_of_kept[span])
    return np.linalg.norm(path(s) - q, axis=1)


def _worst_per_span(error, keep, tolerance) -> np.ndarray:
    """Index of the worst waypoint of each span between kept ones where it exceeds ``tolerance``."""
    span = np.searchsorted(keep, np.arange(len(error)), side="right") - 1
    over = np.flatnonzero(error > tolerance)
    if len(over) == 0:
        return over
    order = np.lexsort((-error[over], span[over]))  # by span, worst first
    over = over[order]
    first = np.r_[True, span[over][1:] != span[over][:-1]]
    return over[first]
