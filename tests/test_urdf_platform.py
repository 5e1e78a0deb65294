"""A robot known only by its URDF (the ROS-Industrial Motoman MH5 in ../shared/data) is an stx
platform with a subclass of a few lines, and a transfer target through the generic controller."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from stx.core.registration.chain_motions import arm_frame
from stx.core.urdf import read_urdf_arm
from stx.core.urdf_platform import ACCELERATION_TIME, JERK_TIME, UrdfPlatform
from stx.plugins.registry import load_registry
from stx.plugins.testing import check_platform_class, check_skeleton
from stx.plugins.urdf import urdf_plugin

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def mh5_file(shared_data):
    return shared_data / "robots" / "motoman_mh5" / "mh5.urdf"


@pytest.fixture(scope="module")
def MH5(mh5_file):
    class MH5(UrdfPlatform):
        name = "mh5"
        description = "Yaskawa Motoman MH5 (ROS-Industrial URDF)"
        urdf = mh5_file

    return MH5


def test_the_platform_is_the_file_s_chain_and_limits(MH5, mh5_file):
    check_platform_class(MH5)
    robot = MH5()
    check_skeleton(robot)
    assert robot.joint_names == ("joint_s", "joint_l", "joint_u", "joint_r", "joint_b", "joint_t")
    # README section 3b, from the file
    np.testing.assert_allclose(robot.limits.lower, [-2.9671, -1.1345, -1.0122, -3.3161, -2.1817,
                                                    -6.2831])
    np.testing.assert_allclose(robot.limits.velocity, [2.96, 2.96, 2.96, 3.48, 3.48, 6.97])
    # no acceleration or jerk in a URDF: full speed in 0.375 s, full acceleration in 0.1 s
    np.testing.assert_allclose(robot.limits.acceleration, robot.limits.velocity / ACCELERATION_TIME)
    np.testing.assert_allclose(robot.limits.jerk, robot.limits.acceleration / JERK_TIME)
    q = np.random.default_rng(3).uniform(robot.limits.lower, robot.limits.upper, (50, 6))
    np.testing.assert_allclose(robot.fk(q), read_urdf_arm(mh5_file).chain.fk(q), atol=1e-15)
    assert robot.arm.tip_link == "link_t" and robot.definition()["parameters"] == {}


def test_its_standard_motions_come_from_its_chain(MH5):
    robot = MH5()
    _, shoulder, ahead, length = arm_frame(robot)
    # the L axis: 88 mm ahead of the S axis, 330 mm up (joint_l's origin in the file)
    np.testing.assert_allclose(shoulder, [0.088, 0.0, 0.33], atol=1e-9)
    # from L to the flange stretched: 0.4 (L-U) + ~0.304 (U to flange, the forearm's offsets)
    assert 0.69 < length < 0.72
    motions = robot.standard_motions()
    assert set(motions) == {"sweep", "reach", "raise"}
    for motion in motions.values():
        robot.limits.check_positions(motion.positions)


def test_the_example_transfers_the_demonstration_to_it_and_the_program_verifies(
        mh5_file, tmp_path, monkeypatch):
    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    out = tmp_path / "mh5.csv"
    done = subprocess.run([sys.executable, str(REPO / "examples" / "urdf_robot.py"), str(mh5_file),
                           "--name", "mh5", "--out", str(out), "--trajectories", "1000"],
                          capture_output=True, text=True, env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    assert "via human -> baxter -> mh5, reached 100.0 %" in done.stdout
    registry = load_registry(plugins=[("mh5", urdf_plugin(mh5_file, name="mh5"))])
    controller = registry.controller("mh5")
    from stx.core.verification import verify_trajectory

    program = controller.read(out)
    assert verify_trajectory(controller.platform, program).ok and len(program) > 100


def test_baxter_from_its_urdf_registers_onto_baxter_s_own_model_as_the_identity(
        shared_data, tmp_path):
    """Two models of one arm: the URDF's (standard motions built from its chain) and the
    thesis's DH model (Baxter's own motions). Their tool points differ by 0.07 mm (the upper
    arm, see test_urdf.py), so the registration must come out as the identity."""
    from stx.plugins.transfer import Transfer

    class BaxterFromUrdf(UrdfPlatform):
        name = "baxter_urdf"
        description = "Baxter's right arm from its URDF"
        urdf = shared_data / "robots" / "baxter" / "baxter.urdf"
        tip_link = "right_hand"

    class Plugin:
        from stx.plugins import hookimpl

        @hookimpl
        def stx_platforms(self):
            return [BaxterFromUrdf]

        @hookimpl
        def stx_registration_pairs(self):
            return [("baxter_urdf", "baxter")]

    registry = load_registry(plugins=[("baxter_urdf", Plugin())])
    transform, _ = Transfer(registry, store=tmp_path).chain(registry.platform("baxter"),
                                                            registry.platform("baxter_urdf"))
    assert transform.scale == pytest.approx(1.0, abs=1e-3)
    angle = np.degrees(np.arccos(np.clip((np.trace(transform.rotation) - 1) / 2, -1, 1)))
    assert angle < 0.05  # degrees
    assert np.linalg.norm(transform.translation) < 1e-3  # metres


def test_a_urdf_file_is_a_platform_on_the_command_line(mh5_file, shared_data, tmp_path,
                                                       monkeypatch):
    from clihelpers import assert_one_line_error, run, run_json

    monkeypatch.setenv("STX_HOME", str(tmp_path / "home"))
    fk = run_json("fk", mh5_file, "0,0,0,0,0,0")
    assert fk["platform"] == "motoman_mh5"  # the file's <robot name>
    np.testing.assert_allclose(fk["position"], [0.4795, 0.0, 0.6799], atol=1e-9)
    out = tmp_path / "mh5.json"
    report = run_json("transfer", "--to", mh5_file, "-o", out, "--trajectories", "1000")
    assert report["path"] == ["human", "baxter", "motoman_mh5"]
    assert report["reachable_fraction"] == 1.0 and report["max_deviation"] < 0.002
    assert run_json("verify", out, "--to", mh5_file)["ok"]
    baxter = shared_data / "robots" / "baxter" / "baxter.urdf"
    assert_one_line_error(run("fk", baxter, "0,0,0,0,0,0,0"), 2,
                          "2 tip links below 'base' tie (left_gripper, right_gripper): name one "
                          "as baxter.urdf#LINK")
    # Baxter's robot name is taken by the built-in platform
    assert run_json("fk", f"{baxter}#right_hand", "0,0,0,0,0,0,0")["platform"] == "urdf_baxter"
    assert_one_line_error(run("fk", tmp_path / "none.urdf", "0"), 2, "no URDF file")


def test_two_arms_of_one_file_and_a_hash_in_a_file_name(shared_data, mh5_file, tmp_path):
    registry = load_registry()
    baxter = shared_data / "robots" / "baxter" / "baxter.urdf"
    left = registry.platform_info(f"{baxter}#left_hand")
    right = registry.platform_info(f"{baxter}#right_hand")
    # both are called after <robot name="baxter">, which the built-in platform has taken
    assert (left.name, right.name) == ("urdf_baxter", "urdf_baxter_2")
    assert registry.platform_info(f"{baxter}#left_hand").name == "urdf_baxter"  # once per file
    tips = [registry.platform(name).fk(np.zeros(7))[:3, 3] for name in (left.name, right.name)]
    assert tips[0][1] > 0.5 and tips[1][1] < -0.5  # the left arm reaches left (+y)
    hashed = tmp_path / "mh5#copy.urdf"
    hashed.write_bytes(mh5_file.read_bytes())
    assert registry.platform_info(str(hashed)).name == "motoman_mh5"
    assert registry.platform_info(f"{hashed}#link_b").cls.tip_link == "link_b"


def test_an_arm_whose_tip_does_not_move_is_refused(shared_data, tmp_path):
    from stx.core.errors import InputError

    still = tmp_path / "still.urdf"
    still.write_text('<robot name="still"><link name="a"/><link name="b"/>'
                     '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
                     '<origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>'
                     '<limit lower="-1" upper="1" velocity="1"/></joint></robot>')
    for file, tip in ((still, None), (shared_data / "robots" / "baxter" / "baxter.urdf", "head")):
        with pytest.raises(InputError) as caught:
            type("Still", (UrdfPlatform,), {"name": "still", "urdf": file, "tip_link": tip})
        assert str(caught.value).startswith(f"{file}: tip link ")
        assert "stays within" in str(caught.value) and "no arm to move a tool" in str(caught.value)
