"""Retiming at a speed scale: the robot's limits scaled by (f, f^2, f^3).

Limits scaled so are the robot's own on a clock running 1/f times slower: the
waypoints retimed within the robot's limits, at f times their own timing, and
slowed down (:meth:`.result.Retimed.slowed`, checked again at 1 kHz) are a motion
within them. Its retiming costs what the faster motion's does, where retiming
within the scaled limits costs what the slow one's does (13_17 to the HP3JC at
0.01: 8 min and 2.0 GB, against 21 s and 1.2 GB); that one is a little shorter
(its 6 ms control cycles are finer for the slower motion: 2.5 % on 13_17, 15 % on
a 2 s path at 0.25), so it is taken while the motion lasts at most SLOWED_BEYOND.
"""

from __future__ import annotations

import numpy as np

from ..errors import LimitError
from .result import Retimed
from .retimer import validate_times, retime, validate

#: Up to this duration (s) a speed-scaled motion is retimed within the scaled limits; beyond,
#: it is the robot's full-speed one slowed down. Retiming within the scaled limits takes
#: 20 ms (13_17's IK to the HP3JC) to 30 ms (to Baxter) per second of motion: 12 to 18 s here.
SLOWED_BEYOND = 600.0
#: A slowed motion lasting longer than this (s) is refused: it is checked at 1 kHz and
#: sampled at the controller's rate, in memory (about 0.2 GB per hour of motion at
#: 100 Hz), and at 1 % of the robot's speed a 2 h motion would last 200 h.
LONGEST_SLOWED = 12 * 3600.0


def retime_scaled(waypoints, limits, speed_scale: float, *, times=None, progress=None,
                  slowed_beyond: float | None = None) -> Retimed:
    """:func:`.retimer.retime` within ``limits.scaled(speed_scale)``, at the cost of the
    motion at full speed where the slow one would last over ``slowed_beyond`` seconds.

    Parameters
    ----------
    waypoints : array-like, shape (n, dof)
        Joint positions, radians (see :func:`.retimer.retime`).
    limits : JointLimits
        The robot's own limits (rad, rad/s, rad/s^2, rad/s^3), not scaled.
    speed_scale : float
        In [MIN_SPEED_SCALE, 1] (:meth:`~stx.core.limits.JointLimits.scaled`).
    times : array-like, shape (n,), optional
        The waypoints' own time stamps, seconds, increasing: the motion follows
        them where the scaled limits allow.
    progress : callable, optional
        Called now and then with the fraction of the path done, in [0, 1], by
        the retiming within the scaled limits, or by the full-speed one where
        that is sure to be slowed down.
    slowed_beyond : float or None
        Seconds (None: SLOWED_BEYOND, as the module has it when called).

    Returns
    -------
    Retimed
        Checked against ``limits.scaled(speed_scale)``: either retimed within
        them, or the motion retimed within ``limits`` at ``speed_scale`` times
        the waypoints' timing, lasting exactly ``1 / speed_scale`` times as long.
        LimitError where that would last over LONGEST_SLOWED (before the retiming
        where a lower bound of its duration, each joint's travel at its velocity
        limit, already does).
    """
    q = validate(waypoints, limits)
    scaled = limits.scaled(speed_scale)  # a scale out of range fails here, before any work
    f = float(speed_scale)
    slowed_beyond = SLOWED_BEYOND if slowed_beyond is None else float(slowed_beyond)
    if f == 1.0:
        return retime(q, limits, times=times, progress=progress)
    fast_times = None if times is None else validate_times(times, len(q)) * f
    # the full-speed motion is sure to be slowed down where a lower bound of its duration,
    # each joint's travel through the waypoints at its velocity limit, is over
    # slowed_beyond times f: then it reports the progress
    travel = np.abs(np.diff(q, axis=0)).sum(axis=0)
    at_least = float(np.max(travel / limits.velocity)) / f
    if at_least > LONGEST_SLOWED:
        _refuse_slowed(at_least, f, "at least ")
    certain = at_least > slowed_beyond
    fast = retime(q, limits, times=fast_times, progress=progress if certain else None)
    if fast.duration / f > LONGEST_SLOWED:
        _refuse_slowed(fast.duration / f, f)
    if fast.duration / f > slowed_beyond:
        return fast.slowed(f)
    return retime(q, scaled, times=times, progress=progress)


def _refuse_slowed(duration: float, speed_scale: float, bound: str = "") -> None:
    raise LimitError(f"at speed scale {speed_scale:g} the motion would last {bound}"
                     f"{duration / 3600:.1f} h, over the {LONGEST_SLOWED / 3600:g} h stx retimes "
                     f"a slowed motion to; raise the speed scale or split the path")
