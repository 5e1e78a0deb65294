"""``retime``: joint waypoints to a checked, jerk-limited, nearly time-optimal motion.

Stages: the C2 spline through the waypoints (:mod:`.path`); the time-optimal
speed profile under velocity and acceleration limits (:mod:`.topp`, with the
constraints of :mod:`.constraints`); Ruckig driving the path parameter along
that profile with jerk limits (:mod:`.tracker`); the 1 kHz check
(:mod:`.check`). Each piece between stops is checked on its own: if it
fails, its profile is slowed down where it failed and it runs again, then
with all margins tightened in turn, and as a last resort it stops at every
knot (:mod:`.fallback`). A motion that still fails raises :class:`LimitError`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, LimitError
from ..limits import JointLimits
from .check import check_motion
from .constraints import (Margins, ScaledLimits, acceleration_bounds, authority_ceiling,
                          reserve_bounds, stage_capability, still_ceiling, velocity_ceiling)
from .fallback import stop_at_knots
from .path import WaypointPath
from .result import Retimed
from .timing import PathTiming
from .topp import time_optimal_profile
from .tracker import track

#: Grid points of the speed profile over the whole path, each piece its share by length
#: (at least MIN_PER_SEGMENT per segment). Per piece, a path with many stops (13_17 to
#: Baxter: 212) was gridded 30 times finer than one without, for no shorter motion.
GRID_POINTS = 1500
MIN_PER_SEGMENT = 4
#: Control cycle of the Ruckig stage, seconds. On bench_retime's paths 3 ms and
#: 6 ms give the same durations (1.06 times toppra's); on 13_17's HP3JC job 6 ms is
#: 2 % slower (212 s instead of 208 s) and takes 40 % less compute; 9 ms fails there.
CYCLE = 6e-3
#: When the check fails, the profile is first slowed down around the first
#: violation (REPAIRS times, to REPAIR_FACTOR of its sdot^2 within
#: REPAIR_TIME seconds of travel), then all margins are tightened in turn. Each
#: repair re-tracks only from before its change. With 2, an HP3JC job decoded
#: through the dictionary (CMU 14_10, free) missed its jerk limit near its end by
#: 3 to 30 % after both repairs at every margin and stopped at every knot: 575 s;
#: its fourth repair passes, 141.5 s (138 s without following the frames' pace).
REPAIRS = 4
REPAIR_FACTOR = 0.8
REPAIR_TIME = 0.3
TIGHTENING = (1.0, 0.8, 0.6)
#: The pace of the waypoints' timing (``times``) is kept above this fraction of its median.
PACE_FLOOR = 0.05
#: A path shorter than this (rad) is a standstill at its first waypoint: far below any
#: joint encoder's resolution (the HP3JC's is 1e-5 rad), and below ~1e-16 rad the
#: spline's arithmetic fails.
STANDSTILL = 1e-12
#: The longest motion (s) retime makes, by the duration of its speed profiles (0.85 to 1.00
#: of the tracked duration: 13_17 to the HP3JC 0.846, to Baxter 0.880, bench_retime's paths
#: 0.98, 3 waypoints 0.89 to 1.001): the control loop's compute and memory grow with the motion's
#: duration. Per hour tracked (ru_maxrss, this 2-core machine): 13_17's IK to the HP3JC
#: (2534 waypoints) 65 to 80 s and 220 MB, to Baxter 105 s and 225 MB, over some 200 MB for
#: the interpreter and the path; 3 waypoints 1.4 to 29 s and 60 to 180 MB. A motion let
#: through lasts up to 2.6 h: up to 4.6 min and 0.8 GB. Its samples (to_trajectory, about
#: 370 bytes each with 6 joints) take 0.35 GB more at 100 Hz, 3.5 GB at 1 kHz.
LONGEST_MOTION = 7200.0


def validate(waypoints, limits, source=None, lines=None) -> np.ndarray:
    """The waypoints as a float array (n, dof), or InputError saying what is wrong.

    ``source`` and ``lines`` (the 1-based line of each waypoint in that
    file), when given, make the errors name the file and line.
    """
    def error(reason, i=None):
        line = lines[i] if lines is not None and i is not None and i < len(lines) else None
        return InputError(reason, source=source, line=line)

    if not isinstance(limits, JointLimits):
        raise InputError(f"limits must be a JointLimits, got {type(limits).__name__}")
    for attr in ("velocity", "acceleration", "jerk"):
        values = np.asarray(getattr(limits, attr), dtype=float)
        bad = ~(np.isfinite(values) & (values > 0))
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"joint {limits.joint_names[j]!r}: {attr} limit must be positive, "
                             f"got {values[j]!r}")
    try:
        q = np.array(waypoints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise error(f"waypoints are not numeric: {exc}") from None
    if q.ndim != 2 or q.shape[1] != limits.dof:
        raise error(f"waypoints have shape {q.shape}, expected (n, {limits.dof}) "
                    f"for joints {list(limits.joint_names)}")
    if len(q) < 2:
        raise error(f"retiming needs at least two waypoints, got {len(q)}")
    bad = ~np.isfinite(q)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise error(f"waypoint {i}, joint {limits.joint_names[j]!r} is {q[i, j]} "
                    f"(not a finite number)", i)
    outside = (q < limits.lower) | (q > limits.upper)
    if outside.any():
        i, j = (int(v) for v in np.argwhere(outside)[0])
        raise error(f"waypoint {i} is outside the limits of joint "
                    f"{limits.joint_names[j]!r}: {q[i, j]:.6g} rad not in "
                    f"[{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]", i)
    return q


def piece_grid(path: WaypointPath, first: int, last: int) -> np.ndarray:
    """Grid of the path parameter over points first..last: every knot, subdivided."""
    knots = path.knots[first:last + 1]
    lengths = np.diff(knots)
    step = path.length / GRID_POINTS
    counts = np.maximum(MIN_PER_SEGMENT, np.ceil(lengths / step)).astype(int)
    parts = [np.linspace(a, b, c, endpoint=False) for a, b, c in zip(knots[:-1], knots[1:], counts)]
    return np.append(np.concatenate(parts), knots[-1])


def path_derivatives(path: WaypointPath, s):
    """d1, d2 and |d3| (the larger of both sides at knots) at ``s``, each (N, dof)."""
    d3 = np.abs(path(s, 3))
    left = np.abs(path(np.maximum(s - 1e-9 * max(path.length, 1.0), 0.0), 3))
    return path(s, 1), path(s, 2), np.maximum(d3, left)


def speed_profile(path, s, limits: ScaledLimits, cap=None):
    """Time-optimal sdot^2 over grid ``s`` under ``limits`` with the profile margin.

    ``cap`` (N,), optional, is a further bound on sdot^2 (local repairs).
    Returns the profile and what the jerk-limited stage can rely on under it
    (:func:`stage_capability`: deceleration, acceleration, jerk; each (N,)).
    """
    d1, d2, d3 = path_derivatives(path, s)
    share = limits.margins.profile
    joint = acceleration_bounds(d1, d2, limits.acceleration * share)
    ceiling = np.minimum.reduce([velocity_ceiling(d1, d3, limits),
                                 still_ceiling(d1, d2, limits.acceleration * share),
                                 authority_ceiling(joint, d1, d2, limits, share),
                                 np.full(len(s), np.inf) if cap is None else cap])
    first = time_optimal_profile(s, joint, ceiling)
    # the jerk reserve bounds sddot less the slower the motion: evaluate it at
    # the first pass's ceiling speed, an upper bound of the final profile's
    reserve = reserve_bounds(d1, d2, d3, np.sqrt(first.ceiling), limits)
    reserve = type(reserve)(reserve.l0 * share, reserve.l1, reserve.h0 * share, reserve.h1)
    profile = time_optimal_profile(s, joint.combined(reserve), ceiling)
    return profile, stage_capability(d1, d2, d3, np.sqrt(profile.x), limits)


def retime(waypoints, limits: JointLimits, *, times=None, check: bool = True,
           progress=None) -> Retimed:
    """A jerk-limited motion through ``waypoints`` within ``limits``, close to time-optimal.

    Parameters
    ----------
    waypoints : array-like, shape (n, dof)
        Joint positions, radians, n >= 2, inside the position limits.
        Repeated consecutive waypoints are allowed (they are one point); a
        path shorter than STANDSTILL is a standstill at the first.
    limits : JointLimits
        Position, velocity, acceleration and jerk limits (rad, rad/s, rad/s^2, rad/s^3).
    times : array-like, shape (n,), optional
        The waypoints' own time stamps, seconds, increasing (a demonstration's
        timing). The motion then moves along the path no faster than they do
        (to within 1 %): it follows their timing where the limits allow it and is slower
        where they do not. Without ``times`` the motion is as fast as the
        limits allow.
    check : bool
        Check the result at 1 kHz (see :mod:`.check`) and raise LimitError if
        it fails. Without the check the result is returned unverified.
    progress : callable, optional
        Called now and then with the fraction of the path done, in [0, 1].

    Returns
    -------
    Retimed
        Starts and ends at rest; moves along the C2 spline through the
        waypoints (stopping where the spline would leave the position limits).

    Raises
    ------
    InputError
        NaN or infinite values, fewer than two waypoints, a waypoint outside
        the position limits (naming the first one and the joint), non-positive limits.
    LimitError
        The motion failed the check even with the tightest margins, or would
        last over LONGEST_MOTION (refused before the control loop runs).
    """
    q = validate(waypoints, limits)
    if times is not None:
        times = validate_times(times, len(q))
    if np.linalg.norm(np.diff(q, axis=0), axis=1).sum() < STANDSTILL:
        # (a spline through points this close is not even finite)
        timing = PathTiming([0.0], [0.0], [0.0], [0.0], [0.0], 0.0)
        return Retimed(WaypointPath(q[:1], limits.lower, limits.upper), timing, limits)
    path = WaypointPath(q, limits.lower, limits.upper)
    pace = None if times is None else PaceCap(path, times)
    # Each piece's first speed profile (default margins; its first attempt starts from it):
    # the tracked motion keeps under it, so their durations add up to a lower bound of the
    # motion's, and a motion too long to track is refused before the control loop runs.
    default = ScaledLimits.of(limits.velocity, limits.acceleration, limits.jerk, Margins())
    pieces = []
    for first, last in zip(path.stops[:-1], path.stops[1:]):
        s = piece_grid(path, first, last)
        pieces.append((first, last, s,
                       speed_profile(path, s, default, None if pace is None else pace(s))))
    estimate = sum(prepared[0].duration for *_, prepared in pieces)
    if estimate > LONGEST_MOTION:
        j = int(np.argmin(limits.velocity))
        raise LimitError(f"the motion would last about {estimate:.0f} s "
                         f"({estimate / 3600:.1f} h) at these limits, over the "
                         f"{LONGEST_MOTION:.0f} s ({LONGEST_MOTION / 3600:g} h) stx retimes at "
                         f"once: are they far below the robot's (velocity down to "
                         f"{limits.velocity[j]:.3g} rad/s, joint {limits.joint_names[j]!r}), "
                         f"from a --limits file in the wrong units or a small --speed-scale? "
                         f"Otherwise split the path")
    done = [0.0]

    def report_to(s):
        if progress is not None and s / path.length > done[0]:
            done[0] = s / path.length
            progress(done[0])

    parts, reports, stopped = [], [], 0
    for first, last, s, prepared in pieces:
        start = sum(part.duration for part in parts)
        timing, report, tracked = _retime_piece(path, first, last, limits, check, report_to,
                                                start, s, prepared, pace)
        parts.append(timing)
        reports.append(report)
        stopped += not tracked
    if not check:
        return Retimed(path, PathTiming.concatenate(parts), limits, stopped_pieces=stopped)
    if len(parts) == 1:  # its own check was the check of the whole
        return Retimed(path, parts[0], limits, reports[0], stopped)
    timing = PathTiming.concatenate(parts)
    report = check_motion(path, timing, limits)
    if not report.ok:  # each piece passed on its own: this would be a bug
        raise LimitError("retimed motion failed its check: " + "; ".join(report.violations))
    return Retimed(path, timing, limits, report, stopped)


def _retime_piece(path, first, last, limits, check, report_to, start, s, prepared, pace=None):
    """``(PathTiming, CheckReport, tracked)``: s(t) over points first..last, its check
    (None when ``check`` is False; a failing motion is never returned), and False
    where the last resort made it.

    ``start`` (s) is when the piece begins in the whole motion: it is checked
    at the same 1 kHz instants as the whole. ``pace`` (a :class:`PaceCap`),
    optional, bounds the path speed by the waypoints' own timing. ``s`` is the
    piece's grid (:func:`piece_grid`) and ``prepared`` its :func:`speed_profile`
    under the default margins (which the caller needs for the duration's estimate).

    Tries the jerk-limited tracking with the default margins, repairing the
    profile where the check fails, then with tighter margins; as a last
    resort stops at every knot (:mod:`.fallback`).
    """
    for factor in TIGHTENING:
        margins = Margins().tightened(factor) if factor < 1 else Margins()
        scaled = ScaledLimits.of(limits.velocity, limits.acceleration, limits.jerk, margins)
        cap = None if pace is None else pace(s)
        earlier = None
        for _ in range(REPAIRS + 1):
            if prepared is None:
                profile, capability = speed_profile(path, s, scaled, cap)
            else:  # the first attempt's, with the default margins
                (profile, capability), prepared = prepared, None
            arrays = (profile.x, *capability)
            # a repair changes the profile only from some point on: the loop resumes before it
            resume = None if earlier is None else (earlier[0], _first_change(s, earlier[1], arrays))
            try:
                timing = track(path, s, profile.x, capability, scaled, CYCLE, report_to,
                               None if pace is None else pace(s), resume)
            except LimitError:  # the control loop stalled: try tighter margins
                break
            earlier = (timing, arrays)
            if not check:
                return timing, None, True
            report = check_motion(path, timing, limits, start)
            if report.ok:
                return timing, report, True
            # slow the profile down around every violation
            cap = _repair_cap(s, profile.x, cap, report.violation_s)
    timing = stop_at_knots(path, first, last, limits)
    report = check_motion(path, timing, limits, start)
    if check and not report.ok:
        raise LimitError("retimed motion failed its check: " + "; ".join(report.violations))
    return timing, report, False


def _first_change(s, before, after) -> float:
    """Smallest grid parameter (rad) at which any of the arrays ``after`` differs
    from ``before`` (each (N,)); infinity if none does."""
    changed = np.zeros(len(s), dtype=bool)
    for old, new in zip(before, after):
        changed |= old != new
    return float(s[np.argmax(changed)]) if changed.any() else np.inf


def validate_times(times, n) -> np.ndarray:
    """``times`` as a float array (n,), finite and increasing (seconds), or InputError."""
    try:
        t = np.asarray(times, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"times are not numeric: {exc}") from None
    if t.shape != (n,):
        raise InputError(f"times have shape {t.shape}, expected ({n},), one per waypoint")
    if not np.isfinite(t).all():
        raise InputError(f"time {int(np.argmax(~np.isfinite(t)))} is not a finite number")
    if (np.diff(t) <= 0).any():
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(f"times must increase: time {i} is {t[i]:.6g} s after {t[i - 1]:.6g} s")
    return t


class PaceCap:
    """A bound on sdot^2 from the waypoints' own timing: never faster than they move.

    At each distinct waypoint the pace is its central chord-length speed
    (ds/dt over the neighbouring waypoints; one-sided at the ends), linear
    in s between them, and never below PACE_FLOOR of the median pace (a
    pause, where the path does not move, is not kept: repeated waypoints
    are one point of the path).
    """

    def __init__(self, path: WaypointPath, times: np.ndarray):
        t = times[path.source_index]
        s = path.knots
        if len(s) < 2:
            self.s, self.pace2 = s, np.full(len(s), np.inf)
            return
        pace = np.empty(len(s))
        pace[1:-1] = (s[2:] - s[:-2]) / (t[2:] - t[:-2])
        pace[0] = (s[1] - s[0]) / (t[1] - t[0])
        pace[-1] = (s[-1] - s[-2]) / (t[-1] - t[-2])
        pace = np.maximum(pace, PACE_FLOOR * float(np.median(pace)))
        self.s, self.pace2 = s, pace ** 2

    def __call__(self, s) -> np.ndarray:
        """sdot^2 bound (rad^2/s^2) at path parameters ``s`` (N,)."""
        return np.interp(s, self.s, self.pace2)


def _repair_cap(s, x, cap, where):
    """``cap`` lowered to REPAIR_FACTOR times the profile ``x`` near each path parameter in ``where``."""
    cap = np.full(len(s), np.inf) if cap is None else cap.copy()
    where = np.atleast_1d(np.asarray(where, dtype=float))
    speed = np.sqrt(np.maximum(np.interp(where, s, x), 0.0))
    width = REPAIR_TIME * speed + 4 * float(np.median(np.diff(s)))
    # the grid points within ``width`` of some violation: intervals merged by sorting
    lo = np.searchsorted(s, where - width, side="left")
    hi = np.searchsorted(s, where + width, side="right")
    mark = np.zeros(len(s) + 1, dtype=int)
    np.add.at(mark, lo, 1)
    np.add.at(mark, hi, -1)
    near = np.cumsum(mark[:-1]) > 0
    cap[near] = np.minimum(cap[near], REPAIR_FACTOR * x[near])
    return cap
