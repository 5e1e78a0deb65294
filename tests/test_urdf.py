"""stx.core.urdf: the real Baxter and MH5 URDFs in ../shared/data, and small URDFs written here."""

import os

import numpy as np
import pytest

from stx.adapters.baxter.platform import DH_TABLE_MM, JOINT_NAMES, S0_IN_BASE, BaxterRightArm
from stx.core.errors import InputError
from stx.core.kinematics import dh_chain
from stx.core.urdf import CONTINUOUS_LIMIT, TiedTipsError, read_urdf_arm, urdf_links

# -- helpers -----------------------------------------------------------------


def data_file(shared_data, *parts):
    path = shared_data.joinpath(*parts)
    if not path.is_file():
        if os.environ.get("STX_REQUIRE_DATA"):
            pytest.fail(f"{path} not found")
        pytest.skip(f"{path} not found")
    return path


def rz(t):
    return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])


LIMIT = '<limit lower="-1" upper="1" velocity="2"/>'


def joint(name, parent, child, kind="revolute", body=('<axis xyz="0 0 1"/>', LIMIT)):
    """A <joint> element, one line per sub-element."""
    return [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>', *(f"    {b}" for b in body), "  </joint>"]


def robot(*joints, links=None):
    """A <robot>: ``links`` (by default those the joints name), then the joints."""
    if links is None:
        named = [line.split('"')[1] for j in joints for line in j if " link=" in line]
        links = sorted(set(named))
    lines = ['<?xml version="1.0"?>', '<robot name="test">']
    lines += [f'  <link name="{n}"/>' for n in links]
    for j in joints:
        lines += j
    return "\n".join(lines + ["</robot>", ""])


def write(tmp_path, text, name="bad.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def line_of(text, needle):
    """1-based line of the first line of ``text`` containing ``needle``."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def fails(path, line, *words, **where):
    """read_urdf_arm(path) raises one line 'path:line: ...' containing ``words``."""
    with pytest.raises(InputError) as caught:
        read_urdf_arm(path, **where)
    message = str(caught.value)
    assert message.startswith(f"{path}:{line}: " if line else f"{path}: "), message
    assert "\n" not in message
    for word in words:
        assert word in message, message
    return message


# -- Baxter ------------------------------------------------------------------


@pytest.fixture(scope="module")
def baxter_file(shared_data):
    return data_file(shared_data, "robots", "baxter", "baxter.urdf")


@pytest.fixture(scope="module")
def baxter(baxter_file):
    # `base` is the root (the parent of `torso`, whose child is `right_arm_mount`);
    # `right_hand` is the child of the fixed joint 0.11355 m past right_w2.
    return read_urdf_arm(baxter_file, "base", "right_hand")


def test_baxter_links_and_default_tip(baxter_file):
    links = urdf_links(baxter_file)
    assert len(links) == 49 and links[0] == "base" and "right_hand" in links
    # both grippers end a 7-revolute chain of the same depth: no unique default tip
    fails(baxter_file, None, "left_gripper, right_gripper", "tip_link")
    with pytest.raises(TiedTipsError) as tie:
        read_urdf_arm(baxter_file)
    assert (tie.value.base, tie.value.tips) == ("base", ("left_gripper", "right_gripper"))
    assert read_urdf_arm(baxter_file, tip_link="right_gripper").chain.dof == 7


def test_baxter_right_arm_joints_and_limits(baxter, baxter_file):
    """The table of shared/data/README.md section 3a."""
    assert baxter.chain.joint_names == tuple(f"right_{n}" for n in JOINT_NAMES)
    assert (baxter.base_link, baxter.tip_link, baxter.source) == ("base", "right_hand",
                                                                  str(baxter_file))
    np.testing.assert_array_equal(baxter.lower, [-1.70167993878, -2.147, -3.05417993878, -0.05,
                                                 -3.059, -1.57079632679, -3.059])
    np.testing.assert_array_equal(baxter.upper, [1.70167993878, 1.047, 3.05417993878, 2.618,
                                                 3.059, 2.094, 3.059])
    np.testing.assert_array_equal(baxter.velocity, [1.5, 1.5, 1.5, 1.5, 4, 4, 4])
    # fixed torso_t0 (identity) and right_torso_arm_mount fold into the base
    np.testing.assert_allclose(baxter.chain.base[:3, :3], rz(-0.7854), atol=1e-15)
    np.testing.assert_allclose(baxter.chain.base[:3, 3], [0.024645, -0.219645, 0.118588])
    np.testing.assert_allclose(baxter.chain.joints[0].origin[:3, 3], [0.055695, 0, 0.011038])
    np.testing.assert_allclose(baxter.chain.tool[:3, 3], [0, 0, 0.11355])


def test_baxter_fk_matches_the_dh_model_but_for_d3(baxter):
    """BaxterRightArm's frame is Baxter's `base` and its default tool point (d7 =
    229.525 mm = w2's 115.975 + right_hand's 113.55) is `right_hand`. Its DH
    upper arm d3 = 364.35 mm; the URDF's is e0's x 102 mm + e1's z 262.42 mm =
    364.42 mm, along the upper arm: the tool points differ by exactly 0.07 mm in
    every configuration, and with d3 = 364.42 mm they agree."""
    dh = BaxterRightArm()
    rng = np.random.default_rng(7)
    q = rng.uniform(dh.limits.lower, dh.limits.upper, size=(200, 7))
    urdf_pose, dh_pose = baxter.chain.fk(q), dh.fk(q)
    gap = np.linalg.norm(urdf_pose[:, :3, 3] - dh_pose[:, :3, 3], axis=1)
    np.testing.assert_allclose(gap, 0.07e-3, atol=1e-9)
    np.testing.assert_allclose(urdf_pose[:, :3, :3], dh_pose[:, :3, :3], atol=1e-9)
    rows = [(o, (364.42 if k == 2 else 229.525 if d is None else d) / 1000, a / 1000, al)
            for k, (o, d, a, al) in enumerate(DH_TABLE_MM)]
    fixed = dh_chain(JOINT_NAMES, rows, base=S0_IN_BASE)
    np.testing.assert_allclose(baxter.chain.fk(q), fixed.fk(q), atol=1e-9)


# -- Motoman MH5 -------------------------------------------------------------


@pytest.fixture(scope="module")
def mh5(shared_data):
    return read_urdf_arm(data_file(shared_data, "robots", "motoman_mh5", "mh5.urdf"))


def test_mh5_defaults_and_limits(mh5):
    """Root base_link, tip link_t; README section 3b."""
    assert (mh5.base_link, mh5.tip_link) == ("base_link", "link_t")
    assert mh5.chain.joint_names == ("joint_s", "joint_l", "joint_u", "joint_r", "joint_b",
                                     "joint_t")
    np.testing.assert_array_equal(mh5.lower, [-2.9671, -1.1345, -1.0122, -3.3161, -2.1817, -6.2831])
    np.testing.assert_array_equal(mh5.upper, [2.9671, 2.6180, 3.2218, 3.3161, 2.1817, 6.2831])
    np.testing.assert_array_equal(mh5.velocity, [2.96, 2.96, 2.96, 3.48, 3.48, 6.97])


def test_mh5_fk_by_hand(mh5):
    # every rpy is 0, so at q = 0 the link_t origin is the sum of the joint xyz:
    # x = 0.0880 (l) + 0.0715 (r) + 0.2335 (b) + 0.0865 (t) = 0.4795
    # z = 0.1990 (s) + 0.1310 (l) + 0.3100 (u) + 0.0399 (r) = 0.6799
    zero = np.array([0.4795, 0.0, 0.6799])
    np.testing.assert_allclose(mh5.chain.tool_positions(np.zeros(6)), zero, atol=1e-12)
    # joint_s (axis +z through the origin) at 90 deg turns that point about z: x -> y
    q = np.radians([90, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(mh5.chain.tool_positions(q), [0, 0.4795, 0.6799], atol=1e-12)
    # joint_l (axis +y) sits at (0.088, 0, 0.330); +90 deg about y maps (dx, dz) to (dz, -dx):
    # (0.3915, 0.3499) -> (0.3499, -0.3915), tool at (0.4379, 0, -0.0615)
    q = np.radians([0, 90, 0, 0, 0, 0])
    np.testing.assert_allclose(mh5.chain.tool_positions(q), [0.4379, 0, -0.0615], atol=1e-12)


# -- small synthetic URDFs ---------------------------------------------------


def test_rpy_is_fixed_axis_x_then_y_then_z(tmp_path):
    text = robot(joint("j", "l0", "l1", body=('<origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963"/>',
                                              '<axis xyz="0 0 1"/>', LIMIT)),
                 joint("tool", "l1", "l2", "fixed", body=('<origin xyz="1 0 0"/>',)))
    arm = read_urdf_arm(write(tmp_path, text, "yaw.urdf"))
    assert (arm.tip_link, arm.chain.dof) == ("l2", 1)
    # yaw 90 deg turns the tool's x offset onto +y; q = 90 deg more onto -x
    np.testing.assert_allclose(arm.chain.tool_positions([0.0]), [0.1, 1.2, 0.3], atol=1e-7)
    np.testing.assert_allclose(arm.chain.tool_positions([np.pi / 2]), [-0.9, 0.2, 0.3], atol=1e-7)
    # roll 90 then yaw 90 (fixed axes): z -> -y -> x. (Yaw first would give z -> -y.)
    text = robot(joint("j", "l0", "l1", body=('<origin rpy="1.5707963268 0 1.5707963268"/>',
                                              '<axis xyz="1 0 0"/>', LIMIT)),
                 joint("tool", "l1", "l2", "fixed", body=('<origin xyz="0 0 1"/>',)))
    arm = read_urdf_arm(write(tmp_path, text, "rpy.urdf"))
    np.testing.assert_allclose(arm.chain.tool_positions([0.0]), [1, 0, 0], atol=1e-10)
    np.testing.assert_allclose(arm.chain.fk([0.0])[:3, :3], [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
                               atol=1e-10)


def test_fixed_joints_fold_into_base_origins_and_tool(tmp_path):
    mount = '<origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>'
    text = robot(joint("mount", "l0", "l1", "fixed", body=(mount,)),
                 joint("a", "l1", "l2"),
                 joint("spacer", "l2", "l3", "fixed", body=('<origin xyz="2 0 0"/>',)),
                 joint("b", "l3", "l4"),
                 joint("flange", "l4", "l5", "fixed", body=('<origin xyz="0 0.5 0"/>',)),
                 links=[f"l{i}" for i in range(6)])
    arm = read_urdf_arm(write(tmp_path, text, "fixed.urdf"))
    assert arm.chain.joint_names == ("a", "b") and arm.tip_link == "l5"
    np.testing.assert_allclose(arm.chain.base[:3, :3], rz(np.pi / 2), atol=1e-10)
    np.testing.assert_allclose(arm.chain.base[:3, 3], [0, 0, 1])
    np.testing.assert_allclose(arm.chain.joints[0].origin, np.eye(4))
    np.testing.assert_allclose(arm.chain.joints[1].origin[:3, 3], [2, 0, 0])
    np.testing.assert_allclose(arm.chain.tool[:3, 3], [0, 0.5, 0])
    # q = 0: the base's yaw turns local x onto world y and local y onto -x, so the
    # spacer puts b at (0, 2, 1) and the flange adds (-0.5, 0, 0)
    np.testing.assert_allclose(arm.chain.tool_positions([0, 0]), [-0.5, 2, 1], atol=1e-12)
    # b at 90 deg turns the flange's local (0, 0.5, 0) onto (-0.5, 0, 0), the base onto (0, -0.5, 0)
    np.testing.assert_allclose(arm.chain.tool_positions([0, np.pi / 2]), [0, 1.5, 1], atol=1e-12)


def test_continuous_joint_and_default_axis(tmp_path):
    text = robot(joint("spin", "l0", "l1", "continuous", body=('<limit velocity="3"/>',)),
                 joint("tool", "l1", "l2", "fixed", body=('<origin xyz="0 1 0"/>',)))
    arm = read_urdf_arm(write(tmp_path, text, "spin.urdf"))
    assert CONTINUOUS_LIMIT == 2 * np.pi
    np.testing.assert_array_equal(arm.lower, [-2 * np.pi])
    np.testing.assert_array_equal(arm.upper, [2 * np.pi])
    np.testing.assert_array_equal(arm.velocity, [3.0])
    # no <axis>: x, so +90 deg takes the tool at +y to +z
    np.testing.assert_allclose(arm.chain.joints[0].axis, [1, 0, 0])
    np.testing.assert_allclose(arm.chain.tool_positions([np.pi / 2]), [0, 0, 1], atol=1e-12)


def test_default_tip_rule(tmp_path):
    links = ["root", "a1", "two_rot", "b1", "slider", "c1", "c2", "two_rot_deep", "one"]
    branches = [joint("ja1", "root", "a1"), joint("ja2", "a1", "two_rot", "continuous",
                                                  body=('<limit velocity="1"/>',)),
                joint("jb1", "root", "b1"), joint("jb2", "b1", "slider", "prismatic"),
                joint("jd", "root", "one")]
    deep = [joint("jc1", "root", "c1"), joint("jc2", "c1", "c2"),
            joint("jc3", "c2", "two_rot_deep", "fixed", body=())]
    # most movable joints (2) tie three ways; two rotating beat one; the deepest wins
    assert read_urdf_arm(write(tmp_path, robot(*branches, *deep, links=links))).tip_link \
        == "two_rot_deep"
    without_deep = robot(*branches, links=links[:-4] + ["one"])
    arm = read_urdf_arm(write(tmp_path, without_deep))
    assert (arm.tip_link, arm.chain.joint_names) == ("two_rot", ("ja1", "ja2"))
    # an explicit base: the rule applies to its subtree only
    assert read_urdf_arm(write(tmp_path, without_deep), base_link="a1").tip_link == "two_rot"
    # movable joints count first, prismatic ones too: then the chain is refused
    text = robot(joint("p", "l0", "l1", "prismatic"), joint("q", "l1", "l2"),
                 joint("r", "l0", "l3"))
    fails(write(tmp_path, text), line_of(text, '"p"'), "joint 'p' is prismatic")


# -- errors ------------------------------------------------------------------


def test_unreadable_or_not_xml(tmp_path):
    fails(tmp_path / "missing.urdf", None, "cannot read the file", "No such file")
    fails(tmp_path, None, "cannot read the file")  # a directory
    path = write(tmp_path, '<?xml version="1.0"?>\n<robot name="x">\n  <link name="a">\n</robot>\n')
    fails(path, 4, "not XML", "mismatched tag")
    fails(write(tmp_path, ""), 1, "not XML", "no element found")
    fails(write(tmp_path, '<?xml version="1.0"?>\n<sdf/>\n'), 2, "root element is <sdf>")


@pytest.mark.parametrize("drop, words", [("parent", "no <parent link=...>"),
                                         ("child", "no <child link=...>")])
def test_joint_without_parent_or_child(tmp_path, drop, words):
    lines = [line for line in joint("j", "l0", "l1") if f"<{drop} " not in line]
    text = robot(lines)
    fails(write(tmp_path, text), line_of(text, "<joint "), "'j'", words)


def test_tree_errors(tmp_path):
    text = robot(joint("j", "l0", "nowhere"), links=("l0", "l1"))
    fails(write(tmp_path, text), line_of(text, '"nowhere"'), "no link 'nowhere'")
    text = robot(joint("j", "l0", "l1", "sliding"))
    fails(write(tmp_path, text), line_of(text, "<joint "), "type 'sliding'")
    text = robot(joint("j", "l0", "l1"), joint("k", "l2", "l1"))
    fails(write(tmp_path, text), line_of(text, '"k"'), "link 'l1' has two parents", "'j' and 'k'")
    text = robot(joint("j", "l0", "l1"), joint("k", "l1", "l0"), links=("l0", "l1"))
    fails(write(tmp_path, text), line_of(text, '"k"'), "cycle through link 'l0'")
    text = robot(joint("j", "l0", "l1"), links=("l0", "l1", "l0"))
    fails(write(tmp_path, text), 5, "repeated name: 'l0'")  # lines 3-5: l0, l1, l0
    text = robot(joint("j", "l0", "l1"), joint("k", "l2", "l3"))
    fails(write(tmp_path, text), None, "2 root links (l0, l2)", "give base_link")


def test_base_and_tip_errors(tmp_path):
    text = robot(joint("j", "l0", "l1"), joint("f", "l1", "l2", "fixed", body=()),
                 links=("l0", "l1", "l2", "l3"))  # l3: a second root
    path = write(tmp_path, text)
    fails(path, None, "no base link 'torso'", "links are l0, l1, l2, l3", base_link="torso")
    fails(path, None, "no tip link 'hand'", base_link="l0", tip_link="hand")
    fails(path, None, "'l0' is not below base link 'l1'", base_link="l1", tip_link="l0")
    fails(path, None, "'l3' is not below", base_link="l0", tip_link="l3")
    fails(path, None, "no revolute joint between 'l1' and 'l2'", base_link="l1", tip_link="l2")
    fails(path, None, "no revolute joint between 'l0' and 'l0'", base_link="l0", tip_link="l0")


@pytest.mark.parametrize("kind", ["prismatic", "floating", "planar"])
def test_non_revolute_joint_on_the_path(tmp_path, kind):
    text = robot(joint("j", "l0", "l1"), joint("slide", "l1", "l2", kind))
    fails(write(tmp_path, text), line_of(text, '"slide"'), f"joint 'slide' is {kind}",
          "revolute only")
    assert read_urdf_arm(write(tmp_path, text), tip_link="l1").chain.dof == 1  # off the path


def test_mimic_joint(tmp_path):
    text = robot(joint("j", "l0", "l1"), joint("m", "l1", "l2", body=(
        '<axis xyz="0 0 1"/>', LIMIT, '<mimic joint="j" multiplier="2"/>')))
    fails(write(tmp_path, text), line_of(text, "<mimic"), "'m'", "<mimic> is not supported")


@pytest.mark.parametrize("element, words", [
    ('<origin xyz="0 0 one"/>', "<origin> xyz='0 0 one' is not 3 finite numbers"),
    ('<origin xyz="0 0"/>', "xyz='0 0' is not 3"),
    ('<origin rpy="0 0 0 0"/>', "rpy='0 0 0 0' is not 3"),
    ('<origin rpy="0 nan 0"/>', "rpy='0 nan 0'"),
    ('<axis xyz="0 1"/>', "<axis> xyz='0 1' is not 3"),
    ('<axis xyz="0 0 0"/>', "the axis is zero"),
    ('<limit lower="1" upper="1" velocity="2"/>', "lower limit 1 rad is not below upper limit 1"),
    ('<limit lower="-1" upper="x" velocity="2"/>', "upper='x' is not a finite number"),
    ('<limit lower="-1" upper="1" velocity="0"/>', "velocity limit 0 rad/s is below 0.01 rad/s"),
    ('<limit lower="-1" upper="1" velocity="-3"/>', "velocity limit -3 rad/s is below 0.01 rad/s"),
    ('<limit lower="-1" upper="1" velocity="inf"/>', "velocity='inf' is not a finite number"),
    ('<limit lower="-1" upper="1"/>', "<limit> has no velocity="),
    # beyond what stx can retime (a velocity of 1e-300 rad/s tried to allocate terabytes)
    ('<limit lower="-1" upper="1" velocity="1e-300"/>', "velocity limit 1e-300 rad/s is below 0.01"),
    ('<limit lower="-1" upper="1" velocity="0.009"/>', "velocity limit 0.009 rad/s is below 0.01"),
    ('<limit lower="-13" upper="1" velocity="2"/>', "limits [-13, 1] rad go beyond two turns"),
    ('<limit lower="-1" upper="1e300" velocity="2"/>', "[-1, 1e+300] rad go beyond two turns"),
    ('<origin xyz="0 0 1e200"/>', "<origin> xyz has a component of 1e+200 m, more than 100 m"),
    ('<origin xyz="60 0 -100.1"/>', "xyz has a component of 100.1 m"),
])
def test_bad_numbers(tmp_path, element, words):
    body = (element,) if element.startswith("<limit") else (element, LIMIT)
    text = robot(joint("j", "l0", "l1", body=body))
    fails(write(tmp_path, text), line_of(text, element), "joint 'j'", words)


def test_limits_at_the_edges_of_the_ranges(tmp_path):
    text = robot(joint("j", "l0", "l1", body=(
        '<origin xyz="0 -100 100"/>', '<limit lower="-12.566" upper="12.566" velocity="0.01"/>')),
        joint("k", "l1", "l2", body=('<limit lower="-1" upper="1" velocity="100"/>',)),
        joint("m", "l2", "l3", body=('<limit lower="-1" upper="1" velocity="1e300"/>',)))
    arm = read_urdf_arm(write(tmp_path, text))
    # a speed beyond any joint's (a placeholder: Baxter's head_pan says 10000) is taken as 100
    np.testing.assert_array_equal(arm.velocity, [0.01, 100, 100])
    np.testing.assert_array_equal(arm.lower, [-12.566, -1, -1])


@pytest.mark.parametrize("name, words", [
    ("\u00e91", "joint name '\u00e91' is not a plain name"),
    ("a,b", "joint name 'a,b' is not a plain name"),
    ("", "joint name '' is not a plain name"),
    ("1st", "joint name '1st' is not a plain name"),
    ("two words", "'two words' is not a plain name"),
])
def test_joint_names_that_cannot_name_a_column(tmp_path, name, words):
    text = robot(joint("ok", "l0", "l1"), joint(name, "l1", "l2"))
    fails(write(tmp_path, text), line_of(text, f'name="{name}"'), words)


def test_joint_names_missing_or_repeated(tmp_path):
    text = robot(joint("j1", "l0", "l1"), joint("j1", "l1", "l2"))
    second = [i for i, line in enumerate(text.splitlines(), 1) if 'name="j1"' in line][1]
    fails(write(tmp_path, text), second, "joint name 'j1' is used twice")
    text = robot(joint("j1", "l0", "l1"), joint("j2", "l1", "l2"))
    text = text.replace('<joint name="j2"', "<joint")
    fails(write(tmp_path, text), line_of(text, '<joint type="revolute"'), "joint name None")
    # names that ROS allows
    text = robot(joint("arm/shoulder_pan", "l0", "l1"), joint("_elbow-1.b", "l1", "l2"))
    assert read_urdf_arm(write(tmp_path, text)).chain.joint_names == \
        ("arm/shoulder_pan", "_elbow-1.b")


def test_missing_limits(tmp_path):
    text = robot(joint("j", "l0", "l1", body=('<axis xyz="0 0 1"/>',)))
    fails(write(tmp_path, text), line_of(text, "<joint "), "revolute joint 'j' has no <limit>")
    text = robot(joint("c", "l0", "l1", "continuous", body=()))
    fails(write(tmp_path, text), line_of(text, "<joint "), "continuous joint 'c' has no <limit>")
    text = robot(joint("c", "l0", "l1", "continuous", body=('<limit effort="1"/>',)))
    fails(write(tmp_path, text), line_of(text, "<limit"), "'c'", "no velocity=")
