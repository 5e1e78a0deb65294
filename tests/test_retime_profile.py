"""The time-optimal speed profile (TOPP-RA-style pass) against hand-derived answers."""

import numpy as np
import pytest
from scipy.optimize import linprog

from stx.core.retiming.constraints import acceleration_bounds, still_ceiling
from stx.core.retiming.lookahead import RangeMin, SpeedLookup, eroded, stop_distance
from stx.core.retiming.topp import time_optimal_profile


def line(length, n):
    s = np.linspace(0, length, n)
    return s, np.ones((n, 1)), np.zeros((n, 1))


@pytest.mark.parametrize("length", [0.1, 3.0])
def test_straight_line_profile_is_bang_bang(length):
    v, a = np.array([1.5]), np.array([2.0])
    s, d1, d2 = line(length, 301)
    profile = time_optimal_profile(s, acceleration_bounds(d1, d2, a), np.full(len(s), v[0] ** 2))
    expected = np.minimum.reduce([np.full(len(s), 2.25), 4.0 * s, 4.0 * (length - s)])
    np.testing.assert_allclose(profile.x, expected, atol=1e-9)
    if length >= v[0] ** 2 / a[0]:
        duration = length / v[0] + v[0] / a[0]
    else:
        duration = 2 * np.sqrt(length / a[0])
    assert profile.duration == pytest.approx(duration, rel=1e-3)


def test_circle_ceiling_is_the_largest_speed_with_an_admissible_acceleration():
    radius, a = 0.8, np.array([2.0, 3.0])
    theta = np.linspace(0, np.pi, 37)
    s = radius * theta
    d1 = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    d2 = np.stack([-np.cos(theta), -np.sin(theta)], axis=1) / radius
    # a joint whose tangent vanishes (at 90 degrees) bounds x through still_ceiling
    profile = time_optimal_profile(s, acceleration_bounds(d1, d2, a), still_ceiling(d1, d2, a))
    for i in range(1, len(s) - 1):
        # maximise x subject to |d1 a_s + d2 x| <= A over (a_s, x): a linear programme
        rows = np.concatenate([np.stack([d1[i], d2[i]], 1), -np.stack([d1[i], d2[i]], 1)])
        best = linprog([0, -1], A_ub=rows, b_ub=np.concatenate([a, a]),
                       bounds=[(None, None), (0, None)]).x[1]
        assert profile.ceiling[i] == pytest.approx(best, rel=1e-9)
    assert np.all(profile.x <= profile.ceiling + 1e-12)
    # rest to rest, and each step is within the acceleration bounds
    assert profile.x[0] == profile.x[-1] == 0
    acc = np.diff(profile.x) / (2 * np.diff(s))
    joint = d1[:-1] * acc[:, None] + d2[:-1] * profile.x[:-1, None]
    assert np.all(np.abs(joint) <= a * (1 + 1e-9))


def test_speed_lookup_range_minimum_and_stop_distance():
    s = np.linspace(0, 1, 11)
    x = np.array([0, 1, 4, 9, 4, 1, 0.25, 1, 4, 1, 0], float)
    lookup = SpeedLookup(s, x)
    assert lookup.speed(0.25) == pytest.approx(np.sqrt(6.5))
    assert lookup.lowest_speed(0.31, 0.69) == pytest.approx(0.5)
    assert lookup.highest_speed(0.0, 0.45) == pytest.approx(3.0)
    rng = np.random.default_rng(0)
    values = rng.normal(size=100)
    table = RangeMin(values)
    for lo, hi in rng.integers(0, 100, size=(200, 2)).tolist():
        lo, hi = min(lo, hi), max(lo, hi)
        assert table(lo, hi) == values[lo:hi + 1].min()
    # braking from 2 rad/s at 4 rad/s^2 with jerk 40: ramp 0.1 s, then v^2 / 2D
    d = stop_distance(2.0, 0.0, 4.0, 40.0)
    v_ramp = 2.0 - 40 * 0.1 ** 2 / 2
    assert d == pytest.approx(2.0 * 0.1 - 40 * 0.1 ** 3 / 6 + v_ramp ** 2 / 8 + v_ramp * 0.1)


def test_narrow_dips_are_widened_but_ends_and_braking_curves_are_not():
    s = np.linspace(0, 1, 1001)
    x = np.minimum(np.minimum(4 * s, 4 * (1 - s)), 1.0)
    x[500] = 0.01  # a dip one grid point wide
    # as the tracker does: the path covered in three 2 ms cycles
    out = eroded(s, x, 3 * 0.002 * np.sqrt(x))
    assert np.all(out[494:507] == 0.01) and out[493] == out[507] == 1.0
    np.testing.assert_array_equal(out[:490], x[:490])
    np.testing.assert_array_equal(out[510:], x[510:])


# -- the control loop's braking model and per-cycle bounds --------------------------------
def _run_phases(v, a, phases):
    """Speed and acceleration after each phase, and the lowest speed within any."""
    lowest = v
    for duration, u in phases:
        for t in np.linspace(0.0, duration, 50):
            lowest = min(lowest, v + a * t + u * t * t / 2)
        v, a = v + a * duration + u * duration ** 2 / 2, a + u * duration
    return v, a, lowest


@pytest.mark.parametrize("v, a", [(1.0, 0.0), (1.0, 2.0), (0.3, -1.5), (2.0, -4.0), (0.05, 0.5),
                                  (0.5, -3.0)])
def test_a_jerk_limited_stop_ends_at_rest_without_moving_back(v, a):
    from stx.core.retiming.lookahead import stop_phases

    decel, jerk, unwind = 3.0, 20.0, 30.0
    phases = stop_phases(v, a, decel, jerk, unwind)
    assert phases is not None
    v_end, a_end, lowest = _run_phases(v, a, phases)
    assert v_end == pytest.approx(0.0, abs=1e-9) and a_end == pytest.approx(0.0, abs=1e-9)
    assert lowest >= -1e-9
    ramp, u = phases[0]
    assert -(a + u * ramp) <= max(decel, -a) + 1e-9  # never harder than asked (or than now)


def test_a_stop_that_cannot_unwind_in_time_does_not_exist():
    from stx.core.retiming.lookahead import stop_phases

    # a^2 / (2 unwind) = 0.6 rad/s of speed is lost just bringing a back to 0
    assert stop_phases(0.5, -6.0, 3.0, 20.0, 30.0) is None
    assert stop_phases(0.61, -6.0, 3.0, 20.0, 30.0) is not None
    assert stop_phases(-0.01, 0.0, 3.0, 20.0, 30.0) is None


def test_one_cycle_at_the_stage_jerk_bound_keeps_every_joint_within_its_jerk_limit():
    """The stage's jerk bound holds (nearly) through the whole cycle, not only at its
    start: the terms 3 d2 v a + d3 v^3 grow while v and s move on."""
    from stx.core.retiming.constraints import Margins, ScaledLimits
    from stx.core.retiming.path import WaypointPath
    from stx.core.retiming.stage_bounds import StageBounds

    rng = np.random.default_rng(4)
    q = np.cumsum(rng.normal(scale=0.15, size=(40, 3)), axis=0)
    jerk_limit = np.array([30.0, 40.0, 50.0])
    limits = ScaledLimits.of([2.0, 2.0, 2.0], [8.0, 8.0, 8.0], jerk_limit, Margins())
    path = WaypointPath(q)
    dt = 3e-3
    bounds = StageBounds(path, limits, dt)
    worst = 0.0
    for s in rng.uniform(0.05 * path.length, 0.95 * path.length, 400):
        v, a = rng.uniform(0.2, 1.5), rng.uniform(-6.0, 6.0)
        hi, lo, jerk, _ = bounds.at(s, v, a, (v + abs(a) * dt) * dt * 1.5)
        if not lo <= a <= hi or jerk <= bounds._floor * (1 + 1e-9):
            continue  # outside the stage's bounds, or only the floor left: not this claim
        for u in (jerk, -jerk):
            t = np.linspace(0.0, dt, 7)
            st = s + v * t + a * t * t / 2 + u * t ** 3 / 6
            vt, at = v + a * t + u * t * t / 2, a + u * t
            d1, d2, d3 = path(st, 1), path(st, 2), path(st, 3)
            joint_jerk = d1 * u + 3 * d2 * (vt * at)[:, None] + d3 * (vt ** 3)[:, None]
            worst = max(worst, float((np.abs(joint_jerk) / limits.jerk).max()))
    # within 0.5 % of the stage's bound (itself 95 % of the joint limit, which absorbs
    # the rest); leaving out the growth within the cycle, it is 4.4 % over
    assert 0.5 < worst <= 1.005


def test_a_repaired_profile_resumes_the_loop_before_the_change_and_keeps_what_came_first(
        monkeypatch):
    """After the profile is slowed from some point on, the loop restarts from a
    checkpoint before it: the motion up to there is the earlier one, piece for
    piece; the rest is what a run from rest would do, within 1 %, and passes the check."""
    from stx.core import JointLimits
    from stx.core.retiming import retimer
    from stx.core.retiming.check import check_motion
    from stx.core.retiming.constraints import Margins, ScaledLimits
    from stx.core.retiming.path import WaypointPath
    from stx.core.retiming import tracker
    from stx.core.retiming.tracker import track

    rng = np.random.default_rng(7)
    q = np.cumsum(rng.normal(scale=0.2, size=(60, 3)), axis=0)
    q = q / np.abs(q).max(axis=0) * 1.5
    limits = JointLimits(["a", "b", "c"], [-2] * 3, [2] * 3, [1.0, 1.5, 2.0], [3.0, 4.0, 5.0],
                         [30.0, 40.0, 50.0])
    path = WaypointPath(q, limits.lower, limits.upper)
    assert len(path.stops) == 2  # one piece
    s = retimer.piece_grid(path, 0, len(path.knots) - 1)
    scaled = ScaledLimits.of(limits.velocity, limits.acceleration, limits.jerk, Margins())
    profile, capability = retimer.speed_profile(path, s, scaled)
    earlier = track(path, s, profile.x, capability, scaled, retimer.CYCLE)
    assert len(earlier.checkpoints) > 3

    changed = 0.6 * path.length
    cap = np.where(s >= changed, 0.5 * profile.x, np.inf)
    slower, slower_capability = retimer.speed_profile(path, s, scaled, cap)
    first = retimer._first_change(s, (profile.x, *capability), (slower.x, *slower_capability))
    assert 0.3 * path.length < first <= changed
    steps = []

    def counted(*args):
        steps[-1] += 1
        return original(*args)

    original = tracker._step
    monkeypatch.setattr(tracker, "_step", counted)
    steps.append(0)
    resumed = track(path, s, slower.x, slower_capability, scaled, retimer.CYCLE,
                    resume=(earlier, first))
    steps.append(0)
    fresh = track(path, s, slower.x, slower_capability, scaled, retimer.CYCLE)
    assert steps[0] < 0.7 * steps[1]               # the kept part is not computed again

    m = min(len(resumed.t0), len(earlier.t0))
    same = np.logical_and.reduce([getattr(resumed, name)[:m] == getattr(earlier, name)[:m]
                                  for name in ("t0", "s0", "v0", "a0", "u")])
    kept = int(np.argmin(same)) if not same.all() else m
    assert kept > 0.3 * len(earlier.t0)            # a good part of the motion is kept ...
    assert resumed.s0[kept - 1] < first            # ... and all of it before the change
    assert resumed.duration > earlier.duration
    assert resumed.duration == pytest.approx(fresh.duration, rel=0.01)
    assert check_motion(path, resumed, limits).ok


def test_the_stage_tables_of_a_path_are_built_once_and_give_the_bounds_of_fresh_ones():
    """Every piece of a path with many stops (13_17 to Baxter: 212) and every margin
    shares one table of the path's spline coefficients."""
    from stx.core.retiming import stage_bounds
    from stx.core.retiming.constraints import Margins, ScaledLimits
    from stx.core.retiming.path import WaypointPath

    rng = np.random.default_rng(5)
    path = WaypointPath(np.cumsum(rng.normal(scale=0.15, size=(40, 3)), axis=0))
    limits = [ScaledLimits.of([2.0] * 3, [8.0] * 3, [40.0] * 3,
                              Margins().tightened(f) if f < 1 else Margins()) for f in (1.0, 0.6)]
    stage_bounds._segment_table.cache_clear()
    shared = [stage_bounds.StageBounds(path, lim, 6e-3) for lim in limits for _ in range(3)]
    info = stage_bounds._segment_table.cache_info()
    assert (info.misses, info.hits) == (1, 5) and shared[0].segments is shared[-1].segments
    states = [(s, rng.uniform(0.2, 1.5), rng.uniform(-6.0, 6.0))
              for s in rng.uniform(0.0, path.length, 50)]
    for k, lim in ((0, limits[0]), (-1, limits[1])):
        stage_bounds._segment_table.cache_clear()
        fresh = stage_bounds.StageBounds(path, lim, 6e-3)
        for s, v, a in states:
            assert shared[k].at(s, v, a, 0.01) == fresh.at(s, v, a, 0.01)
