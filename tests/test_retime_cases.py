"""Hard retiming cases as data (tests/data/retime_cases/*.json), in the spirit of toppra's
YAML problem suite: each file holds waypoints, per-joint limits and what to expect.

Every case is checked independently of the retimer (retimecheck): all limits
at 1 kHz, jerk by finite differences, positions against a scipy spline
through the waypoints, rest at both ends and at every stop. Its duration must
lie between the time-optimal duration under velocity and acceleration limits
alone (a lower bound no motion within the limits can beat) and
``max_ratio`` times it.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from retimecheck import assert_within_limits
from stx.core import JointLimits
from stx.core.retiming import retime
from stx.core.retiming.constraints import acceleration_bounds
from stx.core.retiming.retimer import path_derivatives, piece_grid
from stx.core.retiming.topp import time_optimal_profile

CASES = sorted((Path(__file__).parent / "data" / "retime_cases").glob("*.json"))


def load(path):
    data = json.loads(path.read_text())
    names = list(data["limits"])
    columns = [[data["limits"][n][k] for n in names]
               for k in ("lower", "upper", "velocity", "acceleration", "jerk")]
    return np.array(data["waypoints"], float), JointLimits(names, *columns), data["expect"]


def velocity_acceleration_optimum(result, limits):
    """Time-optimal duration of the same path pieces under velocity and acceleration limits."""
    total = 0.0
    for first, last in zip(result.path.stops[:-1], result.path.stops[1:]):
        s = np.linspace(result.path.knots[first], result.path.knots[last], 4001)
        s = np.union1d(s, piece_grid(result.path, first, last))
        d1, d2, _ = path_derivatives(result.path, s)
        with np.errstate(divide="ignore"):
            ceiling = np.min(limits.velocity ** 2 / np.maximum(d1 * d1, 1e-300), axis=1)
        total += time_optimal_profile(s, acceleration_bounds(d1, d2, limits.acceleration),
                                      ceiling).duration
    return total


def test_the_hard_cases_are_there():
    names = {p.stem for p in CASES}
    assert {"near_stop", "sharp_corner", "long_straight", "barely_moving_joint",
            "edge_of_limits"} <= names


@pytest.mark.parametrize("case", CASES, ids=lambda p: p.stem)
def test_case(case):
    waypoints, limits, expect = load(case)
    result = retime(waypoints, limits)
    _, q, _, _, deviation = assert_within_limits(result, limits, waypoints, result.path.stops)
    assert result.max_deviation <= 1e-3 and deviation.max() <= 1e-3
    stops = len(result.path.stops)
    if "stops" in expect:
        assert stops == expect["stops"]
    if "stops_at_least" in expect:
        assert stops >= expect["stops_at_least"]
    optimum = velocity_acceleration_optimum(result, limits)
    assert optimum * (1 - 1e-3) <= result.duration <= expect["max_ratio"] * optimum, \
        (result.duration, optimum)
    # the reported fractions are the samples' own
    used = max(f["velocity"] for f in result.limit_fractions.values())
    assert 0.5 < used <= 1 + 1e-6
