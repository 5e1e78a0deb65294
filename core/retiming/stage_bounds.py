"""Bounds on the path parameter's acceleration and jerk at one state, for the control loop.

The same constraints as :mod:`.constraints`, evaluated for a single state
``(s, v, a)`` straight from the spline coefficients in plain Python floats:
the Ruckig loop calls this once per control cycle, where numpy's per-call
overhead would dominate.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .constraints import TANGENT_EPS, ScaledLimits, jerk_floor

#: Points per spline segment at which the jerk floor is evaluated (its minimum is used).
FLOOR_SAMPLES = 9
#: A joint whose |q'| is below TURNING * |q''| * reach turns noticeably within the reach.
TURNING = 20.0
#: Over a reach ds = 1.5 v dt, the jerk's factor on sdddot grows by up to
#: |q''| (v + 3 v) dt = SWEEP |q''| ds.
SWEEP = 2.7


@functools.lru_cache(maxsize=2)
def _segment_table(path):
    """``(moving joints, knots, coefficient rows per segment, tangents)`` of ``path``
    (read only; ``tangents`` (m - 1, dof): the largest ``max(|q'|, TANGENT_EPS)`` of
    each segment's FLOOR_SAMPLES points). Built once per path: the retimer runs the
    stage on every piece between the path's stops, and again with tighter margins.

    A segment's row of a joint with q = c3 tau^3 + c2 tau^2 + c1 tau + c0 holds
    the factors :meth:`StageBounds._point` needs: ``(3 c3, 2 c2, c1, 6 c3, 2 |6 c3|)``."""
    c = path.coefficients  # (4, m - 1, dof), highest power first
    # a joint that does not move along the path (all its derivatives zero) bounds nothing
    moving = np.flatnonzero(np.any(c[:3] != 0.0, axis=(0, 1)))
    u = np.linspace(0.0, 1.0, FLOOR_SAMPLES)
    s = (path.knots[:-1, None] + np.diff(path.knots)[:, None] * u).ravel()
    tangents = np.maximum(np.abs(path(s, 1)), TANGENT_EPS).reshape(-1, FLOOR_SAMPLES, c.shape[2])
    c = c[:, :, moving]
    segments = [list(zip((3.0 * c[0, k]).tolist(), (2.0 * c[1, k]).tolist(), c[2, k].tolist(),
                         (6.0 * c[0, k]).tolist(), (2.0 * np.abs(6.0 * c[0, k])).tolist()))
                for k in range(c.shape[1])]
    return moving, path.knots.tolist(), segments, tangents.max(axis=1)


class StageBounds:
    """sddot and sdddot bounds of the jerk-limited stage at single states.

    Parameters
    ----------
    path : WaypointPath
    limits : ScaledLimits
        Joint limits with the stage's margins applied.
    cycle : float
        Control cycle, seconds: the jerk bound leaves room for how much the
        terms ``3 d2 v a + d3 v^3`` grow within one cycle.
    """

    def __init__(self, path, limits: ScaledLimits, cycle: float = 0.0):
        self.cycle = float(cycle)
        moving, self.knots, self.segments, tangents = _segment_table(path)
        # jerk_floor at every sample, least per segment: J / |q'| is least where |q'| is most
        self.floor = jerk_floor(tangents, limits.jerk, limits.margins.jerk_floor).tolist()
        self.vel = limits.velocity[moving].tolist()
        self.acc = limits.acceleration[moving].tolist()
        self.jerk = limits.jerk[moving].tolist()
        self._joined = [None] * len(self.segments)
        self.segment = 0
        self._rows = []
        self._floor = 0.0

    def _locate(self, s: float) -> int:
        knots = self.knots
        k = self.segment
        while k + 2 < len(knots) and s >= knots[k + 1]:
            k += 1
        while k > 0 and s < knots[k]:
            k -= 1
        self.segment = k
        return k

    def at(self, s: float, v: float, a: float, reach: float = 0.0):
        """``(hi, lo, jerk, vmax)`` at the path state (s rad, v rad/s, a rad/s^2).

        ``lo <= sddot <= hi`` keeps every joint within its acceleration limit
        and within the jerk reserve ``|3 d2 v a + d3 v^3| <= J - |d1| floor``;
        ``jerk`` is the largest |sdddot| that keeps every joint's jerk within
        its limit at this acceleration (at least the floor); ``vmax`` is the
        sdot allowed by the joint velocity limits. The bounds hold at ``s``
        and at every knot within the next ``reach`` radians of path (where
        the path's third derivative jumps), and at ``s + reach`` where a
        joint turns (its tangent changes a lot within the reach), at this
        speed and acceleration.
        """
        k = self._locate(s)
        knots = self.knots
        tau = s - knots[k]
        end = s + reach
        floor = self.floor[k]
        more = []
        j = k + 1
        while j < len(knots) - 1 and knots[j] <= end:
            more.append((j, 0.0))
            floor = min(floor, self.floor[j])
            j += 1
        rows = []
        hi, lo, vmax, jerk, turning = self._point(self._rows_of(k), tau, v, a, reach, floor, rows)
        if turning:
            i = j - 1
            more.append((i, min(end, knots[i + 1]) - knots[i]))
        for i, t in more:
            h, l, vm, jk, _ = self._point(self._rows_of(i), t, v, a, reach, floor, rows)
            hi, lo, vmax, jerk = min(hi, h), max(lo, l), min(vmax, vm), min(jerk, jk)
        self._rows = rows
        self._floor = floor
        return hi, lo, (jerk if jerk > floor else floor), vmax

    def _rows_of(self, k: int) -> list:
        """Segment k's coefficient rows, each joined with the joint's limits (made once)."""
        joined = self._joined[k]
        if joined is None:
            joined = self._joined[k] = [row + limits for row, limits in
                                        zip(self.segments[k], zip(self.acc, self.jerk, self.vel))]
        return joined

    def _point(self, segment, tau, v, a, reach, floor, rows):
        """Bounds at one point of a segment; appends the jerk rows; flags a turning joint."""
        vv = v * v
        v3 = vv * v
        hi, lo, vmax, jerk = math.inf, -math.inf, math.inf, math.inf
        turning = False
        sweep = SWEEP * reach
        # within a cycle v grows by about |a| dt and s by v dt: 3 d2 v a + d3 v^3
        # then grows by up to 3 |a| dt (|d2| |a| + 2 |d3| v^2)
        abs_a = a if a > 0 else -a
        growth = 3.0 * abs_a * self.cycle
        for c3x3, c2x2, c1, c3x6, c3x12abs, aa, jj, vl in segment:
            d1 = (c3x3 * tau + c2x2) * tau + c1
            d2 = c3x6 * tau + c2x2
            ad = d1 if d1 > 0 else -d1
            ad2 = d2 if d2 > 0 else -d2
            g = 3.0 * d2 * v
            c = c3x6 * v3
            if ad < TURNING * ad2 * reach:
                turning = True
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
                if vl < vmax * ad:
                    vmax = vl / ad
                # within the reach the tangent grows by d2 * ds and the term
                # 3 d2 v a by 3 d2 v u dt: both act like a larger tangent
                eff = ad + sweep * ad2
                used = g * a + c
                cycle_jerk = jj - growth * (ad2 * abs_a + c3x12abs * vv)
                room = (cycle_jerk - (used if used > 0 else -used)) / eff
                if room < jerk:
                    jerk = room
                rows.append((eff, g, c, cycle_jerk))
            if g > 1e-12 or g < -1e-12:
                budget = jj - ad * floor
                if g > 0:
                    h, l = (budget - c) / g, (-budget - c) / g
                else:
                    h, l = (-budget - c) / g, (budget - c) / g
                if h < hi:
                    hi = h
                if l > lo:
                    lo = l
        return hi, lo, vmax, jerk, turning

    def brake_jerk(self, lo: float, a: float) -> float:
        """Largest |sdddot| for every acceleration between ``a`` and ``lo`` at the last state.

        Call after :meth:`at`; the joint jerk terms are linear in the
        acceleration, so its two ends decide.
        """
        jerk = math.inf
        for ad, g, c, jj in self._rows:
            room = (jj - max(abs(g * a + c), abs(g * lo + c))) / ad
            if room < jerk:
                jerk = room
        return jerk if jerk > self._floor else self._floor
