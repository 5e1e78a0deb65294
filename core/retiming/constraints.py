"""Joint limits seen from the path parameter: what bounds sdot, sddot and sdddot.

Along ``q(s(t))`` with ``v = sdot``, ``a = sddot``, ``u = sdddot`` and the
path derivatives ``d1 = q'(s)``, ``d2 = q''(s)``, ``d3 = q'''(s)``::

    joint velocity      d1 v
    joint acceleration  d1 a + d2 v^2
    joint jerk          d1 u + 3 d2 v a + d3 v^3

The jerk budget ``J_j`` of each joint is split: ``|d1| * jerk_floor`` is kept
for the path-parameter jerk ``u`` (so braking is always possible), the rest
``R_j`` bounds the terms that do not depend on ``u``. ``|d3| v^3 <= cruise R``
caps the speed (jerk while cruising through a bend) and
``|3 d2 v a| + |d3| v^3 <= R`` bounds ``a``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .topp import AffineBounds

#: |d1_j| below this (rad per radian of path) puts no bound on a or u from joint j.
TANGENT_EPS = 1e-9


@dataclass(frozen=True)
class Margins:
    """Fractions of the joint limits each stage may use (all in (0, 1]).

    velocity, acceleration, jerk
        What the jerk-limited stage may use at most (its hard bounds).
    profile
        The time-optimal profile uses ``profile * acceleration``: the gap lets
        the jerk-limited stage brake harder than the profile it follows.
    brake
        The braking look-ahead assumes ``brake`` times the deceleration and
        jerk that :func:`stage_capability` finds under the profile.
    jerk_floor
        Fraction of the joint jerk limit (along the path tangent) always
        kept for the path-parameter jerk.
    cruise
        Fraction of the remaining jerk budget the speed cap allows for
        ``|d3| v^3``; the rest is for ``|3 d2 v a|``.
    authority
        The profile keeps sddot = +-authority * min_j A_j / |d1_j| admissible
        everywhere, so the jerk-limited stage can always brake and speed up.
    """

    velocity: float = 0.999
    acceleration: float = 0.98
    jerk: float = 0.95
    profile: float = 0.97
    brake: float = 0.985
    jerk_floor: float = 0.25
    cruise: float = 0.5
    authority: float = 0.2

    def tightened(self, factor: float) -> "Margins":
        """Every fraction moved towards more conservative values by ``factor`` in (0, 1)."""
        return Margins(self.velocity, self.acceleration * factor, self.jerk * factor,
                       self.profile * factor, self.brake * factor, self.jerk_floor,
                       self.cruise * factor, min(self.authority / factor, 0.5))


@dataclass(frozen=True)
class ScaledLimits:
    """Joint limits times the margins, shape (dof,) each; rad/s, rad/s^2, rad/s^3."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    margins: Margins

    @classmethod
    def of(cls, velocity, acceleration, jerk, margins: Margins) -> "ScaledLimits":
        return cls(np.asarray(velocity, float) * margins.velocity,
                   np.asarray(acceleration, float) * margins.acceleration,
                   np.asarray(jerk, float) * margins.jerk, margins)


def jerk_floor(d1, jerk, fraction: float) -> np.ndarray:
    """Path-parameter jerk kept available, rad/s^3 of s: ``fraction * min_j J_j / |d1_j|``.

    ``d1`` has shape (..., dof); the result has shape (...).
    """
    with np.errstate(divide="ignore"):
        return fraction * np.min(jerk / np.maximum(np.abs(d1), TANGENT_EPS), axis=-1)


def reserve(d1, jerk, floor) -> np.ndarray:
    """Jerk budget per joint left for ``3 d2 v a + d3 v^3``, shape like ``d1``."""
    return jerk - np.abs(d1) * np.asarray(floor)[..., None]


def velocity_ceiling(d1, d3, limits: ScaledLimits) -> np.ndarray:
    """Largest sdot^2 per grid point from velocity limits and the cruise jerk cap, shape (N,)."""
    with np.errstate(divide="ignore"):
        x = np.min(limits.velocity ** 2 / np.maximum(d1 * d1, 1e-300), axis=1)
        budget = limits.margins.cruise * reserve(d1, limits.jerk,
                                                 jerk_floor(d1, limits.jerk,
                                                            limits.margins.jerk_floor))
        cruise = np.min(np.where(np.abs(d3) > 0, (np.maximum(budget, 0.0) /
                                                  np.maximum(np.abs(d3), 1e-300)) ** (2 / 3),
                                 np.inf), axis=1)
    return np.minimum(x, cruise)


def acceleration_bounds(d1, d2, acceleration) -> AffineBounds:
    """sddot bounds from ``|d1 a + d2 x| <= acceleration``, one column per joint.

    ``d1, d2`` have shape (N, dof); ``acceleration`` (dof,). A joint whose
    tangent vanishes bounds no sddot (its column is switched off); its
    ``|d2| x <= A`` is the cap :func:`still_ceiling` returns.
    """
    moving = np.abs(d1) > TANGENT_EPS
    safe = np.where(moving, d1, 1.0)
    l0 = np.where(moving, -acceleration / np.abs(safe), -np.inf)
    h0 = np.where(moving, acceleration / np.abs(safe), np.inf)
    slope = np.where(moving, -d2 / safe, 0.0)
    return AffineBounds(l0, slope, h0, slope.copy())


def still_ceiling(d1, d2, acceleration) -> np.ndarray:
    """sdot^2 cap (N,) from joints whose tangent vanishes: ``|d2| x <= A``."""
    with np.errstate(divide="ignore"):
        cap = np.where(np.abs(d1) > TANGENT_EPS, np.inf, acceleration / np.abs(d2))
    return cap.min(axis=1)


def reserve_bounds(d1, d2, d3, speed, limits: ScaledLimits) -> AffineBounds:
    """Box bounds on sddot from ``|3 d2 v a| + |d3| v^3 <= R`` at speeds up to ``speed`` (N,).

    The bound ``(R - |d3| v^3) / (3 |d2| v)`` falls as v grows, so evaluating
    it at an upper bound of the speed is conservative for every slower motion.
    """
    floor = jerk_floor(d1, limits.jerk, limits.margins.jerk_floor)
    budget = reserve(d1, limits.jerk, floor)
    v = np.asarray(speed, dtype=float)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        box = (budget - np.abs(d3) * v ** 3) / (3.0 * np.abs(d2) * v)
    box = np.where((np.abs(d2) * v > 1e-12), np.maximum(box, 0.0), np.inf)
    zero = np.zeros_like(box)
    return AffineBounds(-box, zero, box, zero.copy())


def authority(d1, acceleration, fraction: float) -> np.ndarray:
    """sddot magnitude (N,) kept admissible in both directions: ``fraction * min_j A_j/|d1_j|``."""
    return fraction * np.min(acceleration / np.maximum(np.abs(d1), TANGENT_EPS), axis=1)


def authority_ceiling(bounds: AffineBounds, d1, d2, limits: ScaledLimits, share: float):
    """sdot^2 cap (N,) below which every bound leaves ``+-authority`` admissible.

    ``bounds`` are the profile's joint acceleration bounds (already scaled by
    ``share``); the jerk-reserve box, ``share * (R - |d3| v^3) / (3 |d2| v)``,
    is at least ``share * (1 - cruise) R / (3 |d2| v)`` under the cruise cap.
    """
    delta = authority(d1, limits.acceleration * share, limits.margins.authority)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        low = np.where(bounds.l1 > 0, (-delta - bounds.l0) / bounds.l1, np.inf)
        high = np.where(bounds.h1 < 0, (bounds.h0 - delta) / -bounds.h1, np.inf)
        budget = reserve(d1, limits.jerk, jerk_floor(d1, limits.jerk, limits.margins.jerk_floor))
        # near a cusp of the path (all |d1| small) delta grows without bound; the
        # jerk reserve need not grant more than a unit-speed path would
        box_delta = np.minimum(delta, limits.margins.authority * share * limits.acceleration.min())
        v = share * (1 - limits.margins.cruise) * budget / (3 * np.abs(d2) * box_delta)
        box = np.where(np.abs(d2) > 0, np.maximum(v, 0.0) ** 2, np.inf)
    cap = np.minimum(np.nan_to_num(low, nan=np.inf), np.nan_to_num(high, nan=np.inf))
    return np.maximum(np.minimum(cap.min(axis=1), box.min(axis=1)), 0.0)


def exact_bounds(d1, d2, d3, v, limits: ScaledLimits):
    """The sddot bounds (lo, hi), each (N,), the jerk-limited stage uses at speed ``v`` (N,).

    The same formulas as the stage's own per-cycle computation: joint
    acceleration and the jerk reserve ``|3 d2 v a + d3 v^3| <= R``.
    """
    v = np.asarray(v, dtype=float)[:, None]
    moving = np.abs(d1) > TANGENT_EPS
    safe = np.where(moving, d1, 1.0)
    cen = d2 * v * v
    a = limits.acceleration
    up = np.where(moving, np.where(safe > 0, (a - cen) / safe, (-a - cen) / safe), np.inf)
    down = np.where(moving, np.where(safe > 0, (-a - cen) / safe, (a - cen) / safe), -np.inf)
    floor = jerk_floor(d1, limits.jerk, limits.margins.jerk_floor)
    budget = reserve(d1, limits.jerk, floor)
    g = 3 * d2 * v
    ok = np.abs(g) > 1e-12
    gs = np.where(ok, g, 1.0)
    c = d3 * v ** 3
    r_up = np.where(ok, np.where(gs > 0, (budget - c) / gs, (-budget - c) / gs), np.inf)
    r_down = np.where(ok, np.where(gs > 0, (-budget - c) / gs, (budget - c) / gs), -np.inf)
    return (np.maximum(down, r_down).max(axis=1), np.minimum(up, r_up).min(axis=1))


def stage_capability(d1, d2, d3, speed, limits: ScaledLimits):
    """What the jerk-limited stage can rely on near the profile, each shape (N,).

    Returns ``(decel, accel, jerk)``: the sddot magnitudes available for any
    speed between 0 and ``speed`` (the bounds are convex/concave in sdot^2,
    so the end points decide), and the sdddot available there while the
    acceleration stays within those bounds (never below the jerk floor).
    """
    zero = np.zeros(len(speed))
    lo0, hi0 = exact_bounds(d1, d2, d3, zero, limits)
    lo1, hi1 = exact_bounds(d1, d2, d3, speed, limits)
    decel = np.minimum(-lo0, -lo1)
    accel = np.minimum(hi0, hi1)
    v = np.asarray(speed, dtype=float)[:, None]
    g, c = 3 * d2 * v, d3 * v ** 3
    used = np.maximum(np.abs(g * lo1[:, None] + c), np.abs(g * hi1[:, None] + c))
    with np.errstate(divide="ignore"):
        room = (limits.jerk - used) / np.maximum(np.abs(d1), TANGENT_EPS)
    floor = jerk_floor(d1, limits.jerk, limits.margins.jerk_floor)
    return decel, accel, np.maximum(room.min(axis=1), floor)
