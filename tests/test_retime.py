"""Retiming (issue 8): limits, path, speed, bad input; checked independently of the retimer."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stx.core.retiming.retimer as retimer_module
from clihelpers import run
from retimecheck import H, assert_within_limits, sample
from stx.core import InputError, JointLimits, JointTrajectory, LimitError, StxError
from stx.core.retiming import Retimed, retime
from stx.core.retiming.check import check_motion
from stx.core.retiming.path import WaypointPath
from stx.core.retiming.timing import PathTiming


def limits3(**change):
    values = dict(lower=[-2, -2, -2], upper=[2, 2, 2], velocity=[1.0, 1.5, 2.0],
                  acceleration=[3.0, 4.0, 5.0], jerk=[30.0, 40.0, 50.0])
    values.update(change)
    return JointLimits(["a", "b", "c"], **values)


def smooth_path(seed, n=40, dof=3, amplitude=1.2):
    rng = np.random.default_rng(seed)
    u = np.linspace(0, 1, n)
    q = np.stack([sum(rng.normal() / k * np.sin(2 * np.pi * k * u * rng.uniform(0.5, 1.5)
                                                 + rng.uniform(0, 6)) for k in range(1, 4))
                  for _ in range(dof)], axis=1)
    return q / np.abs(q).max(axis=0) * amplitude


def jerk_limited_rest_to_rest(distance, v, a, j):
    """Minimum time of a 1-D rest-to-rest move (the classic seven-phase S-curve)."""
    if v * j >= a * a:  # acceleration limit reached on the way to full speed
        d_full = v * (v / a + a / j)
    else:
        d_full = 2 * v * np.sqrt(v / j)
    if distance >= d_full:
        t_acc = v / a + a / j if v * j >= a * a else 2 * np.sqrt(v / j)
        return 2 * t_acc + (distance - d_full) / v
    # no cruise: find the peak speed by bisection on the accelerate-decelerate distance
    lo, hi = 0.0, v
    for _ in range(200):
        w = (lo + hi) / 2
        d = w * (w / a + a / j) if w * j >= a * a else 2 * w * np.sqrt(w / j)
        lo, hi = (w, hi) if d < distance else (lo, w)
    return 2 * (w / a + a / j if w * j >= a * a else 2 * np.sqrt(w / j))


def test_smooth_paths_stay_within_every_limit_and_on_the_spline():
    limits = limits3()
    for seed in range(3):
        q = smooth_path(seed)
        result = retime(q, limits)
        assert_within_limits(result, limits, q)
        assert result.max_deviation <= 1e-3
        fractions = result.limit_fractions
        assert set(fractions) == {"a", "b", "c"}
        # a nearly time-optimal motion cruises at some joint's velocity limit
        # and ramps with some joint at its jerk limit
        for kind, least in (("velocity", 0.99), ("acceleration", 0.5), ("jerk", 0.9)):
            assert least <= max(f[kind] for f in fractions.values()) <= 1 + 1e-3


def test_straight_line_is_as_fast_as_the_one_dimensional_optimum():
    # a straight line: every joint is a multiple of one path parameter, so the
    # best jerk-limited motion is the 1-D S-curve with the tightest limits
    limits = limits3()
    start, end = np.array([-1.0, 0.5, 0.0]), np.array([0.5, -1.0, 0.75])
    result = retime(np.stack([start, end]), limits)
    assert_within_limits(result, limits, [start, end])
    d = end - start
    length = np.linalg.norm(d)
    u = np.abs(d) / length
    v, a, j = (np.min(getattr(limits, k) / u) for k in ("velocity", "acceleration", "jerk"))
    best = jerk_limited_rest_to_rest(length, v, a, j)
    assert best * (1 - 1e-6) <= result.duration <= best * 1.06
    # and the motion is along the line, joint by joint in proportion
    _, q, _, _ = sample(result)
    w = (q - start) @ d / (d @ d)
    np.testing.assert_allclose(q, start + w[:, None] * d, atol=1e-9)


def test_short_move_below_cruise_speed():
    limits = limits3()
    q = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0]])
    result = retime(q, limits)
    assert_within_limits(result, limits, q)
    best = jerk_limited_rest_to_rest(0.02, 1.0, 3.0, 30.0)
    assert best * (1 - 1e-6) <= result.duration <= best * 1.1


def test_speed_scale_slows_the_same_motion_down():
    limits = limits3()
    q = smooth_path(4)
    fast = retime(q, limits)
    slow = retime(q, limits.scaled(0.5))
    assert slow.duration == pytest.approx(2 * fast.duration, rel=0.02)
    assert_within_limits(slow, limits.scaled(0.5), q)


def test_one_joint_limit_override_binds_that_joint():
    q = smooth_path(5)
    base = retime(q, limits3())
    tight = limits3(velocity=[1.0, 0.3, 2.0])
    slow = retime(q, tight)
    assert slow.duration > base.duration * 1.2
    assert_within_limits(slow, tight, q)
    assert slow.limit_fractions["b"]["velocity"] > 0.95


def test_sample_shapes_and_rest_outside_the_motion():
    q = smooth_path(6)
    result = retime(q, limits3())
    pos, vel, acc = result.sample(0.5)
    assert pos.shape == vel.shape == acc.shape == (3,)
    many = result.sample(np.array([-1.0, 0.0, result.duration, result.duration + 5]))
    np.testing.assert_allclose(many[0][0], q[0], atol=1e-12)
    np.testing.assert_allclose(many[0][-1], q[-1], atol=1e-9)
    np.testing.assert_allclose(many[1][[0, 3]], 0, atol=1e-12)
    np.testing.assert_allclose(many[2][[0, 3]], 0, atol=1e-12)


@pytest.mark.parametrize("rate", [100.0, 250.0, 1000.0 / 3])
def test_to_trajectory_samples_uniformly_from_rest_to_rest(rate):
    q = smooth_path(7)
    result = retime(q, limits3())
    traj = result.to_trajectory(rate)
    assert isinstance(traj, JointTrajectory) and traj.joint_names == ("a", "b", "c")
    np.testing.assert_allclose(np.diff(traj.t), 1 / rate, rtol=1e-9)
    assert traj.t[0] == 0 and result.duration <= traj.t[-1] < result.duration + 1 / rate
    np.testing.assert_allclose(traj.positions[[0, -1]], q[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(traj.velocities[[0, -1]], 0, atol=1e-9)
    np.testing.assert_allclose(traj.accelerations[[0, -1]], 0, atol=1e-9)
    pos, vel, acc = result.sample(traj.t[10])
    np.testing.assert_allclose(traj.positions[10], pos)
    np.testing.assert_allclose(traj.velocities[10], vel)
    with pytest.raises(InputError):
        result.to_trajectory(0)


def test_repeated_waypoints_are_a_pause_not_an_error():
    q = np.array([[0, 0, 0], [0.4, 0.1, -0.1], [0.4, 0.1, -0.1], [0.4, 0.1, -0.1], [1, 0.5, 0.2]])
    result = retime(q, limits3())
    assert len(result.path.points) == 3
    assert_within_limits(result, limits3(), q)
    same = retime(np.repeat(q[:1], 4, axis=0), limits3())
    assert same.duration == 0 and same.to_trajectory(100).positions.shape == (2, 3)


@pytest.mark.parametrize("step", [1e-13, 1e-16, 1e-20, 1e-200])
def test_a_move_below_the_standstill_is_a_standstill_at_the_first_waypoint(step):
    # a spline through points 1e-16 rad apart or closer is not finite: it crashed or gave nan
    q = np.zeros((3, 3))
    q[1:, 0] = step, step / 2
    result = retime(q, limits3())
    assert result.duration == 0
    np.testing.assert_array_equal(result.to_trajectory(100).positions, np.zeros((2, 3)))
    # just above it, the move is made
    q[1:, 0] = 2 * retimer_module.STANDSTILL, 2 * retimer_module.STANDSTILL
    assert retime(q, limits3()).to_trajectory(1000).positions[-1, 0] == pytest.approx(2e-12)


def test_nan_names_the_waypoint_and_joint():
    q = smooth_path(8)
    q[5, 1] = np.nan
    with pytest.raises(InputError, match=r"waypoint 5, joint 'b' is nan"):
        retime(q, limits3())


def test_waypoint_outside_the_limits_names_the_first_one_and_the_joint():
    q = smooth_path(9)
    q[7, 2] = 2.5
    q[9, 0] = -3.0
    with pytest.raises(InputError, match=r"waypoint 7 is outside the limits of joint 'c': 2.5 rad"):
        retime(q, limits3())


@pytest.mark.parametrize("bad", [[[0, 0, 0]], np.zeros((0, 3))])
def test_fewer_than_two_waypoints(bad):
    with pytest.raises(InputError, match="at least two waypoints"):
        retime(bad, limits3())


def test_wrong_shape_and_non_positive_limits():
    with pytest.raises(InputError, match=r"expected \(n, 3\)"):
        retime(np.zeros((4, 2)), limits3())
    with pytest.raises(InputError, match="jerk limit must be positive"):
        limits3(jerk=[30.0, 0.0, 50.0])
    limits = limits3()
    object.__setattr__(limits, "acceleration", np.array([3.0, -1.0, 5.0]))  # bypass validation
    with pytest.raises(InputError, match="joint 'b': acceleration limit must be positive"):
        retime(smooth_path(1), limits)


def test_path_spline_interpolates_is_c2_and_has_natural_ends():
    q = smooth_path(10, n=12)
    path = WaypointPath(q)
    np.testing.assert_allclose(path(path.knots), q, atol=1e-12)
    np.testing.assert_allclose(np.diff(path.knots), np.linalg.norm(np.diff(q, axis=0), axis=1))
    inner = path.knots[1:-1]
    for order in (1, 2):
        np.testing.assert_allclose(path(inner - 1e-9, order), path(inner + 1e-9, order), atol=1e-6)
    np.testing.assert_allclose(path(path.knots[[0, -1]], 2), 0, atol=1e-9)


def test_path_stops_where_the_spline_would_leave_the_limits():
    # joint 0 touches its upper limit at a waypoint and turns back: the spline
    # through it overshoots unless the motion stops there
    u = np.linspace(0, 1, 9)
    # a lopsided tent with its apex on the limit
    q = np.stack([1 - np.where(u < 0.5, 1.5, 0.4) * np.abs(u - 0.5), u], axis=1)
    lower, upper = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    free = WaypointPath(q)
    assert free(np.linspace(0, free.length, 5000))[:, 0].max() > 1 + 1e-4
    path = WaypointPath(q, lower, upper)
    assert 4 in path.stops
    dense = path(np.linspace(0, path.length, 20000))
    assert dense.max() <= 1 + 1e-9 and dense.min() >= -1 - 1e-9


def test_splitting_looks_at_each_piece_once_and_stops_where_splitting_from_scratch_does(
        monkeypatch):
    import stx.core.retiming.path as path_module

    # a zigzag of joint 0 with its apexes on both limits (each overshoots unless the
    # motion stops there), its slopes a little uneven: many stops
    rng = np.random.default_rng(3)
    u = np.linspace(0, 1, 401)
    tri = 2 * np.abs(((20 * u) % 2) - 1) - 1
    q = np.stack([tri * (1 - 0.05 * rng.random(401) * (np.abs(tri) < 1)), u], axis=1)
    lower, upper = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    calls = []
    real = path_module._split_point
    monkeypatch.setattr(path_module, "_split_point",
                        lambda *args: calls.append(args[4:]) or real(*args))
    path = WaypointPath(q, lower, upper)
    assert len(path.stops) > 15
    # every piece looked at once: the k - 1 final pieces and the splits' parents
    assert len(calls) == len(set(calls)) <= 2 * len(path.stops)
    # the reference: split the first piece that needs it, then start over
    stops = [0, len(path.points) - 1]
    while True:
        pieces = [(a, b) for a, b in zip(stops[:-1], stops[1:]) if b - a >= 2]
        split = next((x for a, b in pieces if (x := real(path.points, path.knots, lower, upper,
                                                           a, b)) is not None), None)
        if split is None:
            break
        stops = sorted(stops + [split])
    assert stops == path.stops.tolist()


def test_check_catches_a_motion_past_the_end_of_the_path_or_back_along_it():
    limits = JointLimits(["x"], [-1.0], [1.0], [2.0], [2.0], [10.0])
    path = WaypointPath(np.array([[0.0], [0.9]]))
    # at 1 rad/s for 1 s: 0.1 rad of path parameter beyond the end (positions clipped to 0.9)
    report = check_motion(path, PathTiming([0.0], [0.0], [1.0], [0.0], [0.0], 1.0), limits)
    # the first sample beyond the tolerance is named, as for every kind of violation
    assert report.violations == ["the motion goes 0.001 rad past an end of the path at t = 0.901 s"]
    assert report.max_deviation == pytest.approx(0.1)
    assert report.first_violation_s == pytest.approx(0.9 + 1e-3)  # the first sample beyond 1e-4
    exact = check_motion(path, PathTiming([0.0], [0.0], [0.9], [0.0], [0.0], 1.0), limits)
    assert exact.ok and exact.max_deviation == pytest.approx(0.0, abs=1e-12)
    back = check_motion(path, PathTiming([0.0], [0.5], [-1.0], [0.0], [0.0], 0.1), limits)
    assert back.violations == ["the motion moves back along the path by 0.001 rad at t = 0.001 s"]


def test_check_reports_each_kind_of_violation():
    limits = JointLimits(["x"], [-1.0], [1.0], [1.0], [2.0], [10.0])
    path = WaypointPath(np.array([[0.0], [0.9]]))
    # a jerk of 20 for 0.2 s: a = 4, v = 0.4 after it, then coast into the wall
    timing = PathTiming([0.0, 0.2], [0.0, 20 * 0.2 ** 3 / 6], [0.0, 0.4], [0.0, 4.0],
                        [20.0, -20.0], 0.4)
    report = check_motion(path, timing, limits)
    assert not report.ok
    kinds = " ".join(report.violations)
    assert "acceleration of joint 'x'" in kinds and "jerk of joint 'x'" in kinds
    assert report.fractions[2, 0] == pytest.approx(2.0)
    assert report.first_violation_s is not None


@pytest.mark.parametrize("block", [1, 7, 150, 10 ** 6])
def test_the_check_in_blocks_reports_what_the_whole_does(monkeypatch, block):
    """The check takes 1 kHz samples CHECK_BLOCK at a time (a 2 h motion took 2.6 GB at
    once): any block size gives the same report, violations and all."""
    import stx.core.retiming.check as check_module

    limits = JointLimits(["x"], [-1.0], [1.0], [1.0], [2.0], [10.0])
    path = WaypointPath(np.array([[0.0], [0.9]]))
    cases = [  # every kind of violation, each first met in a different block
        PathTiming([0.0, 0.2], [0.0, 20 * 0.2 ** 3 / 6], [0.0, 0.4], [0.0, 4.0], [20.0, -20.0], 0.4),
        PathTiming([0.0], [0.0], [1.0], [0.0], [0.0], 1.0),
        PathTiming([0.0], [0.5], [-1.0], [0.0], [0.0], 0.1),
        PathTiming([0.0, 0.3], [0.0, 0.3 * 0.1], [0.1, 0.1], [0.0, -2.0], [0.0, 0.0], 0.45),
    ]
    whole = [check_motion(path, timing, limits) for timing in cases]
    monkeypatch.setattr(check_module, "CHECK_BLOCK", block)
    for timing, expected in zip(cases, whole):
        report = check_module.check_motion(path, timing, limits)
        assert report.violations == expected.violations and report.violations
        np.testing.assert_array_equal(report.fractions, expected.fractions)
        assert report.max_deviation == expected.max_deviation
        assert report.first_violation_s == expected.first_violation_s
        np.testing.assert_array_equal(report.violation_s, expected.violation_s)
    # what the whole finds, by hand: 1 rad/s for 1 s runs 0.1 rad past the path's end
    assert whole[1].violations == ["the motion goes 0.001 rad past an end of the path at t = 0.901 s"]
    # the fourth moves forward 0.03 rad, then back: 0.1 t - t^2 after 0.3 s
    assert whole[3].violations[-1].startswith("the motion moves back along the path by")


def faster(function):
    """``function`` whose PathTiming runs twice as fast (same path, 8 times the jerk)."""
    def wrapped(*args, **kwargs):
        t = function(*args, **kwargs)
        return PathTiming(t.t0 / 2, t.s0, 2 * t.v0, 4 * t.a0, 8 * t.u, t.duration / 2)
    return wrapped


def test_the_fallback_stops_at_every_knot_within_the_limits(monkeypatch):
    q = smooth_path(11, n=12)
    monkeypatch.setattr(retimer_module, "track", faster(retimer_module.track))
    result = retime(q, limits3())  # every tracked attempt fails its check
    assert_within_limits(result, limits3(), q)
    assert result.stopped_pieces == 1 and retime(q, limits3(), check=False).stopped_pieces == 0
    assert result.slowed(0.5).stopped_pieces == 1
    _, pos, vel, _ = sample(result)
    for point in result.path.points:
        k = int(np.argmin(np.linalg.norm(pos - point, axis=1)))
        assert np.linalg.norm(vel[k]) < 0.05  # (nearly) at rest at each waypoint


def test_the_summaries_say_where_the_motion_stops_at_every_waypoint(monkeypatch, tmp_path):
    from stx.adapters.motoman import MotomanHP3JC
    from stx.cli.common import STOPPED_PIECES

    robot = MotomanHP3JC()
    src = tmp_path / "path.csv"
    q = 0.3 * smooth_path(12, n=10, dof=6)
    src.write_text(",".join(robot.joint_names) + "\n"
                   + "".join(",".join(repr(float(x)) for x in row) + "\n" for row in q))
    out = tmp_path / "out.csv"
    tracked = run("retime", src, "--robot", "motoman", "-o", out, "--json")
    assert json.loads(tracked.stdout)["stopped_pieces"] == 0
    assert STOPPED_PIECES[:20] not in run("retime", src, "--robot", "motoman", "-o", out).stdout
    monkeypatch.setattr(retimer_module, "track", faster(retimer_module.track))
    assert json.loads(run("retime", src, "--robot", "motoman", "-o", out,
                          "--json").stdout)["stopped_pieces"] == 1
    assert STOPPED_PIECES.format(n=1) in run("retime", src, "--robot", "motoman", "-o", out).stdout


def test_a_result_that_fails_its_check_is_an_error(monkeypatch):
    monkeypatch.setattr(retimer_module, "track", faster(retimer_module.track))
    monkeypatch.setattr(retimer_module, "stop_at_knots", faster(retimer_module.stop_at_knots))
    with pytest.raises(LimitError, match="failed its check") as info:
        retime(smooth_path(11), limits3())
    assert isinstance(info.value, StxError)
    # without the check the (wrong) motion comes back, and says what it uses
    result = retime(smooth_path(11), limits3(), check=False)
    assert isinstance(result, Retimed)
    assert max(f["acceleration"] for f in result.limit_fractions.values()) > 3


def test_progress_is_reported_up_to_the_end():
    seen = []
    retime(smooth_path(12), limits3(), progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] <= 1.0


def test_timing_pieces_join_continuously():
    q = smooth_path(13)
    result = retime(q, limits3())
    timing = result.timing
    t = timing.t0[1:]
    s_left = timing.state(t - 1e-9)
    s_right = timing.state(t)
    for left, right in zip(s_left[:3], s_right[:3]):
        np.testing.assert_allclose(left, right, atol=1e-6)
    assert H == 1e-3


@settings(derandomize=True, max_examples=12, deadline=None)
@given(st.integers(2, 14), st.integers(1, 4), st.integers(0, 2 ** 31 - 1),
       st.floats(0.02, 0.5), st.floats(0.5, 3.0), st.floats(2.0, 10.0), st.floats(5.0, 20.0))
def test_random_paths_and_limits(n, dof, seed, step, v, a_over_v, j_over_a):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(scale=step, size=(n, dof)), axis=0)
    span = np.abs(q).max(axis=0) + 0.05
    limits = JointLimits([f"q{i}" for i in range(dof)], -1.2 * span, 1.2 * span,
                         np.full(dof, v) * rng.uniform(0.5, 1.5, dof),
                         np.full(dof, v * a_over_v), np.full(dof, v * a_over_v * j_over_a))
    result = retime(q, limits)
    assert_within_limits(result, limits, q, result.path.stops)


def test_a_path_with_many_stops_is_gridded_as_finely_as_one_without():
    """GRID_POINTS over the whole path, each piece its share by length (at least
    MIN_PER_SEGMENT per spline segment), and the motion still within the limits."""
    rng = np.random.default_rng(0)
    u = np.linspace(0, 1, 150)
    q = np.clip(np.stack([np.sin(2 * np.pi * rng.uniform(1, 6) * u + rng.uniform(0, 6))
                          * rng.uniform(0.5, 1.3) for _ in range(3)], axis=1), -1, 1)
    limits = JointLimits(["a", "b", "c"], np.full(3, -1.0), np.full(3, 1.0), np.full(3, 2.0),
                         np.full(3, 8.0), np.full(3, 60.0))
    path = WaypointPath(q, limits.lower, limits.upper)
    pieces = list(zip(path.stops[:-1], path.stops[1:]))
    assert len(pieces) > 20
    grids = [retimer_module.piece_grid(path, a, b) for a, b in pieces]
    segments = len(path.knots) - 1
    total = sum(len(g) - 1 for g in grids)
    assert total <= retimer_module.GRID_POINTS + retimer_module.MIN_PER_SEGMENT * segments
    step = path.length / retimer_module.GRID_POINTS
    for (a, b), g in zip(pieces, grids):
        assert np.isin(path.knots[a:b + 1], g).all()        # every knot is a grid point
        widest = np.diff(path.knots[a:b + 1]).max() / retimer_module.MIN_PER_SEGMENT
        assert np.diff(g).max() <= max(step, widest) * (1 + 1e-9)
    result = retime(q, limits)
    assert_within_limits(result, limits, q, path.stops)


def test_stop_times_are_when_the_motion_rests_at_a_split_waypoint():
    # the spline through 0.9, 1.0, 0.2 would swing above the limit 1.0: the path stops at 1.0
    limits = JointLimits(["x"], [-1.0], [1.0], [1.0], [2.0], [10.0])
    result = retime(np.array([[0.0], [0.9], [1.0], [0.2]]), limits)
    assert result.path.stops.tolist() == [0, 2, 3]
    (t_stop,) = result.stop_times
    assert 0.0 < t_stop < result.duration
    s, v, a, _ = result.timing.state(np.array([t_stop]))
    assert s[0] == pytest.approx(result.path.knots[2], abs=1e-6)   # at the waypoint 1.0
    assert abs(v[0]) < 2e-3 * 1.0 and result.sample(t_stop)[0][0] == pytest.approx(1.0, abs=1e-6)
    assert retime(np.array([[0.0], [0.5], [0.6]]), limits).stop_times == []


@pytest.mark.parametrize("duration, offset", [(0.0, 0.0), (1e-4, 0.0), (0.0015, 0.0003),
                                              (2.5, 0.0), (3.7771, 12.3456)])
@pytest.mark.parametrize("block", [1, 7, 100_000])
def test_the_check_samples_a_motion_in_blocks_at_the_whole_s_instants(duration, offset, block):
    """0, every k/1000 - offset strictly inside (0, duration), and duration: in blocks
    made one at a time, the same instants whatever the block size."""
    from stx.core.retiming.check import sample_blocks

    blocks = list(sample_blocks(duration, 1000.0, offset, block))
    assert all(len(b) <= block + 2 for b in blocks)
    inner = [k / 1000.0 - offset for k in range(int((offset + duration) * 1000) + 2)
             if 0 < k / 1000.0 - offset < duration]
    expected = [0.0] + inner + [duration] if duration > 0 else [0.0]
    np.testing.assert_array_equal(np.concatenate(blocks), expected)
