"""Look-ahead helpers of the control loop: the profile as a function, range minima, braking.

All in plain Python floats for the per-cycle hot path.
"""

from __future__ import annotations

import bisect
import functools
import math

import numpy as np
from ruckig import ControlInterface, InputParameter, Ruckig, RuckigError, Trajectory


class RangeMin:
    """Minimum of ``values[lo..hi]`` (inclusive) in constant time: a sparse table."""

    def __init__(self, values):
        level = np.asarray(values, dtype=float)
        self.table = [level.tolist()]
        width = 1
        while 2 * width <= len(self.table[0]):
            level = np.minimum(level[:-width], level[width:])
            self.table.append(level.tolist())
            width *= 2

    def __call__(self, lo: int, hi: int) -> float:
        if hi < lo:
            hi = lo
        k = (hi - lo + 1).bit_length() - 1
        row = self.table[k]
        a, b = row[lo], row[hi - (1 << k) + 1]
        return a if a < b else b


def eroded(s, x, halfwidth) -> np.ndarray:
    """``x`` (N,) widened at narrow dips: the minimum over ``s +- halfwidth`` (N,).

    A dip of the profile narrower than the path covered in one control cycle
    could fall between two cycles' checks; widened, it is at least that wide.
    Only points whose window holds less than half their own sdot^2 change
    (an ordinary braking curve does not fall that fast), nor do the ends.
    """
    s = np.asarray(s, dtype=float)
    x = np.array(x, dtype=float)
    ends = x[[0, -1]].copy()
    x[[0, -1]] = np.inf  # the rest at both ends is no dip
    lo = np.searchsorted(s, s - halfwidth, side="left")
    hi = np.searchsorted(s, s + halfwidth, side="right") - 1
    out = x.copy()
    levels = [x]
    width = 1
    while 2 * width <= len(x):
        levels.append(np.minimum(levels[-1][:-width], levels[-1][width:]))
        width *= 2
    k = np.floor(np.log2(np.maximum(hi - lo + 1, 1))).astype(int)
    for level in np.unique(k):
        pick = k == level
        row = levels[level]
        out[pick] = np.minimum(row[lo[pick]], row[hi[pick] - (1 << level) + 1])
    # a braking curve does not halve sdot^2 within a few cycles: only dips do
    out = np.where(out < 0.5 * x, out, x)
    out[[0, -1]] = ends
    return out


class SpeedLookup:
    """The speed profile as a function of s: sdot^2 piecewise linear between grid points.

    Parameters
    ----------
    s, x : ndarray, shape (N,)
        Grid (rad) and sdot^2 ((rad/s)^2) of the profile.
    """

    def __init__(self, s, x):
        x = np.maximum(np.asarray(x, dtype=float), 0.0)
        self.s = np.asarray(s, dtype=float).tolist()
        self.x = x.tolist()
        self.last = len(self.s) - 1
        v = np.sqrt(x)
        steps = 2 * np.diff(s) / np.maximum(v[1:] + v[:-1], 1e-300)
        self.t = np.concatenate([[0.0], np.cumsum(steps)]).tolist()
        self.lowest = RangeMin(v)
        self._highest = RangeMin(-v)

    def index(self, s: float, lo: int = 0) -> int:
        """Grid interval containing ``s``, searching from ``lo``; in [0, N - 2]."""
        i = bisect.bisect_right(self.s, s, lo) - 1
        return 0 if i < 0 else (i if i < self.last else self.last - 1)

    def speed(self, s: float, lo: int = 0) -> float:
        """sdot of the profile at ``s`` (0 past the end), rad/s."""
        gs = self.s
        i = bisect.bisect_right(gs, s, lo) - 1
        if i >= self.last:
            return 0.0
        if i < 0:
            i = 0
        x0 = self.x[i]
        x = x0 + (s - gs[i]) * (self.x[i + 1] - x0) / (gs[i + 1] - gs[i])
        return math.sqrt(x) if x > 0.0 else 0.0

    def lowest_speed(self, s_from: float, s_to: float, lo: int = 0) -> float:
        """Smallest grid-point speed from the interval of ``s_from`` to that of ``s_to``."""
        # index() is at most N - 2, so index() + 1 is still a grid point
        return self.lowest(self.index(s_from, lo), self.index(s_to, lo) + 1)

    def highest_speed(self, s_from: float, s_to: float, lo: int = 0) -> float:
        """Largest grid-point speed from the interval of ``s_from`` to that of ``s_to``."""
        return -self._highest(self.index(s_from, lo), self.index(s_to, lo) + 1)

    def time_left(self, s: float, lo: int = 0) -> float:
        """Seconds the profile takes from ``s`` to its end."""
        i = self.index(s, lo)
        w = (s - self.s[i]) / (self.s[i + 1] - self.s[i])
        return self.t[-1] - (self.t[i] + w * (self.t[i + 1] - self.t[i]))


def braking_stays_under(profile: SpeedLookup, cursor: int, s, v, a, decel, jerk,
                        samples: int, unwind: float | None = None) -> bool:
    """Whether a jerk-limited stop from (s, v, a) keeps under the profile.

    The stop (:func:`stop_phases`) ramps the acceleration at ``jerk`` to
    ``-decel`` (or keeps a harder deceleration), holds it, and ramps it back
    to zero at ``unwind`` (default ``jerk``) as the speed reaches zero. A
    state decelerating so hard that the speed would turn negative before the
    acceleration is back at zero is not safe: the motion would move back
    along the path. The ramp and the hold are checked at ``samples`` times
    each (the ramp denser near its start, where a profile that falls faster
    than the acceleration can follow is crossed first), the final ramp at a few.
    """
    speed, index, lowest = profile.speed, profile.index, profile.lowest
    if v > speed(s, cursor):
        return False
    phases = stop_phases(v, a, decel, jerk, jerk if unwind is None else unwind)
    if phases is None:
        return False
    here = index(s, cursor)  # each phase starts where the last one ended
    for (duration, u), count, dense in zip(phases, (samples, samples, 3), (True, False, False)):
        s1 = s + (v + (a / 2 + u * duration / 6) * duration) * duration
        v1 = v + (a + u * duration / 2) * duration
        there = index(s1, cursor)
        # the phase's fastest speed under the profile's slowest over its stretch
        # (profile.lowest_speed(s, s1)): no need to sample
        peak = v + a * a / (2 * jerk) if a > 0 and u < 0 and a < -u * duration else max(v, v1)
        if peak > lowest(here, there + 1):
            for fraction in _fractions(count, dense):
                t = duration * fraction
                vt = v + a * t + u * t * t / 2
                if vt <= 0.0:
                    return True
                if vt > speed(s + v * t + a * t * t / 2 + u * t ** 3 / 6, cursor):
                    return False
        s, v, a, here = s1, v1, a + u * duration, there
    return True


@functools.lru_cache(maxsize=None)
def _fractions(count: int, dense: bool) -> tuple:
    """The sample times of a phase as fractions of its duration: ``k / count`` for
    k = 1..count, squared when ``dense`` (computed once per count)."""
    return tuple((k / count) ** 2 if dense else k / count for k in range(1, count + 1))


def stop_phases(v, a, decel, jerk, unwind):
    """A jerk-limited stop from (v rad/s, a rad/s^2) of the path parameter.

    Returns ``((t1, -jerk), (t2, 0.0), (t3, unwind))`` (durations in s, jerks in
    rad/s^3), or None.

    Phase 1 ramps the acceleration down to ``-d`` at ``jerk``, phase 2 holds
    ``-d``, phase 3 ramps it back to zero at ``unwind`` as the speed reaches
    zero. ``d`` is the larger of ``decel`` and the present deceleration,
    less when the speed runs out first. None if no stop exists: the state
    moves backwards, or decelerates so hard that unwinding the acceleration
    alone takes more speed than it has (``a < 0`` and ``a^2 > 2 unwind v``).
    """
    if v < 0.0 or (a < 0.0 and a * a > 2.0 * unwind * v):
        return None
    d = max(decel, -a)
    if a > -d:
        spare = v + (a * a - d * d) / (2 * jerk) - d * d / (2 * unwind)
        if spare < 0.0:  # the speed runs out before -d is reached
            d = max(math.sqrt((v + a * a / (2 * jerk)) / (1 / (2 * jerk) + 1 / (2 * unwind))), -a)
            spare = 0.0
        ramp = (a + d) / jerk
    else:
        ramp, spare = 0.0, v - d * d / (2 * unwind)
    return ((ramp, -jerk), (spare / d if d > 0.0 else 0.0, 0.0), (d / unwind, unwind))


def stop_distance(v, a, decel, jerk) -> float:
    """Path distance (rad) to rest when braking with ``jerk`` down to ``-decel`` (an estimate).

    Used to decide when to look at the end; :class:`BrakeReach` is exact.
    """
    ramp = (a + decel) / jerk
    if ramp < 0.0:
        ramp = 0.0
    v_ramp = v + a * ramp - jerk * ramp * ramp / 2
    if v_ramp < 0.0:  # at rest before the ramp ends
        ramp = (a + math.sqrt(max(a * a + 2 * jerk * v, 0.0))) / jerk
        v_ramp = 0.0
    d = v * ramp + a * ramp * ramp / 2 - jerk * ramp ** 3 / 6
    if v_ramp > 0:
        d += v_ramp * v_ramp / (2 * decel) + v_ramp * decel / jerk
    return d if d > 0.0 else 0.0


class BrakeReach:
    """How far the path parameter gets when braking to rest: Ruckig's exact answer."""

    def __init__(self):
        self.otg = Ruckig(1)
        self.inp = InputParameter(1)
        self.inp.control_interface = ControlInterface.Velocity
        self.inp.target_velocity = [0.0]
        self.inp.target_acceleration = [0.0]
        self.inp.max_velocity = [1e9]
        self.trajectory = Trajectory(1)

    def __call__(self, s, v, a, decel, jerk) -> float:
        """Largest path parameter (rad) reached braking from (s, v, a) with ``decel``, ``jerk``."""
        inp = self.inp
        inp.current_position = [s]
        inp.current_velocity = [v]
        inp.current_acceleration = [a]
        inp.max_acceleration = [decel]
        inp.min_acceleration = [-decel]
        inp.max_jerk = [jerk]
        try:
            self.otg.calculate(inp, self.trajectory)
        except RuckigError:
            return math.inf
        return self.trajectory.position_extrema[0].max
