"""What :func:`stx.core.retiming.retime` returns: a checked, sampleable joint motion."""

from __future__ import annotations

import functools
import math

import numpy as np

from ..trajectory import JointTrajectory
from ..errors import LimitError, ValidationError
from .check import CheckReport, check_motion, joint_motion


#: Samples :meth:`Retimed.to_trajectory` evaluates at once.
SAMPLE_BLOCK = 100_000


class Retimed:
    """A jerk-limited joint motion along the path through the waypoints, from rest to rest.

    Attributes
    ----------
    duration : float
        Seconds from start to rest at the last waypoint.
    max_deviation : float
        Largest distance (rad) of the motion from the path at 1 kHz: how far its
        path parameter goes beyond an end of the path (elsewhere the motion is
        the path at s(t)); see :mod:`.check`.
    limit_fractions : dict
        ``{joint: {"velocity": f, "acceleration": f, "jerk": f}}``: the largest
        fraction of each limit the motion uses (1.0 = at the limit), at 1 kHz.
    limits : JointLimits
        The limits the motion was retimed and checked against.
    path : WaypointPath
        The geometric path (C2 spline through the waypoints).
    timing : PathTiming
        The path parameter over time.
    stopped_pieces : int
        Pieces of the path (between its stops) that the jerk-limited tracking could
        not finish, so the motion stops at every waypoint there (:mod:`.fallback`):
        slow, and worth saying.
    """

    def __init__(self, path, timing, limits, report: CheckReport | None = None,
                 stopped_pieces: int = 0):
        self.path = path
        self.timing = timing
        self.limits = limits
        self._report = report
        self.duration = float(timing.duration)
        self.stopped_pieces = int(stopped_pieces)

    @property
    def report(self) -> CheckReport:
        """The 1 kHz check (run now if ``retime`` was called with ``check=False``)."""
        if self._report is None:
            self._report = check_motion(self.path, self.timing, self.limits)
        return self._report

    def slowed(self, speed_scale: float) -> "Retimed":
        """This motion ``1 / speed_scale`` times as long, checked against the limits scaled
        by ``speed_scale`` (:meth:`~stx.core.limits.JointLimits.scaled`: velocity by it,
        acceleration by its square, jerk by its cube), which it meets exactly as this
        one meets its own; LimitError if the 1 kHz check finds otherwise."""
        limits = self.limits.scaled(speed_scale)
        timing = self.timing.stretched(1.0 / speed_scale)
        report = check_motion(self.path, timing, limits)
        if not report.ok:
            raise LimitError("slowed motion failed its check: " + "; ".join(report.violations))
        return Retimed(self.path, timing, limits, report, self.stopped_pieces)

    @property
    def max_deviation(self) -> float:
        return float(self.report.max_deviation)

    @property
    def limit_fractions(self) -> dict:
        f = self.report.fractions
        return {name: {"velocity": float(f[0, j]), "acceleration": float(f[1, j]),
                       "jerk": float(f[2, j])} for j, name in enumerate(self.joint_names)}

    @functools.cached_property
    def stop_times(self) -> list:
        """Seconds (to the millisecond) at which the motion comes to rest on the way: at
        the path's stops between its first and last point (see :mod:`.path`); found by
        the first of the instants ``np.linspace(0, duration, ceil(1000 duration) + 1)``
        at which the path parameter reaches each stop (it never decreases), by
        bisection over them all at once: a motion of hours is not sampled whole."""
        stops = self.path.stop_parameters[1:-1]
        if len(stops) == 0:
            return []
        n = int(np.ceil(self.duration * 1000.0)) + 1
        step = self.duration / (n - 1) if n > 1 else 0.0

        def instant(k):  # np.linspace's k-th value
            return np.where(k >= n - 1, self.duration, k * step)

        target = np.asarray(stops, dtype=float) - 1e-9
        lo, hi = np.zeros(len(target), dtype=int), np.full(len(target), n)
        while (lo < hi).any():
            mid = np.minimum((lo + hi) // 2, n - 1)
            below = self.timing.state(instant(mid))[0] < target
            lo, hi = np.where((lo < hi) & below, mid + 1, lo), np.where((lo < hi) & ~below,
                                                                          mid, hi)
        return [round(float(x), 3) for x in instant(np.minimum(lo, n - 1))]

    @property
    def joint_names(self) -> tuple:
        return self.limits.joint_names

    def sample(self, t):
        """Positions (rad), velocities (rad/s) and accelerations (rad/s^2) at times ``t`` (s).

        ``t`` is a scalar or shape (n,); returns three arrays of shape (dof,)
        or (n, dof). Before 0 the motion is at its start, after ``duration``
        at rest at its end.
        """
        t = np.asarray(t, dtype=float)
        q, qd, qdd, _, _ = joint_motion(self.path, self.timing, np.atleast_1d(t))
        if t.ndim == 0:
            return q[0], qd[0], qdd[0]
        return q, qd, qdd

    def jerks(self, t) -> np.ndarray:
        """Joint jerks (rad/s^3) at times ``t`` (n,), shape (n, dof)."""
        return joint_motion(self.path, self.timing, np.atleast_1d(np.asarray(t, float)))[3]

    def to_trajectory(self, rate_hz: float) -> JointTrajectory:
        """Samples every 1/rate_hz seconds from 0 until at rest at the end, with derivatives.

        The last sample is the first multiple of the period at or after
        ``duration``, so a controller taking setpoints at ``rate_hz`` gets
        uniform steps that start and end at rest.
        """
        rate = float(rate_hz)
        if not math.isfinite(rate) or rate <= 0:
            raise ValidationError(f"sample rate must be a positive number of Hz, got {rate_hz!r}")
        n = max(int(math.ceil(self.duration * rate - 1e-9)), 1)
        t = np.arange(n + 1) / rate
        # in blocks: the path's derivatives at every sample of a motion of hours would
        # take several times the samples' own memory
        parts = [self.sample(t[k:k + SAMPLE_BLOCK]) for k in range(0, len(t), SAMPLE_BLOCK)]
        q, qd, qdd = (np.concatenate(columns) for columns in zip(*parts))
        return JointTrajectory(t, q, self.joint_names, velocities=qd, accelerations=qdd)

    def __repr__(self) -> str:
        return (f"Retimed(duration={self.duration:.4f} s, waypoints={len(self.path.points)}, "
                f"max_deviation={self.max_deviation:.2e} rad)")
