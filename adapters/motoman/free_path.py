"""The ``free`` orientation policy: position-only IK with a continuous joint path.

::

    from stx.adapters.motoman.free_path import solve_free
    sol = solve_free(robot, t, points)          # FreeSolution: q (n, 6), valid, jumps

The redundancy (3 joint freedoms the tool point leaves open) is resolved
along the path by :mod:`.tracking`: the first frame starts from the
closed-form solution with the most joint-limit margin on the arm branch
that serves most of the path, settled in the null space; every later frame
continues from the one before. The joints therefore move continuously
wherever the path lets them.

Where the tracker loses a target that another configuration reaches within
the limits (the path crosses a joint limit or a singularity that this
configuration cannot pass), the path *re-seeds*: it jumps to the nearest
closed-form configuration that reaches that frame and tracks on from there,
if that serves more of the remaining frames. Every such jump is reported
(frame, joint, size); nothing is smoothed over.

Units: metres, radians, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .closed_form import HP3JCGeometry, planar_wrist_solutions
from .tracking import NULL_SPEED, polish, settle, track

#: A frame is reached when its tool point is this close, metres (0.01 mm is required).
TOLERANCE = 1e-6
#: Tool pitches per frame the closed-form candidates are taken at (every 3.75 degrees).
PITCHES = 96
#: At most this many re-seeds per path.
MAX_RESEEDS = 8


@dataclass(frozen=True, eq=False)
class FreeSolution:
    """A position-only joint path.

    Attributes
    ----------
    q : ndarray, shape (n, 6)
        Joint angles, radians, inside the limits on every frame.
    position_error : ndarray, shape (n,)
        |FK(q) - target|, metres.
    reachable : ndarray, shape (n,), bool
        The point is within the arm's reach (joint limits aside).
    valid : ndarray, shape (n,), bool
        Reached (error <= :data:`TOLERANCE`).
    jumps : tuple of dict
        Re-seeds: ``{"frame", "joint", "size" (rad), "reason"}``.
    """

    q: np.ndarray
    position_error: np.ndarray
    reachable: np.ndarray
    valid: np.ndarray
    jumps: tuple


def _margin(geom: HP3JCGeometry, q) -> np.ndarray:
    """Smallest joint-limit margin (..., 6) -> (...) as a fraction of each joint's range."""
    return (np.minimum(q - geom.lower, geom.upper - q) / (geom.upper - geom.lower)).min(axis=-1)


def _candidates(geom: HP3JCGeometry, points):
    """Closed-form configurations (planar wrist, R = T = 0) for points (m, 3) on every
    arm branch and :data:`PITCHES` pitches: q (m, 4 * PITCHES, 6), inside limits (m, 4 * PITCHES)."""
    m = len(points)
    grid = np.linspace(-np.pi, np.pi, PITCHES, endpoint=False)
    q, reach = planar_wrist_solutions(geom, points, np.broadcast_to(grid, (m, PITCHES)))
    ok = reach & ((q >= geom.lower) & (q <= geom.upper)).all(axis=-1)
    return q.reshape(m, -1, 6), ok.reshape(m, -1)


def _first_configuration(geom: HP3JCGeometry, points) -> np.ndarray:
    """The closed-form start: on the arm branch (front/back, elbow up/down) whose best
    candidate is inside the limits on most frames of a subsample (ties: more margin),
    frame 0's candidate with the most margin (any branch if that one cannot serve it)."""
    sub = points[::max(1, len(points) // 48)]
    q, ok = _candidates(geom, sub)
    margin = _margin(geom, q)
    score = np.where(ok, margin, -1.0).reshape(len(sub), 4, PITCHES).max(axis=2)
    served = (score >= 0).sum(axis=0)
    arm = int(np.argmax(served * (len(sub) + 1.0) + score.clip(0).sum(axis=0)))
    first = np.where(ok[0], margin[0], -np.inf).reshape(4, PITCHES)
    if np.isfinite(first[arm]).any():
        return q[0, arm * PITCHES + int(np.argmax(first[arm]))]
    if np.isfinite(first).any():
        return q[0, int(np.argmax(first))]
    return q[0, int(np.argmax(margin[0]))]     # out of reach: the nearest stretched pose


def _errors(platform, q, points) -> np.ndarray:
    return np.linalg.norm(platform.tool_positions(q) - points, axis=1)


def _run(platform, q0, points, dt, kappa):
    q = track(platform, q0, points, dt, kappa)
    err = _errors(platform, q, points)
    rough = (err > TOLERANCE / 100) & (err < 1e-3)
    if rough.any():
        q[rough] = polish(platform, q[rough], points[rough])
        err[rough] = _errors(platform, q[rough], points[rough])
    return q, err


def solve_free(platform, t, positions, start=None, kappa: float = NULL_SPEED) -> FreeSolution:
    """Position-only IK of tool points ``positions`` (n, 3), metres, at times ``t`` (n,) s.

    ``start`` (6,) radians: the configuration the path starts from (it is settled onto
    the first point continuously); by default the closed-form start of
    :func:`_first_configuration`. ``kappa``: null-space speed as a fraction of the
    joint speed limits (:mod:`.tracking`).
    """
    geom = HP3JCGeometry(platform)
    points = np.asarray(positions, dtype=float)
    t = np.asarray(t, dtype=float)
    n = len(points)
    lim = platform.limits
    gaps = np.diff(t)
    dt = np.concatenate([[np.median(gaps) if n > 1 else 1.0], gaps])
    if start is None:
        q0 = _first_configuration(geom, points)
    else:
        q0 = np.clip(np.asarray(start, dtype=float), lim.lower, lim.upper)
    q0 = settle(platform, q0, points[0], kappa)
    q, err = _run(platform, q0, points, dt, kappa)
    jumps = []
    tried = np.zeros(n, dtype=bool)
    for _ in range(MAX_RESEEDS):
        lost = np.nonzero((err > TOLERANCE) & ~tried)[0]
        if not lost.size:
            break
        cand, ok = _candidates(geom, points[lost])
        servable = ok.any(axis=1)
        if not servable.any():
            break
        i = int(np.argmax(servable))
        f = int(lost[i])
        tried[lost[:i + 1]] = True
        # the closed-form configuration nearest (in time at full speed) to where the tracker is
        time_to = np.abs(cand[i] - q[f]) / lim.velocity
        c = cand[i][np.argmin(np.where(ok[i], time_to.max(axis=1), np.inf))]
        c = polish(platform, c[None], points[f:f + 1])[0]
        tail_q, tail_err = _run(platform, c, points[f:], dt[f:], kappa)
        if (tail_err > TOLERANCE).sum() < (err[f:] > TOLERANCE).sum():
            step = np.abs(tail_q[0] - q[f - 1]) if f > 0 else np.zeros(6)
            j = int(np.argmax(step))
            jumps.append({"frame": f, "joint": platform.joint_names[j], "size": float(step[j]),
                          "reason": "the tracked configuration cannot reach this point within "
                                    "the joint limits; jumped to one that can"})
            q[f:], err[f:] = tail_q, tail_err
    reach_radius = geom.a2 + geom.c + geom.l6
    reachable = np.linalg.norm(points - [0.0, 0.0, geom.d1], axis=1) <= reach_radius
    return FreeSolution(q, err, reachable, err <= TOLERANCE, tuple(jumps))
