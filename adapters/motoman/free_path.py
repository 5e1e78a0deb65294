"""The ``free`` orientation policy: position-only IK with a continuous joint path.

::

    from stx.adapters.motoman.free_path import solve_free
    sol = solve_free(robot, t, points)      # FreeSolution: q (n, 6), valid, jumps

A tool point fixes 3 of the HP3JC's 6 joint freedoms. stx keeps the wrist
planar (R = T = 0, the middle of their ranges): the arm then moves in one
vertical plane, and with B given the forearm, wrist and tool are one rigid
link, so S, L and U follow in closed form (:mod:`.planar_wrist`; 4 arm
branches: front/back, elbow up/down). B is the one freedom left, and it is
chosen for the whole path at once, not per frame:

1. every frame is evaluated at :data:`BENDS` values of B across its range
   on the 4 arm branches; a state costs the square of its largest
   normalized distance from mid-range over S, L, U, B (plus a small mean
   square as a tie-break), and much more outside a limit or out of reach;
2. dynamic programming (:mod:`.grid_path`) picks one state per frame,
   moving at most one B step per frame on one branch, so that the whole
   path keeps the most joint-limit margin. Where the tool point crosses the
   S axis, front continues as back; moves that would wrap S or U by 2*pi
   are cut. It *re-seeds* (jumps to another branch or B) only where that
   serves a frame no continuous path of this family can;
3. B is smoothed (penalized second differences, :data:`SMOOTHING_S`
   seconds, one banded solve) between re-seeds, pulled back where that
   would leave a limit, and refined on a fine grid where a frame would
   otherwise be lost or has little margin left (:mod:`.bend_path`);
4. the joints are evaluated in closed form at that B: the tool point is
   exact (about 1e-15 m) on every frame reached.

Holding B still (rather than the tool's direction) lets the tool ride on
the forearm, so the joint step between frames is that of a 3-joint arm
following the point: large only where the tool moves fast, or near the
edge of the workspace, where every IK must straighten the elbow quickly.
The planar wrist cannot keep S steady where the tool point passes close to
the S axis (within the 135 mm wrist-to-tool length): S turns with the
point's azimuth there, and beyond S's limits the branch changes. Every
re-seed and every S turn above :data:`TURN_STEP` is reported (frame, joint,
size, branches, the tool's deviation).

Units: metres, radians, seconds. Joint vectors (..., 6) S, L, U, R, B, T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .closed_form import BRANCH_NAMES, HP3JCGeometry, wrap
from .bend_path import follow, rescue, tighten
from .grid_path import cheapest_path
from .planar_wrist import ARM_JOINTS, planar_arm

#: Candidate B angles per frame, over B's range (every 10 degrees), for the path search.
BENDS = 25
#: Time constant of the B smoothing, seconds.
SMOOTHING_S = 0.1
#: Cost of one B grid step between frames, against node costs in [0, 1.25].
STEP_COST = 0.02
#: A frame is reached when its tool point is this close, metres (0.01 mm is required).
TOLERANCE = 1e-6
#: The arm branch (``2*back + down``) each continues as when the tool crosses the S axis.
PARTNER = (2, 3, 0, 1)
#: An S step above this (rad) while the tool is near the S axis is reported as an S turn.
TURN_STEP = 0.5


@dataclass(frozen=True, eq=False)
class FreeSolution:
    """A position-only joint path.

    Attributes
    ----------
    q : ndarray, shape (n, 6)
        Joint angles, radians, inside the limits on every frame (R = T = 0).
    position_error : ndarray, shape (n,)
        |FK(q) - target|, metres.
    reachable : ndarray, shape (n,), bool
        The point is within the arm's reach (joint limits aside).
    valid : ndarray, shape (n,), bool
        Reached within the joint limits (error <= :data:`TOLERANCE`).
    branch : ndarray, shape (n,), int
        Closed-form branch label per frame, ``4*back + 2*down`` (down: the wrist
        centre below the L-U line, as in :mod:`.closed_form`; never flipped).
    jumps : tuple of dict
        Discontinuities (:func:`_events`): ``{"frame" (the later frame), "joint",
        "size" (rad), "deviation" (m), "kind" ("reseed" or "s_axis"), "reason",
        "from", "to" (branch names)}``.
    """

    q: np.ndarray
    position_error: np.ndarray
    reachable: np.ndarray
    valid: np.ndarray
    branch: np.ndarray
    jumps: tuple


def _normalized(geom: HP3JCGeometry, joint: int, value):
    """|value - mid-range| / half-range of a joint: 1 at a limit."""
    lo, hi = geom.lower[joint], geom.upper[joint]
    return np.abs(value - (lo + hi) / 2) / ((hi - lo) / 2)


def _grid_costs(geom: HP3JCGeometry, points, grid, start=None):
    """Node costs (n, 4, G) of every arm branch and grid B, where they are feasible
    (inside the limits and in reach), the cost of a jump into each frame (n,) (more
    than any path of feasible states, less than one infeasible state), and S, L, U
    of every state (n, 4, G, 3)."""
    n, g = len(points), len(grid)
    node = np.empty((n, 4, g))
    feasible = np.empty((n, 4, g), dtype=bool)
    joints = np.empty((n, 4, g, 3))
    bend = np.broadcast_to(grid, (n, g))
    u_b = _normalized(geom, 4, grid)
    for back in (0, 1):
        s, lu, gap = planar_arm(geom, points, bend, back)
        u_s = _normalized(geom, 0, s)[:, None]
        for down in (0, 1):
            u_l, u_u = _normalized(geom, 1, lu[down, 0]), _normalized(geom, 2, lu[down, 1])
            worst = np.maximum(np.maximum(np.maximum(u_l, u_u), u_b), u_s)
            cost = worst * worst + (u_l * u_l + u_u * u_u + u_b * u_b) / 12
            if start is not None:           # as strong as a jump: begin where the robot is
                q = (s[0], lu[down, 0, 0], lu[down, 1, 0], grid)
                cost[0] += (2.0 * n + 10.0) * sum(
                    ((v - start[j]) / (geom.upper[j] - geom.lower[j])) ** 2
                    for v, j in zip(q, ARM_JOINTS))
            a = 2 * back + down
            joints[:, a, :, 0] = s[:, None]
            joints[:, a, :, 1:] = np.moveaxis(lu[down], 0, -1)
            feasible[:, a] = (worst <= 1.0) & (gap <= 0.0)
            node[:, a] = np.where(feasible[:, a], cost,
                                  np.maximum(worst - 1.0, 0.0) + 100 * np.maximum(gap, 0.0))
    jump = 2.0 * n + 10.0
    node[~feasible] += 10.0 * jump
    # Where a jump cannot be avoided, it is cheapest where the tool is nearest the S axis:
    # turning S there moves the tool least.
    axis = np.hypot(points[:, 0], points[:, 1]) / geom.l6
    return node, feasible, jump + np.minimum(axis, 10.0), joints


def _continuations(geom: HP3JCGeometry, points, joints):
    """How the states continue from frame to frame, for :func:`.grid_path.cheapest_path`.

    Where the tool point crosses over the S axis its azimuth turns by nearly pi:
    there the front branch continues as the back one and vice versa (``crossing``,
    (n,) bool). Moves that wrap an angle are cut: S changing by more than pi/2
    (wrapping past +-pi), and U between the top and the bottom quarter of its
    2*pi window (past the 8 degrees outside its limits); any such move would
    need more than pi.
    """
    n = len(points)
    azimuth = np.arctan2(points[:, 1], points[:, 0])
    crossing = np.concatenate([[False], np.abs(wrap(np.diff(azimuth))) > np.pi / 2])
    came = np.where(crossing[:, None], np.asarray(PARTNER)[None, :], np.arange(4)[None, :])
    frames = np.arange(1, n)[:, None]
    s = joints[:, :, 0, 0]                                           # (n, 4): S per branch
    s_cut = np.zeros((n, 4), dtype=bool)
    s_cut[1:] = np.abs(s[1:] - s[frames - 1, came[1:]]) > np.pi / 2
    centre = (geom.lower[2] + geom.upper[2]) / 2
    u = joints[..., 2]
    top, bottom = u > centre + np.pi / 2, u < centre - np.pi / 2
    top_before, bottom_before = top[:-1].copy(), bottom[:-1].copy()
    cross = np.nonzero(crossing[1:])[0]
    top_before[cross] = top[cross][:, PARTNER]
    bottom_before[cross] = bottom[cross][:, PARTNER]
    top, bottom = top[1:], bottom[1:]
    cuts = tuple(np.repeat(s_cut[:, :, None], joints.shape[2], axis=2) for _ in range(3))
    for cut, here, before in ((cuts[0], np.s_[:], np.s_[:]), (cuts[1], np.s_[1:], np.s_[:-1]),
                              (cuts[2], np.s_[:-1], np.s_[1:])):
        cut[1:, :, here] |= ((top[:, :, here] & bottom_before[:, :, before])
                             | (bottom[:, :, here] & top_before[:, :, before]))
    return crossing, cuts


def _events(platform, geom: HP3JCGeometry, points, branch, jumps, q) -> tuple:
    """The discontinuities, in frame order: re-seeds (``kind`` "reseed", every jump of
    the path search) and S turns (``kind`` "s_axis": S steps by more than
    :data:`CONTINUITY_STEP` while the tool point is within the wrist-to-tool length of
    the S axis, where the planar wrist must turn S with the point's azimuth).
    ``deviation`` (m): how far the tool leaves the straight line between the two
    frames' points while the joints move linearly between them."""
    names = tuple(platform.joint_names)
    rho = np.hypot(points[:, 0], points[:, 1])
    s_step = np.abs(np.diff(q[:, 0]))
    turns = np.nonzero((s_step > TURN_STEP) & (np.minimum(rho[1:], rho[:-1]) < geom.l6))[0] + 1
    reseeds = set(int(f) for f in jumps)
    out = []
    s = np.linspace(0.0, 1.0, 33)[:, None]
    for f in sorted(reseeds | set(int(f) for f in turns)):
        step = np.abs(q[f] - q[f - 1])
        j = int(np.argmax(step))
        tool = platform.tool_positions(q[f - 1] + s * (q[f] - q[f - 1]))
        line = points[f - 1] + s * (points[f] - points[f - 1])
        event = {"frame": f, "joint": names[j], "size": float(step[j]),
                 "deviation": float(np.linalg.norm(tool - line, axis=1).max()),
                 "from": BRANCH_NAMES[int(branch[f - 1])], "to": BRANCH_NAMES[int(branch[f])]}
        if f in reseeds:
            event.update(kind="reseed", reason="no continuous path of the planar wrist serves "
                         "this frame within the joint limits; re-seeded on one that does")
        else:
            event.update(kind="s_axis", reason=f"the tool passes {min(rho[f - 1], rho[f]) * 1000:.0f}"
                         " mm from the S axis; the planar wrist turns S with its azimuth")
        out.append(event)
    return tuple(out)


def solve_free(platform, t, positions, start=None, bends: int = BENDS,
               smoothing: float = SMOOTHING_S) -> FreeSolution:
    """Position-only IK of tool points ``positions`` (n, 3), metres, at times ``t`` (n,) s.

    ``start`` (6,) radians: the configuration the first frame should be nearest
    to (R and T are 0 regardless). ``bends``: B grid size of the path search;
    ``smoothing``: time constant of the B smoothing, seconds.
    """
    geom = HP3JCGeometry(platform)
    points = np.asarray(positions, dtype=float)
    t = np.asarray(t, dtype=float)
    n = len(points)
    grid = np.linspace(geom.lower[4], geom.upper[4], bends)
    start = None if start is None else np.asarray(start, dtype=float)
    node, feasible, jump, joints = _grid_costs(geom, points, grid, start)
    crossing, cuts = _continuations(geom, points, joints)
    states, jumps = cheapest_path(node, STEP_COST, jump, crossing, PARTNER, cuts)
    arm, index = states[:, 0], states[:, 1]
    grid_ok = feasible[np.arange(n), arm, index]
    segment = np.cumsum(np.isin(np.arange(n), jumps))
    target = grid[index]
    weight = np.ones(n)
    rescue(geom, points, arm, target, weight, grid_ok)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    mu = (smoothing / dt) ** 4 if dt > 0 else 0.0
    q, ok, bend = follow(geom, points, arm, target, weight, mu, segment, grid_ok)
    if tighten(geom, points, arm, q, ok, target, weight):
        q, ok, bend = follow(geom, points, arm, target, weight, mu, segment, grid_ok)
    q = np.clip(q, geom.lower, geom.upper)
    error = np.linalg.norm(platform.tool_positions(q) - points, axis=1)
    shoulder = np.linalg.norm(points - [0.0, 0.0, geom.d1], axis=1)
    reachable = shoulder <= geom.a2 + geom.c + geom.l6
    valid = ok & (error <= TOLERANCE)
    branch = 4 * (arm // 2) + 2 * (wrap(geom.gamma - q[:, 2]) < 0)
    return FreeSolution(q, error, reachable, valid, branch,
                        _events(platform, geom, points, branch, jumps, q))
