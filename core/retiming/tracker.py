"""The jerk-limited stage: Ruckig drives the path parameter along the speed profile.

Only the path parameter s is planned, so the joints stay on the geometric
path. A one-dimensional Ruckig (community version, offline; velocity control
in its online mode, one update per control cycle) chooses the jerk of s each
cycle, with limits from the joint limits at the current state
(:mod:`.stage_bounds`) and the profile just ahead as its target. The motion
is exactly Ruckig's plan within each cycle (its phases are kept).

Before a cycle's step is taken, a look-ahead checks that from the new state
the hardest jerk-limited braking the path ahead allows (deceleration and
jerk that :func:`.constraints.stage_capability` guarantees under the
profile) stays under the profile and can stop before the end; the stop it
models ends at rest with the acceleration back at zero (unwound at the jerk
the stage has now), so the loop never decelerates so hard that the path
speed would turn negative. Otherwise the cycle steers with no more jerk than
that braking assumes, and if that is not safe either, it brakes. Once the
profile's deceleration is reached, braking at least that hard keeps the
motion under the profile, because the profile was computed with a fraction
(``Margins.profile``) of the deceleration the stage may use. Near the end of
a piece (or when it is stuck at rest) one Ruckig position-control trajectory
to the end at rest finishes the piece once it fits (:mod:`.finish`); a
straight or short piece may be one such trajectory.

The loop keeps a checkpoint of its state every CHECKPOINT_CYCLES cycles: when
the retimer slows the profile down after a failed check, the loop resumes
from the last checkpoint whose next moves cannot see the change.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Ruckig, RuckigError

from ..errors import LimitError
from .constraints import ScaledLimits
from .finish import Finisher
from .lookahead import BrakeReach, RangeMin, SpeedLookup, braking_stays_under, eroded, stop_distance
from .stage_bounds import StageBounds
from .timing import PathTiming

#: The velocity target is the profile this many grid spacings ahead, or the
#: highest speed of the profile over the next TARGET_TIME seconds of travel.
LEAD_SPACINGS = 1.0
TARGET_TIME = 0.03
#: Dips of the profile are widened to the path this many control cycles cover.
ERODE_CYCLES = 3.0
#: Cycles between attempts to finish with one trajectory.
FINISH_EVERY = 4
#: After this many cycles at rest short of the end (every step judged unsafe:
#: the profile is too slow for one cycle's motion), one trajectory finishes the piece.
STUCK_CYCLES = 10
#: The loop gives up if the path parameter has not advanced for this many
#: cycles, or once the motion takes SLOWEST times the profile (plus 10 s):
#: the retimer then tries tighter margins or its fallback.
STALL_CYCLES = 20_000
SLOWEST = 20.0
#: Cycles between the checkpoints a later run may resume from.
CHECKPOINT_CYCLES = 200


def _step(otg, inp, out, s, v, a, lo, jerk, dt):
    """One Ruckig cycle from (s, v, a): the state after it and its constant-jerk pieces.

    The pieces ``(offset, s, v, a, jerk)`` are Ruckig's own phases within the
    cycle, so the motion is exactly the trajectory Ruckig planned. If Ruckig
    refuses the input, the cycle brakes at ``jerk`` towards ``lo``.
    """
    otg.reset()  # Ruckig would continue its last trajectory if the input repeats
    try:
        otg.update(inp, out)
    except RuckigError:
        a1 = max(a - jerk * dt, min(lo, a))
        u = (a1 - a) / dt
        return (s + (v + (a / 2 + u * dt / 6) * dt) * dt, v + (a + u * dt / 2) * dt, a1,
                [(0.0, s, v, a, u)])
    profile = out.trajectory.profiles[0][0]
    pieces = []
    offset = 0.0
    brake = profile.brake
    # (reading a phase list from Ruckig copies it: skip the brake when it has none)
    for part in ((brake, profile) if brake.duration > 0.0 else (profile,)):
        for duration, j, p0, v0, a0 in zip(part.t, part.j, part.p, part.v, part.a):
            if duration > 0.0:
                pieces.append((offset, p0, v0, a0, j))
                offset += duration
                if offset >= dt:
                    return out.new_position[0], out.new_velocity[0], out.new_acceleration[0], pieces
    # the target is reached within the cycle: Ruckig then holds its velocity
    pieces.append((offset, profile.p[-1], profile.v[-1], profile.a[-1], 0.0))
    return out.new_position[0], out.new_velocity[0], out.new_acceleration[0], pieces


def track(path, grid_s, grid_x, capability, limits: ScaledLimits,
          cycle: float = 6e-3, progress=None, pace=None, resume=None) -> PathTiming:
    """Jerk-limited s(t) from rest at ``grid_s[0]`` to rest at ``grid_s[-1]`` under the profile.

    Parameters
    ----------
    path : WaypointPath
    grid_s, grid_x : ndarray, shape (N,)
        The speed profile of this piece: path parameters (rad) and sdot^2 ((rad/s)^2).
    capability : tuple of three ndarray, shape (N,)
        Deceleration, acceleration and jerk of s the stage can rely on at
        each grid point under the profile (:func:`.constraints.stage_capability`).
    limits : ScaledLimits
        Joint limits with the margins applied (the stage's hard bounds).
    cycle : float
        Control cycle of the Ruckig online loop, seconds.
    progress : callable, optional
        Called now and then with the path parameter reached (rad).
    pace : ndarray, shape (N,), optional
        sdot^2 the loop never steers above (the waypoints' own timing, see
        ``retime(times=...)``). The loop otherwise steers for the profile's
        best speed just ahead, which may lie above the profile here.

    Raises
    ------
    LimitError
        If the loop stops making progress or gets far slower than the
        profile (the retimer then tries again more conservatively).
    """
    return _Loop(path, grid_s, grid_x, capability, limits, cycle, pace).run(progress, resume)


class _Loop:
    """The control loop of one piece; see :func:`track`."""

    def __init__(self, path, grid_s, grid_x, capability, limits, cycle, pace=None):
        self.start, self.end = float(grid_s[0]), float(grid_s[-1])
        self.pace = None if pace is None else SpeedLookup(grid_s, pace)
        grid_x = eroded(grid_s, grid_x, ERODE_CYCLES * cycle * np.sqrt(np.maximum(grid_x, 0.0)))
        self.profile = SpeedLookup(grid_s, grid_x)
        self.bounds = StageBounds(path, limits, cycle)
        margin = limits.margins.brake
        decel, accel, jerk = (np.maximum(c, 1e-9) * margin for c in capability)
        self.min_decel, self.min_jerk = RangeMin(decel), RangeMin(jerk)
        self.decel, self.jerk = decel.tolist(), jerk.tolist()
        self.finisher = Finisher(self.profile, StageBounds(path, limits, cycle), self.end,
                                 decel, accel, jerk, margin, self.pace)
        self.last = len(grid_s) - 1
        self.spacing = float(np.median(np.diff(grid_s)))
        self.brake_reach = BrakeReach()
        self.dt = cycle
        self.otg = Ruckig(1, cycle)
        self.inp = InputParameter(1)
        self.out = OutputParameter(1)
        self.inp.control_interface = ControlInterface.Velocity
        self.inp.target_acceleration = [0.0]
        self.inp.max_velocity = [1e9]

    def braking(self, cursor, s, v, a):
        """Deceleration and jerk braking can rely on over a ramp and as long again."""
        grid, spacing = self.profile.s, self.spacing
        decel, jerk = self.decel[cursor], self.jerk[cursor]
        for _ in range(2):
            ramp = (max(a, 0.0) + decel) / jerk
            reach = s + 2.2 * ramp * (v + max(a, 0.0) * ramp) + 2 * spacing
            far = min(bisect.bisect_right(grid, reach, cursor), self.last)
            decel, jerk = self.min_decel(cursor, far), self.min_jerk(cursor, far)
        return decel, jerk

    def safe(self, cursor, s, v, a, decel, jerk, unwind) -> bool:
        """Whether braking from (s, v, a) stays under the profile and stops before the end.

        ``unwind``: the jerk that brings the acceleration back to zero at the end of
        the stop (the stage's jerk at this state).
        """
        end, spacing = self.end, self.spacing
        if s >= end:
            return False
        if s + stop_distance(v, a, decel, jerk) > end - 4 * spacing and \
                self.brake_reach(s, v, a, decel, jerk) > end:
            return False
        samples = min(max(int(v * (a + decel) / jerk / spacing) + 1, 4), 12)
        return braking_stays_under(self.profile, cursor, s, v, a, decel, jerk, samples, unwind)

    def target(self, cursor, s, v) -> float:
        """The velocity the cycle steers for: the profile just ahead, or its best soon after."""
        profile, spacing = self.profile, self.spacing
        here = profile.speed(s + LEAD_SPACINGS * spacing, cursor)
        ahead = s + max(v, here) * TARGET_TIME + spacing
        best = max(here, profile.highest_speed(s, ahead, cursor))
        if self.pace is not None:
            return min(best, self.pace.speed(s + LEAD_SPACINGS * spacing, cursor))
        return best

    def resume_from(self, earlier: PathTiming, changed: float):
        """The last checkpoint of ``earlier`` whose next moves do not depend on
        the profile from ``changed`` (rad) on: ``(n, pieces, s, v, a)`` or None."""
        for n, pieces, s, v, a in reversed(earlier.checkpoints or []):
            cursor = self.profile.index(s)
            decel, jerk = self.braking(cursor, s, v, a)
            reach = 2.0 * stop_distance(v, a, decel, jerk) + v * (TARGET_TIME + 10 * self.dt)
            if s + reach + 10 * self.spacing < changed:
                return n, pieces, s, v, a
        return None

    def run(self, progress, resume=None) -> PathTiming:
        start, end, dt, inp = self.start, self.end, self.dt, self.inp
        bounds, profile, finisher = self.bounds, self.profile, self.finisher
        step = lambda jerk: _step(self.otg, inp, self.out, s, v, a, lo, jerk, dt)  # noqa: E731

        restart = None if resume is None else self.resume_from(*resume)
        if restart is None:
            # a straight or short piece: one trajectory from rest to rest may be as good
            hi, lo, _, _ = bounds.at(start, 0.0, 0.0)
            pieces = finisher.whole(hi, lo, bounds.brake_jerk(lo, 0.0))
            if pieces is not None:
                return PathTiming(*zip(*pieces[0]), pieces[1])
            first, s, v, a = 0, start, 0.0, 0.0
            t0, s0, v0, a0, uu = [], [], [], [], []
            checkpoints = []
        else:  # the earlier motion up to the checkpoint, then on from its state
            first, kept, s, v, a = restart
            earlier = resume[0]
            t0, s0, v0, a0, uu = (getattr(earlier, name)[:kept].tolist()
                                  for name in ("t0", "s0", "v0", "a0", "u"))
            checkpoints = [c for c in earlier.checkpoints if c[0] <= first]
        cursor, last_s, resting = 0, -math.inf, 0
        for n in range(first, int((SLOWEST * profile.t[-1] + 10.0) / dt)):
            if n % CHECKPOINT_CYCLES == 0 and (not checkpoints or checkpoints[-1][0] < n):
                checkpoints.append((n, len(t0), s, v, a))
            cursor = max(bisect.bisect_right(profile.s, s, cursor) - 1, 0)
            if progress is not None and n % 2000 == 0:
                progress(s)
            hi, lo, jerk_now, _ = bounds.at(s, v, a, (v + abs(a) * dt) * dt * 1.5)
            hi, lo = max(hi, 1e-9), min(lo, -1e-9)
            decel, jerk = self.braking(cursor, s, v, a)
            resting = resting + 1 if v < 1e-9 and abs(a) < 1e-9 else 0
            stuck = resting >= STUCK_CYCLES
            if stuck or ((v < 1e-6 or n % FINISH_EVERY == 0)
                         and finisher.near_end(cursor, s, v, a, self.spacing) is not None):
                pieces = finisher.attempt(cursor, s, v, a, hi, lo, bounds.brake_jerk(lo, a),
                                          self.spacing, n * dt, force=stuck)
                if pieces is not None:
                    for col, values in zip((t0, s0, v0, a0, uu), zip(*pieces[0])):
                        col.extend(values)
                    return PathTiming(t0, s0, v0, a0, uu, pieces[1], checkpoints)
            inp.current_position, inp.current_velocity, inp.current_acceleration = [s], [v], [a]
            inp.max_acceleration, inp.min_acceleration = [hi], [lo]
            inp.max_jerk = [jerk_now]
            inp.target_velocity = [self.target(cursor, s, v)]
            s1, v1, a1, steps = step(jerk_now)
            safe = self.safe(cursor, s1, v1, a1, decel, jerk, jerk_now)
            if not safe and jerk < jerk_now:
                # gentler: no faster acceleration ramp than the braking ahead can undo
                inp.max_jerk = [jerk]
                s1, v1, a1, steps = step(jerk)
                inp.max_jerk = [jerk_now]
                safe = self.safe(cursor, s1, v1, a1, decel, jerk, jerk_now)
            if not safe:
                inp.target_velocity = [0.0]
                s1, v1, a1, steps = step(jerk_now)
            now = n * dt
            for offset, p, w, c, j in steps:
                t0.append(now + offset)
                s0.append(p)
                v0.append(w)
                a0.append(c)
                uu.append(j)
            s, v, a = s1, v1, a1
            if n % STALL_CYCLES == 0:
                if s <= last_s:
                    break
                last_s = s
        raise LimitError(f"retiming stalled at path parameter {s:.6g} of {end:.6g} rad")
