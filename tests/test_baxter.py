"""Baxter's DH model against the Rethink URDF in ../shared/data, read independently here."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from stx.adapters.baxter import BaxterRightArm


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class Urdf:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}
        for j in root.findall("joint"):  # not the <joint> refs inside <transmission>
            origin = j.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            axis = j.find("axis")
            limit = j.find("limit")
            self.joints[j.find("child").get("link")] = dict(
                name=j.get("name"), type=j.get("type"), parent=j.find("parent").get("link"),
                xyz=np.array(xyz), rot=rpy_matrix(*rpy),
                axis=np.array([float(v) for v in axis.get("xyz").split()]) if axis is not None else None,
                limit=limit)

    def chain(self, tip, base="base"):
        out, link = [], tip
        while link != base:
            joint = self.joints[link]
            out.append(joint)
            link = joint["parent"]
        return out[::-1]

    def pose(self, tip, q: dict, base="base"):
        rot, pos = np.eye(3), np.zeros(3)
        for j in self.chain(tip, base):
            pos = pos + rot @ j["xyz"]
            rot = rot @ j["rot"]
            if j["type"] == "revolute":
                rot = rot @ axis_angle(j["axis"], q.get(j["name"], 0.0))
        return rot, pos


@pytest.fixture(scope="module")
def urdf(shared_data):
    return Urdf(shared_data / "robots" / "baxter" / "baxter.urdf")


def test_hand_frame_matches_the_urdf(urdf):
    robot = BaxterRightArm()  # tool 229.525 mm = Rethink's hand frame
    rng = np.random.default_rng(3)
    worst_pos, worst_rot = 0.0, 0.0
    for q in rng.uniform(robot.limits.lower, robot.limits.upper, size=(200, 7)):
        rot, pos = urdf.pose("right_hand", {f"right_{n}": v for n, v in zip(robot.joint_names, q)})
        pose = robot.fk(q)
        worst_pos = max(worst_pos, np.linalg.norm(pose[:3, 3] - pos))
        worst_rot = max(worst_rot, np.abs(pose[:3, :3] - rot).max())
    # reference: the DH d3 (364.35 mm) is 0.07 mm shorter than the URDF's 364.42 mm
    assert worst_pos < 0.1e-3
    assert worst_rot < 1e-4  # the mount yaw -0.7854 is the URDF's value, not -pi/4


def test_limits_are_the_urdf_limits(urdf):
    robot = BaxterRightArm()
    by_name = {j["name"]: j["limit"] for j in urdf.joints.values()}
    for k, name in enumerate(robot.joint_names):
        limit = by_name[f"right_{name}"]
        assert robot.limits.lower[k] == float(limit.get("lower"))
        assert robot.limits.upper[k] == float(limit.get("upper"))
        assert robot.limits.velocity[k] == float(limit.get("velocity"))


def test_s0_frame_and_tool_length_parameters():
    s0 = BaxterRightArm(frame="s0", tool_length=0.0)
    q = np.zeros(7)
    # the s1 joint sits at (0.069, 0, 0.27035) in the s0 frame (URDF s0 -> s1 origin)
    np.testing.assert_allclose(s0.fk_all(q)[1, :3, 3], [0.069, 0, 0.27035], atol=1e-12)
    # a longer tool extends the tool point along the last frame's z axis
    longer = BaxterRightArm(frame="s0", tool_length=0.1).tool_positions(q)
    np.testing.assert_allclose(longer - s0.tool_positions(q), 0.1 * s0.fk(q)[:3, 2], atol=1e-12)
