"""The generic controller: any programmable chain platform is a transfer target (the UR5 plugin
brings only its kinematics), with the chain IK, standard motions built from the chain, and
trajectory CSV / ROS JSON programs that read back."""

import json

import numpy as np
import pytest

from clihelpers import assert_one_line_error, run, run_json
from stx.adapters.generic.controller import ChainController
from stx.core import CartesianPath, InputError, JointTrajectory, LimitError, UnreachableError
from stx.core.chain_ik import ChainIK
from stx.core.registration import motions as shared
from stx.core.registration.chain_motions import STRETCH, arm_frame
from stx.plugins.registry import load_registry
from stx_ur5 import UR5


@pytest.fixture(scope="module")
def ur5():
    return UR5()


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    return tmp_path / "home"


def joint_motion(robot, n=400, seconds=4.0):
    """A smooth joint motion around the home pose (n, 6) and its time stamps."""
    t = np.linspace(0.0, seconds, n)
    phase = 2 * np.pi * t / seconds
    q = robot.home + 0.4 * np.sin(phase)[:, None] * np.array([1.0, 0.5, -0.6, 0.3, 0.8, 0.2]) \
        + 0.2 * (1 - np.cos(phase))[:, None] * np.array([0.2, -0.3, 0.4, 0.5, -0.2, 0.6])
    return t, q


def test_the_chain_ik_meets_a_reachable_path_exactly_within_the_limits(ur5):
    t, q = joint_motion(ur5)
    pose = ur5.fk(q)
    path = CartesianPath(t, pose[:, :3, 3], pose[:, :3, :3], frame="ur5")
    for orientation in ("free", "source"):
        joints, report = ChainIK(ur5).solve(path, orientation=orientation)
        got = ur5.fk(joints.positions)
        assert np.abs(got[:, :3, 3] - pose[:, :3, 3]).max() < 1e-6  # metres
        assert report["reachable_fraction"] == 1.0 and report["unreachable_count"] == 0
        ur5.limits.check_positions(joints.positions)
        # continuous: no joint moves more in a frame than the motion itself does, twice over
        assert report["max_joint_step"] < 2 * np.abs(np.diff(q, axis=0)).max()
        if orientation == "source":
            cos = (np.einsum("nij,nij->n", got[:, :3, :3], pose[:, :3, :3]) - 1) / 2
            assert np.arccos(np.clip(cos, -1, 1)).max() < 1e-6  # radians
            # 6 joints, a 6-D task: the arm goes back to the joints it came from
            assert np.abs(joints.positions - q).max() < 1e-5


def test_a_point_beyond_the_arm_is_counted_with_its_distance(ur5):
    _, shoulder, ahead, length = arm_frame(ur5)
    t = np.linspace(0.0, 2.0, 50)
    points = shoulder + np.outer(np.linspace(0.5, 0.7, 50), ahead)
    points[30] = shoulder + 1.5 * ahead  # 1.5 m from the shoulder: beyond the 0.95 m arm
    path = CartesianPath(t, points, frame="ur5")
    with pytest.raises(UnreachableError, match=r"^1 of 50 path points are out of ur5's reach") \
            as caught:
        ChainIK(ur5).solve(path)
    report = caught.value.report
    assert report["worst_frame"] == 30
    # the closest pose within the limits is the arm stretched towards the point
    assert 1.5 - length - 0.002 < report["worst_distance"] < 1.5 - 0.99 * length
    joints, report = ChainIK(ur5).solve(path, allow_unreachable=True)
    assert report["unreachable_count"] == 1 and len(joints) == 50


def test_an_orientation_out_of_reach_at_reachable_points_says_so(ur5):
    """Near full stretch, the tool cannot point back at the shoulder: the IK reaches the
    points and not the orientation, and the message says that (it said "worst 0.0 mm")."""
    _, shoulder, ahead, length = arm_frame(ur5)
    t = np.linspace(0.0, 2.0, 20)
    points = shoulder + np.outer(np.linspace(0.85, 0.9, 20) * length, ahead)
    z = -ahead
    x = np.array([0.0, 0.0, 1.0])
    rotation = np.stack([x, np.cross(z, x), z], axis=1)
    path = CartesianPath(t, points, np.repeat(rotation[None], 20, axis=0), frame="ur5")
    with pytest.raises(UnreachableError) as caught:
        ChainIK(ur5).solve(path, orientation="source")
    report = caught.value.report
    assert report["unreachable_count"] == 20 and report["worst_distance"] <= 1e-6
    assert report["worst_orientation_error"] > np.radians(90)
    assert str(caught.value).startswith(
        "20 of 20 path points are out of ur5's reach with the tool turned as asked: the points "
        "are reached, the orientation is up to ")
    assert str(caught.value).endswith(" deg off (--orientation free leaves it to the arm)")
    assert ChainIK(ur5).solve(path, orientation="free").report["unreachable_count"] == 0


def test_standard_motions_from_the_chain_are_the_shared_gestures(ur5):
    pivot, shoulder, ahead, length = arm_frame(ur5)
    np.testing.assert_allclose(ahead, [-1, 0, 0])  # UR5.ahead
    np.testing.assert_allclose(shoulder, [0, 0, 0.089159], atol=1e-12)  # d1 above the base
    # the arm is 0.425 + 0.39225 m of links plus the wrist's offsets: sqrt(0.817^2 + 0.191^2 + ...)
    assert 0.85 < length < 0.95
    motions = ur5.standard_motions()
    assert set(motions) == set(shared.STANDARD_MOTIONS)
    reach = STRETCH * length
    for name, motion in motions.items():
        assert len(motion) == shared.SAMPLES and motion.joint_names == ur5.joint_names
        ur5.limits.check_positions(motion.positions)
    sweep = ur5.tool_positions(motions["sweep"].positions)
    np.testing.assert_allclose(sweep[:, 2], shoulder[2], atol=1e-6)  # at shoulder height
    rel = sweep - pivot
    azimuth = np.degrees(np.arctan2(-rel[:, 1], -rel[:, 0]))  # 0 ahead (-x), positive to the left
    assert azimuth[0] == pytest.approx(-90, abs=1e-4) and azimuth[-1] == pytest.approx(20, abs=1e-4)
    np.testing.assert_allclose(np.linalg.norm(rel[:, :2], axis=1), reach, atol=1e-6)
    end = ur5.tool_positions(motions["reach"].positions[-1])
    np.testing.assert_allclose(end, shoulder + reach * ahead, atol=1e-6)
    raised = ur5.tool_positions(motions["raise"].positions) - shoulder
    elevation = np.degrees(np.arctan2(raised[:, 2], -raised[:, 0]))
    assert elevation[0] == pytest.approx(-45, abs=1e-4) and elevation[-1] == pytest.approx(45, abs=1e-4)


def test_the_registry_drives_a_chain_platform_without_a_controller_but_not_a_person():
    reg = load_registry()
    assert reg.drives("ur5") and isinstance(reg.controller("ur5"), ChainController)
    assert not reg.drives("human")
    with pytest.raises(InputError, match="no controller drives platform 'human'"):
        reg.controller("human")
    assert type(reg.controller("baxter")).__name__ == "BaxterController"  # its own wins


def test_programs_round_trip_and_a_program_beyond_the_limits_is_never_written(ur5, tmp_path):
    controller = ChainController(ur5)
    t, q = joint_motion(ur5, n=300, seconds=6.0)
    trajectory = controller.retime(JointTrajectory(t, q, ur5.joint_names))
    for name in ("p.csv", "p.json"):
        written = controller.write(trajectory, tmp_path / name)
        back = controller.read(written[0])
        np.testing.assert_allclose(back.t, trajectory.t - trajectory.t[0], atol=1e-6)
        np.testing.assert_allclose(back.positions, trajectory.positions, atol=1e-11)
        assert back.joint_names == ur5.joint_names
    message = json.loads((tmp_path / "p.json").read_text())
    assert message["joint_names"] == list(ur5.joint_names)
    fast = JointTrajectory(t / 20, q, ur5.joint_names)  # 20 times faster than its limits allow
    with pytest.raises(LimitError, match=r"refusing to write fast.csv: \d+ limit violations"):
        controller.write(fast, tmp_path / "fast.csv")
    assert not (tmp_path / "fast.csv").exists()
    with pytest.raises(InputError, match=r"ur5 programs are \.csv or \.json files, not '\.jbi'"):
        controller.check_destination(tmp_path / "x.JBI")


def test_a_broken_trajectory_csv_names_its_line(ur5, tmp_path):
    names = ",".join(ur5.joint_names)
    bad = tmp_path / "bad.csv"
    bad.write_text(f"t,{names}\n0,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n0.5,0,0,0,0,0,0\n")
    with pytest.raises(InputError, match=r"bad\.csv:4: t = 0\.500000 s does not increase"):
        ChainController(ur5).read(bad)
    bad.write_text("t,a,b\n0,0,0\n")
    with pytest.raises(InputError, match=r"bad\.csv:1: header must name the columns"):
        ChainController(ur5).read(bad)


def test_cli_transfers_the_built_in_demonstration_to_the_ur5_and_verifies_it(home, tmp_path):
    out = tmp_path / "demo.json"
    report = run_json("transfer", "--to", "ur5", "-o", out, "--trajectories", "1000")
    assert report["path"] == ["human", "baxter", "ur5"]  # the pair the UR5 plugin declares
    assert report["reachable_fraction"] == 1.0 and report["outputs"] == [str(out)]
    assert report["max_deviation"] < 0.002  # metres, the program's tool path
    checked = run_json("verify", out, "--to", "ur5")
    assert checked["ok"] and checked["frames"] > 100
    assert_one_line_error(run("transfer", "--to", "ur5", "-o", tmp_path / "demo.JBI"), 2,
                          "ur5 programs are .csv or .json files, not '.jbi'")


def test_a_generic_program_is_a_source_for_another_robot(ur5, home, tmp_path):
    from stx.adapters.generic.readers import program_reader

    controller = ChainController(ur5)
    t, q = joint_motion(ur5, n=300, seconds=6.0)
    trajectory = controller.retime(JointTrajectory(t, q, ur5.joint_names))
    csv, js = (controller.write(trajectory, tmp_path / name)[0] for name in ("p.csv", "p.json"))
    reader = program_reader(UR5)()
    for path in (csv, js):
        assert reader.claims(path, path.read_bytes()[:4096])
        recording = load_registry().reader_for(path, platform_name="ur5").read(path)
        assert recording.platform == "ur5" and len(recording.path) == len(trajectory)
        # the tool path is the program's, by forward kinematics
        np.testing.assert_allclose(recording.path.positions,
                                   ur5.tool_positions(trajectory.positions), atol=1e-9)
    other = tmp_path / "baxter.csv"
    other.write_text("time,right_s0,right_s1\n0,0,0\n")
    assert not reader.claims(other, other.read_bytes())
    report = run_json("transfer", js, "--from", "ur5", "--to", "baxter", "-o", tmp_path / "b.csv",
                      "--trajectories", "1000", "--orientation", "free", "--fit-workspace")
    assert report["path"] == ["ur5", "baxter"] and report["frames"] == len(trajectory)
    assert report["outputs"] == [str(tmp_path / "b.csv")] and report["max_deviation"] < 0.002


def test_stx_platforms_says_which_programs_each_runs():
    listed = {p["name"]: p for p in run_json("platforms")["platforms"]}
    assert listed["ur5"]["programs"] == [".csv", ".json"]  # the generic controller's
    assert listed["motoman"]["programs"] == [".jbi"] and listed["human"]["programs"] == []
