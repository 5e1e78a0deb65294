"""The check every retimed motion passes before it is returned.

The motion is sampled at 1 kHz (and at its end). At every sample the joint
positions must lie within the position limits, velocity and acceleration
within their limits up to a relative 1e-6, and jerk within its limit up to a
relative 1e-3. The motion is the path at s(t) (the C2 spline of
:mod:`.path`), so it leaves the path only where its path parameter leaves
[0, length]: it must stay within 1e-4 rad of path parameter of that range
(chord length: about that far in joint space; beyond an end the spline's
derivatives would describe a motion its clipped positions do not make), and
never move back along the path by more than 1e-4 rad (a motion that
retraces part of its path is no retiming; the control loop's dips of the
speed below zero near rest, where its jerk bound falls from one cycle to the
next, move it back by about 1e-5 rad).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CHECK_RATE = 1000.0
VELOCITY_TOL = 1e-6
ACCELERATION_TOL = 1e-6
JERK_TOL = 1e-3
POSITION_TOL = 1e-9
BACKWARD_TOL = 1e-4


@dataclass(frozen=True)
class CheckReport:
    """What the 1 kHz check found.

    Attributes
    ----------
    fractions : ndarray, shape (3, dof)
        Largest |velocity|, |acceleration|, |jerk| over the limit, per joint.
    max_deviation : float
        Largest distance (rad of path parameter) by which a sample's path
        parameter lies beyond an end of the path: how far the motion leaves it.
    violations : list of str
        One line per kind of violation (first sample, joint and value); empty when it passes.
    first_violation_s : float or None
        Path parameter (rad) of the earliest violating sample.
    violation_s : ndarray, shape (k,)
        Path parameters (rad) of every violating sample, increasing.
    """

    fractions: np.ndarray
    max_deviation: float
    violations: list
    first_violation_s: float | None
    violation_s: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def ok(self) -> bool:
        return not self.violations


def sample_times(duration: float, rate: float = CHECK_RATE, offset: float = 0.0) -> np.ndarray:
    """0, the instants k/rate - offset within (0, duration), and ``duration``, seconds.

    ``offset`` is when this motion starts within a longer one, so that a part
    is sampled at the same instants as the whole.
    """
    first = int(np.floor(offset * rate)) + 1
    last = int(np.ceil((offset + duration) * rate)) - 1
    inner = np.arange(first, last + 1) / rate - offset
    inner = inner[(inner > 0) & (inner < duration)]
    return np.concatenate([[0.0], inner, [duration]]) if duration > 0 else np.zeros(1)


def joint_motion(path, timing, t):
    """Joint positions, velocities, accelerations and jerks at times ``t`` (n,), each
    (n, dof), and the path parameter s (n,)."""
    s, v, a, u = timing.state(t)
    d1, d2, d3 = path(s, 1), path(s, 2), path(s, 3)
    v, a, u = v[:, None], a[:, None], u[:, None]
    q = path(s)
    return q, d1 * v, d1 * a + d2 * v * v, d1 * u + 3 * d2 * v * a + d3 * v ** 3, s


def check_motion(path, timing, limits, offset: float = 0.0) -> CheckReport:
    """Sample ``timing`` along ``path`` at 1 kHz and compare with ``limits`` (JointLimits).

    ``offset`` (s): where this motion starts within the whole (see :func:`sample_times`).
    """
    t = sample_times(timing.duration, offset=offset)
    q, qd, qdd, qddd, s = joint_motion(path, timing, t)
    deviation = np.maximum(-s, s - path.length).clip(min=0.0)
    names = limits.joint_names
    violations = []
    any_bad = np.zeros(len(t), dtype=bool)
    for kind, values, limit, tol in (("velocity", qd, limits.velocity, VELOCITY_TOL),
                                     ("acceleration", qdd, limits.acceleration, ACCELERATION_TOL),
                                     ("jerk", qddd, limits.jerk, JERK_TOL)):
        bad = np.abs(values) > limit * (1 + tol)
        any_bad |= bad.any(axis=1)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            violations.append(f"{kind} of joint {names[j]!r} is {abs(values[i, j]):.6g} at "
                              f"t = {t[i]:.3f} s, limit {limit[j]:.6g}")
    outside = (q < limits.lower - POSITION_TOL) | (q > limits.upper + POSITION_TOL)
    if outside.any():
        i, j = np.argwhere(outside)[0]
        violations.append(f"joint {names[j]!r} is at {q[i, j]:.6g} rad at t = {t[i]:.3f} s, "
                          f"outside [{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]")
        any_bad |= outside.any(axis=1)
    for amount, what in ((np.maximum.accumulate(s) - s, "moves back along the path by {:.3g} rad"),
                         (deviation, "goes {:.3g} rad past an end of the path")):
        far = amount > BACKWARD_TOL
        any_bad |= far
        if far.any():
            i = int(np.argmax(far))
            violations.append(f"the motion {what.format(amount[i])} at t = {t[i]:.3f} s")
    fractions = np.stack([np.abs(x).max(axis=0) / lim for x, lim in
                          ((qd, limits.velocity), (qdd, limits.acceleration),
                           (qddd, limits.jerk))])
    return CheckReport(fractions, float(deviation.max()), violations,
                       float(s[np.argmax(any_bad)]) if any_bad.any() else None,
                       np.sort(s[any_bad]))
