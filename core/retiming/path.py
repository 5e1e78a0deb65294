"""The geometric path through the waypoints: what the retimer moves along.

The path is the C2 cubic spline through the waypoints, parameterized by
chord length ``s`` (cumulative Euclidean joint-space distance between
consecutive waypoints, radians) with natural end conditions (zero second
derivative). Consecutive repeated waypoints are one point of the path.

A spline can swing outside the range of its waypoints. Where it would leave
the position limits, or bend tighter than CURVATURE_SPLIT, the path is split
at a waypoint next to the offending stretch: each piece is its own spline and
the motion comes to rest at the split waypoint (at rest, a corner costs no
jerk). A piece of two waypoints is a straight line, inside the limits and
without bend, so splitting ends.
The deviation check of the retimer measures against exactly this path.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

#: Consecutive waypoints closer than this (rad, Euclidean) are one point.
DUPLICATE_TOL = 1e-6
#: Where the spline would bend tighter than this (|q''(s)|, 1/rad), the motion
#: stops at a waypoint instead: such a bend comes from waypoints bunched far
#: closer than the path turns, and passing it at speed is impossible anyway.
CURVATURE_SPLIT = 1e4
#: The spline may touch a position limit but not pass it by more than this (rad).
LIMIT_TOL = 1e-9


class WaypointPath:
    """C2 cubic spline pieces through joint waypoints, chord-length parameterized.

    Parameters
    ----------
    waypoints : array-like, shape (n, dof)
        Joint positions, radians; validated by the caller.
    lower, upper : array-like, shape (dof,), optional
        Position limits, radians; the path is split where a spline would leave them.

    Attributes
    ----------
    points : ndarray, shape (m, dof)
        The waypoints without consecutive repeats.
    knots : ndarray, shape (m,)
        Path parameter of each point, radians of chord length; ``knots[0] == 0``.
    stops : ndarray, shape (k,)
        Indices into ``points`` where the motion is at rest: the first and last
        point and every split.
    length : float
        ``knots[-1]``.
    """

    def __init__(self, waypoints, lower=None, upper=None):
        q = np.asarray(waypoints, dtype=float)
        keep = _distinct(q)
        self.points = q[keep]
        self.source_index = keep
        self.knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.points, axis=0),
                                                                    axis=1))])
        self.length = float(self.knots[-1])
        self.dof = q.shape[1]
        stops = [0, len(self.points) - 1] if len(self.points) > 1 else [0]
        if len(self.points) > 2:
            stops = _split(self.points, self.knots, lower, upper, stops)
        self.stops = np.array(sorted(set(stops)), dtype=int)
        self._build()

    def _build(self):
        coeffs = []
        for a, b in zip(self.stops[:-1], self.stops[1:]):
            coeffs.append(_piece(self.knots[a:b + 1], self.points[a:b + 1]).c)
        if not coeffs:  # a single point: the path is that point
            c = np.zeros((4, 1, self.dof))
            c[3, 0] = self.points[0]
            self._pp = [PPoly(c, [0.0, 1.0])]
        else:
            self._pp = [PPoly(np.concatenate(coeffs, axis=1), self.knots)]
        for _ in range(3):
            self._pp.append(self._pp[-1].derivative())

    @property
    def stop_parameters(self) -> np.ndarray:
        """Path parameters (rad) where the motion is at rest, shape (k,)."""
        return self.knots[self.stops]

    @property
    def coefficients(self) -> np.ndarray:
        """Cubic coefficients per segment, shape (4, m - 1, dof), highest power first."""
        return self._pp[0].c

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """Path positions (order 0) or derivatives d^k q / ds^k at ``s``.

        ``s`` is a scalar or shape (n,), radians of path parameter, clipped to
        [0, length]; returns shape (dof,) or (n, dof). The third derivative is
        piecewise constant; at a knot it is the value of the segment that starts there.
        """
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        return self._pp[order](s)

    def segment_of(self, s) -> np.ndarray:
        """Index of the spline segment containing ``s`` (shape like ``s``)."""
        return np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0,
                       max(len(self.knots) - 2, 0))

    def dense(self, per_segment: int = 16):
        """Parameters and positions sampled ``per_segment`` times per segment,
        shapes (k,) and (k, dof), both ends included."""
        u = np.linspace(0.0, 1.0, per_segment, endpoint=False)
        s = (self.knots[:-1, None] + np.diff(self.knots)[:, None] * u).ravel()
        s = np.append(s, self.length)
        return s, self(s)


def _piece(knots, points) -> PPoly:
    if len(knots) == 2:  # a straight line; CubicSpline would refuse natural ends
        c = np.zeros((4, 1, points.shape[1]))
        c[2, 0] = (points[1] - points[0]) / (knots[1] - knots[0])
        c[3, 0] = points[0]
        return PPoly(c, knots)
    return CubicSpline(knots, points, bc_type="natural")


def _segment_extremes(pp: PPoly):
    """Minimum and maximum of each cubic segment per joint, shapes (m - 1, dof)."""
    c = pp.c  # (4, m-1, dof): c0 h^3 + c1 h^2 + c2 h + c3
    width = np.diff(pp.x)[:, None]
    lo = np.minimum(c[3], pp(pp.x[1:]))
    hi = np.maximum(c[3], pp(pp.x[1:]))
    # roots of 3 c0 h^2 + 2 c1 h + c2 inside (0, width)
    qa, qb, qc = 3 * c[0], 2 * c[1], c[2]
    disc = qb * qb - 4 * qa * qc
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        candidates = [(-qb + root) / (2 * qa), (-qb - root) / (2 * qa), -qc / qb]
    for h in candidates:
        ok = np.isfinite(h) & (h > 0) & (h < width)
        h = np.where(ok, h, 0.0)
        value = ((c[0] * h + c[1]) * h + c[2]) * h + c[3]
        lo = np.where(ok, np.minimum(lo, value), lo)
        hi = np.where(ok, np.maximum(hi, value), hi)
    return lo, hi


def _distinct(q) -> np.ndarray:
    """Indices of the waypoints kept: each more than DUPLICATE_TOL from the last kept one.

    The first and the last waypoint are always kept (the last replaces the
    last kept point if it is within DUPLICATE_TOL of it), unless all are equal.
    """
    keep = [0]
    for i in range(1, len(q)):
        if np.linalg.norm(q[i] - q[keep[-1]]) > DUPLICATE_TOL:
            keep.append(i)
    if len(keep) > 1:
        keep[-1] = len(q) - 1
    elif np.any(q[-1] != q[0]):
        keep.append(len(q) - 1)  # a move shorter than the tolerance still ends there
    return np.array(keep, dtype=int)


def _split(points, knots, lower, upper, stops):
    """Stop indices such that every piece's spline stays inside [lower, upper]
    (when given) and bends no tighter than CURVATURE_SPLIT."""
    # each piece's spline depends on its own points only: a piece found fine stays fine,
    # and only the two halves of a split one need looking at again
    stops = sorted(stops)
    result = set(stops)
    pieces = list(zip(stops[:-1], stops[1:]))
    while pieces:
        a, b = pieces.pop()
        if b - a < 2:
            continue
        split = _split_point(points, knots, lower, upper, a, b)
        if split is not None:
            result.add(split)
            pieces += [(a, split), (split, b)]
    return sorted(result)


def _split_point(points, knots, lower, upper, a, b):
    """The waypoint to stop at within piece a..b, or None if its spline is fine."""
    pp = _piece(knots[a:b + 1], points[a:b + 1])
    interior = lambda *ends: [i for i in ends if a < i < b]  # noqa: E731
    if lower is not None:
        lo, hi = _segment_extremes(pp)
        below = lo < np.asarray(lower) - LIMIT_TOL
        above = hi > np.asarray(upper) + LIMIT_TOL
        bad = below | above
        if bad.any():
            seg, joint = (int(v) for v in np.argwhere(bad)[0])
            limit = lower[joint] if below[seg, joint] else upper[joint]
            return min(interior(a + seg, a + seg + 1), key=lambda i: abs(points[i, joint] - limit))
    # the second derivative is linear on each segment: its ends bound it
    bend = np.linalg.norm(pp(knots[a:b + 1], 2), axis=1)
    segment = np.maximum(bend[:-1], bend[1:])
    if segment.max() > CURVATURE_SPLIT:
        seg = int(np.argmax(segment))
        return max(interior(a + seg, a + seg + 1), key=lambda i: bend[i - a])
    return None
