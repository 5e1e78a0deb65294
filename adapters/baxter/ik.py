"""Redundancy-resolved inverse kinematics of Baxter's 7-joint arm along a path.

:class:`BaxterIK` solves the frame problem of :mod:`.ik_model` at every
sample of a :class:`~stx.core.path.CartesianPath`: the task (the tool point,
plus the tool orientation when the policy asks) is an exact constraint, the
joint limits are hard (and kept ``LIMIT_MARGIN`` = 0.02 rad inside where the
task allows: a joint pinned at its limit makes a corner the retimer must
stop at), and the arm's spare freedom goes to a secondary
objective: stay near the previous frame's configuration, away from the
joint limits (near the neutral pose) and from the straight wrist, and, when
the path carries the human arm's ``shoulder``,
``elbow`` and ``wrist`` landmarks, keep Baxter's swivel angle near the
human's (:mod:`.swivel`).

Speed comes from solving the path in one CasADi call: two SQP iterations per
frame, warm-started by extrapolating the previous two frames, chained with
``Function.mapaccum``. Every frame is then checked with numpy FK; a frame
that missed the tolerance is refined, then handed to IPOPT (the same
problem, inside the margin and then in the whole range), and if IPOPT cannot
meet the task either the frame is unreachable and its distance is the
closest pose IPOPT finds within the limits.

Orientation policies: ``"free"`` (position only, 4 spare degrees of
freedom), ``"source"`` (the path's per-frame orientations), ``"fixed"`` (one
tool orientation held throughout: ``fixed_rotation`` or the tool's
orientation in the neutral pose).
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from stx.core.errors import InputError, UnreachableError
from stx.core.path import CartesianPath
from stx.core.trajectory import JointTrajectory
from stx.core.validation import check_rotations

from .ik_model import ProblemModel, Weights
from .swivel import human_swivel, robot_swivel, swivel_confidence, wrap

ORIENTATIONS = ("free", "source", "fixed")
POSITION_TOL = 1e-6      # m; the requirement is 1e-5 (0.01 mm)
ORIENTATION_TOL = 1e-6   # rad
CHUNK = 512              # frames per mapaccum call
ELBOW_RAMP = 0.5         # s over which the elbow objective's weight may rise or fall
_MODELS: dict = {}


def ramped(confidence, t) -> np.ndarray:
    """Per-frame elbow weights (n,) that change over about ELBOW_RAMP seconds.

    Where the human arm straightens its swivel angle is meaningless
    (confidence 0); when it bends again the confidence jumps to 1 within a
    few frames, and switching the elbow pull on that fast would make Baxter's
    elbow jump. The confidence is eroded (a running minimum) and then
    smoothed over ELBOW_RAMP, so the weight rises and falls gently and stays
    where the confidence is low.
    """
    from scipy.ndimage import gaussian_filter1d, minimum_filter1d

    if len(t) < 3:
        return confidence
    sigma = ELBOW_RAMP / 3 / float(np.median(np.diff(t)))
    eroded = minimum_filter1d(confidence, size=2 * int(np.ceil(3 * sigma)) + 1, mode="nearest")
    return np.clip(gaussian_filter1d(eroded, sigma, mode="nearest"), 0.0, 1.0)


class IKResult(NamedTuple):
    """What :meth:`BaxterIK.solve` returns; unpacks as ``trajectory, report``.

    trajectory : JointTrajectory
        Positions (n, 7) rad at the path's time stamps (no velocities: retime it).
    report : dict
        JSON-ready: ``frames``, ``orientation``, ``elbow``, ``max_position_error``
        (m), ``max_orientation_error`` (rad or None), ``max_joint_step`` (rad) and
        its ``max_joint_step_frame``, ``limit_margin`` (rad, per joint and
        ``min``), ``swivel_rms_error`` and ``swivel_max_error`` (rad, over
        frames with an elbow target: confidence-weighted RMS, and the largest
        over frames of at least half the top confidence), ``refined_frames``,
        ``ipopt_frames``, ``unreachable_count``, ``reachable_fraction``,
        ``worst_distance`` (m), ``worst_frame``, ``seconds``.
    """

    trajectory: JointTrajectory
    report: dict


def _model(platform, weights: Weights) -> dict:
    key = (platform.definition_hash(), weights)
    if key not in _MODELS:
        _MODELS[key] = {"model": ProblemModel(platform, weights)}
    return _MODELS[key]


class BaxterIK:
    """IK along paths for one arm model (a :class:`BaxterRightArm` instance).

    Parameters
    ----------
    platform : BaxterRightArm
    weights : Weights, optional
        Secondary-objective weights.
    iterations : int
        SQP iterations per frame in the fast pass.
    """

    def __init__(self, platform, weights: Weights = Weights(), iterations: int = 2):
        self.platform = platform
        self.weights = weights
        self.iterations = int(iterations)
        self._cache = _model(platform, weights)
        self.model = self._cache["model"]

    # -- compiled pieces, built once per model and policy -------------------
    def _functions(self, oriented: bool) -> tuple:
        key = ("step", oriented, self.iterations)
        if key not in self._cache:
            self._cache[key] = self.model.build_step(oriented, self.iterations)
        return self._cache[key]

    def _chunk(self, oriented: bool, size: int):
        key = ("chunk", oriented, self.iterations, size)
        if key not in self._cache:
            self._cache[key] = self._functions(oriented)[1].mapaccum("path", size)
        return self._cache[key]

    def _nlp(self, oriented: bool, objective: str):
        key = ("nlp", oriented, objective)
        if key not in self._cache:
            self._cache[key] = self.model.build_nlp(oriented, objective)
        return self._cache[key]

    # -- targets -------------------------------------------------------------
    def targets(self, path: CartesianPath, orientation: str = "free", elbow="auto",
                fixed_rotation=None) -> tuple[np.ndarray, bool, str]:
        """Parameter columns (15, n) for the solver, whether orientation is a task,
        and what the elbow objective follows (``"human"``, ``"given"``, ``"none"``)."""
        if not isinstance(path, CartesianPath):
            raise InputError("IK needs a CartesianPath")
        if path.frame not in ("", self.platform.name):
            raise InputError(f"the path is in {path.frame}'s frame, not {self.platform.name}'s "
                             "(map it into the target's base frame first)")
        if orientation not in ORIENTATIONS:
            raise InputError(f"orientation must be one of {', '.join(ORIENTATIONS)}, "
                             f"got {orientation!r}")
        n = len(path)
        cols = np.zeros((ProblemModel.N_TARGET, n))
        cols[0:3] = path.positions.T
        cols[3:12] = np.eye(3).reshape(9, 1)
        if orientation == "source":
            if path.orientations is None:
                raise InputError("orientation 'source' needs a path with orientations; "
                                 "this one has none (use 'fixed' or 'free')")
            cols[3:12] = path.orientations.transpose(0, 2, 1).reshape(n, 9).T  # column-major
        elif orientation == "fixed":
            rot = self.platform.fk(self.platform.home)[:3, :3] if fixed_rotation is None else \
                check_rotations(np.asarray(fixed_rotation, dtype=float).reshape(3, 3), "fixed_rotation")
            cols[3:12] = np.asarray(rot).T.reshape(9, 1)
        psi, weight, source = self._elbow_targets(path, elbow)
        cols[12], cols[13], cols[14] = np.cos(psi), np.sin(psi), np.sqrt(weight * self.weights.swivel)
        return cols, orientation != "free", source

    def _elbow_targets(self, path, elbow):
        n = len(path)
        if elbow is None or (isinstance(elbow, str) and elbow in ("none", "off")):
            return np.zeros(n), np.zeros(n), "none"
        if isinstance(elbow, str):
            if elbow != "auto":
                raise InputError(f"elbow must be 'auto', 'none' or swivel angles, got {elbow!r}")
            marks = path.landmarks
            if not all(k in marks for k in ("shoulder", "elbow", "wrist")):
                return np.zeros(n), np.zeros(n), "none"
            pts = (marks["shoulder"], marks["elbow"], marks["wrist"])
            return human_swivel(*pts), ramped(swivel_confidence(*pts), path.t), "human"
        psi = np.asarray(elbow, dtype=float)
        if psi.shape != (n,) or not np.isfinite(psi).all():
            raise InputError(f"elbow swivel angles must be {n} finite values (rad), "
                             f"got shape {psi.shape}")
        return psi, np.ones(n), "given"

    # -- solving ---------------------------------------------------------------
    def _errors(self, q, cols, oriented):
        """Position error (n,) m and orientation error (n,) rad of q (n, 7)."""
        pose = self.platform.fk(q)
        pos = np.linalg.norm(pose[:, :3, 3] - cols[0:3].T, axis=1)
        if not oriented:
            return pos, np.zeros(len(q))
        target = cols[3:12].T.reshape(-1, 3, 3).transpose(0, 2, 1)
        cos = (np.einsum("nij,nij->n", pose[:, :3, :3], target) - 1) / 2
        return pos, np.arccos(np.clip(cos, -1, 1))

    def _ok(self, q, col, oriented) -> bool:
        pos, rot = self._errors(q[None], col[:, None], oriented)
        return pos[0] <= POSITION_TOL and rot[0] <= ORIENTATION_TOL

    def _start(self, col, seed, oriented, moving_anchor: bool):
        """First frame from ``seed``; with a moving anchor the result is the
        configuration the limit and elbow terms prefer, not the one nearest the seed."""
        refine = self._functions(oriented)[0]
        q = np.array(seed, dtype=float)
        for round_ in range(60):
            anchor = q if moving_anchor and round_ >= 5 else seed
            q = np.asarray(refine(q, anchor, col)).ravel()
        if self._ok(q, col, oriented):
            return q, 0
        return self._rescue(col, seed, oriented)

    def _rescue(self, col, anchor, oriented):
        """IPOPT on one frame: (q, 1) when the task can be met, else (closest q, -1).

        First inside the working range (the limits less LIMIT_MARGIN), then,
        where the task cannot be met there, in the joints' whole range: the
        margin gives way before the frame counts as out of reach, and an
        unreachable frame's distance is measured within the limits themselves.
        """
        model = self.model
        q, status = self._solve_frame(col, anchor, anchor, oriented, model.lower, model.upper)
        if status < 0:  # from the closest pose inside the margin: a few iterations
            q, status = self._solve_frame(col, anchor, q, oriented, model.range_lower,
                                          model.range_upper)
        return q, status

    def _solve_frame(self, col, anchor, start, oriented, lower, upper):
        """IPOPT on one frame within ``lower`` .. ``upper`` (dof,): (q, 1) or (closest q, -1).

        First the closest pose within the bounds (least squares on the task
        error) from ``start``; when it meets the task, the secondary objective
        (around ``anchor``) is then optimized from there with the task as a
        constraint (the problem the fast pass solves).
        """
        par = np.concatenate([col, anchor])
        bounds = dict(lbx=lower, ubx=upper)
        sol = self._nlp(oriented, "distance")(x0=np.clip(start, lower, upper), p=par, **bounds)
        q = np.clip(np.asarray(sol["x"]).ravel(), lower, upper)
        if not self._ok(q, col, oriented):
            return q, -1
        m = 6 if oriented else 3
        sol = self._nlp(oriented, "secondary")(x0=q, p=par, lbg=np.zeros(m), ubg=np.zeros(m),
                                                **bounds)
        q_opt = np.clip(np.asarray(sol["x"]).ravel(), lower, upper)
        return (q_opt if self._ok(q_opt, col, oriented) else q), 1

    def _run(self, cols, q_first, oriented, stop: bool = False):
        """Solve every frame after the first; returns (Q (n, 7), status (n,)):
        0 fast pass, 2 refined, 1 IPOPT, -1 unreachable. With ``stop`` it returns
        at the first unreachable frame, both arrays cut after it."""
        n = cols.shape[1]
        refine = self._functions(oriented)[0]
        q_all = np.empty((n, self.model.dof))
        status = np.zeros(n, dtype=int)
        q_all[0] = q_first
        state = np.concatenate([q_first, q_first])
        pos, size = 1, CHUNK
        while pos < n:
            take = min(size, n - pos)
            block = cols[:, pos:pos + take]
            if take < size:  # pad with the last target; the extra frames are dropped
                block = np.hstack([block, np.repeat(block[:, -1:], size - take, axis=1)])
            x = np.asarray(self._chunk(oriented, size)(state, block))[:self.model.dof, :take].T
            e_pos, e_rot = self._errors(x, cols[:, pos:pos + take], oriented)
            bad = np.flatnonzero((e_pos > POSITION_TOL) | (e_rot > ORIENTATION_TOL))
            good = take if bad.size == 0 else int(bad[0])
            q_all[pos:pos + good] = x[:good]
            pos += good
            if bad.size:
                i, anchor = pos, q_all[pos - 1]
                q = x[good]
                for _ in range(8):
                    q = np.asarray(refine(q, anchor, cols[:, i])).ravel()
                if self._ok(q, cols[:, i], oriented):
                    q_all[i], status[i] = q, 2
                else:
                    q_all[i], status[i] = self._rescue(cols[:, i], anchor, oriented)
                    if stop and status[i] < 0:
                        return q_all[:i + 1], status[:i + 1]
                pos += 1
                size = 1  # after a failure, grow the block again: 1, 2, 4, ...
            else:
                size = min(CHUNK, 2 * size)
            previous = q_all[pos - 2] if pos >= 2 else q_all[pos - 1]
            state = np.concatenate([q_all[pos - 1], previous])
        return q_all, status

    def reaches(self, path: CartesianPath, orientation: str = "free", elbow="auto",
                start=None, fixed_rotation=None) -> bool:
        """Whether :meth:`solve` would reach every frame of ``path`` (same arguments).

        The same computation, stopped at the first frame it cannot reach (the
        frames before it are solved exactly as :meth:`solve` does), so a path
        far out of reach costs one IPOPT rescue instead of one per frame.
        """
        cols, oriented, _ = self.targets(path, orientation, elbow, fixed_rotation)
        q_first, status0 = self._first(cols, start, oriented)
        if status0 < 0:
            return False
        _, status = self._run(cols, q_first, oriented, stop=True)
        return len(status) == cols.shape[1] and bool((status[1:] >= 0).all())

    def _first(self, cols, start, oriented):
        """``(q (7,), status)`` of the first frame, from ``start`` or the neutral pose."""
        if start is not None:
            start = np.asarray(start, dtype=float)
            if start.shape != (self.model.dof,) or not np.isfinite(start).all():
                raise InputError(f"start must be {self.model.dof} finite joint angles (rad)")
            self.platform.limits.check_positions(start, what="starting configuration")
        seed = self.platform.home if start is None else start
        return self._start(cols[:, 0], np.asarray(seed, dtype=float), oriented,
                           moving_anchor=start is None)

    def solve(self, path: CartesianPath, orientation: str = "free", elbow="auto",
              start=None, fixed_rotation=None, allow_unreachable: bool = False) -> IKResult:
        """Joint trajectory that follows ``path`` (metres, Baxter's base frame).

        Parameters
        ----------
        path : CartesianPath
            Tool targets (n, 3); orientations (n, 3, 3) for ``"source"``;
            landmarks ``shoulder``/``elbow``/``wrist`` (n, 3) for the elbow objective.
        orientation : {"free", "source", "fixed"}
        elbow : "auto", "none" or array (n,)
            ``"auto"`` follows the human's swivel angle (:func:`.swivel.human_swivel`)
            when the path has the landmarks; an array gives Baxter's swivel
            angles (rad, :func:`.swivel.robot_swivel`'s convention) to follow.
        start : array (7,), optional
            Starting configuration (rad); the first frame stays near it. By
            default the first frame starts from the neutral pose and settles
            where the limit and elbow terms prefer.
        fixed_rotation : array (3, 3), optional
            Tool orientation for ``"fixed"`` (columns: tool axes in the base frame).
        allow_unreachable : bool
            False: raise UnreachableError (its message gives the count and the
            worst distance, its ``report`` attribute the report) when frames
            cannot be reached. True: return the closest poses within the
            limits for them, counted in the report.
        """
        started = time.perf_counter()
        cols, oriented, source = self.targets(path, orientation, elbow, fixed_rotation)
        limits = self.platform.limits
        q_first, status0 = self._first(cols, start, oriented)
        q_all, status = self._run(cols, q_first, oriented)
        status[0] = status0
        limits.check_positions(q_all, tol=1e-12, what="IK frame")  # clipping guarantees it
        report = self._report(path, q_all, cols, oriented, status, source, orientation)
        report["seconds"] = time.perf_counter() - started
        if report["unreachable_count"] and not allow_unreachable:
            raise self._unreachable(report, path)
        trajectory = JointTrajectory(path.t, q_all, self.platform.joint_names)
        return IKResult(trajectory, report)

    def _report(self, path, q_all, cols, oriented, status, source, orientation) -> dict:
        e_pos, e_rot = self._errors(q_all, cols, oriented)
        unreachable = status < 0
        steps = np.abs(np.diff(q_all, axis=0)).max(axis=1) if len(q_all) > 1 else np.zeros(1)
        lim = self.platform.limits
        margin = np.minimum(q_all - lim.lower, lim.upper - q_all).min(axis=0)
        report = {
            "frames": len(q_all), "orientation": orientation, "elbow": source,
            "max_position_error": float(e_pos[~unreachable].max(initial=0.0)),
            "max_orientation_error": float(e_rot[~unreachable].max(initial=0.0)) if oriented else None,
            "max_joint_step": float(steps.max()), "max_joint_step_frame": int(np.argmax(steps)) + 1,
            "limit_margin": {**{n: float(m) for n, m in zip(lim.joint_names, margin)},
                             "min": float(margin.min())},
            "refined_frames": int((status == 2).sum()), "ipopt_frames": int((status == 1).sum()),
            "unreachable_count": int(unreachable.sum()),
            "reachable_fraction": float(1 - unreachable.mean()),
            "worst_distance": float(e_pos[unreachable].max(initial=0.0)),
            "worst_frame": int(np.flatnonzero(unreachable)[np.argmax(e_pos[unreachable])])
            if unreachable.any() else None,
            "swivel_rms_error": None, "swivel_max_error": None,
        }
        weight = cols[14] ** 2
        if (weight > 0).any():
            err = np.abs(wrap(robot_swivel(self.platform, q_all) - np.arctan2(cols[13], cols[12])))
            report["swivel_rms_error"] = float(np.sqrt(np.sum(weight * err ** 2) / weight.sum()))
            report["swivel_max_error"] = float(err[weight >= 0.5 * weight.max()].max())
        return report

    def _unreachable(self, report, path) -> UnreachableError:
        i = report["worst_frame"]
        err = UnreachableError(
            f"{report['unreachable_count']} of {report['frames']} path points are out of "
            f"{self.platform.name}'s reach: worst {1000 * report['worst_distance']:.1f} mm at "
            f"frame {i} (t = {path.t[i]:.3f} s, target "
            f"{' '.join(f'{v:.3f}' for v in path.positions[i])} m)")
        err.report = report
        return err

