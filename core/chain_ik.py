"""Inverse kinematics of any serial chain along a path (CasADi), with the spare freedom used.

Each frame is the problem of :mod:`.chain_problem`: the task exact, the joints
within their limits (kept a margin inside where the task allows), the spare
freedom near the previous frame and away from the limits. A path that carries
the joints of the same arm (:class:`~stx.core.path.Posture`, a robot program
read as a source) also pulls every frame towards its own ``q_posture``, and
starts there: sent back to its own robot, a program keeps
its posture instead of drifting wherever the previous frame and the home pose
lead (onto a joint limit, or to a straight elbow the path then cannot leave);
a frame the fast pass cannot serve from the previous one (the arm on another
branch that ends) is tried from its posture before IPOPT.

Speed comes from solving the path in one CasADi call: a few SQP iterations
per frame (:func:`stx.core.symbolic_chain.bounded_step`), warm-started by
extrapolating the previous two frames, chained with ``Function.mapaccum``.
Every frame is then checked with numpy FK; a frame that missed the tolerance
is refined, then handed to IPOPT (the same problem, inside the margin and
then in the whole range), and if IPOPT cannot meet the task either the frame
is unreachable and its distance is the closest pose IPOPT finds within the
limits.

Orientation policies: ``"free"`` (position only), ``"source"`` (the path's
per-frame orientations), ``"fixed"`` (one tool orientation held throughout:
``fixed_rotation`` or the tool's orientation in the home pose).
Units: radians, metres, seconds. Matrices are column-major inside CasADi parameters.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from .chain_problem import ChainProblem, ChainWeights
from .errors import InputError, UnreachableError
from .path import CartesianPath
from .trajectory import JointTrajectory
from .validation import check_rotations

ORIENTATIONS = ("free", "source", "fixed")
POSITION_TOL = 1e-6      # m; 0.01 mm is what a transfer needs
ORIENTATION_TOL = 1e-6   # rad
CHUNK = 512              # frames per mapaccum call
#: m (or rad): a frame after one out of reach that IPOPT's first solve leaves farther
#: than this from its task is out of reach without the second (see ChainIK._rescue)
FAR_MISS = 1e-3


class IKResult(NamedTuple):
    """What :meth:`ChainIK.solve` returns; unpacks as ``trajectory, report``.

    trajectory : JointTrajectory
        Positions (n, dof) rad at the path's time stamps (no velocities: retime it).
    report : dict
        JSON-ready: ``frames``, ``orientation``, ``max_position_error`` (m),
        ``max_orientation_error`` (rad or None), ``max_joint_step`` (rad) and
        its ``max_joint_step_frame``, ``limit_margin`` (rad, per joint and
        ``min``), ``refined_frames``, ``ipopt_frames``, ``unreachable_count``,
        ``reachable_fraction``, ``worst_distance`` (m), ``worst_frame``,
        ``worst_orientation_error`` (rad, over the unreachable frames; None when
        the orientation is free), ``posture`` (``"followed"`` or ``"none"``) and
        ``posture_max_deviation`` (rad, the largest joint's distance from it; None
        without one), ``seconds``; a platform's solver may add its own keys.
    """

    trajectory: JointTrajectory
    report: dict



_MODELS: dict = {}


class ChainIK:
    """IK along paths for one arm model (any :class:`~stx.core.platform.ChainPlatform`).

    Parameters
    ----------
    platform : ChainPlatform
    weights : optional
        Secondary-objective weights (:class:`ChainWeights` by default).
    iterations : int
        SQP iterations per frame in the fast pass.

    A platform's solver subclasses it: ``problem_class`` (its
    :class:`ChainProblem`, with more target rows and objective terms),
    ``default_weights``, and the hooks :meth:`_fill_targets` and
    :meth:`_report_more`.
    """

    problem_class = ChainProblem
    default_weights = ChainWeights()

    def __init__(self, platform, weights=None, iterations: int = 2):
        self.platform = platform
        self.weights = self.default_weights if weights is None else weights
        self.iterations = int(iterations)
        models = self._models()
        key = (type(self).__name__, platform.definition_hash(), self.weights)
        if key not in models:
            models[key] = {"model": self.problem_class(platform, self.weights)}
        self._cache = models[key]
        self.model = self._cache["model"]

    def _models(self) -> dict:
        """The cache of compiled models, shared by the solvers of one class."""
        return _MODELS

    # -- compiled pieces, built once per model and policy -------------------
    # (``posture``: whether the frames carry a posture, the column's last row; those
    # without are solved by functions without its terms, as fast as before it)
    def _functions(self, oriented: bool, posture: bool = False) -> tuple:
        key = ("step", oriented, self.iterations, posture)
        if key not in self._cache:
            self._cache[key] = self.model.build_step(oriented, self.iterations,
                                                     posture=posture)
        return self._cache[key]

    def _chunk(self, oriented: bool, size: int, posture: bool = False):
        key = ("chunk", oriented, self.iterations, size, posture)
        if key not in self._cache:
            self._cache[key] = self._functions(oriented, posture)[1].mapaccum("path", size)
        return self._cache[key]

    def _nlp(self, oriented: bool, objective: str, posture: bool = False):
        key = ("nlp", oriented, objective, posture)
        if key not in self._cache:
            self._cache[key] = self.model.build_nlp(oriented, objective, posture=posture)
        return self._cache[key]

    # -- targets -------------------------------------------------------------
    def targets(self, path: CartesianPath, orientation: str = "free", fixed_rotation=None,
                **options) -> tuple[np.ndarray, bool, dict]:
        """Parameter columns (rows, n) for the solver, whether orientation is a task,
        and what :meth:`_fill_targets` and the posture say of the rest (for the report)."""
        if not isinstance(path, CartesianPath):
            raise InputError("IK needs a CartesianPath")
        if path.frame not in ("", self.platform.name):
            raise InputError(f"the path is in {path.frame}'s frame, not {self.platform.name}'s "
                             "(map it into the target's base frame first)")
        if orientation not in ORIENTATIONS:
            raise InputError(f"orientation must be one of {', '.join(ORIENTATIONS)}, "
                             f"got {orientation!r}")
        n = len(path)
        cols = np.zeros((self.model.rows, n))
        cols[0:3] = path.positions.T
        cols[3:12] = np.eye(3).reshape(9, 1)
        if orientation == "source":
            if path.orientations is None:
                raise InputError("orientation 'source' needs a path with orientations; "
                                 "this one has none (use 'fixed' or 'free')")
            cols[3:12] = path.orientations.transpose(0, 2, 1).reshape(n, 9).T  # column-major
        elif orientation == "fixed":
            rot = self.platform.fk(self.platform.home)[:3, :3] if fixed_rotation is None else \
                check_rotations(np.asarray(fixed_rotation, dtype=float).reshape(3, 3),
                                "fixed_rotation")
            cols[3:12] = np.asarray(rot).T.reshape(9, 1)
        notes = self._fill_targets(path, cols, **options)
        posture = None if path.posture is None else path.posture.of(self.platform)
        if posture is not None:
            cols[self.model.posture_rows] = posture.T
            cols[self.model.weight_row] = self.weights.posture
        notes["posture"] = "none" if posture is None else "followed"
        return cols, orientation != "free", notes

    def _fill_targets(self, path, cols, **options) -> dict:
        """Fill a subclass's rows 12.. of ``cols``; returns report entries. Here: none."""
        if options:
            raise InputError(f"{self.platform.name}'s IK takes no option "
                             f"{', '.join(map(repr, options))}")
        return {}

    # -- solving ---------------------------------------------------------------
    def _errors(self, q, cols, oriented):
        """Position error (n,) m and orientation error (n,) rad of q (n, dof)."""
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
        configuration the secondary terms prefer, not the one nearest the seed."""
        refine = self._functions(oriented, bool(col[self.model.weight_row] > 0))[0]
        q = np.array(seed, dtype=float)
        for round_ in range(60):
            anchor = q if moving_anchor and round_ >= 5 else seed
            q = np.asarray(refine(q, anchor, col)).ravel()
        if self._ok(q, col, oriented):
            return q, 0
        return self._rescue(col, seed, oriented)

    def _rescue(self, col, anchor, oriented, after_unreachable: bool = False):
        """IPOPT on one frame: (q, 1) when the task can be met, else (closest q, -1).

        First inside the working range (the limits less the margin), then,
        where the task cannot be met there, in the joints' whole range: the
        margin gives way before the frame counts as out of reach, and an
        unreachable frame's distance is measured within the limits themselves.
        A frame whose posture (``col``'s) meets the task is given it first: a
        program that runs its joint along a limit keeps doing so. A frame
        ``after_unreachable`` one (``anchor`` is then that frame's closest pose)
        is tried in the whole range first, and only where that comes within
        :data:`FAR_MISS` (or its angle) of the task solved as above: a stretch
        far out of reach costs one IPOPT solve a frame, not two, and the verdict
        on a frame at the edge of the workspace is the one it has alone.
        """
        model = self.model
        if col[model.weight_row] > 0:  # the posture itself, where it serves (at a limit, say)
            q = model.posture_in_range(col)
            if self._ok(q, col, oriented):
                return q, 1
        if after_unreachable:
            q, status = self._solve_frame(col, anchor, anchor, oriented, model.range_lower,
                                          model.range_upper)
            if status < 0:
                pos, rot = self._errors(q[None], col[:, None], oriented)
                if pos[0] > FAR_MISS or rot[0] > FAR_MISS:
                    return q, status
        lower, upper = model.working_range(col)
        q, status = self._solve_frame(col, anchor, anchor, oriented, lower, upper)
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
        secondary = self._nlp(oriented, "secondary", bool(col[self.model.weight_row] > 0))
        sol = secondary(x0=q, p=par, lbg=np.zeros(m), ubg=np.zeros(m), **bounds)
        q_opt = np.clip(np.asarray(sol["x"]).ravel(), lower, upper)
        return (q_opt if self._ok(q_opt, col, oriented) else q), 1

    def _run(self, cols, q_first, oriented, stop: bool = False):
        """Solve every frame after the first; returns (Q (n, dof), status (n,)):
        0 fast pass, 2 refined, 1 IPOPT, -1 unreachable. With ``stop`` it returns
        at the first unreachable frame, both arrays cut after it."""
        n = cols.shape[1]
        posture = bool(cols[self.model.weight_row].any())
        refine = self._functions(oriented, posture)[0]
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
            x = np.asarray(self._chunk(oriented, size, posture)(state, block))
            x = x[:self.model.dof, :take].T
            e_pos, e_rot = self._errors(x, cols[:, pos:pos + take], oriented)
            bad = np.flatnonzero((e_pos > POSITION_TOL) | (e_rot > ORIENTATION_TOL))
            good = take if bad.size == 0 else int(bad[0])
            q_all[pos:pos + good] = x[:good]
            pos += good
            if bad.size:
                i, anchor = pos, q_all[pos - 1]
                beyond = status[i - 1] < 0  # in a stretch out of reach: IPOPT's verdict at once
                q = x[good] if beyond else self._refined(refine, x[good], anchor, cols[:, i])
                if not beyond and posture and not self._ok(q, cols[:, i], oriented):
                    # lost on the way (another branch, a straight arm): the posture's own
                    q = self._refined(refine, cols[self.model.posture_rows, i], anchor,
                                      cols[:, i])
                if not beyond and self._ok(q, cols[:, i], oriented):
                    q_all[i], status[i] = q, 2
                else:
                    q_all[i], status[i] = self._rescue(cols[:, i], anchor, oriented,
                                                       after_unreachable=beyond)
                    if stop and status[i] < 0:
                        return q_all[:i + 1], status[:i + 1]
                pos += 1
                size = 1  # after a failure, grow the block again: 1, 2, 4, ...
            else:
                size = min(CHUNK, 2 * size)
            previous = q_all[pos - 2] if pos >= 2 else q_all[pos - 1]
            state = np.concatenate([q_all[pos - 1], previous])
        return q_all, status

    @staticmethod
    def _refined(refine, q, anchor, col):
        """8 more SQP iterations on one frame from ``q``."""
        for _ in range(8):
            q = np.asarray(refine(q, anchor, col)).ravel()
        return q

    def reaches(self, path: CartesianPath, orientation: str = "free", start=None,
                fixed_rotation=None, **options) -> bool:
        """Whether :meth:`solve` would reach every frame of ``path`` (same arguments).

        The same computation, stopped at the first frame it cannot reach (the
        frames before it are solved exactly as :meth:`solve` does), so a path
        far out of reach costs one IPOPT rescue instead of one per frame.
        """
        cols, oriented, _ = self.targets(path, orientation, fixed_rotation, **options)
        q_first, status0 = self._first(cols, start, oriented)
        if status0 < 0:
            return False
        _, status = self._run(cols, q_first, oriented, stop=True)
        return len(status) == cols.shape[1] and bool((status[1:] >= 0).all())

    def _first(self, cols, start, oriented):
        """``(q (dof,), status)`` of the first frame, from ``start``, else the path's
        posture, else the home pose.

        Where the posture cannot meet the first frame's task (a tool orientation
        other than the program's asked), the home pose is tried as without one: the
        orientation error's Newton steps from a turn over 90 deg off would settle
        on the half-turn, where that error vanishes too, and the frames after it
        would follow.
        """
        model = self.model
        if start is not None:
            start = np.asarray(start, dtype=float)
            if start.shape != (model.dof,) or not np.isfinite(start).all():
                raise InputError(f"start must be {model.dof} finite joint angles (rad)")
            self.platform.limits.check_positions(start, what="starting configuration")
        elif cols[model.weight_row, 0] > 0:
            q, status = self._start(cols[:, 0], model.posture_in_range(cols[:, 0]), oriented,
                                    moving_anchor=False)
            if status >= 0:
                return q, status
        seed = self.platform.home if start is None else start
        return self._start(cols[:, 0], np.asarray(seed, dtype=float), oriented,
                           moving_anchor=start is None)

    def solve(self, path: CartesianPath, orientation: str = "free", start=None,
              fixed_rotation=None, allow_unreachable: bool = False, **options) -> IKResult:
        """Joint trajectory that follows ``path`` (metres, the platform's base frame).

        Parameters
        ----------
        path : CartesianPath
            Tool targets (n, 3); orientations (n, 3, 3) for ``"source"``.
        orientation : {"free", "source", "fixed"}
        start : array (dof,), optional
            Starting configuration (rad); the first frame stays near it. By
            default the first frame starts from the home pose and settles
            where the secondary terms prefer.
        fixed_rotation : array (3, 3), optional
            Tool orientation for ``"fixed"`` (columns: tool axes in the base frame).
        allow_unreachable : bool
            False: raise UnreachableError (its message gives the count and the
            worst distance, its ``report`` attribute the report) when frames
            cannot be reached. True: return the closest poses within the
            limits for them, counted in the report.
        options : a subclass's own (see :meth:`_fill_targets`).
        """
        started = time.perf_counter()
        cols, oriented, notes = self.targets(path, orientation, fixed_rotation, **options)
        q_first, status0 = self._first(cols, start, oriented)
        q_all, status = self._run(cols, q_first, oriented)
        status[0] = status0
        self.platform.limits.check_positions(q_all, tol=1e-12, what="IK frame")  # clipped
        report = self._report(q_all, cols, oriented, status, orientation, notes)
        report["seconds"] = time.perf_counter() - started
        if report["unreachable_count"] and not allow_unreachable:
            raise self._unreachable(report, path)
        trajectory = JointTrajectory(path.t, q_all, self.platform.joint_names)
        return IKResult(trajectory, report)

    def _report(self, q_all, cols, oriented, status, orientation, notes) -> dict:
        e_pos, e_rot = self._errors(q_all, cols, oriented)
        unreachable = status < 0
        steps = np.abs(np.diff(q_all, axis=0)).max(axis=1) if len(q_all) > 1 else np.zeros(1)
        lim = self.platform.limits
        margin = np.minimum(q_all - lim.lower, lim.upper - q_all).min(axis=0)
        report = {
            "frames": len(q_all), "orientation": orientation, **notes,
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
            "worst_orientation_error": float(e_rot[unreachable].max(initial=0.0))
            if oriented else None,
            "posture_max_deviation": self._posture_deviation(q_all, cols),
        }
        report.update(self._report_more(q_all, cols))
        return report

    def _posture_deviation(self, q_all, cols) -> float | None:
        """The largest distance (rad) of any joint from the posture followed, or None."""
        model = self.model
        if not (cols[model.weight_row] > 0).any():
            return None
        return float(np.abs(q_all - cols[model.posture_rows].T).max())

    def _report_more(self, q_all, cols) -> dict:
        """A subclass's own report entries, from the solution (n, dof). Here: none."""
        return {}

    def _unreachable(self, report, path) -> UnreachableError:
        i = report["worst_frame"]
        if report["worst_distance"] <= POSITION_TOL:  # the points are reached, not the turn
            err = UnreachableError(
                f"{report['unreachable_count']} of {report['frames']} path points are out of "
                f"{self.platform.name}'s reach with the tool turned as asked: the points are "
                f"reached, the orientation is up to "
                f"{np.degrees(report['worst_orientation_error']):.1f} deg off "
                f"(--orientation free leaves it to the arm)")
            err.report = report
            return err
        err = UnreachableError(
            f"{report['unreachable_count']} of {report['frames']} path points are out of "
            f"{self.platform.name}'s reach: worst {1000 * report['worst_distance']:.3g} mm at "
            f"frame {i} (t = {path.t[i]:.3f} s, target "
            f"{' '.join(f'{v:.3f}' for v in path.positions[i])} m)"
            + ("" if report["orientation"] == "free" else
               f" with the tool turned as asked (orientation {report['orientation']}); "
               "--orientation free leaves the turn to the arm and may reach them")
            + "; --fit-workspace scales and shifts the path to fit")
        err.report = report
        return err
