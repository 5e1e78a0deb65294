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
