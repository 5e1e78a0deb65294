"""B along the path for the ``free`` policy: the grid path smoothed, kept inside the
limits, and refined where reach or margin is at stake (:mod:`.free_path`).

Units: radians, metres; arrays per frame (n,).
"""

from __future__ import annotations

import numpy as np

from .closed_form import HP3JCGeometry
from .planar_wrist import arm_joints, limit_margin

#: Rounds of pulling the smoothed B back towards the grid path where it leaves the limits.
REPAIR_ROUNDS = 8
#: Fine B grid for frames in reach that no grid state serves.
RESCUE_BENDS = 721
#: Frames with less margin than this (fraction of a joint's range) get their B refined.
MARGIN_WATCH = 0.02
#: ... within this many radians of the B they have.
TIGHTEN_REACH = 0.35


def smooth_bend(target, weight, mu, segment):
    """B (n,) minimizing sum weight*(b - target)^2 + mu * sum (second difference)^2,
    with no second difference across a change of ``segment`` (a banded solve)."""
    from scipy.linalg import solve_banded

    n = len(target)
    if n < 3:
        return np.array(target, dtype=float)
    inner = np.where((segment[:-2] == segment[1:-1]) & (segment[1:-1] == segment[2:]), mu, 0.0)
    # row i of the second-difference operator touches i, i+1, i+2 with (1, -2, 1)
    bands = np.zeros((5, n))
    main = np.array(weight, dtype=float)
    main[:-2] += inner
    main[1:-1] += 4 * inner
    main[2:] += inner
    first = np.zeros(n - 1)
    first[:-1] -= 2 * inner
    first[1:] -= 2 * inner
    bands[0, 2:] = inner
    bands[1, 1:] = first
    bands[2] = main
    bands[3, :-1] = first
    bands[4, :-2] = inner
    return solve_banded((2, 2), bands, weight * target)


def rescue(geom: HP3JCGeometry, points, arm, target, weight, grid_ok, fine: int = RESCUE_BENDS):
    """Frames in reach whose grid state is infeasible may still be served between
    grid values: there the nearest feasible B on the frame's branch (a fine grid)
    becomes the target, held firmly. Updates ``target``, ``weight``, ``grid_ok``."""
    gap = np.linalg.norm(points - [0.0, 0.0, geom.d1], axis=1) - (geom.a2 + geom.c + geom.l6)
    frames = np.nonzero(~grid_ok & (gap <= 0.0))[0]
    if not frames.size:
        return
    bends = np.linspace(geom.lower[4], geom.upper[4], fine)
    m = len(frames)
    q, ok = arm_joints(geom, np.repeat(points[frames], fine, axis=0), np.tile(bends, m),
                    np.repeat(arm[frames], fine))
    ok = ok.reshape(m, fine)
    distance = np.where(ok, np.abs(bends - target[frames, None]), np.inf)
    best = np.argmin(distance, axis=1)
    found = ok.any(axis=1)
    target[frames[found]] = bends[best[found]]
    weight[frames[found]] = 1e6
    grid_ok[frames[found]] = True


def follow(geom: HP3JCGeometry, points, arm, target, weight, mu, segment, grid_ok):
    """Smooth B towards ``target`` and evaluate the joints; where the smoothed B leaves
    the limits on a frame the target serves, hold it firmer and smooth again. Returns
    q (n, 6), feasible (n,), B (n,); updates ``weight``."""
    for _ in range(REPAIR_ROUNDS):
        bend = np.clip(smooth_bend(target, weight, mu, segment), geom.lower[4], geom.upper[4])
        q, ok = arm_joints(geom, points, bend, arm)
        lost = grid_ok & ~ok
        if not lost.any():
            return q, ok, bend
        weight[lost] *= 100.0
    bend[lost] = target[lost]
    q, ok = arm_joints(geom, points, bend, arm)
    return q, ok, bend


def tighten(geom: HP3JCGeometry, points, arm, q, ok, target, weight) -> bool:
    """Where a frame's margin is below :data:`MARGIN_WATCH`, the B within
    :data:`TIGHTEN_REACH` rad of its own with the most margin (a fine grid) becomes the
    target, held firmly: the grid and the smoothing cost no margin where little is
    left. Returns whether any target changed."""
    frames = np.nonzero(ok & (limit_margin(geom, q) < MARGIN_WATCH))[0]
    if not frames.size:
        return False
    offsets = np.linspace(-TIGHTEN_REACH, TIGHTEN_REACH, 71)
    m = len(frames)
    bends = np.clip(q[frames, 4][:, None] + offsets, geom.lower[4], geom.upper[4])
    cand, fine_ok = arm_joints(geom, np.repeat(points[frames], 71, axis=0), bends.ravel(),
                            np.repeat(arm[frames], 71))
    score = np.where(fine_ok, limit_margin(geom, cand), -np.inf).reshape(m, 71)
    best = np.argmax(score, axis=1)
    better = score[np.arange(m), best] > limit_margin(geom, q[frames]) + 1e-4
    target[frames[better]] = bends[better, best[better]]
    weight[frames[better]] = 1e6
    return bool(better.any())
