"""Potential trajectories (thesis section 3.1): random smooth motions covering a workspace.

Each trajectory joins ``anchors`` joint vectors drawn uniformly within the
joint limits with a shape-preserving (PCHIP) interpolant, so it is C1-smooth
and never leaves the limits, and maps it through forward kinematics.
"""

from __future__ import annotations

import numpy as np

from .errors import ValidationError


def potential_joint_paths(lower, upper, n: int, samples: int = 100, anchors: int = 4,
                          rng: np.random.Generator | int | None = 0) -> np.ndarray:
    """Random smooth joint paths within ``[lower, upper]``.

    Parameters
    ----------
    lower, upper : array-like, shape (dof,)
        Joint limits, radians.
    n : int
        Number of paths.
    samples : int
        Samples per path.
    anchors : int
        Random anchor vectors per path (the thesis uses four).
    rng : numpy Generator or int seed

    Returns
    -------
    ndarray, shape (n, samples, dof), radians.
    """
    from scipy.interpolate import PchipInterpolator

    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if n < 1 or samples < 2 or anchors < 2:
        raise ValidationError("need n >= 1 paths, samples >= 2 and anchors >= 2")
    rng = np.random.default_rng(rng)
    knots = rng.uniform(lower, upper, size=(anchors, n, lower.size))
    s = np.linspace(0.0, 1.0, samples)
    paths = PchipInterpolator(np.linspace(0.0, 1.0, anchors), knots, axis=0)(s)
    return np.ascontiguousarray(np.moveaxis(np.clip(paths, lower, upper), 0, 1))


def potential_trajectories(skeleton, n: int = 10000, samples: int = 100, anchors: int = 4,
                           seed: int | np.random.Generator | None = 0) -> np.ndarray:
    """End-effector paths of ``skeleton`` along random joint paths.

    Returns
    -------
    ndarray, shape (n, samples, 3), metres, in the skeleton's base frame.
    """
    limits = skeleton.limits
    q = potential_joint_paths(limits.lower, limits.upper, n, samples, anchors, seed)
    return skeleton.tool_positions(q)
