"""Similarity increments for ICP's line search, and rotation vector helpers.

Transforms inside the ICP loop are plain tuples ``(s, R, t)`` (scale,
(3, 3) rotation, (3,) translation in metres) to keep the loop lean; they
become :class:`~stx.core.sim3.Sim3` at the end.
"""

from __future__ import annotations

import numpy as np


def log_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) of the rotation ``R`` (3, 3), radians; accurate away from pi."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-8:
        return w / 2.0
    return w * (angle / (2.0 * np.sin(angle)))


def exp_rotation(w: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of the rotation vector ``w`` (3,), radians (Rodrigues)."""
    angle = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if angle < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + np.sin(angle) / angle * k + (1.0 - np.cos(angle)) / angle ** 2 * (k @ k)


class Move:
    """The ICP step from ``T`` to ``step`` as an increment about the source centroid.

    The increment ``x -> ds dR (x - c) + c + dt`` (``c``: the source centroid
    as placed by ``T``) can be taken ``factor`` times, which is the line
    search of :class:`~stx.core.registration.icp.ScaleICP`.

    Parameters
    ----------
    T, step : tuple (s, R, t)
    centre : ndarray, shape (3,), source centroid, metres (source frame)
    size : float, metres; translations are divided by it when comparing
        directions, so that rotation, scale and translation weigh alike.
    """

    def __init__(self, T, step, centre, size):
        s0, R0, t0 = T
        s1, R1, t1 = step
        self.T = T
        self.c = s0 * R0 @ centre + t0
        self.ds = s1 / s0
        self.dR = R1 @ R0.T
        self.dt = s1 * R1 @ centre + t1 - self.c
        self.w = log_rotation(self.dR)
        self.vector = np.concatenate([[np.log(self.ds)], self.w, self.dt / size])
        self.length = float(np.linalg.norm(self.vector))

    def aligned(self, other: "Move", cosine: float = 0.9) -> bool:
        """Whether this step points the way ``other`` did (cosine of the angle)."""
        a, b = self.vector, other.vector
        n = np.linalg.norm(a) * np.linalg.norm(b)
        return bool(n > 0 and float(a @ b) >= cosine * n)

    def power(self, factor: float):
        """``T`` followed by the increment taken ``factor`` times: a tuple (s, R, t)."""
        s0, R0, t0 = self.T
        ds = self.ds ** factor
        dR = self.dR if factor == 1.0 else exp_rotation(factor * self.w)
        return (ds * s0, dR @ R0, ds * dR @ (t0 - self.c) + self.c + factor * self.dt)
