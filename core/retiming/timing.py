"""The path parameter over time, s(t): pieces of constant jerk.

Every stage of the retimer produces s(t) as consecutive pieces; piece k
starts at time ``t0[k]`` in state ``(s0, v0, a0)[k]`` (rad, rad/s, rad/s^2 of
path parameter) and has constant jerk ``u[k]`` (rad/s^3) until the next piece
starts. After the last piece ends (``duration``) the motion is at rest.
"""

from __future__ import annotations

import numpy as np


class PathTiming:
    """s(t) as constant-jerk pieces.

    Parameters
    ----------
    t0, s0, v0, a0, u : array-like, shape (K,)
        Piece start times (s, strictly increasing, ``t0[0] == 0``), start
        states and jerks.
    duration : float
        End of the last piece, seconds.
    checkpoints : list, optional
        The control loop's states it may resume from (see :func:`.tracker.track`).
    """

    def __init__(self, t0, s0, v0, a0, u, duration: float, checkpoints=None):
        self.checkpoints = checkpoints
        self.t0 = np.asarray(t0, dtype=float)
        self.s0 = np.asarray(s0, dtype=float)
        self.v0 = np.asarray(v0, dtype=float)
        self.a0 = np.asarray(a0, dtype=float)
        self.u = np.asarray(u, dtype=float)
        self.duration = float(duration)
        tau = self.duration - self.t0[-1]
        self.end = float(self.s0[-1] + self.v0[-1] * tau + self.a0[-1] * tau ** 2 / 2
                         + self.u[-1] * tau ** 3 / 6)

    def __len__(self) -> int:
        return self.t0.size

    def state(self, t):
        """``(s, v, a, u)`` at times ``t`` (s), each shaped like ``t``.

        Before 0 the motion is at its start, after ``duration`` at rest at its
        end. At a piece boundary the jerk is the one of the piece that starts there.
        """
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.t0, t, side="right") - 1, 0, len(self.t0) - 1)
        tau = np.clip(t, 0.0, self.duration) - self.t0[k]
        u = self.u[k]
        a = self.a0[k] + u * tau
        v = self.v0[k] + (self.a0[k] + u * tau / 2) * tau
        s = self.s0[k] + (self.v0[k] + (self.a0[k] / 2 + u * tau / 6) * tau) * tau
        after = t >= self.duration
        if np.any(after):
            s = np.where(after, self.end, s)
            v, a, u = (np.where(after | (t < 0), 0.0, x) for x in (v, a, u))
        return s, v, a, u

    def stretched(self, factor: float) -> "PathTiming":
        """The same s(t) on a clock running ``factor`` times slower: s'(t) = s(t / factor)
        (velocities over ``factor``, accelerations over its square, jerks over its cube)."""
        k = float(factor)
        return PathTiming(self.t0 * k, self.s0, self.v0 / k, self.a0 / k ** 2, self.u / k ** 3,
                          self.duration * k)

    @staticmethod
    def concatenate(parts) -> "PathTiming":
        """One timing running ``parts`` one after another (each from rest to rest)."""
        offset = 0.0
        cols = [[], [], [], [], []]
        for part in parts:
            for col, values in zip(cols, (part.t0 + offset, part.s0, part.v0, part.a0, part.u)):
                col.append(values)
            offset += part.duration
        return PathTiming(*(np.concatenate(c) for c in cols), offset)
