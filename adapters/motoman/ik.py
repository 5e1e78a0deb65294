"""Inverse kinematics of the HP3JC along a Cartesian path (issue 6, requirements 1-2).

::

    from stx.adapters.motoman.ik import solve_path
    result = solve_path(robot, path, orientation="fixed")   # IKResult
    trajectory = result.to_trajectory()                      # at the path's time stamps

Poses (``source``, ``fixed``): closed form for all 8 branches
(:mod:`.closed_form`), one branch per frame continuous with the previous
frame (:mod:`.branches`). Position only (``free``): the redundancy resolved
for the whole path at once (:mod:`.free_path`), whose re-seeds are listed
in ``IKResult.jumps``. Units: metres, radians, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stx.core.trajectory import JointTrajectory
from stx.core.validation import check_finite_array, check_rotations

from .branches import choose_branches
from .closed_form import BRANCH_NAMES, HP3JCGeometry, all_branches, within_limits
from .free_path import solve_free
from .orientation import target_rotations
from .straight_wrist import straighten_branches, straighten_path

#: A joint step larger than this (rad) between consecutive frames is counted in reports.
LARGE_STEP = 0.1


@dataclass(frozen=True, eq=False)
class IKResult:
    """Joint solution of a tool path and what it achieved.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time stamps, seconds (the path's).
    q : ndarray, shape (n, 6)
        Joint angles S, L, U, R, B, T, radians.
    joint_names : tuple of str
    branch : ndarray, shape (n,), int
        Branch per frame, ``4*back + 2*down + flip`` (:data:`BRANCH_NAMES`).
    valid : ndarray, shape (n,), bool
        Target reached with every joint inside its limits.
    reachable : ndarray, shape (n,), bool
        The wrist centre (``free``: the tool point) is within the arm's reach
        (joint limits aside).
    targets : ndarray, shape (n, 3)
        The tool points that were targeted, metres.
    rotations : ndarray, shape (n, 3, 3)
        The tool rotations that were targeted.
    orientation : str
        The policy used (``source``, ``fixed``, ``free`` or ``poses``).
    position_error : ndarray, shape (n,)
        |FK(q) - target| of the tool point, metres.
    orientation_error : ndarray, shape (n,)
        Angle between FK(q)'s rotation and the target, radians.
    limits : JointLimits
    jumps : tuple of dict
        ``free`` only: the re-seeds the solver had to make, in frame order,
        ``{"frame" (the later frame), "joint", "size" (rad), "deviation" (m),
        "from", "to" (branch names), "reason"}`` (:mod:`.free_path`). The pose
        policies do not re-seed (their branch choice is in :mod:`.branches`).
    straightened : ndarray, shape (n,), bool, optional
        Pose policies: the frames near the wrist singularity solved with R held
        (:mod:`.straight_wrist`), whose tool direction is up to 1 degree off the
        asked one. None for ``free``.
    """

    t: np.ndarray
    q: np.ndarray
    joint_names: tuple
    branch: np.ndarray
    valid: np.ndarray
    reachable: np.ndarray
    targets: np.ndarray
    rotations: np.ndarray
    orientation: str
    position_error: np.ndarray
    orientation_error: np.ndarray
    limits: object
    jumps: tuple = ()
    straightened: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        """Every frame reached within the joint limits."""
        return bool(self.valid.all())

    @property
    def steps(self) -> np.ndarray:
        """|q[t+1] - q[t]| per joint, shape (n - 1, 6), radians."""
        return np.abs(np.diff(self.q, axis=0))

    def largest_step(self) -> dict:
        """The largest joint step between consecutive frames: ``{"value" (rad),
        "frame" (the later frame), "joint"}``."""
        step = self.to_trajectory().largest_step()
        if step is None:
            return {"value": 0.0, "frame": 0, "joint": self.joint_names[0]}
        return {k: step[k] for k in ("value", "frame", "joint")}

    def to_trajectory(self) -> JointTrajectory:
        """The joint motion at the path's time stamps."""
        return JointTrajectory(self.t, self.q, self.joint_names)

    def to_dict(self) -> dict:
        """JSON-ready summary (metres, radians). Margins are over the valid frames
        (all frames when none is valid); ``reseeds`` counts ``jumps`` (``free``; None
        for the pose policies)."""
        valid = self.valid
        span = self.limits.upper - self.limits.lower
        q = self.q[valid] if valid.any() else self.q
        margin = np.minimum(q - self.limits.lower, self.limits.upper - q)
        branches, counts = np.unique(self.branch, return_counts=True)
        return {
            "frames": int(len(self.t)), "valid": int(valid.sum()),
            "unreachable": int((~self.reachable).sum()),
            "outside_limits": int((self.reachable & ~valid).sum()),
            "orientation": self.orientation,
            "max_position_error": float(self.position_error[valid].max()) if valid.any() else None,
            "max_orientation_error": float(self.orientation_error[valid].max()) if valid.any() else None,
            "largest_step": self.largest_step(),
            "large_steps": int((self.steps.max(axis=1) > LARGE_STEP).sum()) if len(self.t) > 1 else 0,
            "reseeds": len(self.jumps) if self.orientation == "free" else None,
            "straightened": None if self.straightened is None else int(self.straightened.sum()),
            "jumps": [dict(j) for j in self.jumps],
            "min_margin": {n: float(margin[:, k].min()) for k, n in enumerate(self.joint_names)},
            "min_margin_fraction": float((margin / span).min()),
            "branches": {BRANCH_NAMES[int(b)]: int(c) for b, c in zip(branches, counts)},
        }


def _rotation_angle(a, b) -> np.ndarray:
    c = (np.einsum("nij,nij->n", a, b) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def solve_poses(platform, positions, rotations, t=None, start=None,
                orientation: str = "poses") -> IKResult:
    """IK of tool poses: points (n, 3) metres and rotations (n, 3, 3), base frame.

    ``t`` (n,) seconds defaults to the frame index; ``start`` (6,) radians is
    the configuration the first frame's branch should be nearest to.
    Unreachable or limit-blocked frames are flagged in ``valid``, not raised.
    """
    positions = check_finite_array(positions, "positions", (None, 3))
    n = positions.shape[0]
    rotations = check_rotations(np.broadcast_to(rotations, (n, 3, 3)), "rotations")
    geom = HP3JCGeometry(platform)
    solutions, reach = all_branches(geom, positions, rotations)
    ok = reach & within_limits(geom, solutions)
    solutions, straightened = straighten_branches(geom, solutions, ok, positions, rotations)
    choice = choose_branches(geom, solutions, ok, start=start)
    q, branch, changed = straighten_path(geom, choice.q, choice.branch, choice.valid, positions,
                                         rotations)
    straightened = straightened[np.arange(n), choice.branch] | changed
    pose = platform.fk(q)
    position_error = np.linalg.norm(pose[:, :3, 3] - positions, axis=1)
    orientation_error = _rotation_angle(pose[:, :3, :3], rotations)
    reachable = reach.any(axis=1)
    # A closed-form solution off its target can only be an unreachable frame's stand-in.
    valid = choice.valid & (position_error < 1e-6)
    return IKResult(np.arange(n, dtype=float) if t is None else np.asarray(t, dtype=float),
                    q, tuple(platform.joint_names), branch, valid, reachable,
                    positions, np.asarray(rotations), orientation, position_error, orientation_error,
                    platform.limits, straightened=straightened)


def solve_path(platform, path, orientation: str = "fixed", fixed_rotation=None,
               start=None) -> IKResult:
    """IK of a CartesianPath (metres, HP3JC base frame) under an orientation policy.

    Parameters
    ----------
    platform : MotomanHP3JC
    path : CartesianPath
    orientation : {"source", "fixed", "free"}
        See :mod:`.orientation`. ``free`` solves for position only
        (:mod:`.free_path`).
    fixed_rotation : array (3, 3), optional
        The rotation ``fixed`` holds (default: the path's first orientation,
        else tool pointing down).
    start : array (6,), optional
        Configuration to start nearest to (radians); by default the path's
        posture's first frame where it has the HP3JC's joints (a job read back
        as a source starts on its own branch).
    """
    posture = None if path.posture is None else path.posture.of(platform)
    if start is None and posture is not None:
        start = posture[0]
    if orientation == "free":
        return _solve_free_path(platform, path, start)
    rotations = target_rotations(platform, path, orientation, fixed_rotation)
    return solve_poses(platform, path.positions, rotations, t=path.t, start=start,
                       orientation=orientation)


def _solve_free_path(platform, path, start) -> IKResult:
    sol = solve_free(platform, path.t, path.positions, start=start)
    rotations = platform.fk(sol.q)[:, :3, :3]
    return IKResult(np.asarray(path.t, dtype=float), sol.q, tuple(platform.joint_names), sol.branch,
                    sol.valid, sol.reachable, np.asarray(path.positions), rotations, "free",
                    sol.position_error, np.zeros(len(path.t)), platform.limits, sol.jumps)
