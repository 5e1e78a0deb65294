"""The ``free`` orientation policy: position-only IK with a continuous joint path.

::

    from stx.adapters.motoman.free_path import solve_free
    sol = solve_free(robot, t, points)      # FreeSolution: q (n, 6), valid, jumps

A tool point fixes 3 of the HP3JC's 6 joint freedoms. stx keeps the wrist
planar (R = T = 0, the middle of their ranges): the arm then moves in one
vertical plane, and with B given the forearm, wrist and tool are one rigid
link, so S, L and U follow in closed form (:func:`planar_arm`; 4 arm
branches: front/back, elbow up/down). B is the one freedom left, and it is
chosen for the whole path at once, not per frame:

1. every frame is evaluated at :data:`BENDS` values of B across its range
   on the 4 arm branches; a state costs the square of its largest
   normalized distance from mid-range over S, L, U, B (plus a small mean
   square as a tie-break), and much more outside a limit or out of reach;
2. dynamic programming (:mod:`.grid_path`) picks one state per frame,
   moving at most one B step per frame on one branch, so that the whole
   path keeps the most joint-limit margin; it *re-seeds* (jumps to another
   branch or B) only where that serves a frame that no continuous path in
   this family can;
3. B is smoothed (penalized second differences, :data:`SMOOTHING_S`
   seconds, one banded solve) within each stretch between re-seeds, and
   pulled back towards the grid path where smoothing would leave a limit;
4. the joints are evaluated in closed form at the smoothed B: the tool
   point is exact (about 1e-15 m) on every reachable frame.

Holding B still (rather than the tool's direction) lets the tool ride on
the forearm, so the joint step between frames is that of a 3-joint arm
following the point: large only where the tool moves fast, or near the
edge of the workspace, where every IK must straighten the elbow quickly.
Every re-seed is reported (frame, joint, size, branches). The planar wrist
cannot keep S steady when the tool point passes close over the S axis
(within about the 135 mm wrist-to-tool length): there S turns by about pi,
a reported re-seed.

Units: metres, radians, seconds. Joint vectors (..., 6) S, L, U, R, B, T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .closed_form import BRANCH_NAMES, TWO_PI, HP3JCGeometry, wrap
from .grid_path import cheapest_path

#: Candidate B angles per frame, over B's range (every 10 degrees), for the path search.
BENDS = 25
#: Time constant of the B smoothing, seconds.
SMOOTHING_S = 0.1
#: Cost of one B grid step between frames, against node costs in [0, 1.25].
STEP_COST = 0.02
#: A frame is reached when its tool point is this close, metres (0.01 mm is required).
TOLERANCE = 1e-6
#: Rounds of pulling the smoothed B back towards the grid path where it leaves the limits.
REPAIR_ROUNDS = 8
#: Fine B grid for frames in reach that no grid state serves.
RESCUE_BENDS = 721
#: The arm branch (``2*back + down``) each continues as when the tool crosses the S axis.
PARTNER = (2, 3, 0, 1)
#: An S step above this (rad) while the tool is near the S axis is reported as an S turn.
TURN_STEP = 0.5
#: Frames with less margin than this (fraction of a joint's range) get their B refined.
MARGIN_WATCH = 0.02
#: ... within this many radians of the B they have.
TIGHTEN_REACH = 0.35
#: The joints the planar wrist moves (S, L, U, B); R and T stay at 0.
ARM_JOINTS = (0, 1, 2, 4)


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


def planar_arm(geom: HP3JCGeometry, points, bend, back):
    """Closed-form S, L, U that put the tool point on ``points`` with R = T = 0 and B = ``bend``.

    With R = T = 0 and B given, the forearm, the wrist and the tool are one
    rigid link from the U axis to the tool point (length ``c'``, at angle
    ``epsilon`` from the forearm), so L and U solve a two-link problem in the
    arm plane (elbow up: ``gamma - U + epsilon > 0``; down: < 0).

    Parameters
    ----------
    points : array, shape (n, 3)
        Tool points, metres, base frame.
    bend : array, shape (n, m) or (n,)
        B per point, radians.
    back : bool or array (n,) of bool
        Reach over the back (S turned by pi).

    Returns
    -------
    s : ndarray, shape (n,)
        S, radians.
    lu : ndarray, shape (2, 2) + bend.shape
        L and U for the extended elbow up (index 0) and down (1), radians; U
        mapped by 2*pi into its limits where that helps.
    gap : ndarray, shape bend.shape
        How far (metres) the tool point is outside the extended arm's reach
        (<= 0: reachable); there the arm stretches (or folds) towards it.
    """
    points = np.asarray(points, dtype=float)
    bend = np.asarray(bend, dtype=float)
    rho = np.hypot(points[:, 0], points[:, 1])
    azimuth = np.arctan2(points[:, 1], points[:, 0])
    back = np.asarray(back, dtype=bool)
    s = np.where(back, wrap(azimuth + np.pi), azimuth)
    column = (slice(None),) + (None,) * (bend.ndim - 1)
    r = np.where(back, -rho, rho)[column]
    h = (points[:, 2] - geom.d1)[column]
    # the tool point from the U axis, in the forearm's frame: c along it, l6 at psi from it
    psi = np.pi / 2 - geom.gamma - bend
    across, along = geom.l6 * np.sin(psi), geom.c + geom.l6 * np.cos(psi)
    link = np.hypot(across, along)
    epsilon = np.arctan2(across, along)
    dist = np.hypot(r, h)
    gap = np.maximum(dist - (geom.a2 + link), np.abs(geom.a2 - link) - dist)
    k = np.clip((dist * dist - geom.a2 ** 2 - link * link) / (2 * geom.a2 * link), -1.0, 1.0)
    delta = np.arccos(k)
    base = np.arctan2(r, h)
    e = np.arctan2(link * np.sqrt(1.0 - k * k), geom.a2 + link * k)
    lu = np.empty((2, 2) + bend.shape)
    lu[0, 0] = wrap(base - e)
    lu[1, 0] = wrap(base + e)
    centre = (geom.lower[2] + geom.upper[2]) / 2
    lu[0, 1] = wrap(geom.gamma + epsilon - delta - centre) + centre
    lu[1, 1] = wrap(geom.gamma + epsilon + delta - centre) + centre
    return s, lu, gap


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
    cuts[0][1:] |= (top & bottom_before) | (bottom & top_before)
    cuts[1][1:, :, 1:] |= (top[:, :, 1:] & bottom_before[:, :, :-1]) | (bottom[:, :, 1:] & top_before[:, :, :-1])
    cuts[2][1:, :, :-1] |= (top[:, :, :-1] & bottom_before[:, :, 1:]) | (bottom[:, :, :-1] & top_before[:, :, 1:])
    return crossing, cuts


def _smooth(target, weight, mu, segment):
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


def _joints(geom: HP3JCGeometry, points, bend, arm):
    """Joint vectors (n, 6) at one B and arm branch per frame, and their
    feasibility (inside the limits and in reach)."""
    s, lu, gap = planar_arm(geom, points, bend, arm // 2 == 1)
    down = arm % 2 == 1
    q = np.zeros((len(points), 6))
    q[:, 0] = s
    q[:, 1:3] = np.where(down[:, None], lu[1].T, lu[0].T)
    q[:, 4] = bend
    inside = ((q >= geom.lower) & (q <= geom.upper)).all(axis=1)
    return q, inside & (gap <= 0.0)


def _rescue(geom: HP3JCGeometry, points, arm, target, weight, grid_ok, fine: int = RESCUE_BENDS):
    """Frames in reach whose grid state is infeasible may still be served between
    grid values: there the nearest feasible B on the frame's branch (a fine grid)
    becomes the target, held firmly. Updates ``target``, ``weight``, ``grid_ok``."""
    gap = np.linalg.norm(points - [0.0, 0.0, geom.d1], axis=1) - (geom.a2 + geom.c + geom.l6)
    frames = np.nonzero(~grid_ok & (gap <= 0.0))[0]
    if not frames.size:
        return
    bends = np.linspace(geom.lower[4], geom.upper[4], fine)
    m = len(frames)
    q, ok = _joints(geom, np.repeat(points[frames], fine, axis=0), np.tile(bends, m),
                    np.repeat(arm[frames], fine))
    ok = ok.reshape(m, fine)
    distance = np.where(ok, np.abs(bends - target[frames, None]), np.inf)
    best = np.argmin(distance, axis=1)
    found = ok.any(axis=1)
    target[frames[found]] = bends[best[found]]
    weight[frames[found]] = 1e6
    grid_ok[frames[found]] = True


def _follow(geom: HP3JCGeometry, points, arm, target, weight, mu, segment, grid_ok):
    """Smooth B towards ``target`` and evaluate the joints; where the smoothed B leaves
    the limits on a frame the target serves, hold it firmer and smooth again. Returns
    q (n, 6), feasible (n,), B (n,); updates ``weight``."""
    for _ in range(REPAIR_ROUNDS):
        bend = np.clip(_smooth(target, weight, mu, segment), geom.lower[4], geom.upper[4])
        q, ok = _joints(geom, points, bend, arm)
        lost = grid_ok & ~ok
        if not lost.any():
            return q, ok, bend
        weight[lost] *= 100.0
    bend[lost] = target[lost]
    q, ok = _joints(geom, points, bend, arm)
    return q, ok, bend


def _margin(geom: HP3JCGeometry, q) -> np.ndarray:
    """Smallest joint-limit margin over S, L, U, B as a fraction of the range, (...)."""
    j = list(ARM_JOINTS)
    span = geom.upper[j] - geom.lower[j]
    return (np.minimum(q[..., j] - geom.lower[j], geom.upper[j] - q[..., j]) / span).min(axis=-1)


def _tighten(geom: HP3JCGeometry, points, arm, q, ok, target, weight) -> bool:
    """Where a frame's margin is below :data:`MARGIN_WATCH`, the B within
    :data:`TIGHTEN_REACH` rad of its own with the most margin (a fine grid) becomes the
    target, held firmly: the grid and the smoothing cost no margin where little is
    left. Returns whether any target changed."""
    frames = np.nonzero(ok & (_margin(geom, q) < MARGIN_WATCH))[0]
    if not frames.size:
        return False
    offsets = np.linspace(-TIGHTEN_REACH, TIGHTEN_REACH, 71)
    m = len(frames)
    bends = np.clip(q[frames, 4][:, None] + offsets, geom.lower[4], geom.upper[4])
    cand, fine_ok = _joints(geom, np.repeat(points[frames], 71, axis=0), bends.ravel(),
                            np.repeat(arm[frames], 71))
    score = np.where(fine_ok, _margin(geom, cand), -np.inf).reshape(m, 71)
    best = np.argmax(score, axis=1)
    better = score[np.arange(m), best] > _margin(geom, q[frames]) + 1e-4
    target[frames[better]] = bends[better, best[better]]
    weight[frames[better]] = 1e6
    return bool(better.any())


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
    _rescue(geom, points, arm, target, weight, grid_ok)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    mu = (smoothing / dt) ** 4 if dt > 0 else 0.0
    q, ok, bend = _follow(geom, points, arm, target, weight, mu, segment, grid_ok)
    if _tighten(geom, points, arm, q, ok, target, weight):
        q, ok, bend = _follow(geom, points, arm, target, weight, mu, segment, grid_ok)
    q = np.clip(q, geom.lower, geom.upper)
    error = np.linalg.norm(platform.tool_positions(q) - points, axis=1)
    shoulder = np.linalg.norm(points - [0.0, 0.0, geom.d1], axis=1)
    reachable = shoulder <= geom.a2 + geom.c + geom.l6
    valid = ok & (error <= TOLERANCE)
    branch = 4 * (arm // 2) + 2 * (wrap(geom.gamma - q[:, 2]) < 0)
    return FreeSolution(q, error, reachable, valid, branch,
                        _events(platform, geom, points, branch, jumps, q))
