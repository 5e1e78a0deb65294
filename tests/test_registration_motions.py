"""The built-in platforms' standard motions mean what the shared names say."""

import numpy as np
import pytest

from stx.adapters.baxter import BaxterRightArm
from stx.adapters.motoman import MotomanHP3JC
from stx.core import InputError, JointTrajectory
from stx.core.registration import STANDARD_MOTIONS, matched_paths
from stx.core.registration.motions import SAMPLES

PLATFORMS = {"motoman": MotomanHP3JC, "baxter": BaxterRightArm}


def shoulder_and_axis(robot):
    """The shoulder point and the vertical axis the sweep turns about."""
    if robot.name == "motoman":
        return robot.fk_all(np.zeros(6))[1, :3, 3], np.zeros(3)
    q = np.zeros(7)
    q[0] = np.pi / 4
    frames = robot.fk_all(q)
    return frames[1, :3, 3], frames[0, :3, 3]


@pytest.fixture(scope="module", params=sorted(PLATFORMS))
def robot(request):
    return PLATFORMS[request.param]()


def test_every_motion_is_feasible(robot):
    motions = robot.standard_motions()
    assert set(motions) == set(STANDARD_MOTIONS)
    for motion in motions.values():
        assert isinstance(motion, JointTrajectory) and len(motion) == SAMPLES
        assert motion.joint_names == robot.joint_names
        robot.limits.check_positions(motion.positions)  # raises LimitError when outside


def test_sweep_is_horizontal_at_shoulder_height_from_the_right_side_across(robot):
    shoulder, axis = shoulder_and_axis(robot)
    path = robot.tool_positions(robot.standard_motions()["sweep"].positions)
    np.testing.assert_allclose(path[:, 2], shoulder[2], atol=1e-6)
    azimuth = np.degrees(np.arctan2(path[:, 1] - axis[1], path[:, 0] - axis[0]))
    assert azimuth[0] == pytest.approx(-90, abs=0.5) and azimuth[-1] == pytest.approx(20, abs=0.5)
    assert (np.diff(azimuth) > 0).all()
    # minimum-jerk phases, like the human's: slow at both ends, fastest in the middle
    steps = np.diff(azimuth)
    assert steps[0] < 0.05 * steps.max() and steps[-1] < 0.05 * steps.max()
    assert np.argmax(steps) in (23, 24, 25)
    radius = np.linalg.norm(path[:, :2] - axis[:2], axis=1)
    np.testing.assert_allclose(radius, radius[0], rtol=1e-9)  # the straight arm turns rigidly


def test_reach_moves_the_tool_from_before_the_chest_to_the_straight_arm_ahead(robot):
    shoulder, axis = shoulder_and_axis(robot)
    motions = robot.standard_motions()
    path = robot.tool_positions(motions["reach"].positions)
    straight_ahead = path[-1]
    length = np.linalg.norm(straight_ahead - shoulder)
    ahead = (straight_ahead - shoulder) / length
    assert straight_ahead[2] == pytest.approx(shoulder[2], abs=1e-6) and abs(ahead[2]) < 1e-6
    # (Baxter's arm mount is turned by -0.7854 rad, not exactly -pi/4)
    np.testing.assert_allclose(ahead, [1.0, 0.0, 0.0], atol=1e-5)
    start = shoulder + length * (0.63 * ahead + np.array([0, 0, -0.11]))
    np.testing.assert_allclose(path[0], start, atol=1e-6)
    # a straight line, always moving forward
    offsets = path - path[0]
    line = (path[-1] - path[0]) / np.linalg.norm(path[-1] - path[0])
    np.testing.assert_allclose(offsets - np.outer(offsets @ line, line), 0, atol=1e-6)
    assert (np.diff(offsets @ line) > 0).all()
    # it ends on the circle the straight arm sweeps
    sweep = robot.tool_positions(motions["sweep"].positions)
    radius = np.linalg.norm(sweep[0, :2] - axis[:2])
    assert np.linalg.norm(straight_ahead[:2] - axis[:2]) == pytest.approx(radius, rel=1e-6)


def test_raise_lifts_the_straight_arm_from_45_below_to_45_above(robot):
    shoulder, _ = shoulder_and_axis(robot)
    path = robot.tool_positions(robot.standard_motions()["raise"].positions)
    horizontal = np.linalg.norm(path[:, :2] - shoulder[:2], axis=1)
    elevation = np.degrees(np.arctan2(path[:, 2] - shoulder[2], horizontal))
    assert elevation[0] == pytest.approx(-45, abs=0.1) and elevation[-1] == pytest.approx(45, abs=0.1)
    assert (np.diff(elevation) > 0).all()
    assert np.ptp(path[:, 1]) < 1e-6  # in the vertical plane straight ahead


def test_motions_follow_the_tool_parameter():
    short = MotomanHP3JC().standard_motions()["sweep"]
    long = MotomanHP3JC(tool_length=0.1).standard_motions()["sweep"]
    a, b = (MotomanHP3JC(tool_length=t).tool_positions(m.positions)
            for t, m in ((0.045, short), (0.1, long)))
    assert np.linalg.norm(b[0, :2]) > np.linalg.norm(a[0, :2]) + 0.05


def test_matched_paths_concatenate_motions_in_order():
    moto, bax = MotomanHP3JC(), BaxterRightArm()
    p, q, names = matched_paths(moto, bax)
    assert names == list(STANDARD_MOTIONS) and p.shape == q.shape == (3 * SAMPLES, 3)
    sweep = moto.tool_positions(moto.standard_motions()["sweep"].positions)
    np.testing.assert_array_equal(p[:SAMPLES], sweep)
    p2, _, names2 = matched_paths(moto, bax, ["raise"])
    assert names2 == ["raise"] and len(p2) == SAMPLES


class Shortened(MotomanHP3JC):
    """An HP3JC whose sweep has fewer samples than the shared count."""

    def standard_motions(self):
        motions = dict(super().standard_motions())
        sweep = motions["sweep"]
        motions["sweep"] = JointTrajectory(sweep.t[:40], sweep.positions[:40], sweep.joint_names)
        del motions["raise"]
        return motions


def test_mismatched_standard_motions_are_clear_errors():
    with pytest.raises(InputError, match="'sweep' has 40 samples on 'motoman' and 50 on 'baxter'"):
        matched_paths(Shortened(), BaxterRightArm(), ["sweep"])
    with pytest.raises(InputError, match="no standard motion 'raise'"):
        matched_paths(Shortened(), BaxterRightArm(), ["raise"])
