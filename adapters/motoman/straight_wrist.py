"""Tool poses near the wrist singularity: R held continuous, the tool point kept exact.

With B near 0 the R and T axes nearly line up and a tool rotation fixes
R + T well but R and T apart badly: a tilt of the tool by B = 0.002 rad
(what decoding a program made with the wrist straight leaves) turns R by
whatever the tilt's direction is, so the exact solution swings R and T by
up to half a turn between frames while the tool barely moves. The
controller must then slow the motion down, and its joint moves between the
points swing the tool off the path.

Where |B| is under :data:`NEAR_STRAIGHT`, :func:`straighten_near_singular`
instead takes R from the frames on either side where the wrist is not near
straight (linear in frame index between them, held past the path's ends),
chooses B and T for the target rotation with that R, and solves S, L, U
again so that the tool point stays exactly where it was asked. The tool's
direction then differs from the asked one by the tilt left out, at most
|B| < NEAR_STRAIGHT. Units: metres, radians.
"""

from __future__ import annotations

import numpy as np

from .closed_form import TWO_PI, HP3JCGeometry, arm_branches, arm_rotations, wrap

#: |B| (rad) under which the wrist counts as near straight (1 degree): the largest
#: change of the tool's direction this module makes.
NEAR_STRAIGHT = np.radians(1.0)
#: A near-straight run is re-solved only if its exact solution's slowest step takes this
#: many times as long at full speed as the re-solved one's.
STRAIGHTENING_GAIN = 2.0
#: The wrist centre's fixed point is iterated until it moves less than this (m) ...
CONVERGED = 1e-12
#: ... or this many times (it contracts by about l6 / forearm, 0.5, per step).
MAX_ITERATIONS = 80


def _rz(angle):
    c, s = np.cos(angle), np.sin(angle)
    r = np.zeros(np.shape(angle) + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 1, 0], r[..., 1, 1], r[..., 2, 2] = c, -s, s, c, 1.0
    return r


def _ry(angle):
    c, s = np.cos(angle), np.sin(angle)
    r = np.zeros(np.shape(angle) + (3, 3))
    r[..., 0, 0], r[..., 0, 2], r[..., 2, 0], r[..., 2, 2], r[..., 1, 1] = c, s, -s, c, 1.0
    return r


def held_r(q: np.ndarray, near: np.ndarray, start=None) -> np.ndarray:
    """R (n,) for every frame: its own where not ``near``, else linear in frame index
    between the nearest frames that are not, held past the ends. A path near straight
    throughout holds R at ``start``'s (6,) R, else at mid-range 0."""
    frames = np.arange(len(q))
    if near.all():
        return np.full(len(q), 0.0 if start is None else float(start[3]))
    return np.interp(frames, frames[~near], q[~near, 3])


def wrist_for_r(r03: np.ndarray, rotations: np.ndarray, r: np.ndarray):
    """B and T (m,) that best give the wrist rotations ``r03^T rotations`` (m, 3, 3) with R
    held at ``r`` (m,), and the tool rotations (m, 3, 3) they give.

    The wrist turns by Rz(R) Ry(-B) Rz(T) (:func:`.closed_form.wrist_branches`);
    the part of the asked rotation that tilts the tool out of R's plane is left out.
    """
    m = np.swapaxes(_rz(r), 1, 2) @ np.swapaxes(r03, 1, 2) @ rotations    # Ry(-B) Rz(T), nearly
    b = np.arctan2(-m[:, 0, 2], m[:, 2, 2])
    rest = _ry(b) @ m                                   # Rz(T) and the tilt left out
    t = np.arctan2(rest[:, 1, 0], rest[:, 0, 0])
    return b, t, r03 @ _rz(r) @ _ry(-b) @ _rz(t)


def straighten_near_singular(geom: HP3JCGeometry, q: np.ndarray, branch: np.ndarray,
                             usable: np.ndarray, positions: np.ndarray, rotations: np.ndarray,
                             start=None):
    """Re-solve the ``usable`` frames whose |B| < NEAR_STRAIGHT with R held (:func:`held_r`).

    Parameters
    ----------
    q : array, shape (n, 6)
        The chosen joint path, radians (R and T unwrapped into their limits).
    branch : array, shape (n,), int
        Its branch labels (``4*back + 2*down + flip``).
    usable : array, shape (n,), bool
        Frames reached within the limits; only those are re-solved.
    positions, rotations : arrays, shapes (n, 3) and (n, 3, 3)
        The tool poses asked, metres, base frame.
    start : array (6,), optional
        R to hold when the whole path is near straight.

    Returns
    -------
    (q, branch, straightened): the new joint path and labels, and a bool mask (n,)
    of the frames re-solved. A frame whose re-solution leaves the arm's reach or a
    joint's limits keeps its exact solution.
    """
    near = np.abs(wrap(q[:, 4])) < NEAR_STRAIGHT
    todo = near & usable
    if not todo.any():
        return q, branch, todo
    r = held_r(q, near, start)[todo]
    p, rot = positions[todo], rotations[todo]
    arm_index = branch[todo] >> 1                       # 2*back + down
    rows = np.arange(len(p))
    z = rot[:, :, 2]
    for _ in range(MAX_ITERATIONS):
        arm, reach = arm_branches(geom, p + geom.l6 * z)    # the wrist centre
        arm, reach = arm[rows, arm_index], reach[rows, arm_index]
        r03 = arm_rotations(arm[:, 0], arm[:, 1] - arm[:, 2])
        b, t, achieved = wrist_for_r(r03, rot, r)
        moved = geom.l6 * np.abs(achieved[:, :, 2] - z).max(axis=1)
        z = achieved[:, :, 2]
        if moved.max() < CONVERGED:
            break
    new = np.column_stack([arm, r, b, t])
    # T: the 2*pi equivalent nearest to where R + T stays as it was
    t_ref = q[todo, 5] + q[todo, 3] - r
    new[:, 5] = t + TWO_PI * np.round((t_ref - t) / TWO_PI)
    fits = reach & (moved < 1e-9) & ((new >= geom.lower) & (new <= geom.upper)).all(axis=1)
    candidate = q.copy()
    candidate[np.flatnonzero(todo)[fits]] = new[fits]
    keep = _runs_worth_straightening(q, candidate, near, geom.velocity)
    changed = (candidate != q).any(axis=1) & keep
    q, branch = np.where(changed[:, None], candidate, q), branch.copy()
    branch[changed] = (branch[changed] & ~1) | (q[changed, 4] < 0)
    return q, branch, changed


def _runs_worth_straightening(exact, candidate, near, velocity) -> np.ndarray:
    """Per frame (n,) bool: its run of ``near`` frames is better straightened, as its
    exact solution's slowest step (into, within or out of the run; time at full
    speed) takes more than STRAIGHTENING_GAIN times the straightened one's. A path
    that turns R smoothly through the singularity keeps its exact orientation."""
    n = len(near)
    run = np.cumsum(near & ~np.concatenate([[False], near[:-1]])) - 1     # run index per frame
    run[~near] = -1
    if n < 2:
        return near.copy()
    # each step k -> k + 1 belongs to the run of either frame (runs never touch)
    step_run = np.maximum(run[1:], run[:-1])
    inside = step_run >= 0
    count = int(run.max()) + 1
    slowest = []
    for q in (exact, candidate):
        time = (np.abs(np.diff(q, axis=0)) / velocity).max(axis=1)
        worst = np.zeros(count)
        np.maximum.at(worst, step_run[inside], time[inside])
        slowest.append(worst)
    better = slowest[0] > STRAIGHTENING_GAIN * slowest[1]
    return near & better[np.maximum(run, 0)]
