"""A robot program sent back to its own arm keeps its posture (core.path.Posture, the chain
IK's posture term): the path carries the program's joints, and the IK of the same arm
follows them with its spare freedom, along joint limits and through a straight wrist."""

import json

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from clihelpers import run
from stx.adapters.baxter.ik import BaxterIK
from stx.adapters.baxter.platform import BaxterRightArm
from stx.adapters.baxter.playback import write_playback
from stx.core import CartesianPath, JointTrajectory, Posture, Recording, ValidationError
from stx.core.chain_ik import ChainIK
from stx.core.sim3 import Sim3
from stx_ur5 import UR5


@pytest.fixture(scope="module")
def baxter():
    return BaxterRightArm()


@pytest.fixture(scope="module")
def ur5():
    return UR5()


def baxter_program(baxter, n=600, seconds=6.0):
    """(t, q (n, 7)): s1 rises onto its upper limit and runs along it for two thirds of
    the motion, the wrist straight throughout (w1 = 0), the elbow far from neutral."""
    t = np.linspace(0.0, seconds, n)
    u = t / seconds
    q = np.zeros((n, 7))
    q[:, 0] = -0.3 + 0.5 * u
    q[:, 1] = np.minimum(baxter.limits.upper[1], 0.6 + 0.9 * np.sin(np.pi * u))
    q[:, 2] = 1.2 - 0.8 * u
    q[:, 3] = 1.0 + 0.5 * np.sin(2 * np.pi * u)
    q[:, 4] = -0.5 + 0.6 * u
    q[:, 6] = 0.4 * np.sin(np.pi * u)
    return t, q


def ur5_program(n=400, seconds=4.0):
    """(t, q (n, 6)) around a posture the IK would not choose from the home pose (shoulder
    turned, elbow bent the other way)."""
    t = np.linspace(0.0, seconds, n)
    centre = np.array([0.5, -1.0, -1.6, -2.0, 1.2, 0.3])
    swing = np.sin(2 * np.pi * t / seconds)[:, None] * np.array([1.0, 0.5, -0.6, 0.3, 0.8, 0.2])
    return t, centre + 0.3 * swing


def tool_path(robot, t, q, posture=True):
    pose = robot.fk(q)
    return CartesianPath(t, pose[:, :3, 3], pose[:, :3, :3], robot.name,
                         posture=Posture(robot.name, robot.joint_names, q) if posture else None)


# -- the path's posture --------------------------------------------------------------
def test_a_posture_goes_with_its_path_through_transforms_resampling_and_thinning(ur5):
    t, q = ur5_program(n=5)
    path = tool_path(ur5, t, q)
    moved = path.transformed(Sim3(2.0, np.eye(3), np.ones(3)), "ur5")
    assert moved.posture is path.posture  # joints do not move with the frame
    half = path.resampled([0.5, 1.5])  # stamps 0, 1, 2, 3, 4 s: midpoints by hand
    np.testing.assert_allclose(half.posture.positions, [(q[0] + q[1]) / 2, (q[1] + q[2]) / 2])
    np.testing.assert_array_equal(path.every(2).posture.positions, q[[0, 2, 4]])
    assert path.every(2).posture.joint_names == tuple(ur5.joint_names)


def test_a_posture_must_match_its_path_and_names_what_it_is_of(ur5):
    t, q = ur5_program(n=5)
    with pytest.raises(ValidationError, match="5 samples but its posture 4"):
        tool_path(ur5, t, q).replace(posture=Posture("ur5", ur5.joint_names, q[:4]))
    with pytest.raises(ValidationError, match=r"posture has shape \(5, 6\), expected \(n, 5\)"):
        Posture("ur5", ur5.joint_names[:5], q)
    with pytest.raises(ValidationError, match="non-finite"):
        Posture("ur5", ur5.joint_names, np.where(np.eye(5, 6) > 0, np.nan, q))
    posture = Posture("ur5", ur5.joint_names, q)
    assert posture.of(ur5) is posture.positions
    assert posture.of(BaxterRightArm()) is None
    assert Posture("ur5", ur5.joint_names[::-1], q).of(ur5) is None  # other joint order


def test_a_robot_program_read_as_a_source_carries_its_joints(baxter, tmp_path):
    t, q = baxter_program(baxter, n=50)
    recording = Recording.of_program(JointTrajectory(t, q, baxter.joint_names), baxter,
                                     "x.csv", {})
    np.testing.assert_array_equal(recording.path.posture.positions, q)
    assert recording.path.posture.of(baxter) is recording.path.posture.positions


# -- the IK follows it -----------------------------------------------------------------
@pytest.mark.parametrize("orientation", ["source", "free"])
def test_the_ur5_ik_takes_the_programs_own_branch(ur5, orientation):
    t, q = ur5_program()
    joints, report = ChainIK(ur5).solve(tool_path(ur5, t, q), orientation=orientation)
    assert report["posture"] == "followed"
    assert np.abs(joints.positions - q).max() < 1e-3  # rad
    assert report["posture_max_deviation"] == pytest.approx(np.abs(joints.positions - q).max())
    # the same path without its posture: the IK starts from home and finds another arm
    other, report = ChainIK(ur5).solve(tool_path(ur5, t, q, posture=False),
                                       orientation=orientation)
    assert report["posture"] == "none" and report["posture_max_deviation"] is None
    assert np.abs(other.positions - q).max() > 1.0


@pytest.mark.parametrize("orientation", ["source", "free"])
def test_baxter_follows_a_program_along_a_joint_limit_with_its_wrist_straight(
        baxter, orientation):
    t, q = baxter_program(baxter)
    at_limit = q[:, 1] >= baxter.limits.upper[1]
    assert at_limit.sum() > 300  # inside the IK's 0.02 rad margin, on the limit itself
    joints, report = BaxterIK(baxter).solve(tool_path(baxter, t, q), orientation=orientation)
    assert report["unreachable_count"] == 0 and report["ipopt_frames"] == 0
    assert np.abs(joints.positions - q).max() < 1e-3
    # no joint jumps where the program runs smoothly
    program_step = np.abs(np.diff(q, axis=0)).max()
    assert report["max_joint_step"] < 1.01 * program_step
    reached = baxter.fk(joints.positions)[:, :3, 3]
    assert np.linalg.norm(reached - baxter.fk(q)[:, :3, 3], axis=1).max() < 1e-6  # metres
    # without the posture the margin, the wrist bump and the neutral pose choose another arm
    other, _ = BaxterIK(baxter).solve(tool_path(baxter, t, q, posture=False),
                                      orientation=orientation)
    assert np.abs(other.positions - q).max() > 0.5


def test_an_hp3jc_job_read_back_starts_on_its_own_wrist_branch():
    from stx.adapters.motoman.ik import solve_path
    from stx.adapters.motoman.platform import MotomanHP3JC

    hp3jc = MotomanHP3JC()
    t = np.linspace(0.0, 4.0, 400)
    swing = np.sin(2 * np.pi * t / 4.0)[:, None] * np.array([1.0, 0.5, -0.6, 0.3, 0.8, 0.2])
    q = np.array([0.3, 0.2, -0.3, 2.5, 0.9, 0.5]) + 0.2 * swing  # R far from home
    own = solve_path(hp3jc, tool_path(hp3jc, t, q), "source")
    assert own.valid.all() and np.abs(own.q - q).max() < 1e-9
    # from the home pose the IK takes the flipped wrist (R - pi, -B, T - pi): the same tool
    other = solve_path(hp3jc, tool_path(hp3jc, t, q, posture=False), "source")
    assert other.valid.all()
    np.testing.assert_allclose(np.abs(other.q - q).max(axis=0)[3], np.pi, atol=1e-9)


def test_an_ik_that_lost_the_posture_takes_it_again_where_its_own_branch_ends():
    from twolink import TwoLink

    arm = TwoLink()  # planar, two 0.5 m links, joints within +-2 rad
    t = np.linspace(0.0, 2.0, 201)
    q = np.stack([np.linspace(-0.5, 1.2, 201), np.full(201, 1.2)], axis=1)
    mirror = np.stack([q[:, 0] + q[:, 1], -q[:, 1]], axis=1)  # the other elbow, same points
    assert np.abs(arm.tool_positions(mirror) - arm.tool_positions(q)).max() < 1e-12
    # started on the mirror, the IK follows it until its shoulder reaches the limit
    # (a + 1.2 > 2 - margin from a = 0.78, frame 151), then takes the program's own elbow
    path = CartesianPath(t, arm.tool_positions(q), frame="twolink",
                         posture=Posture("twolink", arm.joint_names, q))
    joints, report = ChainIK(arm).solve(path, orientation="free", start=mirror[0])
    assert report["unreachable_count"] == 0
    on_mirror = np.abs(joints.positions - mirror).max(axis=1) < 1e-6
    switch = int(np.argmin(on_mirror))
    assert on_mirror[:switch].all() and 140 < switch < 160
    np.testing.assert_allclose(joints.positions[switch:], q[switch:], atol=1e-6)


def test_a_program_asked_for_another_tool_orientation_starts_as_without_its_posture(baxter):
    # --orientation fixed with a rotation 120 deg from the program's own: started from the
    # program's joints, the orientation error's Newton steps settle on the half-turn
    # (where that error vanishes too) and report the points reached, the tool 180 deg off
    t, q = baxter_program(baxter, n=200)
    fixed = baxter.fk(q[0])[:3, :3] @ Rotation.from_euler("x", 120, degrees=True).as_matrix()
    reports = [BaxterIK(baxter).solve(tool_path(baxter, t, q, posture=p), orientation="fixed",
                                      fixed_rotation=fixed, allow_unreachable=True).report
               for p in (True, False)]
    followed, plain = reports
    assert followed["posture"] == "followed"
    assert followed["unreachable_count"] == plain["unreachable_count"] == 200
    assert followed["worst_distance"] == pytest.approx(plain["worst_distance"], rel=1e-6)
    assert followed["worst_distance"] > 0.1  # metres: the turn asked is not reached, nor
    assert np.degrees(followed["worst_orientation_error"]) < 10  # a half-turn stand-in


def test_a_stretch_out_of_reach_is_measured_as_each_frame_alone(ur5):
    # 30 frames 0.2 to 0.5 m beyond the arm's reach, then 10 back inside: the frames of the
    # stretch after its first get one IPOPT solve each (from the frame before's closest
    # pose) and must come out as the full procedure gives them one by one
    from stx.core.registration.chain_motions import arm_frame

    _, shoulder, ahead, length = arm_frame(ur5)
    far = shoulder + np.outer(length + np.linspace(0.2, 0.5, 30), ahead)
    near = shoulder + np.outer(np.linspace(0.6, 0.5, 10) * length, ahead)
    points = np.vstack([far[::-1], near])
    t = np.linspace(0.0, 4.0, len(points))
    _, report = ChainIK(ur5).solve(CartesianPath(t, points, frame="ur5"), orientation="free",
                                   allow_unreachable=True)
    assert report["unreachable_count"] == 30
    alone = [ChainIK(ur5).solve(CartesianPath(t[k:k + 1], points[k:k + 1], frame="ur5"),
                                orientation="free", allow_unreachable=True).report
             for k in range(len(points))]
    assert [a["unreachable_count"] for a in alone] == [1] * 30 + [0] * 10
    assert report["worst_distance"] == pytest.approx(max(a["worst_distance"] for a in alone),
                                                     abs=1e-6)
    assert report["worst_distance"] > 0.45  # metres: 0.5 m beyond the stretched arm, about


def test_a_posture_of_another_arm_is_not_followed(baxter, ur5):
    t, q = baxter_program(baxter, n=100)
    path = tool_path(baxter, t, q).replace(posture=Posture("ur5", ur5.joint_names[:6] + ("x",),
                                                           q))
    _, report = BaxterIK(baxter).solve(path, orientation="source", allow_unreachable=True)
    assert report["posture"] == "none"


# -- the transfer ---------------------------------------------------------------------
def test_a_baxter_program_sent_back_to_baxter_keeps_its_joints(baxter, tmp_path, monkeypatch):
    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    t, q = baxter_program(baxter)
    source = write_playback(JointTrajectory(t, q, baxter.joint_names), tmp_path / "prog.csv",
                            baxter)
    out = tmp_path / "back.csv"
    result = run("transfer", source, "--from", "baxter", "--to", "baxter", "--direct",
                 "--orientation", "source", "-o", out, "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["posture_max_deviation"] < 1e-3
    written = baxter_from_csv(out, baxter)
    # every written sample lies on the program's own joint path (the retimer's spline
    # through its frames), not on another arm reaching the same points
    gap, _ = cKDTree(q).query(written)
    assert gap.max() < 5e-3  # rad
    assert "posture" in run("transfer", source, "--from", "baxter", "--to", "baxter",
                            "--direct", "--orientation", "source", "-o", out).stdout


def baxter_from_csv(path, baxter):
    from stx.adapters.baxter.playback import read_playback

    return read_playback(path, baxter).positions
