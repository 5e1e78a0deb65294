"""Bounds of Baxter's trajectory files (the fuzzing run's cases): time, sample count,
the left arm's columns, and JSON that is not a JointTrajectory object."""

import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.controller import BaxterController
from stx.adapters.baxter.playback import HEADER
from stx.core import InputError, JointTrajectory

NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
RIGHT = [f"right_{j}" for j in BaxterRightArm.joint_names]


def playback(path, times, left=None, right=None):
    """A playback CSV with rows at ``times``; ``left``/``right`` (n, 7) default to neutral."""
    n = len(times)
    left = np.tile(NEUTRAL, (n, 1)) if left is None else np.asarray(left, dtype=float)
    right = np.tile(NEUTRAL, (n, 1)) if right is None else np.asarray(right, dtype=float)
    rows = [",".join([f"{t!r}"] + [repr(float(v)) for v in lq] + ["100.0"]
                     + [repr(float(v)) for v in rq] + ["100.0"])
            for t, lq, rq in zip(times, left, right)]
    path.write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    return path


def ros_json(path, stamps, positions=None):
    points = [{"positions": list(NEUTRAL) if positions is None else positions[k],
               "time_from_start": {"secs": s, "nsecs": ns}} for k, (s, ns) in enumerate(stamps)]
    path.write_text(json.dumps({"joint_names": RIGHT, "points": points}))
    return path


def received(bus) -> int:
    count = 0
    while bus.recv(timeout=0) is not None:
        count += 1
    return count


def stream(path, name):
    return run("stream", path, "--robot", "baxter", "--interface", "virtual", "--channel", name,
               "--no-realtime")


@pytest.mark.parametrize("times, line, shown", [
    ([0.0, 0.01, 1e308], 4, "time 1e+308 s"),
    ([0.0, 0.01, 86400.5], 4, "time 86400.5 s"),
    ([-1.0, 0.01, 0.02], 2, "time -1 s"),
])
def test_times_outside_a_day_from_zero_are_refused_at_their_line(tmp_path, channel, times, line,
                                                                 shown):
    f = playback(tmp_path / "t.csv", times)
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2, f"{f}:{line}: {shown}")
    assert_one_line_error(stream(f, channel[0]), 2, f"{f}:{line}: {shown}")
    assert received(channel[1]) == 0
    out = tmp_path / "T.JBI"
    assert_one_line_error(run("transfer", f, "--from", "baxter", "--to", "motoman", "-o", out),
                          2, f"{f}:{line}: {shown}")
    assert not out.exists()
    # the bounds themselves are allowed: from 0 s to exactly one day
    edge = playback(tmp_path / "day.csv", [0.0, 86400.0])
    assert run("verify", edge, "--to", "baxter").exit_code == 0


@pytest.mark.parametrize("joint, value", [
    ("e1", 1e308), ("e1", 2.7), ("e1", -0.5), ("s0", -1.75), ("w1", 2.2)])
def test_left_arm_beyond_its_limits_is_never_ok(tmp_path, channel, joint, value):
    """The playback script sends the left columns to the left arm: its limits apply
    (the right arm's ranges, not mirrored: e1 -0.5 is out, as on the right)."""
    left = np.tile(NEUTRAL, (3, 1))
    left[1, BaxterRightArm.joint_names.index(joint)] = value
    f = playback(tmp_path / "l.csv", [0.0, 5.0, 10.0], left=left)
    result = run("verify", f, "--to", "baxter")
    assert_one_line_error(result, 1, f"{f}:3: left_{joint} {value:.6g} rad is outside the left "
                                     "arm's limits")
    assert "OK" not in result.stdout
    assert_one_line_error(stream(f, channel[0]), 1, f"{f}:3: left_{joint}")
    assert received(channel[1]) == 0


def test_left_arm_within_its_limits_but_too_fast_is_refused(tmp_path, channel):
    left = np.tile(NEUTRAL, (4, 1))
    left[2:, 3] = 2.0           # left e1 from 0.75 to 2.0 rad in 10 ms: 125 rad/s
    ok_left = np.tile(NEUTRAL, (4, 1))
    ok_left[2:, 3] = 0.76       # 1 rad/s, below e1's 1.5
    assert run("verify", playback(tmp_path / "ok.csv", [0.0, 0.01, 0.02, 0.03], left=ok_left),
               "--to", "baxter").exit_code == 0
    f = playback(tmp_path / "fast.csv", [0.0, 0.01, 0.02, 0.03], left=left)
    assert_one_line_error(run("verify", f, "--to", "baxter"), 1,
                          f"{f}:4: left_e1 moves at 125 rad/s")
    assert_one_line_error(stream(f, channel[0]), 1, f"{f}:4: left_e1")
    assert received(channel[1]) == 0


def test_a_single_sample_is_not_a_trajectory(tmp_path, channel):
    f = playback(tmp_path / "one.csv", [0.0])
    message = f"{f}:2: a trajectory needs at least 2 samples"
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2, message)
    assert_one_line_error(stream(f, channel[0]), 2, message)
    assert received(channel[1]) == 0
    assert_one_line_error(run("transfer", f, "--from", "baxter", "--to", "motoman",
                              "-o", tmp_path / "O.JBI"), 2, message)
    js = ros_json(tmp_path / "one.json", [(0, 0)])
    assert_one_line_error(run("verify", js, "--to", "baxter"), 2,
                          f"{js}: a trajectory needs at least 2 points")
    # and stx does not write what it would not read back
    controller = BaxterController(BaxterRightArm())
    single = JointTrajectory([0.0], [NEUTRAL], BaxterRightArm.joint_names)
    longer = JointTrajectory([0.0, 86401.0], [NEUTRAL, NEUTRAL], BaxterRightArm.joint_names)
    for name in ("w.csv", "w.json"):
        with pytest.raises(InputError, match="at least 2 samples"):
            controller.write(single, tmp_path / name)
        with pytest.raises(InputError, match=r"lasts at most 86400 s \(one day\)"):
            controller.write(longer, tmp_path / name)
        assert not (tmp_path / name).exists()


@pytest.mark.parametrize("stamp, shown", [
    ((10 ** 400, 0), "time_from_start {secs: 1000000000"),
    ((86401, 0), "time_from_start {secs: 86401, nsecs: 0} is not whole secs in [0, 86400]"),
])
def test_json_times_beyond_a_day_are_refused_at_their_point(tmp_path, stamp, shown):
    stamps = [(0, 10_000_000 * k) for k in range(20)] + [stamp]
    f = ros_json(tmp_path / "t.json", stamps)
    result = run("verify", f, "--to", "baxter")
    assert_one_line_error(result, 2, f"{f}: frame 20: {shown}")
    assert len(result.stderr) < 400


def test_json_numbers_beyond_float_are_refused(tmp_path):
    positions = [list(NEUTRAL), list(NEUTRAL)]
    positions[1][3] = 10 ** 400
    f = ros_json(tmp_path / "p.json", [(0, 0), (1, 0)], positions)
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2,
                          f"{f}: frame 1: positions has 1000")


@pytest.mark.parametrize("text, got", [
    ("[1, 2, 3]", "an array"), ("null", "null"), ("\ufeff[1]", "an array"), ('"x"', "a string")])
def test_json_that_is_not_an_object_gets_the_json_readers_error(tmp_path, text, got):
    f = tmp_path / "x.json"
    f.write_text(text, encoding="utf-8")
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2,
                          f"{f}: expected a JSON object (ROS JointTrajectory) with joint_names "
                          f"and points, got {got}")


def test_json_nested_too_deeply_is_one_line(tmp_path):
    f = tmp_path / "deep.json"
    f.write_text('{"joint_names": ' + "[" * 100_000 + "]" * 100_000 + ', "points": []}')
    assert_one_line_error(run("verify", f, "--to", "baxter"), 2,
                          f"{f}: JSON nested too deeply to read")


def test_a_json_trajectory_with_a_bom_reads(tmp_path):
    f = ros_json(tmp_path / "plain.json", [(0, 0), (1, 0)],
                 [list(NEUTRAL), [0.1] + NEUTRAL[1:]])
    bom = tmp_path / "bom.json"
    bom.write_bytes(b"\xef\xbb\xbf" + f.read_bytes())
    traj = BaxterController(BaxterRightArm()).read(bom)
    np.testing.assert_array_equal(traj.t, [0.0, 1.0])
    np.testing.assert_array_equal(traj.positions[1], [0.1] + NEUTRAL[1:])


@pytest.mark.parametrize("value", [1e308, -2e3])
def test_a_right_arm_cell_that_is_no_angle_is_refused_at_its_line(tmp_path, channel, value):
    """Beyond 1000 rad a cell is a stray exponent, not a joint angle: refused at its line
    (verify --json used to print Infinity, which is no JSON, and leaked numpy warnings)."""
    right = np.tile(NEUTRAL, (3, 1))
    right[2, 3] = value
    f = playback(tmp_path / "r.csv", [0.0, 0.5, 1.0], right=right)
    message = f"{f}:4: right_e1: {value:.6g} is no joint angle (more than 1000 rad)"
    result = run("verify", f, "--to", "baxter", "--json")
    assert_one_line_error(result, 2, message)
    assert result.stdout == ""
    assert_one_line_error(stream(f, channel[0]), 2, message)
    assert received(channel[1]) == 0
