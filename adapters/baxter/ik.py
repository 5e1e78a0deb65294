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

import numpy as np

from stx.core.chain_ik import ORIENTATIONS, ChainIK, IKResult
from stx.core.errors import InputError

from .ik_model import ProblemModel, Weights
from .swivel import human_swivel, robot_swivel, swivel_confidence, wrap

__all__ = ["BaxterIK", "IKResult", "ORIENTATIONS", "ramped"]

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


class BaxterIK(ChainIK):
    """IK along paths for one arm model (a :class:`BaxterRightArm` instance).

    The chain IK (:class:`~stx.core.chain_ik.ChainIK`) with Baxter's own
    objective (:class:`.ik_model.ProblemModel`): the elbow's swivel angle
    follows the human's, and the wrist stays bent.

    Parameters
    ----------
    platform : BaxterRightArm
    weights : Weights, optional
        Secondary-objective weights.
    iterations : int
        SQP iterations per frame in the fast pass.
    """

    problem_class = ProblemModel
    default_weights = Weights()

    def _models(self) -> dict:
        return _MODELS

    def _fill_targets(self, path, cols, elbow="auto") -> dict:
        """Rows 12-14 of ``cols``: the elbow's target swivel angle (cos, sin) and the
        square root of its weight; says what the elbow objective follows
        (``"human"``, ``"given"``, ``"none"``).

        ``elbow``: ``"auto"`` follows the human's swivel angle
        (:func:`.swivel.human_swivel`) when the path has the landmarks
        ``shoulder``/``elbow``/``wrist``; ``"none"``; or an array (n,) of
        Baxter's swivel angles (rad, :func:`.swivel.robot_swivel`'s convention).
        """
        psi, weight, source = self._elbow_targets(path, elbow)
        cols[12], cols[13], cols[14] = np.cos(psi), np.sin(psi), np.sqrt(weight * self.weights.swivel)
        return {"elbow": source}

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

    def _report_more(self, q_all, cols) -> dict:
        """``swivel_rms_error`` and ``swivel_max_error`` (rad, over frames with an elbow
        target: confidence-weighted RMS, and the largest over frames of at least half
        the top confidence), None without one."""
        report = {"swivel_rms_error": None, "swivel_max_error": None}
        weight = cols[14] ** 2
        if (weight > 0).any():
            err = np.abs(wrap(robot_swivel(self.platform, q_all) - np.arctan2(cols[13], cols[12])))
            report["swivel_rms_error"] = float(np.sqrt(np.sum(weight * err ** 2) / weight.sum()))
            report["swivel_max_error"] = float(err[weight >= 0.5 * weight.max()].max())
        return report
