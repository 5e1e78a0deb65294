"""The end of a piece: one Ruckig position-control trajectory to the end at rest.

The control loop follows the profile towards the end; to land exactly at
rest on the last point, it hands over to a single offline Ruckig trajectory
(position control, target: end position, zero velocity and acceleration)
once one fits: it never runs past the end or back, stays within the stage's
bounds (joint velocity, acceleration, jerk) at its own states, and takes
little longer than the profile would (or the motion has stopped short of
the end). Ending at rest, it needs no braking reserve, so the profile itself
is no bound here.
"""

from __future__ import annotations

import bisect

from ruckig import InputParameter, Result, Ruckig, RuckigError, Trajectory

from .lookahead import RangeMin, stop_distance

#: Samples of a final trajectory compared with the profile and the bounds.
SAMPLES = 64
#: A final trajectory may take this much longer than the profile (plus one braking ramp).
SLACK = 1.02
#: A final trajectory may exceed the pace (``retime(times=...)``) by this factor.
PACE_SLACK = 1.01


def pieces_of(trajectory: Trajectory, t_start: float):
    """Constant-jerk pieces ``(t0, s0, v0, a0, u)`` of a 1-DOF Ruckig trajectory, and its end."""
    profile = trajectory.profiles[0][0]
    out = []
    t = t_start
    for part in (profile.brake, profile):
        for dt, j, p, v, a in zip(part.t, part.j, part.p, part.v, part.a):
            if dt > 0:
                out.append((t, p, v, a, j))
                t += dt
    return out, t


class Finisher:
    """Plans the final trajectory of a piece.

    Parameters
    ----------
    profile : SpeedLookup
    bounds : StageBounds
        A bounds evaluator of its own (it keeps a cursor).
    end : float
        Path parameter of the end of the piece, rad.
    decel, accel, jerk : ndarray, shape (N,)
        What the stage can rely on per grid point, margins applied.
    margin : float
        ``Margins.brake``, applied to the bounds of the current state.
    pace : SpeedLookup, optional
        A speed the final trajectory never exceeds (the waypoints' own
        timing): unlike the profile, a bound here too.
    """

    def __init__(self, profile, bounds, end, decel, accel, jerk, margin, pace=None):
        self.profile = profile
        self.pace = pace
        self.bounds = bounds
        self.end = end
        self.margin = margin
        self.last = len(profile.s) - 1
        self.decel, self.jerk = decel.tolist(), jerk.tolist()
        self.min_decel, self.min_accel = RangeMin(decel), RangeMin(accel)
        self.min_jerk = RangeMin(jerk)
        self.otg = Ruckig(1)
        self.inp = InputParameter(1)
        self.inp.target_position = [end]
        self.inp.target_velocity = [0.0]
        self.inp.target_acceleration = [0.0]
        self.trajectory = Trajectory(1)
        #: no final trajectory may take longer than this, seconds (a creeping
        #: plan is a bug, not a result)
        self.longest = 10 * profile.t[-1] + 10.0

    def attempt(self, cursor, s, v, a, hi, lo, brake_jerk, spacing, t_start, force=False):
        """``(pieces, end_time)`` of a fitting final trajectory from (s, v, a), or None.

        ``hi``, ``lo``, ``brake_jerk``: the stage's bounds at this state. Tried
        once braking to the end is near; taken if it takes at most SLACK times
        the profile's time plus one braking ramp, or whatever fits once the
        motion has stopped short of the end. ``force``: the motion is stuck at
        rest; try from here whatever the distance left.
        """
        last = self.last
        near = self.near_end(cursor, s, v, a, spacing)
        if near is None and not force:
            return None
        first, d_end, j_end = near if near is not None else (cursor, 0.0, 0.0)
        if force:
            first = cursor
            d_end, j_end = self.min_decel(first, last), self.min_jerk(first, last)
        stopped = v < 1e-6
        m = self.margin
        options = [(hi * m, -lo * m, brake_jerk * m), (self.min_accel(first, last), d_end, j_end)]
        if stopped:
            options.append((hi, -lo, brake_jerk))
        allowed = None if stopped else SLACK * self.profile.time_left(s, cursor)
        if self._fitting_plan(cursor, s, v, a, options, allowed, ramps=1):
            return pieces_of(self.trajectory, t_start)
        if stopped:
            # nothing fits: take the plan with this state's bounds and leave
            # the verdict to the 1 kHz check
            self._set_state(s, v, a, hi, -lo, brake_jerk)
            self.inp.max_velocity = [max(v, self.profile.highest_speed(s, self.end, cursor), 1e-9)]
            if self._plan(s):
                return pieces_of(self.trajectory, t_start)
        return None

    def near_end(self, cursor, s, v, a, spacing):
        """``(first, decel, jerk)`` if braking from (s, v, a) to the end is near, else None.

        ``first``: grid index where the stretch braking covers begins; decel,
        jerk: what the stage can rely on over it.
        """
        last, end = self.last, self.end
        d_end, j_end = self.decel[last], self.jerk[last]
        for _ in range(2):  # the stretch that braking from here to the end covers
            stretch = 1.5 * stop_distance(v, a, d_end, j_end) + 2 * spacing
            first = bisect.bisect_left(self.profile.s, end - stretch, cursor)
            first = min(max(first, cursor), last)
            d_end, j_end = self.min_decel(first, last), self.min_jerk(first, last)
        return (first, d_end, j_end) if end - s <= stretch else None

    def whole(self, hi, lo, brake_jerk):
        """``(pieces, end_time)`` of one trajectory from rest to rest over the whole piece, or None.

        Taken when it fits and is about as fast as the profile allows: at most
        SLACK times the profile's time plus a braking ramp at each end (a
        straight or short piece, where constant limits lose nothing).
        """
        start = self.profile.s[0]
        last = self.last
        options = [(hi * self.margin, -lo * self.margin, brake_jerk * self.margin),
                   (self.min_accel(0, last), self.min_decel(0, last), self.min_jerk(0, last))]
        if self._fitting_plan(0, start, 0.0, 0.0, options, SLACK * self.profile.t[-1], ramps=2):
            return pieces_of(self.trajectory, 0.0)
        return None

    def _set_state(self, s, v, a, accel, decel, jerk):
        inp = self.inp
        inp.current_position = [s]
        inp.current_velocity = [v]
        inp.current_acceleration = [a]
        inp.max_acceleration = [max(accel, 1e-9)]
        inp.min_acceleration = [-max(decel, 1e-9)]
        inp.max_jerk = [max(jerk, 1e-9)]

    def _fitting_plan(self, cursor, s, v, a, options, allowed, ramps) -> bool:
        """Plan with the first of ``options`` (accel, decel, jerk) that fits and, unless
        ``allowed`` is None, takes at most ``allowed`` seconds plus ``ramps`` braking ramps."""
        for accel, decel, jerk in options:
            self._set_state(s, v, a, accel, decel, jerk)
            top = self.profile.highest_speed(s, self.end, cursor)
            caps = {max(v, top), max(v, self.profile.speed(s, cursor))}
            if self.pace is not None:
                caps = {min(c, self.pace.highest_speed(s, self.end, cursor)) for c in caps}
                caps.add(self.pace.lowest_speed(s, self.end, cursor))
            for cap in sorted(caps, reverse=True):
                if cap <= 1e-9 and self.end - s > 1e-9:
                    continue
                self.inp.max_velocity = [cap]
                if not self._plan(s):
                    continue
                if (allowed is None or self.trajectory.duration <= allowed + ramps * decel / jerk) \
                        and self._fits(cursor, jerk):
                    return True
        return False

    def _plan(self, s) -> bool:
        """Ruckig's plan for the current input; True if it exists and stays within [s, end]."""
        try:
            result = self.otg.calculate(self.inp, self.trajectory)
        except RuckigError:
            return False
        if result not in (Result.Working, Result.Finished) or \
                self.trajectory.duration > self.longest:
            return False
        extrema = self.trajectory.position_extrema[0]
        return extrema.min >= s - 1e-12 and extrema.max <= self.end + 1e-12

    def _fits(self, cursor, jerk) -> bool:
        trajectory, bounds = self.trajectory, self.bounds
        duration = trajectory.duration
        for k in range(1, SAMPLES):
            pos, vel, acc = trajectory.at_time(duration * k / SAMPLES)
            p, w, c = pos[0], vel[0], acc[0]
            if w < -1e-9:
                return False
            hi, lo, j_now, vmax = bounds.at(p, max(w, 0.0), c)
            if c > hi + 1e-9 or c < lo - 1e-9 or jerk > j_now * (1 + 1e-9) or w > vmax:
                return False
            if self.pace is not None and w > self.pace.speed(p, cursor) * PACE_SLACK + 1e-9:
                return False
        return True
