"""Whole-skeleton forward kinematics (CMU convention) and the arm chain that reproduces it."""

import numpy as np
import pytest

from stx.adapters.human.amc import parse_amc
from stx.adapters.human.arm import arm_angles
from stx.adapters.human.asf import parse_asf
from stx.adapters.human.fk import skeleton_fk
from stx.adapters.human.platform import HumanArm
from stx.adapters.human.rotations import axis_rotations

SPINE = ("root", "lowerback", "upperback", "thorax")
FEET = ("lfoot", "rfoot", "ltoes", "rtoes")


@pytest.fixture(scope="module")
def clip(shared_data):
    skeleton = parse_asf(shared_data / "cmu" / "13.asf")
    return skeleton, parse_amc(shared_data / "cmu" / "13_17.amc", skeleton)


@pytest.fixture(scope="module")
def poses(clip):
    return skeleton_fk(*clip)


def test_upper_arm_is_0_345_m_in_every_frame(poses):
    length = np.linalg.norm(poses["rhumerus"].end - poses["rhumerus"].start, axis=1)
    assert length.shape == (4840,)
    np.testing.assert_allclose(length, 0.345, atol=5e-4)
    assert np.ptp(length) < 1e-12


def test_feet_stay_near_the_floor(poses):
    # shared/reference/cmu-asf-amc.md 3: lowest foot joint 0.01-0.07 m above y = 0
    lowest = np.min([poses[b].end[:, 1] for b in FEET], axis=0)
    assert 0.0 < np.median(lowest) < 0.07
    low, high = np.percentile(lowest, [5, 95])
    assert -0.01 < low and high < 0.08
    # the top of the head stays above the root by a standing person's trunk and neck
    head = poses["head"].end[:, 1] - poses["root"].end[:, 1]
    assert 0.55 < np.median(head) < 0.65


def test_rest_pose_size(clip):
    rest = skeleton_fk(clip[0])
    ends = np.array([p.end[0] for p in rest.values()])
    assert np.ptp(ends[:, 1]) == pytest.approx(1.62, abs=0.01)   # head to toe
    hands = np.array([rest["lfingers"].end[0], rest["rfingers"].end[0]])
    assert np.linalg.norm(hands[0] - hands[1]) == pytest.approx(1.76, abs=0.01)


def _player_fk(skeleton, motion, frame):
    """The CMU player's recursion (shared/reference/cmu-asf-amc.md 3.6), frame by frame:
    M_child = M_parent rot_parent_current R_child with rot = C_parent^-1 C_child and the
    direction in local axes C^-1 d; an independent formulation of the same kinematics."""
    def motion_matrix(name):
        values = motion.values.get(name)
        dofs = motion.dofs.get(name, ())
        r = np.eye(3)
        for k, dof in enumerate(dofs):
            if dof in ("rx", "ry", "rz"):
                r = axis_rotations(values[frame, k], dof[1]) @ r
        return r

    root = motion.values["root"][frame]
    out = {"root": (motion_matrix("root"), root[:3] + skeleton.root_position)}
    axes = {"root": skeleton.root_axis}
    for name in skeleton.order:
        bone = skeleton.bones[name]
        parent = skeleton.parent[name]
        m_parent, p_parent = out[parent]
        rot = axes[parent].T @ bone.axis
        m = m_parent @ rot @ motion_matrix(name)
        local = bone.axis.T @ bone.direction * bone.length
        out[name] = (m, p_parent + m @ local)
        axes[name] = bone.axis
    return {k: v[1] for k, v in out.items()}


def test_matches_the_players_recursion(clip, poses):
    skeleton, motion = clip
    for frame in (0, 714, 2000, 4839):
        player = _player_fk(skeleton, motion, frame)
        for name in skeleton.bones:
            np.testing.assert_allclose(poses[name].end[frame], player[name], atol=1e-12)


def test_arm_platform_equals_whole_skeleton_fk_with_spine_at_rest(clip):
    skeleton, motion = clip
    arm = HumanArm(skeleton)
    whole = skeleton_fk(skeleton, motion, at_rest=SPINE)
    origin = whole["rclavicle"].start
    q = arm_angles(motion)
    frames = arm.fk_all(q)
    np.testing.assert_allclose(frames[:, -1, :3, 3], whole["rhand"].end - origin, atol=1e-12)
    np.testing.assert_allclose(frames[:, -1, :3, :3],
                               whole["rhand"].rotation @ skeleton.bones["rhand"].axis, atol=1e-12)
    marks = arm.landmark_positions(q)
    np.testing.assert_allclose(marks["shoulder"], whole["rclavicle"].end - origin, atol=1e-12)
    np.testing.assert_allclose(marks["elbow"], whole["rhumerus"].end - origin, atol=1e-12)
    np.testing.assert_allclose(marks["wrist"], whole["rwrist"].end - origin, atol=1e-12)
    # holding the spine at rest is what removes the body: the free skeleton's hand differs
    free = skeleton_fk(skeleton, motion, bones=["rhand"])
    moved = free["rhand"].end - free["rclavicle"].start
    assert np.abs(moved - (whole["rhand"].end - origin)).max() > 0.05


def test_subset_of_bones_gives_the_same_poses(clip, poses):
    subset = skeleton_fk(*clip, bones=["rhand"])
    assert "lfoot" not in subset
    np.testing.assert_array_equal(subset["rhand"].end, poses["rhand"].end)
