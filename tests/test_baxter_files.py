"""Baxter playback CSV and ROS JointTrajectory JSON (issue 7, requirements 3 and 6)."""

import json

import numpy as np
import pytest

from baxter_paths import slow_trajectory
from clihelpers import assert_one_line_error, run
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.controller import BaxterController
from stx.adapters.baxter.playback import HEADER
from stx.core import InputError, JointTrajectory, LimitError
from stx.plugins.registry import load_registry

NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
# shared/reference/baxter.md section 4.1, spelled out
RECORDER_HEADER = ("time,left_s0,left_s1,left_e0,left_e1,left_w0,left_w1,left_w2,left_gripper,"
                   "right_s0,right_s1,right_e0,right_e1,right_w0,right_w1,right_w2,right_gripper")


@pytest.fixture(scope="module")
def controller():
    return BaxterController(BaxterRightArm())


@pytest.fixture(scope="module")
def trajectory():
    return slow_trajectory()


def test_csv_is_the_joint_recorder_format(tmp_path, controller, trajectory):
    out = controller.write(trajectory, tmp_path / "motion.csv")
    assert out == [tmp_path / "motion.csv"]
    lines = out[0].read_text().splitlines()
    assert lines[0] == RECORDER_HEADER == HEADER
    assert len(lines) == len(trajectory) + 1
    first, last = lines[1].split(","), lines[-1].split(",")
    assert len(first) == 17 and first[0] == "0.000000"
    assert last[0] == f"{trajectory.t[-1] - trajectory.t[0]:.6f}"
    assert [float(v) for v in first[1:8]] == NEUTRAL           # left arm: neutral pose
    assert first[8] == "100.0" and first[16] == "100.0"         # grippers open
    np.testing.assert_array_equal([float(v) for v in first[9:16]], trajectory.positions[0])
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert (np.ptp(rows[:, 1:9], axis=0) == 0).all()            # the left arm holds still


def test_left_pose_and_grippers_are_configurable(tmp_path, controller, trajectory):
    left = [0.1, -0.5, 0.2, 1.0, -0.3, 0.9, 0.4]
    path = controller.write(trajectory, tmp_path / "m.csv", left=left, left_gripper=0.0,
                            right_gripper=42.5)[0]
    cells = path.read_text().splitlines()[5].split(",")
    assert [float(v) for v in cells[1:8]] == left
    assert float(cells[8]) == 0.0 and float(cells[16]) == 42.5
    with pytest.raises(InputError, match="right gripper must be in"):
        controller.write(trajectory, tmp_path / "x.csv", right_gripper=120)
    with pytest.raises(LimitError, match="left arm pose"):
        controller.write(trajectory, tmp_path / "x.csv", left=[0, 0, 0, 3.0, 0, 0, 0])


def test_csv_and_json_round_trip(tmp_path, controller, trajectory):
    for name in ("m.csv", "m.json"):
        back = controller.read(controller.write(trajectory, tmp_path / name)[0])
        np.testing.assert_array_equal(back.positions, trajectory.positions)  # repr round-trips
        np.testing.assert_allclose(back.t, trajectory.t - trajectory.t[0], atol=5e-7)
        assert back.joint_names == trajectory.joint_names
    back = controller.read(tmp_path / "m.json")
    np.testing.assert_allclose(back.velocities, np.gradient(trajectory.positions, trajectory.t, axis=0))


def test_json_is_shaped_like_a_ros_joint_trajectory(tmp_path, controller):
    t = np.array([0.0, 0.5, 1.25])
    q = np.tile(NEUTRAL, (3, 1)) + np.array([[0.0], [0.1], [0.2]])
    traj = JointTrajectory(t, q, BaxterRightArm.joint_names, velocities=np.full((3, 7), 0.2),
                           accelerations=np.zeros((3, 7)))
    msg = json.loads(controller.write(traj, tmp_path / "m.json")[0].read_text())
    assert msg["joint_names"] == ["right_s0", "right_s1", "right_e0", "right_e1",
                                  "right_w0", "right_w1", "right_w2"]
    assert [p["time_from_start"] for p in msg["points"]] == [
        {"secs": 0, "nsecs": 0}, {"secs": 0, "nsecs": 500_000_000}, {"secs": 1, "nsecs": 250_000_000}]
    assert msg["points"][1]["positions"] == list(q[1])
    assert msg["points"][2]["velocities"] == [0.2] * 7
    assert msg["points"][0]["accelerations"] == [0.0] * 7
    assert msg["header"]["frame_id"] == "base"
    # a file with the joints in another order reads back in Baxter's order
    msg["joint_names"] = msg["joint_names"][::-1]
    for p in msg["points"]:
        for key in ("positions", "velocities", "accelerations"):
            p[key] = p[key][::-1]
    (tmp_path / "r.json").write_text(json.dumps(msg))
    back = controller.read(tmp_path / "r.json")
    np.testing.assert_array_equal(back.positions, q)
    np.testing.assert_allclose(back.t, t)


def test_a_trajectory_beyond_the_limits_is_never_written(tmp_path, controller, trajectory):
    fast = trajectory.replace(t=trajectory.t / 20)                 # 20 times faster
    far = trajectory.replace(positions=trajectory.positions + [0, 0, 0, 2.0, 0, 0, 0])
    (tmp_path / "keep.csv").write_text("old\n")
    for bad, what in ((fast, "velocity"), (far, "position")):
        for name in ("new.csv", "keep.csv", "new.json"):
            with pytest.raises(LimitError, match=f"refusing to write .* {what}"):
                controller.write(bad, tmp_path / name)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.csv"]
    assert (tmp_path / "keep.csv").read_text() == "old\n"


def test_unknown_suffix_and_foreign_joints_are_refused(tmp_path, controller, trajectory):
    with pytest.raises(InputError, match="Baxter writes .csv or .json files, not '.txt'"):
        controller.write(trajectory, tmp_path / "m.txt")
    other = JointTrajectory(trajectory.t, trajectory.positions, [f"j{k}" for k in range(7)])
    with pytest.raises(InputError, match="are not baxter's right arm"):
        controller.write(other, tmp_path / "m.csv")


def test_a_hand_written_recorder_file_is_read(tmp_path, controller):
    # the example of shared/reference/baxter.md section 4.3, with the recorder's jitter
    f = tmp_path / "rec.csv"
    f.write_text(RECORDER_HEADER + "\n"
                 "0.000000,0.0,-0.55,0.0,0.75,0.0,1.26,0.0,100.0,0.0,-0.55,0.0,0.75,0.0,1.26,0.0,100.0\n"
                 "0.010375,0.001,-0.55,0.0,0.75,0.0,1.26,0.0,100.0,0.0,-0.5505,0.0,0.751,0.0,1.26,0.0,100.0\n"
                 "\n")
    traj = controller.read(f)
    np.testing.assert_array_equal(traj.t, [0.0, 0.010375])
    np.testing.assert_array_equal(traj.positions[1], [0.0, -0.5505, 0.0, 0.751, 0.0, 1.26, 0.0])


def row(t, right=NEUTRAL, cells=None):
    cells = cells or [f"{t:.6f}"] + [str(v) for v in NEUTRAL] + ["100.0"] + \
        [str(v) for v in right] + ["100.0"]
    return ",".join(cells)


@pytest.mark.parametrize("text, line, message", [
    (RECORDER_HEADER.replace(",left_gripper", "") + "\n", 1, "missing column left_gripper"),
    (RECORDER_HEADER.replace("right_e1", "right_elbow") + "\n", 1, "missing column right_e1"),
    (RECORDER_HEADER + "\n" + row(0.0) + "\n" + row(0.02) + "\n" + row(0.01) + "\n", 4,
     "time 0.010000 s does not increase"),
    (RECORDER_HEADER + "\n" + row(0.0) + "\n" + row(0.0) + "\n", 3, "does not increase"),
    (RECORDER_HEADER + "\n" + row(0.0).replace("0.75", "abc", 1) + "\n", 2,
     "left_e1: 'abc' is not a number"),
    (RECORDER_HEADER + "\n" + row(0.0).replace("1.26", "nan") + "\n", 2, "not a finite number"),
    (RECORDER_HEADER + "\n" + row(0.0)[:-6] + "\n", 2, "16 values, expected 17"),
    (RECORDER_HEADER + "\n", 2, "no data rows"),
    ("", 1, "the file is empty"),
])
def test_bad_playback_files_name_the_file_and_line(tmp_path, controller, text, line, message):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(InputError) as info:
        controller.read(f)
    assert str(info.value).startswith(f"{f}:{line}: ")
    assert message in str(info.value)


@pytest.mark.parametrize("doc, message", [
    ("{not json", "not valid JSON"),
    ('{"joint_names": ["a"], "points": []}', "are not Baxter's right arm"),
    (json.dumps({"joint_names": [f"right_{j}" for j in BaxterRightArm.joint_names], "points": [
        {"positions": [0.0] * 7, "time_from_start": {"secs": 1, "nsecs": 0}},
        {"positions": [0.0] * 7, "time_from_start": {"secs": 0, "nsecs": 5}}]}),
     "frame 1: time_from_start 0.000000005 s does not increase"),
    (json.dumps({"joint_names": [f"right_{j}" for j in BaxterRightArm.joint_names], "points": [
        {"positions": [0.0] * 6, "time_from_start": {"secs": 0, "nsecs": 0}}]}),
     "frame 0: positions must be a list of 7 numbers"),
    (json.dumps({"joint_names": [f"right_{j}" for j in BaxterRightArm.joint_names], "points": [
        {"positions": [0.0] * 7}]}), "frame 0: time_from_start must be"),
])
def test_bad_json_files_are_input_errors(tmp_path, controller, doc, message):
    f = tmp_path / "bad.json"
    f.write_text(doc)
    with pytest.raises(InputError, match=message):
        controller.read(f)


def test_readers_make_baxter_files_a_source(tmp_path, controller, trajectory):
    """stx_readers: Baxter CSV and JSON claimed by content, read as Recordings with the FK tool path."""
    reg = load_registry(autoload=False)
    arm = controller.platform
    csv = controller.write(trajectory, tmp_path / "take.txt.csv")[0]
    renamed = csv.rename(tmp_path / "take.dat")  # judged by content, not by the name
    reader = reg.reader_for(renamed)
    assert reader.name == "baxter-csv" and reader.platform_name == "baxter"
    rec = reader.read(renamed)
    assert rec.platform == "baxter" and rec.path.frame == "baxter"
    pose = arm.fk(trajectory.positions)
    np.testing.assert_allclose(rec.path.positions, pose[:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(rec.path.orientations, pose[:, :3, :3], atol=1e-12)
    assert dict(rec.path.landmarks) == {}   # landmarks name a human arm, not Baxter's
    np.testing.assert_array_equal(rec.joints.positions, trajectory.positions)
    assert rec.notes["format"] == "baxter-csv" and rec.notes["left_moves"] is False
    assert rec.notes["platform_parameters"] == {"tool_length": 0.229525, "frame": "base"}
    assert rec.notes["rate"] == pytest.approx(1 / np.diff(trajectory.t)[0], rel=1e-3)
    js = controller.write(trajectory, tmp_path / "take.json")[0]
    assert reg.reader_for(js).name == "baxter-json"
    np.testing.assert_allclose(reg.reader_for(js).read(js).path.positions, pose[:, :3, 3], atol=1e-12)


def test_stx_verify_reads_baxter_files(tmp_path, controller, trajectory):
    for name in ("out.csv", "out.json"):
        out = controller.write(trajectory, tmp_path / name)[0]
        result = run("verify", out, "--to", "baxter", "--json")
        assert result.exit_code == 0, result.stderr
        data = json.loads(result.stdout)
        assert data["ok"] and data["frames"] == len(trajectory)
        assert data["tool_path"]["end"] == pytest.approx(
            list(controller.platform.tool_positions(trajectory.positions[-1])))
    # a hand-edited file, too fast for joint e1: verify reports it
    lines = (tmp_path / "out.csv").read_text().splitlines()
    cells = lines[10].split(",")
    cells[12] = str(float(cells[12]) + 0.5)          # right_e1 jumps 0.5 rad in 40 ms
    lines[10] = ",".join(cells)
    (tmp_path / "edited.csv").write_text("\n".join(lines) + "\n")
    result = run("verify", tmp_path / "edited.csv", "--to", "baxter")
    assert result.exit_code == 1 and "VIOLATIONS" in result.stdout
    assert "joint e1 velocity" in result.stderr
    # the moves into and out of the edited row (line 11: the header is line 1) are too
    # fast; each violation names the line of the row its move starts at, past a blank
    # line too (which is no sample)
    assert "(edited.csv:10) joint e1 velocity" in result.stderr
    assert "(edited.csv:11) joint e1 velocity" in result.stderr
    lines.insert(5, "")
    (tmp_path / "blank.csv").write_text("\n".join(lines) + "\n")
    data = json.loads(run("verify", tmp_path / "blank.csv", "--to", "baxter", "--json").stdout)
    assert [v["where"] for v in data["violations"]] == ["blank.csv:11", "blank.csv:12"]
    (tmp_path / "broken.csv").write_text(RECORDER_HEADER + "\n1.0,2.0\n")
    assert_one_line_error(run("verify", tmp_path / "broken.csv", "--to", "baxter"), 2,
                          "broken.csv:2: 2 values, expected 17")


def test_solve_retimes_the_ik_into_a_writable_trajectory(tmp_path, controller):
    """IK, then the retimer, then the writer: what `stx transfer ... --to baxter` chains."""
    pytest.importorskip("stx.core.retiming")
    from baxter_paths import joint_motion, tool_path

    arm = controller.platform
    t, q = joint_motion(arm, n=400, duration=2.0)
    path = tool_path(arm, 0.2 * t, q, orientations=False)   # s0 at 1.6 x its speed limit
    traj = controller.solve(path)
    assert np.allclose(np.diff(traj.t), 0.01)      # 100 Hz, the controller rate
    assert traj.t[-1] > path.duration              # slowed down to respect the limits
    speeds = np.abs(np.diff(traj.positions, axis=0)) / np.diff(traj.t)[:, None]
    assert (speeds <= arm.limits.velocity * (1 + 1e-6)).all()
    # on the path: every retimed tool point lies on the IK's tool path
    ik_traj, _ = controller.ik(path)
    dense = arm.tool_positions(ik_traj.positions)
    tool = arm.tool_positions(traj.positions)
    gap = np.min(np.linalg.norm(tool[:, None, :] - dense[None, :, :], axis=2), axis=1)
    assert gap.max() < 5e-3
    out = controller.write(traj, tmp_path / "out.csv")[0]
    result = run("verify", out, "--to", "baxter", "--json")
    assert result.exit_code == 0 and json.loads(result.stdout)["ok"]
