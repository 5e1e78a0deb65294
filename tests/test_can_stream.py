"""stx stream: CANopen-style setpoints over python-can's virtual bus (issue 7, requirement 4)."""

import json
import struct

import can
import numpy as np
import pytest

from baxter_paths import slow_trajectory
from clihelpers import assert_one_line_error, run
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.can_stream import (DEFAULT_COUNTS_PER_RADIAN, CanConfig, CycleDecoder,
                                            plan_stream)
from stx.adapters.baxter.controller import BaxterController
from stx.core import InputError, JointTrajectory, LimitError


def drain(bus) -> list:
    out = []
    while (msg := bus.recv(timeout=0)) is not None:
        out.append(msg)
    return out


@pytest.fixture(scope="module")
def trajectory():
    return slow_trajectory(n=150, duration=3.0)


@pytest.fixture
def playback(tmp_path, trajectory):
    return BaxterController(BaxterRightArm()).write(trajectory, tmp_path / "motion.csv")[0]


def expected_positions(trajectory, rate):
    t = np.arange(int(np.floor(trajectory.duration * rate + 1e-9)) + 1) / rate
    if trajectory.duration - t[-1] > 1e-9:
        t = np.append(t, trajectory.duration)
    return t, np.column_stack([np.interp(t, trajectory.t - trajectory.t[0], trajectory.positions[:, j])
                               for j in range(7)])


def test_stream_is_received_whole_and_in_order(channel, playback, trajectory):
    name, rx = channel
    result = run("stream", playback, "--interface", "virtual", "--channel", name, "--no-realtime", "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    frames = drain(rx)
    t, q = expected_positions(trajectory, 100.0)
    assert report["robot"] == "baxter" and report["cycles"] == len(t) == 301
    assert len(frames) == report["frames"] == len(t) * 8                 # no frame lost
    ids = [m.arbitration_id for m in frames]
    assert ids == [0x201, 0x202, 0x203, 0x204, 0x205, 0x206, 0x207, 0x080] * len(t)
    assert all(len(m.data) == 4 for m in frames if m.arbitration_id != 0x080)
    assert all(len(m.data) == 0 and not m.is_extended_id for m in frames if m.arbitration_id == 0x080)
    counts = np.array([struct.unpack("<i", bytes(m.data))[0] for m in frames
                       if m.arbitration_id != 0x080]).reshape(-1, 7)
    assert np.abs(counts - q * DEFAULT_COUNTS_PER_RADIAN).max() <= 1.0  # within one count
    decoder = CycleDecoder(CanConfig.defaults(BaxterRightArm()))
    for m in frames:
        decoder.add(m)
    np.testing.assert_allclose(decoder.positions(), q, atol=1 / DEFAULT_COUNTS_PER_RADIAN)


def test_rate_and_config_are_honoured(tmp_path, channel, playback, trajectory):
    name, rx = channel
    config = tmp_path / "can.json"
    config.write_text(json.dumps({"motoman": {"rate_hz": 10},
                                  "baxter": {"node_ids": [11, 12, 13, 14, 15, 16, 17],
                                             "counts_per_radian": {"w2": 1000.0}, "rate_hz": 25}}))
    result = run("stream", playback, "--interface", "virtual", "--channel", name, "--no-realtime",
                 "--can-config", config, "--rate", 40, "--robot", "baxter", "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["config"]["rate_hz"] == 40 and report["config"]["joints"]["w2"]["node_id"] == 17
    frames = drain(rx)
    t, q = expected_positions(trajectory, 40.0)
    assert len(frames) == 8 * len(t) == 8 * 121
    assert [m.arbitration_id for m in frames[:8]] == [0x200 + k for k in range(11, 18)] + [0x080]
    cfg = CanConfig.load(config, BaxterRightArm())
    assert cfg.rate_hz == 25 and cfg.counts_per_radian[6] == 1000.0
    decoder = CycleDecoder(cfg)
    for m in frames:
        decoder.add(m)
    cpr = np.array(cfg.counts_per_radian)
    assert (np.abs(decoder.positions() - q) * cpr <= 1.0).all()   # within one count per joint


def test_realtime_pacing_takes_the_motion_time(channel, tmp_path):
    name, rx = channel
    traj = slow_trajectory(n=21, duration=0.2)
    f = BaxterController(BaxterRightArm()).write(traj, tmp_path / "short.csv")[0]
    result = run("stream", f, "--interface", "virtual", "--channel", name, "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    # the last cycle waits for its time (0.2 s after the first): it cannot finish early
    assert report["cycles"] == 21 and report["seconds"] >= 0.2
    assert sum(m.arbitration_id == 0x080 for m in drain(rx)) == 21


def test_a_trajectory_beyond_the_limits_is_not_streamed(tmp_path, channel):
    name, rx = channel
    arm = BaxterRightArm()
    f = tmp_path / "fast.csv"
    q = np.tile(arm.home, (3, 1))
    q[2, 3] += 0.5    # e1 0.5 rad in 10 ms: 50 rad/s
    lines = ["time,left_s0,left_s1,left_e0,left_e1,left_w0,left_w1,left_w2,left_gripper,"
             "right_s0,right_s1,right_e0,right_e1,right_w0,right_w1,right_w2,right_gripper"]
    for k, row in enumerate(q):
        lines.append(",".join([f"{k * 0.01:.6f}"] + [repr(float(v)) for v in arm.home] + ["100.0"]
                              + [repr(float(v)) for v in row] + ["100.0"]))
    f.write_text("\n".join(lines) + "\n")
    result = run("stream", f, "--interface", "virtual", "--channel", name, "--no-realtime")
    assert_one_line_error(result, 1, "refusing to stream the trajectory")
    assert "joint e1 velocity" in result.stderr
    assert drain(rx) == []
    with pytest.raises(LimitError):
        plan_stream(JointTrajectory([0.0, 1.0], [arm.home, arm.home + [0, 0, 0, 5.0, 0, 0, 0]],
                                    arm.joint_names), arm, CanConfig.defaults(arm))


def test_a_missing_interface_is_one_line(playback):
    result = run("stream", playback, "--interface", "no-such-interface", "--channel", "can0",
                 "--no-realtime")
    assert_one_line_error(result, 2, "cannot open CAN interface 'no-such-interface' channel 'can0'")


@pytest.mark.parametrize("config, message", [
    ({"node_ids": [1, 1, 2, 3, 4, 5, 6]}, "node ids must be distinct"),
    ({"node_ids": [0, 1, 2, 3, 4, 5, 6]}, "node id must be an integer 1..127"),
    ({"counts_per_radian": -5}, "counts_per_radian must be a positive number"),
    ({"counts_per_radian": {"elbow": 5}}, "no joint 'elbow'"),
    ({"cycle": 0.01}, "unknown CAN config key 'cycle'"),
    ({"rate_hz": 0}, "rate must be a positive number"),
    ({"rpdo_base": "x"}, "rpdo_base must be an 11-bit COB-ID, got 'x'"),
    ({"motoman": {"rate_hz": 50}}, "has settings for 'motoman', none for 'baxter'"),
    ({"rpdo_base": None}, "rpdo_base must be an 11-bit COB-ID"),
])
def test_bad_can_configs_are_input_errors(tmp_path, playback, config, message):
    f = tmp_path / "can.json"
    f.write_text(json.dumps(config))
    with pytest.raises(InputError, match=message):
        CanConfig.load(f, BaxterRightArm())
    result = run("stream", playback, "--interface", "virtual", "--channel", "unused",
                 "--can-config", f, "--no-realtime")
    assert_one_line_error(result, 2, message)


def test_decoder_refuses_an_incomplete_cycle():
    config = CanConfig.defaults(BaxterRightArm())
    decoder = CycleDecoder(config)
    decoder.add(can.Message(arbitration_id=0x201, data=struct.pack("<i", 5), is_extended_id=False))
    with pytest.raises(InputError, match="cycle 0: SYNC before the RPDOs of s1, e0"):
        decoder.add(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))


def test_a_file_no_controller_reads_is_refused(tmp_path):
    f = tmp_path / "x.csv"
    f.write_text("a,b\n1,2\n")
    result = run("stream", f, "--interface", "virtual", "--channel", "unused", "--no-realtime")
    assert_one_line_error(result, 2, "no robot's controller reads this file")


def test_a_trajectory_that_leaves_the_cell_is_not_streamed(channel, playback, trajectory):
    name, rx = channel
    arm = BaxterRightArm()
    # the farthest any joint or the tool gets along x, and which, by FK
    x = arm.fk_all(trajectory.positions)[..., 0, 3]                    # (n, 8)
    farthest = [*arm.joint_names, "tool point"][np.unravel_index(np.argmax(x), x.shape)[1]]
    cell = f"x<={x.max() - 0.005:.6f}"  # 5 mm beyond the box
    result = run("stream", playback, "--interface", "virtual", "--channel", name, "--no-realtime",
                 "--cell", cell)
    assert_one_line_error(result, 1, "refusing to stream the trajectory: sample ")
    point = farthest if farthest == "tool point" else f"joint {farthest}"
    assert f"takes baxter's {point} 5.0 mm out of the cell" in result.stderr
    assert drain(rx) == []
    inside = run("stream", playback, "--interface", "virtual", "--channel", name, "--no-realtime",
                 "--cell", f"x<={x.max() + 0.005:.6f}", "--json")
    assert inside.exit_code == 0, inside.stderr
    assert len(drain(rx)) > 0
