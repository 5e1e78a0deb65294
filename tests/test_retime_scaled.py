"""The longest motion retime makes (LONGEST_MOTION), and retiming at a speed scale
(retime_scaled, and ``stx retime --speed-scale``) the way the transfer does it."""

import csv
import json
import re

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run
from retimecheck import assert_within_limits
from stx.adapters.motoman import MotomanHP3JC
from stx.core import JointLimits, LimitError
from stx.core.retiming import retime, retime_scaled
from stx.core.retiming.check import check_motion
from stx.core.retiming.retimer import LONGEST_MOTION
from stx.core.retiming.scaled import SLOWED_BEYOND

#: The brief's three waypoints (rad).
CORNER = np.array([[0.0, 0.0, 0.0], [0.5, 0.2, 0.1], [1.0, 0.4, 0.0]])


def limits3(factor=1.0):
    """Three joints, every limit but position's scaled by ``factor``."""
    return JointLimits(("a", "b", "c"), lower=np.full(3, -2.0), upper=np.full(3, 2.0),
                       velocity=np.full(3, 1.0 * factor), acceleration=np.full(3, 2.0 * factor),
                       jerk=np.full(3, 10.0 * factor))


def wave(n=12, dof=3, amplitude=1.2):
    """A smooth path of ``n`` waypoints (n, dof), rad, within +-amplitude."""
    u = np.linspace(0.0, 1.0, n)[:, None]
    k = np.arange(1, dof + 1)
    return amplitude * np.sin(2 * np.pi * u * (0.6 + 0.3 * k) + k)


def test_a_motion_too_long_to_track_is_refused_before_the_control_loop_runs():
    # at 1e-6 the control loop would track some 280 h of motion (a day of compute,
    # gigabytes): a test that gets past this line was refused before it
    with pytest.raises(LimitError) as refused:
        retime(CORNER, limits3(1e-6))
    message = str(refused.value)
    assert "\n" not in message
    estimate = float(re.search(r"would last about (\d+) s", message)[1])
    # joint a travels 1 rad at 1e-6 rad/s at most: nothing within the limits is shorter
    assert 1e6 <= estimate <= 1.1e6
    assert f"over the {LONGEST_MOTION:.0f} s" in message
    assert "velocity down to 1e-06 rad/s, joint 'a'" in message
    assert "--limits file in the wrong units" in message and "--speed-scale" in message


def test_a_motion_just_under_the_longest_retimes():
    """A straight move of 1 rad at v = a takes 1/v + 1 s at the fastest: just under the
    cap it is retimed, just over it refused."""
    q = np.array([[0.0, 0.0], [1.0, 0.5]])

    def limits(fastest):
        v = 1.0 / (fastest - 1.0)
        return JointLimits(("a", "b"), lower=[-2, -2], upper=[2, 2], velocity=[v, v],
                           acceleration=[v, v], jerk=[10 * v, 10 * v])

    # unchecked: the 1 kHz check of 2 h (3.6 s) is not what is tested here
    result = retime(q, limits(0.99 * LONGEST_MOTION), check=False)
    assert 0.99 * LONGEST_MOTION <= result.duration <= LONGEST_MOTION
    with pytest.raises(LimitError) as refused:
        retime(q, limits(1.01 * LONGEST_MOTION))
    estimate = float(re.search(r"would last about (\d+) s", str(refused.value))[1])
    assert 1.01 * LONGEST_MOTION <= estimate <= 1.02 * LONGEST_MOTION


def test_a_short_scaled_motion_is_retimed_within_the_scaled_limits():
    q, limits, f = wave(), limits3(), 0.5
    scaled = limits.scaled(f)
    fast = retime(q, limits)
    result = retime_scaled(q, limits, f)
    assert fast.duration / f < SLOWED_BEYOND
    np.testing.assert_array_equal(result.limits.velocity, scaled.velocity)
    assert check_motion(result.path, result.timing, scaled).ok
    assert_within_limits(result, scaled, q)
    # the scaled limits' time-optimal motion is the full-speed one's over f; the control
    # loop's 6 ms cycles make each a little slower than that, the fast one relatively more
    # (measured: within 0.2 % on these paths, 15 % on a 2 s paced path at 0.25)
    assert result.duration >= fast.duration / f * (1 - 0.01)
    assert result.duration == retime(q, scaled).duration


def test_a_long_scaled_motion_is_the_full_speed_one_slowed_down():
    q, limits, f = wave(), limits3(), 0.01
    scaled = limits.scaled(f)
    fast = retime(q, limits)
    assert fast.duration / f > SLOWED_BEYOND  # the default decides here
    result = retime_scaled(q, limits, f)
    assert result.duration == pytest.approx(fast.duration / f, rel=1e-12)
    np.testing.assert_array_equal(result.limits.acceleration, scaled.acceleration)
    assert result.report.ok and check_motion(result.path, result.timing, scaled).ok
    t = np.linspace(0.0, fast.duration, 97)
    (q0, v0, a0), (q1, v1, a1) = fast.sample(t), result.sample(t / f)
    np.testing.assert_allclose(q1, q0, atol=1e-12)
    np.testing.assert_allclose(v1, v0 * f, atol=1e-12)
    np.testing.assert_allclose(a1, a0 * f * f, atol=1e-12)


def test_a_slowed_motion_over_the_longest_is_refused(monkeypatch):
    """At 1 % of the robot's speed a 2 h motion would last 200 h: checked at 1 kHz and
    sampled at the controller's rate, tens of gigabytes. Refused in one line, before
    the retiming where each joint's travel at its speed limit already says so."""
    import stx.core.retiming.scaled as scaled

    q, limits, f = wave(), limits3(), 0.01
    at_least = float(np.max(np.abs(np.diff(q, axis=0)).sum(axis=0) / limits.velocity)) / f
    slowed = retime(q, limits).duration / f
    assert at_least < slowed
    calls = []
    monkeypatch.setattr(scaled, "retime", lambda *a, **k: calls.append(1) or retime(*a, **k))
    monkeypatch.setattr(scaled, "LONGEST_SLOWED", 0.9 * at_least)
    with pytest.raises(LimitError) as caught:
        retime_scaled(q, limits, f)
    assert calls == []                                   # before any retiming
    assert str(caught.value) == (f"at speed scale 0.01 the motion would last at least "
                                 f"{at_least / 3600:.1f} h, over the "
                                 f"{0.9 * at_least / 3600:g} h stx retimes a slowed motion to; "
                                 "raise the speed scale or split the path")
    monkeypatch.setattr(scaled, "LONGEST_SLOWED", (at_least + slowed) / 2)
    with pytest.raises(LimitError, match=rf"would last {slowed / 3600:.1f} h, over the"):
        retime_scaled(q, limits, f)
    monkeypatch.setattr(scaled, "LONGEST_SLOWED", 1.01 * slowed)
    assert retime_scaled(q, limits, f).duration == pytest.approx(slowed, rel=1e-12)


def test_waypoint_times_are_followed_on_the_scaled_clock():
    """Waypoints timed slower than the scaled limits allow: the motion follows their 40 s
    (no faster, to within 1 %; starting and stopping add a little) either way."""
    q, limits, f = wave(30), limits3(), 0.5
    times = np.linspace(0.0, 40.0, 30)
    direct = retime_scaled(q, limits, f, times=times, slowed_beyond=np.inf)
    assert direct.duration == retime(q, limits.scaled(f), times=times).duration
    slowed = retime_scaled(q, limits, f, times=times, slowed_beyond=0.0)
    assert slowed.duration == pytest.approx(retime(q, limits, times=times * f).duration / f,
                                            rel=1e-12)
    for result in (direct, slowed):
        assert 0.99 * 40.0 <= result.duration <= 1.05 * 40.0
        assert result.report.ok


def motoman_waypoints(n=40):
    """Waypoints (n, 6), rad, swinging the HP3JC's joints back and forth: 37 s at full
    speed (n = 40)."""
    u = np.linspace(0.0, 1.0, n)[:, None]
    swing = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)[:, None]
    middle = np.array([0.0, 0.9, 0.5, 0.0, 0.0, 0.0])
    return middle + swing * np.array([1.2, 1.0, 1.5, 2.0, 1.5, 3.0]) * (0.6 + 0.4 * u)


def test_stx_retime_speed_scale_keeps_the_samples_within_the_scaled_limits(tmp_path):
    robot, f = MotomanHP3JC(), 0.05
    q = motoman_waypoints()
    src = tmp_path / "path.csv"
    src.write_text(",".join(robot.joint_names) + "\n"
                   + "".join(",".join(repr(float(x)) for x in row) + "\n" for row in q))
    out = tmp_path / "out.csv"
    result = run("retime", src, "--robot", "motoman", "--speed-scale", f, "-o", out, "--json")
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    expected = retime_scaled(q, robot.limits, f)
    assert data["duration"] == expected.duration
    assert expected.duration > SLOWED_BEYOND  # the full-speed motion slowed down
    with open(out, newline="") as file:
        rows = list(csv.reader(file))
    assert rows[0] == ["t", *robot.joint_names]
    table = np.array(rows[1:], dtype=float)
    t, positions = table[:, 0], table[:, 1:]
    assert t[-1] == pytest.approx(expected.duration, abs=1 / robot.controller_rate)
    scaled = robot.limits.scaled(f)
    # A chord's speed is the mean velocity over its 10 ms, a second difference over dt^2 a
    # weighted mean of the acceleration over 20 ms: neither exceeds the motion's largest,
    # which the 1 kHz check holds within 1e-6 of the limit. The CSV rounds positions to
    # 1e-12 rad: at most 1e-10 rad/s over a chord, 2e-8 rad/s^2 over a second difference.
    dt = np.diff(t)[:, None]
    speed = np.abs(np.diff(positions, axis=0)) / dt
    assert (speed <= scaled.velocity * (1 + 1e-6) + 1e-10).all()
    acceleration = np.abs(np.diff(positions, 2, axis=0)) / (dt[1:] * dt[:-1])
    assert (acceleration <= scaled.acceleration * (1 + 1e-6) + 2e-8).all()
    assert (speed.max(axis=0) / scaled.velocity).max() > 0.9  # the scaled limits bind


def test_stx_retime_refuses_a_motion_too_long_in_one_line(tmp_path):
    robot = MotomanHP3JC()
    src = tmp_path / "path.csv"
    src.write_text(",".join(robot.joint_names) + "\n" + "".join(
        ",".join(repr(float(x)) for x in row) + "\n" for row in motoman_waypoints()))
    slow = tmp_path / "limits.json"  # mrad/s where rad/s were meant
    slow.write_text(json.dumps({name: {"velocity": 0.01} for name in robot.joint_names}))
    out = tmp_path / "out.csv"
    result = run("retime", src, "--robot", "motoman", "--limits", slow, "-o", out)
    assert_one_line_error(result, 1, "velocity down to 0.01 rad/s")
    assert "--limits file in the wrong units" in result.stderr and not out.exists()
