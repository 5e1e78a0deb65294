"""Bounds on the path parameter's acceleration and jerk at one state, for the control loop.

The same constraints as :mod:`.constraints`, evaluated for a single state
``(s, v, a)`` straight from the spline coefficients in plain Python floats:
the Ruckig loop calls this once per control cycle, where numpy's per-call
overhead would dominate.
"""

from __future__ import annotations

import math

import numpy as np

from .constraints import TANGENT_EPS, ScaledLimits, jerk_floor

#: Points per spline segment at which the jerk floor is evaluated (its minimum is used).
FLOOR_SAMPLES = 9


class StageBounds:
    """sddot and sdddot bounds of the jerk-limited stage at single states.

    Parameters
    ----------
    path : WaypointPath
    limits : ScaledLimits
        Joint limits with the stage's margins applied.
    """

    def __init__(self, path, limits: ScaledLimits):
        c = path.coefficients  # (4, m - 1, dof), highest power first
        self.knots = path.knots.tolist()
        self.segments = [list(zip(*(c[p, k].tolist() for p in range(3)))) for k in range(c.shape[1])]
        u = np.linspace(0.0, 1.0, FLOOR_SAMPLES)
        s = (path.knots[:-1, None] + np.diff(path.knots)[:, None] * u).ravel()
        floors = jerk_floor(path(s, 1), limits.jerk, limits.margins.jerk_floor)
        self.floor = floors.reshape(-1, FLOOR_SAMPLES).min(axis=1).tolist()
        self.vel = limits.velocity.tolist()
        self.acc = limits.acceleration.tolist()
        self.jerk = limits.jerk.tolist()
        self.segment = 0
        self._rows = []
        self._v = 0.0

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
        sdot allowed by the joint velocity limits. If the next ``reach``
        radians of path pass a knot, where the path's third derivative jumps,
        the third derivatives on both sides count.
        """
        k = self._locate(s)
        knots = self.knots
        tau = s - knots[k]
        floor = self.floor[k]
        segment = self.segments[k]
        cross = k + 2 < len(knots) and s + reach >= knots[k + 1]
        following = self.segments[k + 1] if cross else segment
        vv = v * v
        v3 = vv * v
        hi, lo, vmax, jerk = math.inf, -math.inf, math.inf, math.inf
        rows = []
        for (c0, c1, c2), (n0, _, _), aa, jj, vl in zip(segment, following, self.acc,
                                                        self.jerk, self.vel):
            d1 = (3.0 * c0 * tau + 2.0 * c1) * tau + c2
            d2 = 6.0 * c0 * tau + 2.0 * c1
            ad = abs(d1)
            g = 3.0 * d2 * v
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
            budget = jj - ad * floor
            for c in ((6.0 * c0 * v3, 6.0 * n0 * v3) if cross else (6.0 * c0 * v3,)):
                if abs(g) > 1e-12:
                    h, l = (budget - c) / g, (-budget - c) / g
                    if g < 0:
                        h, l = l, h
                    if h < hi:
                        hi = h
                    if l > lo:
                        lo = l
                if ad > TANGENT_EPS:
                    room = (jj - abs(g * a + c)) / ad
                    if room < jerk:
                        jerk = room
                    rows.append((ad, g, c, jj))
        self._rows = rows
        return hi, lo, (jerk if jerk > floor else floor), vmax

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
        floor = self.floor[self.segment]
        return jerk if jerk > floor else floor
