"""Stored velocities beyond the limits are reported at their own point (not n - 1 later),
through verify_trajectory, check_writable, ``stx verify`` and ``stx stream``."""

import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run
from stx.adapters.baxter import BaxterRightArm
from stx.core import JointTrajectory, LimitError
from stx.core.verification import check_writable, verify_trajectory
from twolink import TwoLink

NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]  # Baxter's move_to_neutral pose, rad


def twolink_trajectory():
    """4 samples 1 s apart; TwoLink's speed limit is 1 rad/s on both joints.

    a moves 1.5 rad between samples 2 and 3 (1.5 rad/s, the move after sample 2);
    b's stored velocity at sample 1 is -1.25 rad/s. Positions stay inside +-2 rad."""
    q = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.5, 0.0]]
    qd = [[0.0, 0.0], [0.0, -1.25], [0.0, 0.0], [0.0, 0.0]]
    return JointTrajectory([0.0, 1.0, 2.0, 3.0], q, ("a", "b"), velocities=qd)


def test_stored_and_segment_velocities_keep_their_own_samples():
    report = verify_trajectory(TwoLink(), twolink_trajectory())
    assert report.violations == [
        {"sample": 1, "joint": "b", "kind": "stored velocity", "value": 1.25, "limit": 1.0},
        {"sample": 2, "joint": "a", "kind": "velocity", "value": 1.5, "limit": 1.0},
    ]
    np.testing.assert_allclose(report.velocity_fraction, [1.5, 1.25])


def test_check_writable_names_the_stored_velocitys_sample():
    slow = twolink_trajectory()
    slow = JointTrajectory(slow.t * 2, slow.positions, slow.joint_names,  # a: 0.75 rad/s
                           velocities=slow.velocities)
    with pytest.raises(LimitError) as info:
        check_writable(slow, TwoLink(), "to test")
    assert str(info.value) == ("refusing to test: 1 limit violations, first at sample 1: joint b "
                               "stored velocity 1.25 rad/s beyond 1 rad/s")


def baxter_json(path, bad_point=5, n=8):
    """A still Baxter right-arm trajectory JSON, n points 0.1 s apart, with s0's stored
    velocity 4 rad/s at ``bad_point`` (Baxter's s0 limit: 1.5 rad/s)."""
    points = []
    for i in range(n):
        qd = [4.0 if i == bad_point else 0.0] + [0.0] * 6
        points.append({"positions": NEUTRAL, "velocities": qd,
                       "time_from_start": {"secs": 0, "nsecs": i * 100_000_000}})
    names = [f"right_{j}" for j in BaxterRightArm.joint_names]
    path.write_text(json.dumps({"joint_names": names, "points": points}))
    return path


def test_stx_verify_reports_the_point(tmp_path):
    f = baxter_json(tmp_path / "over.json")
    result = run("verify", f, "--to", "baxter", "--json")
    assert result.exit_code == 1, result.stderr
    data = json.loads(result.stdout)
    assert not data["ok"] and data["frames"] == 8 and data["violation_count"] == 1
    assert data["violations"] == [{"sample": 5, "joint": "s0", "kind": "stored velocity",
                                   "value": 4.0, "limit": 1.5, "where": "over.json: point 5"}]
    text = run("verify", f, "--to", "baxter")
    assert text.exit_code == 1 and "1 VIOLATIONS" in text.stdout
    assert text.stderr.strip() == ("violation: sample 5 (over.json: point 5) joint s0 "
                                   "stored velocity 4 beyond 1.5")


def test_stx_stream_refuses_naming_the_point(tmp_path, channel):
    name, rx = channel
    f = baxter_json(tmp_path / "over.json", bad_point=2)
    result = run("stream", f, "--interface", "virtual", "--channel", name, "--no-realtime")
    assert_one_line_error(result, 1, "refusing to stream the trajectory: 1 limit violations, "
                          "first at sample 2: joint s0 stored velocity 4 rad/s beyond 1.5 rad/s")
    assert rx.recv(timeout=0.05) is None  # nothing was sent
