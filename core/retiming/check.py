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
    return np.concatenate(list(sample_blocks(duration, rate, offset)))


def sample_blocks(duration: float, rate: float = CHECK_RATE, offset: float = 0.0,
                  block: int | None = None):
    """:func:`sample_times` in consecutive pieces of at most ``block`` + 2 instants (default
    CHECK_BLOCK), made one at a time: a motion of hours is never held at 1 kHz at once."""
    block = CHECK_BLOCK if block is None else block
    if not duration > 0:
        yield np.zeros(1)
        return
    first = int(np.floor(offset * rate)) + 1
    last = int(np.ceil((offset + duration) * rate)) - 1
    starts = range(first, last + 1, block)
    if len(starts) == 0:
        yield np.array([0.0, duration])
        return
    for n, k in enumerate(starts):
        inner = np.arange(k, min(k + block, last + 1)) / rate - offset
        inner = inner[(inner > 0) & (inner < duration)]
        head = [[0.0]] if n == 0 else []
        tail = [[duration]] if n == len(starts) - 1 else []
        yield np.concatenate(head + [inner] + tail)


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
    The samples are taken about CHECK_BLOCK at a time, in time order.
    """
    found = {}                              # kind of violation -> its earliest sample's line
    fractions = np.zeros((3, limits.dof))
    deviation_max, top = 0.0, -np.inf       # top: the furthest path parameter reached so far
    first_s, bad_s = None, []
    for t in sample_blocks(timing.duration, offset=offset):
        q, qd, qdd, qddd, s = joint_motion(path, timing, t)
        reached = np.maximum.accumulate(np.maximum(s, top))
        top = reached[-1]
        deviation = np.maximum(-s, s - path.length).clip(min=0.0)
        any_bad = _block_violations(t, q, (qd, qdd, qddd), s, reached - s, deviation, limits,
                                    found)
        fractions = np.maximum(fractions, np.stack([np.abs(x).max(axis=0) / lim for x, lim in
                                                    ((qd, limits.velocity),
                                                     (qdd, limits.acceleration),
                                                     (qddd, limits.jerk))]))
        deviation_max = max(deviation_max, float(deviation.max()))
        if any_bad.any():
            first_s = float(s[np.argmax(any_bad)]) if first_s is None else first_s
            bad_s.append(s[any_bad])
    violations = [found[kind] for kind in KINDS if kind in found]
    return CheckReport(fractions, deviation_max, violations, first_s,
                       np.sort(np.concatenate(bad_s)) if bad_s else np.zeros(0))


#: The kinds of violation, in the order the report lists them.
KINDS = ("velocity", "acceleration", "jerk", "position", "back", "past end")
#: Samples checked at once, so that memory stays bounded on a motion of hours (a 2 h
#: one took 2.6 GB at once); about 70 MB for 7 joints.
CHECK_BLOCK = 100_000


def _block_violations(t, q, derivatives, s, back, deviation, limits, found) -> np.ndarray:
    """Which samples (n,) of one block break a limit; records in ``found`` the first
    sample of each kind not found in an earlier block."""
    names = limits.joint_names
    any_bad = np.zeros(len(t), dtype=bool)
    for kind, values, limit, tol in zip(
            KINDS, derivatives, (limits.velocity, limits.acceleration, limits.jerk),
            (VELOCITY_TOL, ACCELERATION_TOL, JERK_TOL)):
        bad = np.abs(values) > limit * (1 + tol)
        any_bad |= bad.any(axis=1)
        if bad.any() and kind not in found:
            i, j = np.argwhere(bad)[0]
            found[kind] = (f"{kind} of joint {names[j]!r} is {abs(values[i, j]):.6g} at "
                           f"t = {t[i]:.3f} s, limit {limit[j]:.6g}")
    outside = (q < limits.lower - POSITION_TOL) | (q > limits.upper + POSITION_TOL)
    if outside.any():
        any_bad |= outside.any(axis=1)
        if "position" not in found:
            i, j = np.argwhere(outside)[0]
            found["position"] = (f"joint {names[j]!r} is at {q[i, j]:.6g} rad at t = "
                                 f"{t[i]:.3f} s, outside [{limits.lower[j]:.6g}, "
                                 f"{limits.upper[j]:.6g}]")
    for kind, amount, what in (("back", back, "moves back along the path by {:.3g} rad"),
                               ("past end", deviation, "goes {:.3g} rad past an end of the path")):
        far = amount > BACKWARD_TOL
        any_bad |= far
        if far.any() and kind not in found:
            i = int(np.argmax(far))
            found[kind] = f"the motion {what.format(amount[i])} at t = {t[i]:.3f} s"
    return any_bad
