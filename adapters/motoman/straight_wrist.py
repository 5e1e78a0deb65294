"""Tool poses near the wrist singularity: R held continuous, the tool point kept exact.

With B near 0 the R and T axes nearly line up and a tool rotation fixes
R + T well but R and T apart badly: a tilt of the tool by B = 0.002 rad
(what decoding a program made with the wrist straight leaves) turns R by
whatever the tilt's direction is, so the exact solution swings R and T by
up to half a turn between frames while the tool barely moves. The
controller must then slow the motion down, and its joint moves between the
points swing the tool off the path.

:func:`straighten_branches` works on the closed form's 8 candidates of
every frame (:func:`.closed_form.all_branches`), before one is chosen per
frame, so that the choice compares the joint paths that will be used.
Along each candidate (a fixed branch label), where |B| is under
:data:`NEAR_STRAIGHT` it takes R from the frames on either side where the
wrist is not near straight (eased from one to the other, held past
the path's ends), chooses B and T for the target rotation with that R, and
solves S, L, U again so that the tool point stays exactly where it was
asked. The tool's direction then differs from the asked one by the tilt
left out, at most |B| < NEAR_STRAIGHT. A run of such frames is re-solved
only where its exact solutions swing R or T, whichever of the wrist and its
flip is taken (STRAIGHTENING_GAIN): a path that turns R smoothly through the
singularity keeps its exact orientation.
Units: metres, radians.
"""

from __future__ import annotations

import numpy as np

from .closed_form import TWO_PI, HP3JCGeometry, arm_branches, arm_rotations, within_limits, wrap

#: |B| (rad) under which the wrist counts as near straight (1 degree): the largest
#: change of the tool's direction this module makes.
NEAR_STRAIGHT = np.radians(1.0)
#: A near-straight run is re-solved only if its exact solution's slowest step of R or T
#: (WRIST_TURNS) takes this many times as long at full speed as the re-solved one's.
STRAIGHTENING_GAIN = 2.0
WRIST_TURNS = [3, 5]
#: A run is tried only where WRIST_TURNS step slower than these joints (S, L, U, B).
ARM_MOVES = [0, 1, 2, 4]
#: The wrist centre's fixed point is iterated until it moves less than this (m) ...
CONVERGED = 1e-12
#: ... or this many times (it contracts by about l6 / forearm, 0.5, per step); a
#: re-solution whose last step still moved it more than UNSETTLED (m) is not used.
MAX_ITERATIONS = 80
UNSETTLED = 1e-9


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


def held_r(r: np.ndarray, near: np.ndarray, hold: float = 0.0, wrapped: bool = True) -> np.ndarray:
    """R (n,) radians for every frame: its own ``r`` where not ``near``, else eased from
    the last frame before that is not to the first after (3 u^2 - 2 u^3 of the way at
    fraction u of the frames between them: the joint starts and ends the turn
    gently), held past the ends; ``hold`` where every frame is near. ``wrapped``:
    ``r`` is in [-pi, pi), and so is the result, turned the shorter way round; else
    ``r`` is a joint path's own (unwrapped) R, used as it is."""
    frames = np.arange(len(r))
    if near.all():
        return np.full(len(r), wrap(hold) if wrapped else float(hold))
    regular = np.unwrap(r[~near]) if wrapped else r[~near]
    place = np.interp(frames, frames[~near], np.arange(len(regular)))   # fractional index
    before = np.floor(place).astype(int)
    after = np.minimum(before + 1, len(regular) - 1)
    u = place - before
    eased = regular[before] + (regular[after] - regular[before]) * u * u * (3.0 - 2.0 * u)
    return wrap(eased) if wrapped else eased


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


def _solve_with_r(geom: HP3JCGeometry, positions, rotations, arm_index, r):
    """Joint vectors (m, 6) that put the tool at ``positions`` (m, 3) with R = ``r`` (m,)
    in arm branch ``arm_index`` (m,) and the rotation nearest ``rotations``; and a bool
    (m,) of those found (in reach, converged)."""
    rows = np.arange(len(positions))
    z = rotations[:, :, 2]
    for _ in range(MAX_ITERATIONS):
        arm, reach = arm_branches(geom, positions + geom.l6 * z)    # the wrist centre
        arm, reach = arm[rows, arm_index], reach[rows, arm_index]
        b, t, achieved = wrist_for_r(arm_rotations(arm[:, 0], arm[:, 1] - arm[:, 2]),
                                     rotations, r)
        moved = geom.l6 * np.abs(achieved[:, :, 2] - z).max(axis=1)
        z = achieved[:, :, 2]
        if moved.max() < CONVERGED:
            break
    return np.column_stack([arm, r, b, wrap(t)]), reach & (moved < UNSETTLED)


def straighten_branches(geom: HP3JCGeometry, solutions: np.ndarray, ok: np.ndarray,
                        positions: np.ndarray, rotations: np.ndarray):
    """The closed form's candidates with the wrist held near its singularity.

    Parameters
    ----------
    solutions : array, shape (n, 8, 6)
        :func:`.closed_form.all_branches`' joint vectors, radians.
    ok : array, shape (n, 8), bool
        Candidate reachable and inside the limits; only those are re-solved.
    positions, rotations : arrays, shapes (n, 3) and (n, 3, 3)
        The tool poses asked, metres, base frame.

    Returns
    -------
    (solutions, straightened): the candidates (n, 8, 6), R and T in [-pi, pi), and a
    bool (n, 8) of those re-solved. A candidate whose re-solution leaves the arm's
    reach or a joint's limits keeps its exact solution (and stays ok).
    """
    n = solutions.shape[0]
    straightened = np.zeros((n, 8), dtype=bool)
    # a wrist and its flip (labels 2 * arm and 2 * arm + 1: R + pi, -B, T + pi) share
    # their |B|, so their runs
    runs = [_Runs(solutions[:, [2 * a, 2 * a + 1]], np.abs(wrap(solutions[:, 2 * a, 4]))
                  < NEAR_STRAIGHT, geom.velocity) for a in range(4)]
    todo = np.repeat(np.stack([r.worth_trying for r in runs], axis=1), 2, axis=1) & ok
    if not todo.any():
        return solutions, straightened
    hold = np.where(np.arange(8) & 1, np.pi, 0.0)       # R where every frame is near
    frames, labels = np.nonzero(todo)
    r = np.empty(len(frames))
    for b in np.unique(labels):
        mine = labels == b
        r[mine] = held_r(solutions[:, b, 3], runs[b >> 1].near, hold[b])[frames[mine]]
    new, found = _solve_with_r(geom, positions[frames], rotations[frames], labels >> 1, r)
    found &= within_limits(geom, new)
    candidate = solutions.copy()
    candidate[frames[found], labels[found]] = new[found]
    out = solutions.copy()
    for arm, arm_runs in enumerate(runs):
        keep = arm_runs.better(candidate[:, [2 * arm, 2 * arm + 1]])
        for b in (2 * arm, 2 * arm + 1):
            changed = keep & (candidate[:, b] != solutions[:, b]).any(axis=1)
            out[changed, b] = candidate[changed, b]
            straightened[:, b] = changed
    return out, straightened


def straighten_path(geom: HP3JCGeometry, q: np.ndarray, branch: np.ndarray,
                    usable: np.ndarray, positions: np.ndarray, rotations: np.ndarray):
    """The chosen joint path ``q`` (n, 6) with the wrist held near its singularity, where
    it still swings R or T (the choice can take a candidate's exact solution, or
    change between candidates, inside a run :func:`straighten_branches` left).

    ``branch`` (n,) its labels, ``usable`` (n,) its frames reached within the limits
    (only those are re-solved); R and T in ``q`` are unwrapped into their limits.
    Returns (q, branch, changed) with ``changed`` (n,) bool.
    """
    runs = _Runs(q[:, None], np.abs(wrap(q[:, 4])) < NEAR_STRAIGHT, geom.velocity, wrapped=False)
    todo = runs.worth_trying & usable
    if not todo.any():
        return q, branch, todo
    r = held_r(q[:, 3], runs.near, q[0, 3], wrapped=False)[todo]
    new, found = _solve_with_r(geom, positions[todo], rotations[todo], branch[todo] >> 1, r)
    # T: the 2*pi equivalent nearest to where R + T stays as it was
    t_ref = q[todo, 5] + q[todo, 3] - r
    new[:, 5] += TWO_PI * np.round((t_ref - new[:, 5]) / TWO_PI)
    found &= ((new >= geom.lower) & (new <= geom.upper)).all(axis=1)
    candidate = q.copy()
    candidate[np.flatnonzero(todo)[found]] = new[found]
    changed = runs.better(candidate[:, None]) & (candidate != q).any(axis=1)
    q, branch = np.where(changed[:, None], candidate, q), branch.copy()
    branch[changed] = (branch[changed] & ~1) | (q[changed, 4] < 0)
    return q, branch, changed


class _Runs:
    """The runs of ``near`` frames (n,) of ``exact`` solutions (n, k, 6) and whether
    re-solving them pays.

    k = 2: a wrist and its flip, R and T ``wrapped`` into [-pi, pi) and compared
    modulo 2*pi; k = 1: a chosen joint path. A step's time (at full speed) is that
    of the fastest of the k * k ways from one frame to the next: the exact
    solutions pass a singularity smoothly by changing from a wrist to its flip.
    A run is worth trying where its exact solutions' slowest step of R or T, into,
    within or out of it, is slower than the arm's (S, L, U, B) there: the wrist's
    swinging then paces the motion. It is better re-solved (:meth:`better`) where
    that step also takes more than STRAIGHTENING_GAIN times the re-solved one's.
    """

    def __init__(self, exact, near, velocity, wrapped: bool = True):
        self.near, self.velocity, self.wrapped = near, velocity, wrapped
        if not near.any():
            self.worth_trying = near
            return
        run = np.cumsum(near & ~np.concatenate([[False], near[:-1]])) - 1
        run[~near] = -1
        self.run = run                                   # run index per frame, -1 outside
        # each step k -> k + 1 belongs to the run of either frame (runs never touch)
        self.step_run = np.maximum(run[1:], run[:-1])
        self.exact = self._slowest(exact, WRIST_TURNS)
        tried = self.exact > self._slowest(exact, ARM_MOVES)
        self.worth_trying = near & tried[np.maximum(run, 0)]

    def _slowest(self, q, joints) -> np.ndarray:
        """Per run, the slowest step time of ``joints`` of ``q`` (n, k, 6)."""
        count = int(self.run.max()) + 1
        worst = np.zeros(max(count, 0))
        steps = np.flatnonzero(self.step_run >= 0)      # only the steps that touch a run
        if steps.size == 0:
            return worst
        turn = q[steps + 1][:, :, None, joints] - q[steps][:, None, :, joints]   # (m, k, k, j)
        if self.wrapped:
            turn = np.where(np.isin(joints, WRIST_TURNS), wrap(turn), turn)
        time = (np.abs(turn) / self.velocity[joints]).max(axis=3).min(axis=(1, 2))
        np.maximum.at(worst, self.step_run[steps], time)
        return worst

    def better(self, candidate) -> np.ndarray:
        """Per frame (n,) bool: its run is worth trying and better re-solved as in
        ``candidate`` (n, k, 6)."""
        if not self.worth_trying.any():
            return self.worth_trying
        gain = self.exact > STRAIGHTENING_GAIN * self._slowest(candidate, WRIST_TURNS)
        return self.worth_trying & gain[np.maximum(self.run, 0)]
