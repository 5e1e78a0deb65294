"""Retiming a demonstration: thinning dense frames, following the frames' own timing."""

import numpy as np
import pytest

from retimecheck import assert_within_limits, distance_to_polyline, reference_polyline, sample
from stx.core import InputError, JointLimits, JointTrajectory
from stx.core.retiming import retime
from stx.core.retiming.demonstration import retime_demonstration
from stx.core.retiming.thin import thin_waypoints


def limits3(velocity=(1.0, 1.5, 2.0)):
    return JointLimits(["a", "b", "c"], [-2, -2, -2], [2, 2, 2], list(velocity),
                       [3.0, 4.0, 5.0], [30.0, 40.0, 50.0])


def dense_curve(n=2000):
    """A smooth 3-joint curve sampled densely (n, 3), radians."""
    u = np.linspace(0.0, 1.0, n)
    return np.stack([1.2 * np.sin(2 * np.pi * u), 0.8 * np.cos(3 * np.pi * u) - 0.3,
                     0.5 * u ** 2], axis=1)


def constant_speed_times(q, speed):
    """Time stamps (n,) that move along the polyline through q at ``speed`` rad/s."""
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    return chord / speed


# -- thinning ------------------------------------------------------------------------------
@pytest.mark.parametrize("tolerance", [1e-3, 1e-4])
def test_thinning_keeps_few_waypoints_and_every_frame_near_the_path(tolerance):
    q = dense_curve()
    keep = thin_waypoints(q, tolerance)
    assert keep[0] == 0 and keep[-1] == len(q) - 1 and np.all(np.diff(keep) > 0)
    assert len(keep) < 0.1 * len(q)
    # independent: the natural chord-length spline through the kept points,
    # sampled densely by the test's own scipy spline, passes every frame
    path = reference_polyline(q[keep], [0, len(keep) - 1])
    assert distance_to_polyline(q, path).max() <= tolerance


def test_thinning_keeps_a_sharp_corner():
    leg = np.linspace(0.0, 1.0, 500)[:, None]
    q = np.vstack([leg * [1.0, 0.0, 0.0], [1.0, 0.0, 0.0] + leg[1:] * [0.0, 1.0, 0.0]])
    keep = thin_waypoints(q, 1e-4)
    assert 499 in keep  # the corner
    path = reference_polyline(q[keep], [0, len(keep) - 1])
    assert distance_to_polyline(q, path).max() <= 1e-4


def test_a_looser_tolerance_keeps_fewer_waypoints():
    q = dense_curve()
    counts = [len(thin_waypoints(q, tol)) for tol in (1e-5, 1e-4, 1e-3, 1e-2)]
    assert counts == sorted(counts, reverse=True) and counts[0] > counts[-1]


def test_thinning_rejects_a_non_positive_tolerance():
    with pytest.raises(ValueError, match="tolerance must be positive"):
        thin_waypoints(dense_curve(10), 0.0)


# -- the frames' timing --------------------------------------------------------------------
def test_a_slow_demonstration_keeps_its_pace():
    """Far inside the limits, the motion moves along the path at the frames'
    speed: never faster, and only the start and stop ramps make it longer."""
    q = dense_curve(400)
    speed = 0.2  # rad/s along the path; the limits allow about 1 rad/s
    times = constant_speed_times(q, speed)
    limits = limits3()
    result = retime(q, limits, times=times)
    assert_within_limits(result, limits, q)
    t, _, v, _ = sample(result)
    path_speed = np.linalg.norm(v, axis=1)
    assert path_speed.max() <= speed * 1.02  # |q'(s)| of the chord-length spline is ~1
    assert times[-1] <= result.duration <= times[-1] + 1.0
    fast = retime(q, limits)
    assert fast.duration < 0.5 * result.duration


def test_a_fast_demonstration_is_slowed_to_the_limits():
    q = dense_curve(400)
    limits = limits3()
    result = retime(q, limits, times=constant_speed_times(q, 20.0))
    assert_within_limits(result, limits, q)
    unpaced = retime(q, limits)
    assert result.duration == pytest.approx(unpaced.duration, rel=0.01)


def test_times_must_match_and_increase():
    q = dense_curve(50)
    with pytest.raises(InputError, match=r"expected \(50,\)"):
        retime(q, limits3(), times=np.arange(49.0))
    t = np.arange(50.0)
    t[10] = t[9]
    with pytest.raises(InputError, match="times must increase: time 10"):
        retime(q, limits3(), times=t)


def test_retime_demonstration_thins_follows_and_reports():
    q = dense_curve(1200)
    times = constant_speed_times(q, 0.3)
    limits = limits3()
    result, notes = retime_demonstration(JointTrajectory(times, q, limits.joint_names), limits)
    assert notes["waypoints"] < 120
    assert notes["time_scale"] == pytest.approx(result.duration / times[-1])
    assert 1.0 <= notes["time_scale"] <= 1.0 + 1.0 / times[-1]
    _, positions, _, _ = sample(result)
    # within the thinning tolerance and the retimer's own deviation of every frame's path
    dense = reference_polyline(q, [0, len(q) - 1])
    assert distance_to_polyline(positions, dense).max() <= 1e-3 + 1e-3


def test_the_pace_holds_on_a_straight_line_too():
    """A straight piece may be one rest-to-rest trajectory: it keeps the pace as well."""
    u = np.linspace(0.0, 1.0, 201)
    q = np.outer(u, [0.6, -0.4, 0.3]) - [0.3, -0.2, 0.1]
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    half = chord[100]
    speed = np.where(chord <= half, 0.1, 0.3)  # slow, then three times as fast
    times = np.concatenate([[0.0], np.cumsum(np.diff(chord) / speed[1:])])
    limits = limits3()
    result = retime(q, limits, times=times)
    assert_within_limits(result, limits, q)
    _, positions, v, _ = sample(result)
    travelled = np.linalg.norm(positions - q[0], axis=1)
    pace = np.concatenate([[0.1], speed[1:]])  # per waypoint: the speed of the step into it
    # the pace is linear between waypoints: allow its rise across the step
    # and the 1 % the retimer allows
    allowed = np.interp(travelled + chord[1], chord, pace) * 1.011
    assert (np.linalg.norm(v, axis=1) <= allowed).all()
    assert result.duration >= times[-1] - 1e-6


def test_a_repair_slows_the_profile_near_every_violation_and_nowhere_else():
    import stx.core.retiming.retimer as retimer

    s = np.linspace(0.0, 10.0, 1001)
    x = np.full(len(s), 4.0)                       # sdot = 2 rad/s everywhere
    cap = retimer._repair_cap(s, x, None, np.array([2.0037, 2.0137, 7.0051]))
    width = retimer.REPAIR_TIME * 2.0 + 4 * 0.01
    near = (np.abs(s - 2.0037) <= width) | (np.abs(s - 2.0137) <= width) | (np.abs(s - 7.0051) <= width)
    assert np.allclose(cap[near], retimer.REPAIR_FACTOR * 4.0)
    assert np.isinf(cap[~near]).all() and (~near).sum() > 500


# -- a long, fast demonstration: the boxer of 13_17 on the HP3JC ---------------------------
@pytest.fixture(scope="module")
def boxer_joints(shared_data, tmp_path_factory):
    """13_17's hand path (direct, no dictionary) registered to the HP3JC, fitted into
    its workspace (61 frames are a little beyond its reach) and solved with the free
    orientation policy: a JointTrajectory (4,840 frames at 120 Hz)."""
    from stx.plugins.transfer import Transfer

    transfer = Transfer(store=tmp_path_factory.mktemp("stx_home"))
    cmu = shared_data / "cmu"
    rec = transfer.load(cmu / "13_17.amc", asf=cmu / "13.asf")
    human, motoman = transfer.registry.platform("human"), transfer.registry.platform("motoman")
    source2robot, _ = transfer.chain(human, motoman)
    controller = transfer.registry.controller(motoman)
    source2robot, _ = controller.fit_workspace(rec.path, source2robot, "free")
    joints, _ = controller.ik(rec.path.transformed(source2robot, "motoman"), orientation="free")
    return joints, motoman.limits


def test_a_fast_demonstration_is_slowed_without_ever_moving_back_along_the_path(boxer_joints):
    joints, limits = boxer_joints
    retimed, notes = retime_demonstration(joints, limits)
    t = np.arange(0.0, retimed.duration, 1e-3)
    s = retimed.timing.state(t)[0]
    assert np.all(np.diff(s) >= -1e-12), "the motion retraces its path"
    assert retimed.timing.v0.min() >= 0.0
    assert retimed.report.ok
    # the punches need 20-50 times the HP3JC's acceleration: the job is several times
    # slower than the boxer (5.90 times); a retimer that braked into stops it could not
    # unwind (moving back along the path) and was then repaired by slowing down took 6.66
    assert 2.0 < notes["time_scale"] < 6.2


def test_joints_are_matched_to_their_limits_by_name_not_by_column():
    """Frames of joints (c, b, a) with limits of (a, b, c): each joint keeps its own
    limits (the columns were taken by position: a joint moved at another's speed)."""
    from stx.core.errors import ValidationError

    q = dense_curve(600)
    times = constant_speed_times(q, 5.0)      # fast: the limits bind
    limits = limits3(velocity=(0.2, 1.5, 2.0))
    in_order, _ = retime_demonstration(JointTrajectory(times, q, ["a", "b", "c"]), limits)
    reversed_, _ = retime_demonstration(JointTrajectory(times, q[:, ::-1], ["c", "b", "a"]),
                                        limits)
    assert reversed_.duration == in_order.duration
    _, positions, velocities, _ = sample(reversed_)
    assert np.abs(velocities[:, 0]).max() <= 0.2 * (1 + 1e-9)   # joint a, the slow one
    with pytest.raises(ValidationError, match=r"trajectory joints \['x', 'y', 'z'\] are not "
                                              r"the limits' joints \['a', 'b', 'c'\]"):
        retime_demonstration(JointTrajectory(times, q, ["x", "y", "z"]), limits)
