"""The ``human`` platform (issue 3, req. 2): the right arm as a Skeleton, its frame, limits,
home and standard motions; the built-in generic arm."""

import numpy as np
import pytest

from stx.adapters.human.asf import parse_asf_text
from stx.adapters.human.generic import GENERIC_ASF, generic_skeleton
from stx.adapters.human.platform import HumanArm
from stx.core import InputError, Skeleton
from stx.plugins.registry import load_registry
from stx.plugins.testing import check_platform_class, check_skeleton

JOINTS = ("rclavicle_ry", "rclavicle_rz", "rhumerus_rx", "rhumerus_ry", "rhumerus_rz",
          "rradius_rx", "rwrist_ry", "rhand_rx", "rhand_rz")


@pytest.fixture(scope="module")
def generic():
    return HumanArm()


@pytest.fixture(scope="module")
def subject13(shared_data):
    return HumanArm(asf=shared_data / "cmu" / "13.asf")


def test_registered_and_conforming(generic, subject13):
    reg = load_registry(autoload=False)
    info = reg.platform_info("human")
    assert info.cls is HumanArm and info.distribution == "stx"
    check_platform_class(HumanArm)
    assert HumanArm.joint_names == JOINTS and HumanArm.controller_rate == 120.0
    for arm in (generic, subject13):
        assert isinstance(arm, Skeleton)
        check_skeleton(arm)


def test_limits_come_from_the_asf(subject13):
    lim = subject13.limits
    deg = dict(zip(lim.joint_names, zip(np.degrees(lim.lower), np.degrees(lim.upper))))
    assert deg["rhumerus_rx"] == pytest.approx((-90, 60))
    assert deg["rclavicle_rz"] == pytest.approx((-20, 0))
    assert deg["rwrist_ry"] == pytest.approx((-180, 0))
    assert deg["rhand_rz"] == pytest.approx((-45, 45))
    assert (lim.velocity > 0).all() and (lim.acceleration > 0).all() and (lim.jerk > 0).all()


def test_frame_origin_at_the_clavicle_and_rest_pose_is_the_t_pose(subject13):
    bones = subject13.skeleton.bones
    frames = subject13.fk_all(np.zeros(9))
    np.testing.assert_allclose(frames[0, :3, 3], 0.0, atol=1e-15)  # rclavicle's start
    expected_hand = sum(bones[b].offset for b in
                        ("rclavicle", "rhumerus", "rradius", "rwrist", "rhand"))
    np.testing.assert_allclose(frames[-1, :3, 3], expected_hand, atol=1e-12)
    # 13.asf lengths (units * 0.056444 m): clavicle 3.27864, then 6.1067 + 3.63052 + 1.81526 + 0.583848
    arm_units = 6.1067 + 3.63052 + 1.81526 + 0.583848
    assert frames[-1, 0, 3] == pytest.approx(-0.9009 * 3.27864 * 0.056444 - arm_units * 0.056444,
                                             abs=1e-4)
    np.testing.assert_allclose(subject13.shoulder_rest, bones["rclavicle"].offset)
    assert subject13.segment_lengths["upper_arm"] == pytest.approx(0.3447, abs=1e-4)
    assert subject13.segment_lengths["forearm"] == pytest.approx((3.63052 + 1.81526) * 0.056444,
                                                                 abs=1e-4)


def test_home_hangs_the_arm_down(generic, subject13):
    for arm in (generic, subject13):
        marks = arm.landmark_positions(arm.home)
        upper = marks["elbow"] - marks["shoulder"]
        assert upper @ np.array([0, -1, 0]) / np.linalg.norm(upper) > np.cos(np.radians(2))
        assert (arm.home >= arm.limits.lower).all() and (arm.home <= arm.limits.upper).all()


def _shoulder(arm):
    return arm.shoulder_rest


@pytest.mark.parametrize("which", ["generic", "subject13"])
def test_standard_motions_are_the_named_gestures(which, request):
    arm = request.getfixturevalue(which)
    motions = arm.standard_motions()
    assert set(motions) == {"sweep", "reach", "raise"}
    shoulder = _shoulder(arm)
    reach = sum(arm.segment_lengths.values())
    for name, motion in motions.items():
        assert len(motion) == 50 and motion.duration == pytest.approx(2.0)
        assert motion.joint_names == JOINTS
        assert (motion.positions >= arm.limits.lower - 1e-12).all()
        assert (motion.positions <= arm.limits.upper + 1e-12).all()
    sweep = arm.tool_positions(motions["sweep"].positions) - shoulder
    assert np.abs(sweep[:, 1]).max() < 0.06                      # at shoulder height
    assert sweep[0, 0] < -0.9 * reach and abs(sweep[0, 2]) < 0.05   # out to the right side
    assert sweep[-1, 2] > 0.9 * reach and sweep[-1, 0] > 0.1 * reach   # ahead and across
    azimuth = np.unwrap(np.arctan2(sweep[:, 0], sweep[:, 2]))
    assert (np.diff(azimuth) >= -1e-3).all()                     # one way across
    out = arm.tool_positions(motions["reach"].positions) - shoulder
    distance = np.linalg.norm(out, axis=1)
    assert distance[0] < 0.75 * reach and distance[-1] == pytest.approx(reach, rel=0.02)
    assert (np.diff(distance) > -1e-4).all() and out[-1, 2] > 0.97 * reach
    raised = arm.tool_positions(motions["raise"].positions) - shoulder
    assert raised[0, 1] < -0.97 * reach and raised[-1, 1] > 0.97 * reach
    assert (np.diff(raised[:, 1]) > -1e-3).all()
    middle = raised[np.argmin(np.abs(raised[:, 1]))]
    assert middle[2] > 0.6 * reach                                # passes in front


def test_generic_arm_raises_straight_ahead_cmu_limits_need_a_side_plane(generic, subject13):
    generic.standard_motions()
    subject13.standard_motions()
    assert generic.raise_plane_azimuth == pytest.approx(0.0)
    assert subject13.raise_plane_azimuth == pytest.approx(np.radians(-45))
    raised = generic.tool_positions(generic.standard_motions()["raise"].positions)
    assert np.ptp(raised[:, 0]) < 0.03                            # in the sagittal plane


def test_generic_skeleton_is_a_full_cmu_style_body(shared_data):
    generic = generic_skeleton()
    cmu = HumanArm(asf=shared_data / "cmu" / "13.asf").skeleton
    assert generic.bones.keys() == cmu.bones.keys() and generic.parent == cmu.parent
    for name, bone in generic.bones.items():
        assert bone.dofs == cmu.bones[name].dofs
        np.testing.assert_allclose(bone.axis, cmu.bones[name].axis, atol=1e-6)
    arm = HumanArm()
    assert arm.segment_lengths == pytest.approx({"upper_arm": 0.32, "forearm": 0.255, "hand": 0.07})
    assert arm.parameters == {"asf": None}
    assert "built-in" in arm.skeleton_name


def test_an_asf_without_the_cmu_arm_is_refused():
    bad = parse_asf_text(GENERIC_ASF.replace("    name rradius\n    direction -1 0 0\n"
                                             "    length 0.17\n    axis 180 30 90 XYZ\n    dof rx",
                                             "    name rradius\n    direction -1 0 0\n"
                                             "    length 0.17\n    axis 180 30 90 XYZ\n    dof rx ry"
                                             ).replace("    limits (-10 170)\n  end\n  begin\n    id 27",
                                                       "    limits (-10 170) (-5 5)\n  end\n  begin\n    id 27"))
    with pytest.raises(InputError, match="'rradius' has dofs rx ry"):
        HumanArm(bad)
    with pytest.raises(InputError, match="no such ASF"):
        HumanArm(asf="/nonexistent/13.asf")


def test_definitions_differ_between_subjects(generic, subject13):
    assert generic.definition_hash() != subject13.definition_hash()
    assert HumanArm().definition_hash() == generic.definition_hash()


def test_an_arm_is_keyed_by_its_bones_not_by_where_its_asf_lies(subject13, shared_data,
                                                                 tmp_path, monkeypatch):
    """The same ASF named relatively, or copied, keys the same dictionaries and
    registrations (before, each spelling of the path learned its own); the generic
    skeleton passed parsed is the generic arm, with no file to rebuild it from."""
    import shutil

    copy = tmp_path / "subject.asf"
    shutil.copy(shared_data / "cmu" / "13.asf", copy)
    monkeypatch.chdir(shared_data / "cmu")
    for same in (HumanArm(asf="13.asf"), HumanArm(asf=copy)):
        assert same.definition_hash() == subject13.definition_hash()
        assert same.parameters["asf"] != subject13.parameters["asf"]   # named otherwise
    parsed = HumanArm(generic_skeleton())
    assert parsed.parameters == {"asf": None}
    assert parsed.definition_hash() == HumanArm().definition_hash()
    other = (shared_data / "cmu" / "14.asf")
    assert HumanArm(asf=other).definition_hash() != subject13.definition_hash()


def test_potential_trajectories_stay_within_the_arms_reach(subject13):
    paths = subject13.potential_trajectories(n=200, samples=30, seed=3)
    assert paths.shape == (200, 30, 3)
    clavicle = subject13.skeleton.bones["rclavicle"].length
    reach = sum(subject13.segment_lengths.values())
    # the clavicle turns about the origin, the arm about the clavicle's end
    distance = np.linalg.norm(paths, axis=2)
    assert distance.max() <= clavicle + reach + 1e-9
    # they cover the arm's workspace: in front, above and below the shoulder
    rel = paths.reshape(-1, 3) - subject13.shoulder_rest
    assert rel[:, 1].min() < -0.5 * reach and rel[:, 1].max() > 0.3 * reach
    assert rel[:, 2].max() > 0.5 * reach


@pytest.mark.parametrize("scale, words", [(0.0, "is 0 m long"), (26.0, "is 17.8 m long")])
def test_an_arm_no_human_has_is_refused_at_its_humerus(shared_data, scale, words):
    """Subject 13's right arm is 0.685 m from the shoulder to the end of the hand; a zero
    arm coded into NaN (a traceback from the Lasso) and a 26 times longer one, every bone
    under the ASF's 10 m, put the hand 22 m away."""
    import re

    text = (shared_data / "cmu" / "13.asf").read_text()
    for bone in ("rhumerus", "rradius", "rwrist", "rhand"):
        text = re.sub(rf"(name {bone}\s+direction[^\n]*\n\s*length\s+)(\S+)",
                      lambda m: f"{m.group(1)}{float(m.group(2)) * scale!r}", text)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "name rhumerus" in row) - 2
    with pytest.raises(InputError) as caught:
        HumanArm(parse_asf_text(text, source="13.asf"))
    assert str(caught.value) == (f"13.asf:{line}: the right arm (rhumerus to rhand) {words}; a "
                                 f"human arm is 0.1 to 2 m")
