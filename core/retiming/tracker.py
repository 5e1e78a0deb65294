"""The jerk-limited stage: Ruckig drives the path parameter along the speed profile.

The joints stay on the geometric path because only the path parameter s is
planned: a one-dimensional Ruckig (community version, offline; velocity
control in its online mode, one update per control cycle) chooses the jerk
of s each cycle. Its limits come from the joint limits at the current state
(see :mod:`.constraints`); its target is the time-optimal speed profile a
little ahead. Before a cycle's step is taken, a look-ahead checks that from
the new state the hardest jerk-limited braking (jerk down to the available
deceleration) stays under the profile; otherwise the cycle brakes instead.
Once the profile's deceleration is reached, braking at least that hard
keeps the motion under the profile, because the profile was computed with
a fraction (``Margins.profile``) of the deceleration the tracker may use.
Near the end of a piece, a Ruckig position-control trajectory to the end at
rest finishes the piece exactly once it stays under the profile.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from ruckig import (ControlInterface, InputParameter, OutputParameter, Result, Ruckig,
                    RuckigError, Trajectory)

from ..errors import LimitError
from .constraints import TANGENT_EPS, ScaledLimits
from .timing import PathTiming

#: Look-ahead of the velocity target, seconds of travel at the current speed.
TARGET_LEAD = 0.05
LEAD_SPACINGS = 2
TARGET_ACC = False
EXACT = False
OVER = 1.0
EXACT_STEP = 0.005
#: Samples of a final-approach trajectory compared with the profile.
FINAL_SAMPLES = 48
#: Cycles between attempts to finish with one trajectory.
FINAL_EVERY = 4
#: A final trajectory may take this much longer than the profile (plus one braking ramp).
FINAL_SLACK = 1.02


class _Profile:
    """sqrt of the speed profile (piecewise linear in sdot^2) with a moving cursor."""

    def __init__(self, s, x):
        self.s = s.tolist()
        self.x = np.maximum(x, 0.0).tolist()
        self.last = len(self.s) - 1
        v = np.sqrt(np.maximum(x, 0.0))
        self.t = np.concatenate([[0.0], np.cumsum(2 * np.diff(s) / np.maximum(v[1:] + v[:-1],
                                                                          1e-300))]).tolist()

    def speed(self, s: float, lo: int = 0) -> float:
        gs = self.s
        i = bisect.bisect_right(gs, s, lo) - 1
        if i >= self.last:
            return 0.0
        if i < 0:
            i = 0
        x0 = self.x[i]
        x = x0 + (s - gs[i]) * (self.x[i + 1] - x0) / (gs[i + 1] - gs[i])
        return math.sqrt(x) if x > 0.0 else 0.0

    def time_left(self, s: float, lo: int = 0) -> float:
        """Seconds the profile takes from ``s`` to its end."""
        i = min(max(bisect.bisect_right(self.s, s, lo) - 1, 0), self.last - 1)
        w = (s - self.s[i]) / (self.s[i + 1] - self.s[i])
        return self.t[-1] - (self.t[i] + w * (self.t[i + 1] - self.t[i]))

    def accel(self, s: float, lo: int = 0) -> float:
        """The profile's sddot at ``s`` (constant between grid points)."""
        i = min(max(bisect.bisect_right(self.s, s, lo) - 1, 0), self.last - 1)
        return (self.x[i + 1] - self.x[i]) / (2 * (self.s[i + 1] - self.s[i]))


class _Bounds:
    """sddot and sdddot bounds at one state from the spline coefficients (pure Python, hot loop)."""

    def __init__(self, path, limits: ScaledLimits):
        c = path.coefficients  # (4, m-1, dof), highest power first
        self.coef = [list(zip(*(c[p, k].tolist() for p in range(3)))) for k in range(c.shape[1])]
        self.knots = path.knots.tolist()
        self.vel = limits.velocity.tolist()
        self.acc = limits.acceleration.tolist()
        self.jerk = limits.jerk.tolist()
        self.floor_fraction = limits.margins.jerk_floor
        self.segment = 0

    def at(self, s: float, v: float, a: float, reach: float = 0.0):
        """``(hi, lo, jerk_now, jerk_brake, vmax)`` at path state (s, v, a).

        hi, lo: sddot bounds (joint acceleration and the jerk reserve);
        jerk_now: largest |sdddot| at this acceleration; jerk_brake: the same
        for any acceleration between a and lo (for braking); vmax: sdot cap
        from the joint velocity limits here. If ``s + reach`` passes a knot,
        where the third derivative of the path jumps, both segments count.
        """
        knots = self.knots
        k = self.segment
        while k + 2 < len(knots) and s >= knots[k + 1]:
            k += 1
        while k > 0 and s < knots[k]:
            k -= 1
        self.segment = k
        tau = s - knots[k]
        coef = self.coef[k]
        after = self.coef[k + 1] if k + 2 < len(knots) and s + reach >= knots[k + 1] else coef
        rows = []
        floor = math.inf
        for (c0, c1, c2), (n0, _, _), jj in zip(coef, after, self.jerk):
            d1 = (3.0 * c0 * tau + 2.0 * c1) * tau + c2
            rows.append((d1, 6.0 * c0 * tau + 2.0 * c1, 6.0 * c0, 6.0 * n0))
            ad = abs(d1)
            if ad > TANGENT_EPS and jj / ad < floor:
                floor = jj / ad
        floor *= self.floor_fraction
        hi, lo, vmax = math.inf, -math.inf, math.inf
        vv = v * v
        v3 = vv * v
        for (d1, d2, d3, e3), aa, jj, vl in zip(rows, self.acc, self.jerk, self.vel):
            ad = abs(d1)
            if ad > TANGENT_EPS:
                cen = d2 * vv
                if d1 > 0:
                    h, l = (aa - cen) / d1, (-aa - cen) / d1
                else:
                    h, l = (-aa - cen) / d1, (aa - cen) / d1
                if h < hi:
                    hi = h
                if l > lo:
                    lo = l
                if vl / ad < vmax:
                    vmax = vl / ad
            g = 3.0 * d2 * v
            if abs(g) > 1e-12:
                budget = jj - ad * floor
                for c in (d3 * v3, e3 * v3):
                    h, l = (budget - c) / g, (-budget - c) / g
                    if g < 0:
                        h, l = l, h
                    if h < hi:
                        hi = h
                    if l > lo:
                        lo = l
        now = brake = math.inf
        for (d1, d2, d3, e3), jj in zip(rows, self.jerk):
            ad = abs(d1)
            if ad <= TANGENT_EPS:
                continue
            g = 3.0 * d2 * v
            for c in (d3 * v3, e3 * v3):
                r_now = abs(g * a + c)
                r_brake = max(r_now, abs(g * lo + c))
                if (jj - r_now) / ad < now:
                    now = (jj - r_now) / ad
                if (jj - r_brake) / ad < brake:
                    brake = (jj - r_brake) / ad
        return hi, lo, max(now, floor), max(brake, floor), vmax


class _RangeMin:
    """Minimum of ``values[l..r]`` in O(1) (a sparse table)."""

    def __init__(self, values):
        level = np.asarray(values, dtype=float)
        self.table = [level.tolist()]
        width = 1
        while 2 * width <= len(level):
            level = np.minimum(level[:-width], level[width:])
            self.table.append(level.tolist())
            width *= 2

    def __call__(self, lo: int, hi: int) -> float:
        k = (hi - lo + 1).bit_length() - 1
        row = self.table[k]
        a, b = row[lo], row[hi - (1 << k) + 1]
        return a if a < b else b


def _transient_safe(profile: _Profile, cursor: int, s, v, a, decel, jerk, samples) -> bool:
    """Whether braking from (s, v, a) with jerk ``-jerk`` down to ``-decel`` stays under the profile.

    Checks the ramp of the acceleration and as long again at full deceleration.
    """
    if v > profile.speed(s, cursor):
        return False
    ramp = (a + decel) / jerk
    if ramp <= 0.0:
        ramp = samples * 1e-3
    v_r = v + a * ramp - jerk * ramp * ramp / 2
    s_r = s + v * ramp + a * ramp * ramp / 2 - jerk * ramp ** 3 / 6
    # denser near the start, where a profile that falls faster than the
    # acceleration can follow is crossed first
    for k in range(1, 2 * samples + 1):
        t = ramp * (k / samples) ** 2 if k <= samples else ramp * k / samples
        if t <= ramp:
            vt = v + a * t - jerk * t * t / 2
            st = s + v * t + a * t * t / 2 - jerk * t ** 3 / 6
        else:
            r = t - ramp
            vt = v_r - decel * r
            st = s_r + v_r * r - decel * r * r / 2
        if vt <= 0.0:
            return True
        if vt > profile.speed(st, cursor):
            return False
    return True


def _braking_safe_exact(bounds, profile, cursor, s, v, a, brake_margin, step, extra) -> bool:
    """Whether braking as hard as the exact bounds allow keeps (s, v, a) under the profile.

    Steps of ``step`` seconds: the acceleration falls at the available jerk
    until it reaches the available deceleration, then follows it for
    ``extra`` more seconds.
    """
    if v > profile.speed(s, cursor) * OVER:
        return False
    held = 0.0
    for _ in range(400):
        hi, lo, _, j_brake, vmax = bounds.at(s, v, a)
        if a < lo - 1e-9 or v > vmax:
            return False
        goal = lo * brake_margin
        if a - j_brake * step >= goal:
            a_next = a - j_brake * step
        else:
            a_next = goal if a >= goal else min(a + j_brake * step, goal)
            held += step
        v_next = v + (a + a_next) * step / 2
        s += (v + v_next) * step / 2 - (a_next - a) * step * step / 12
        v, a = v_next, a_next
        if v <= 0.0:
            return True
        if v > profile.speed(s, cursor) * OVER:
            return False
        if held >= extra:
            return True
    return True


def _stop_distance(v, a, decel, jerk) -> float:
    """Distance to rest braking with jerk ``jerk`` and deceleration ``decel`` (an upper bound)."""
    ramp = max((a + decel) / jerk, 0.0)
    v_ramp = v + a * ramp - jerk * ramp * ramp / 2
    d = v * ramp + a * ramp * ramp / 2 - jerk * ramp ** 3 / 6
    if v_ramp > 0:
        d += v_ramp * v_ramp / (2 * decel) + v_ramp * decel / jerk
    return max(d, 0.0)


def _pieces_of(trajectory: Trajectory, t_start: float):
    """Constant-jerk pieces ``(t0, s0, v0, a0, u)`` of a 1-DOF Ruckig trajectory, and its end time."""
    profile = trajectory.profiles[0][0]
    out = []
    t = t_start
    for part in (profile.brake, profile):
        for dt, j, p, v, a in zip(part.t, part.j, part.p, part.v, part.a):
            if dt > 0:
                out.append((t, p, v, a, j))
                t += dt
    return out, t


def track(path, grid_s, grid_x, capability, limits: ScaledLimits,
          cycle: float = 1e-3) -> PathTiming:
    """Jerk-limited s(t) from rest at ``grid_s[0]`` to rest at ``grid_s[-1]`` under the profile.

    Parameters
    ----------
    path : WaypointPath
    grid_s, grid_x : ndarray, shape (N,)
        The speed profile of this piece: path parameters (rad) and sdot^2.
    capability : tuple of three ndarray, shape (N,)
        Deceleration, acceleration and jerk of s the stage can rely on at
        each grid point under the profile (:func:`.constraints.stage_capability`).
    limits : ScaledLimits
        Joint limits with the margins applied (hard bounds of this stage).
    cycle : float
        Control cycle of the Ruckig online loop, seconds.
    """
    start, end = float(grid_s[0]), float(grid_s[-1])
    profile = _Profile(grid_s, grid_x)
    bounds = _Bounds(path, limits)
    exact = _Bounds(path, limits)
    brake_margin = limits.margins.brake
    decel_c, accel_c, jerk_c = (np.maximum(c, 1e-9) for c in capability)
    min_decel, min_accel, min_jerk = (_RangeMin(c * brake_margin) for c in (decel_c, accel_c, jerk_c))
    max_decel, max_jerk = _RangeMin(-decel_c), _RangeMin(-jerk_c)  # minus the range maximum
    weakest_d, weakest_j = float(decel_c.min()) * brake_margin, float(jerk_c.min()) * brake_margin
    last = len(grid_s) - 1
    spacing = float(np.median(np.diff(grid_s))) if last > 0 else end - start
    otg = Ruckig(1, cycle)
    inp = InputParameter(1)
    out = OutputParameter(1)
    inp.control_interface = ControlInterface.Velocity
    inp.target_acceleration = [0.0]
    inp.max_velocity = [1e9]
    final_otg = Ruckig(1)
    final_inp = InputParameter(1)
    final_inp.target_position = [end]
    final_inp.target_velocity = [0.0]
    final_inp.target_acceleration = [0.0]
    final = Trajectory(1)
    grid = profile.s

    t0, s0, v0, a0, uu = [], [], [], [], []
    s, v, a = start, 0.0, 0.0
    cursor = 0
    dt = cycle
    most = int(20 * profile.t[-1] / dt) + 100_000
    for n in range(most):
        cursor = max(bisect.bisect_right(grid, s, cursor) - 1, 0)
        hi, lo, j_now, j_here, _ = bounds.at(s, v, a, (v + abs(a) * dt) * dt * 1.5)
        hi = max(hi, 1e-9)
        lo = min(lo, -1e-9)
        # what braking can rely on over the next stretch of path
        decel, jerk = decel_c[cursor] * brake_margin, jerk_c[cursor] * brake_margin
        for _ in range(2):  # the stretch a braking ramp and as long again would cover
            ramp = (max(a, 0.0) + decel) / jerk
            reach = s + 2.2 * ramp * (v + max(a, 0.0) * ramp) + 2 * spacing
            far = min(bisect.bisect_right(grid, reach, cursor), last)
            decel, jerk = min_decel(cursor, far), min_jerk(cursor, far)
        # near the end: try to finish with one Ruckig trajectory, braking as
        # hard as the state now allows or else as the last stretch allows
        if end - s <= 1.5 * _stop_distance(v, a, weakest_d, weakest_j) + 4 * spacing:
            d_end, j_end = decel_c[last] * brake_margin, jerk_c[last] * brake_margin
            for _ in range(2):
                stretch = 1.5 * _stop_distance(v, a, d_end, j_end) + 2 * spacing
                first = max(min(bisect.bisect_left(grid, end - stretch, cursor), last), cursor)
                d_end, j_end = min_decel(first, last), min_jerk(first, last)
            urgent = v < 1e-6  # stopped short of the end
            if end - s <= stretch and (urgent or n % FINAL_EVERY == 0):
                options = ((hi * brake_margin, -lo * brake_margin, j_here * brake_margin),
                           (min_accel(first, last), d_end, j_end))
                if urgent:
                    options += ((hi, -lo, j_here),)
                done = _final_approach(final_otg, final_inp, final, profile, exact, cursor, s, v, a,
                                       options, urgent)
                if not done and urgent:
                    # nothing fits: take the plan with the bounds of this state and
                    # leave the verdict to the 1 kHz check
                    final_inp.current_position = [s]
                    final_inp.current_velocity = [v]
                    final_inp.current_acceleration = [a]
                    final_inp.max_acceleration = [hi]
                    final_inp.min_acceleration = [lo]
                    final_inp.max_jerk = [j_here]
                    final_inp.max_velocity = [max(v, profile.speed(s, cursor), 1e-6)]
                    done = _plan(final_otg, final_inp, final, s, end)
                if done:
                    steps, t_end = _pieces_of(final, n * dt)
                    for piece in steps:
                        for col, value in zip((t0, s0, v0, a0, uu), piece):
                            col.append(value)
                    return PathTiming(t0, s0, v0, a0, uu, t_end)
        inp.current_position = [s]
        inp.current_velocity = [v]
        inp.current_acceleration = [a]
        inp.max_acceleration = [hi]
        inp.min_acceleration = [lo]
        inp.max_jerk = [j_now]
        lead = s + v * TARGET_LEAD + LEAD_SPACINGS * spacing
        inp.target_velocity = [profile.speed(lead, cursor)]
        if TARGET_ACC:
            inp.target_acceleration = [min(max(profile.accel(lead, cursor), lo), hi)]
        a1 = _step(otg, inp, out, a, lo, j_now, dt)
        u = (a1 - a) / dt
        s1 = s + (v + (a / 2 + u * dt / 6) * dt) * dt
        v1 = v + (a + u * dt / 2) * dt
        samples = min(max(int(v1 * (a1 + decel) / jerk / spacing) + 1, 4), 12)
        if EXACT:
            safe = s1 < end and _braking_safe_exact(exact, profile, cursor, s1, v1, a1, brake_margin, EXACT_STEP, (a1 + decel) / jerk)
        else:
            safe = s1 < end and _transient_safe(profile, cursor, s1, v1, a1, decel, jerk, samples)
        if safe and s1 + _stop_distance(v1, a1, decel, jerk) > end:
            safe = False  # the end is a wall: always able to stop before it
        if not safe:
            inp.target_velocity = [0.0]
            inp.target_acceleration = [0.0]
            a1 = _step(otg, inp, out, a, lo, j_now, dt)
            u = (a1 - a) / dt
            s1 = s + (v + (a / 2 + u * dt / 6) * dt) * dt
            v1 = v + (a + u * dt / 2) * dt
        t0.append(n * dt)
        s0.append(s)
        v0.append(v)
        a0.append(a)
        uu.append(u)
        s, v, a = s1, max(v1, 0.0), a1
    raise LimitError(f"retiming stalled at path parameter {s:.6g} of {end:.6g} rad")


def _step(otg, inp, out, a, lo, jerk, dt) -> float:
    """Acceleration after one Ruckig cycle; if Ruckig refuses the input, brake at ``jerk``."""
    try:
        otg.update(inp, out)
        return out.new_acceleration[0]
    except RuckigError:
        return max(a - jerk * dt, min(lo, a))


def _final_approach(otg, inp, trajectory, profile, bounds, cursor, s, v, a, options,
                    urgent: bool) -> bool:
    """Plan Ruckig position control from (s, v, a) to the end at rest into ``trajectory``.

    ``options`` are (accel, decel, jerk) limit sets tried in turn. A plan is
    taken (True) when it never runs past the end or back, stays under the
    profile and within the exact bounds (acceleration and jerk) at its own
    states (sampled), and either it is ``urgent`` (braking must start now) or
    it takes little longer than the profile.
    """
    inp.current_position = [s]
    inp.current_velocity = [v]
    inp.current_acceleration = [a]
    end = inp.target_position[0]
    allowed = FINAL_SLACK * profile.time_left(s, cursor)
    for accel, decel, jerk in options:
        inp.max_acceleration = [max(accel, 1e-9)]
        inp.min_acceleration = [-max(decel, 1e-9)]
        inp.max_jerk = [max(jerk, 1e-9)]
        for cap in (max(v, profile.speed(s, cursor)), v):
            if cap <= 1e-9 and end - s > 1e-9:
                continue
            inp.max_velocity = [max(cap, 1e-9)]
            if not _plan(otg, inp, trajectory, s, end):
                continue
            if (urgent or trajectory.duration <= allowed + decel / jerk) and \
                    _plan_fits(trajectory, profile, bounds, cursor, jerk):
                return True
    return False


def _plan(otg, inp, trajectory, s, end) -> bool:
    """Ruckig's plan for ``inp``; True if it exists and stays within [s, end]."""
    try:
        result = otg.calculate(inp, trajectory)
    except RuckigError:
        return False
    if result not in (Result.Working, Result.Finished):
        return False
    extrema = trajectory.position_extrema[0]
    return extrema.min >= s - 1e-12 and extrema.max <= end + 1e-12


def _plan_fits(trajectory, profile, bounds, cursor, jerk) -> bool:
    duration = trajectory.duration
    for k in range(1, FINAL_SAMPLES):
        pos, vel, acc = trajectory.at_time(duration * k / FINAL_SAMPLES)
        p, w, c = pos[0], vel[0], acc[0]
        if w < -1e-9 or w > profile.speed(p, cursor) * OVER + 1e-12:
            return False
        hi, lo, j_now, _, vmax = bounds.at(p, max(w, 0.0), c)
        if c > hi + 1e-9 or c < lo - 1e-9 or jerk > j_now * (1 + 1e-9) or w > vmax:
            return False
    return True
