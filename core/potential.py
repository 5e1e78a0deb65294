"""Potential trajectories (thesis section 3.1): random smooth motions covering a workspace.

Each trajectory joins ``anchors`` joint vectors drawn uniformly within the
joint limits with a shape-preserving (PCHIP) interpolant, so it is C1-smooth
and never leaves the limits, and maps it through forward kinematics.

A joint whose range spans more than WIDE_RANGE (one and a half turns: the
UR5's two, the HP3JC's T) draws its anchors from the one turn in the middle
of its range instead. Every angle is in that turn; anchors turns apart only
make the joint wind through them and the tool loop: the UR5's paths were 3.4
times rougher (mean third difference over first) than in one turn, its
dictionary's bases too, and skills decoded with it took twice as long as
the motion itself to run.
"""

from __future__ import annotations

import numpy as np

from .errors import ValidationError


#: A joint range wider than this (rad) is sampled in the one turn at its middle.
WIDE_RANGE = 3.0 * np.pi


def _wide(lower, upper) -> np.ndarray:
    """(dof,) bool: the joints whose range spans more than WIDE_RANGE."""
    return np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float) > WIDE_RANGE


def anchor_ranges(lower, upper):
    """The ranges (lower, upper), each (dof,) radians, the anchors are drawn from: the
    joint's own, or the one turn at its middle where it spans more than WIDE_RANGE."""
    middle = (lower + upper) / 2
    wide = _wide(lower, upper)
    return np.where(wide, middle - np.pi, lower), np.where(wide, middle + np.pi, upper)


def sampling_key(limits) -> dict:
    """What cache keys of results drawn from potential trajectories hold of how they are
    drawn: the joints sampled in one turn (:func:`anchor_ranges`), if any. Empty where
    none is, so the keys of such platforms are what they were before the window."""
    wide = np.flatnonzero(_wide(limits.lower, limits.upper))
    return {"one_turn_joints": [int(j) for j in wide]} if wide.size else {}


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
    low, high = anchor_ranges(lower, upper)
    knots = rng.uniform(low, high, size=(anchors, n, lower.size))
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
