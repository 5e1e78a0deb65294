"""The built-in demonstration that stx transfer uses without a clip."""

import numpy as np

from stx.adapters.human import HumanArm
from stx.adapters.human.demo import builtin_demonstration


def test_demo_is_a_smooth_human_recording_within_the_arm_limits():
    arm = HumanArm()
    rec = builtin_demonstration(arm)
    assert rec.platform == "human" and rec.path.frame == "human"
    assert len(rec.path) == 900 and np.allclose(np.diff(rec.path.t), 1 / 120)
    arm.limits.check_positions(rec.joints.positions)
    # the path is the arm's own forward kinematics of the joint angles
    np.testing.assert_allclose(rec.path.positions, arm.tool_positions(rec.joints.positions), atol=1e-12)
    speed = np.linalg.norm(np.diff(rec.path.positions, axis=0), axis=1) * 120
    assert 0.05 < speed.max() < 1.0           # a calm wiping motion, m/s
    assert rec.notes["direction_error_deg"] < 0.1
    # three loops: the hand comes down through its mean height three times
    y = rec.path.positions[:, 1] - rec.path.positions[:, 1].mean()
    assert ((y[:-1] > 0) & (y[1:] <= 0)).sum() == 3
    assert set(rec.path.landmarks) == {"shoulder", "elbow", "wrist"}
