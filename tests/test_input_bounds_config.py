"""Bounds of the files and options ``stx retime`` and ``stx stream`` take (the fuzzing
run's cases): limits JSON, CAN config JSON, waypoint CSV cells, --rate, --speed-scale."""

import csv
import json

import can
import numpy as np
import pytest

from clihelpers import assert_one_line_error, run, run_json
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter import can_stream
from stx.adapters.baxter.can_stream import CanConfig
from stx.adapters.baxter.controller import BaxterController
from stx.core import InputError, JointTrajectory, ValidationError
from stx.plugins.registry import load_registry

NAMES = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]
NEUTRAL = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])


@pytest.fixture
def waypoints(tmp_path):
    """Three waypoints about Baxter's neutral pose."""
    q = NEUTRAL + np.outer([0.0, 0.2, 0.4], [1, 0.5, 0.5, 0.5, 1, 0.5, 1])
    f = tmp_path / "wp.csv"
    rows = [",".join(repr(float(v)) for v in r) for r in q]
    f.write_text("\n".join([",".join(NAMES)] + rows) + "\n")
    return f


@pytest.fixture
def motion(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    q = NEUTRAL + 0.2 * np.sin(np.pi * t)[:, None] * np.ones(7)
    traj = JointTrajectory(t, q, NAMES)
    return BaxterController(BaxterRightArm()).write(traj, tmp_path / "m.csv")[0]


def frames(bus) -> list:
    out = []
    while (msg := bus.recv(timeout=0)) is not None:
        out.append(msg)
    return out


def stream(path, name, *options):
    return run("stream", path, "--interface", "virtual", "--channel", name, "--no-realtime",
               *options)


@pytest.mark.parametrize("spec, shown", [
    ({"s0": {"velocity": 1e-300}}, "joint 's0': velocity 1e-300 rad/s is outside [0.01, 100]"),
    ({"s0": {"velocity": 1e308}}, "joint 's0': velocity 1e+308 rad/s is outside [0.01, 100] rad/s"),
    ({"w1": {"velocity": 150}}, "joint 'w1': velocity 150 rad/s is outside"),
    ({"e1": {"acceleration": 1e-3}}, "joint 'e1': acceleration 0.001 rad/s^2 is outside "
                                     "[0.01, 10000] rad/s^2"),
    ({"w2": {"jerk": 1e7}}, "joint 'w2': jerk 10000000 rad/s^3 is outside [0.01, 1e+06] rad/s^3"),
    # not rounded to look like the bound it exceeds
    ({"w2": {"jerk": 1000001}}, "joint 'w2': jerk 1000001 rad/s^3 is outside [0.01, 1e+06]"),
])
def test_limits_outside_the_plausible_range_name_file_joint_and_value(tmp_path, waypoints, spec,
                                                                      shown):
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps(spec))
    out = tmp_path / "o.csv"
    result = run("retime", waypoints, "--robot", "baxter", "--limits", limits, "-o", out)
    assert_one_line_error(result, 2, f"{limits}: {shown}")
    assert not out.exists()


def test_limits_beyond_float_are_refused_and_the_top_of_the_range_retimes(tmp_path, waypoints):
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps({j: {"velocity": 100, "acceleration": 1e4, "jerk": 1e6}
                                  for j in NAMES}))
    huge = tmp_path / "huge.json"
    huge.write_text('{"s0": {"velocity": 1' + "0" * 400 + "}}")
    assert_one_line_error(run("retime", waypoints, "--robot", "baxter", "--limits", huge,
                              "-o", tmp_path / "h.csv"), 2, f"{huge}: joint 's0': velocity")
    result = run("retime", waypoints, "--robot", "baxter", "--limits", limits,
                 "-o", tmp_path / "o.csv")
    assert result.exit_code == 0 and "Warning" not in result.stderr


@pytest.mark.parametrize("option", ["--limits", "--can-config"])
def test_json_files_that_do_not_load_are_one_line_naming_the_file(tmp_path, waypoints, motion,
                                                                  option):
    def use(f):
        if option == "--limits":
            return run("retime", waypoints, "--robot", "baxter", "--limits", f,
                       "-o", tmp_path / "o.csv")
        return stream(motion, "unused", "--can-config", f)

    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    assert_one_line_error(use(deep), 2, f"{deep}: JSON nested too deeply to read")
    binary = tmp_path / "binary.json"
    binary.write_bytes(b'{"s0": {"velocity": 1.0}}' + b"\xff\xfe")
    assert_one_line_error(use(binary), 2, f"{binary}: not a text file (invalid start byte")
    broken = tmp_path / "broken.json"
    broken.write_text('{\n  "s0": ')
    assert_one_line_error(use(broken), 2, f"{broken}:2: not valid JSON")


def test_limits_with_a_bom_apply(tmp_path, waypoints):
    limits = tmp_path / "limits.json"
    limits.write_bytes(b"\xef\xbb\xbf" + json.dumps({"s0": {"velocity": 0.1}}).encode())
    out = tmp_path / "o.csv"
    data = run_json("retime", waypoints, "--robot", "baxter", "--limits", limits, "-o", out)
    assert data["limits"]["s0"]["velocity"] == 0.1
    rows = np.array(list(csv.reader(out.open()))[1:], dtype=float)
    speed = np.abs(np.diff(rows[:, 1])) / np.diff(rows[:, 0])
    assert speed.max() <= 0.1 * (1 + 1e-6)


def test_a_can_config_with_a_bom_applies(tmp_path, channel, motion):
    config = tmp_path / "can.json"
    config.write_bytes(b"\xef\xbb\xbf" + json.dumps({"node_ids": list(range(21, 28))}).encode())
    result = stream(motion, channel[0], "--can-config", config)
    assert result.exit_code == 0, result.stderr
    assert [m.arbitration_id for m in frames(channel[1])[:8]] == \
        [0x200 + k for k in range(21, 28)] + [0x080]


def test_a_waypoint_cell_over_the_csv_field_limit_is_one_line(tmp_path, waypoints):
    lines = waypoints.read_text().splitlines()
    lines.insert(2, "0.1," + "1" * 200_000 + ",0,0,0,0,0")
    waypoints.write_text("\n".join(lines) + "\n")
    result = run("retime", waypoints, "--robot", "baxter", "-o", tmp_path / "o.csv")
    assert_one_line_error(result, 2, f"{waypoints}:3: not a CSV row: field larger than field limit")


def test_retime_rate_and_speed_scale_are_bounded(tmp_path, waypoints):
    out = tmp_path / "o.csv"
    result = run("retime", waypoints, "--robot", "baxter", "--rate", "1e12", "-o", out)
    assert_one_line_error(result, 2, "--rate: 1000000000000.0 is not a rate in [1, 1000] Hz")
    result = run("retime", waypoints, "--robot", "baxter", "--speed-scale", "1e-300", "-o", out)
    assert_one_line_error(result, 2, "--speed-scale: 1e-300 is not in [0.01, 1] (at 0.01 the "
                                     "motion takes 100 times as long)")
    assert not out.exists()
    with pytest.raises(ValidationError, match=r"must be in \[0.01, 1\]"):
        load_registry().platform("baxter").limits.scaled(0.009)
    # 5 % speed, common for a first run on a real cell: the same motion 20 times as long
    fast = json.loads(run("retime", waypoints, "--robot", "baxter", "--json",
                          "-o", tmp_path / "f.csv").stdout)
    slow = json.loads(run("retime", waypoints, "--robot", "baxter", "--speed-scale", "0.05",
                          "--json", "-o", out).stdout)
    assert slow["duration"] == pytest.approx(20 * fast["duration"], rel=0.05)
    result = run("transfer", "--to", "motoman", "--speed-scale", "0.005", "-o", tmp_path / "T.JBI")
    assert result.exit_code == 2 and "0.005 is not in the range 0.01<=x<=1" in result.stderr


def test_can_rate_is_bounded_by_what_the_bus_carries(tmp_path, channel, motion):
    from stx.adapters.baxter.can_stream import frame_bits, max_rate_hz

    # 11-bit id: 47 + 8n bits with intermission, plus worst-case stuffing of 34 + 8n bits
    assert (frame_bits(4), frame_bits(0)) == (95, 55)
    assert max_rate_hz(7) == pytest.approx(1e6 / (7 * 95 + 55))    # 1388.9 cycles/s for Baxter
    config = tmp_path / "can.json"
    config.write_text(json.dumps({"baxter": {"rate_hz": 1e12}}))
    assert_one_line_error(stream(motion, channel[0], "--can-config", config), 2,
                          f"{config}: CAN rate 1e+12 Hz is more than a 1 Mbit/s bus carries")
    assert_one_line_error(stream(motion, channel[0], "--rate", "1e12"), 2,
                          "--rate: CAN rate 1e+12 Hz is more than a 1 Mbit/s bus carries: 7 "
                          "RPDOs and a SYNC take up to 720 bits a cycle, at most 1388 cycles")
    assert frames(channel[1]) == []
    result = stream(motion, channel[0], "--rate", 1388, "--json")
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["cycles"] == len(frames(channel[1])) // 8 == 2777


def test_counts_beyond_int32_name_the_config_joint_and_time(tmp_path, channel, motion):
    config = tmp_path / "can.json"
    config.write_text(json.dumps({"baxter": {"counts_per_radian": {"w2": 1e12}}}))
    result = stream(motion, channel[0], "--can-config", config)
    # w2 = 0.2 sin(pi t): its first non-zero target, 0.2 sin(pi / 100) rad, is 6.28e9 counts
    q = 0.2 * np.sin(np.pi / 100)
    assert_one_line_error(result, 1, f"{config}: joint 'w2': the target {q:.6g} rad at "
                                     f"t = 0.010 s (cycle 1) is {np.rint(q * 1e12):.6g} counts")
    assert frames(channel[1]) == []


def test_a_robots_can_config_must_be_an_object(tmp_path, motion):
    config = tmp_path / "can.json"
    config.write_text(json.dumps({"baxter": [1, 2, 3]}))
    assert_one_line_error(stream(motion, "unused", "--can-config", config), 2,
                          f"{config}: the value for 'baxter' must be an object of CAN settings, "
                          "got an array")
    with pytest.raises(InputError, match="must be an object"):
        CanConfig.load(config, BaxterRightArm())


def test_a_stream_longer_than_the_cycle_bound_is_refused(monkeypatch, channel, motion):
    monkeypatch.setattr(can_stream, "MAX_CYCLES", 150, raising=False)   # 2 s at 100 Hz is 201
    result = stream(motion, channel[0])
    assert_one_line_error(result, 2, f"{motion}: 2 s at 100 Hz is 201 cycles; a stream holds at "
                                     "most 150")
    assert frames(channel[1]) == []
