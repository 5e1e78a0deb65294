import numpy as np

from stx.adapters.baxter import BaxterRightArm
from stx.core.potential import potential_joint_paths


def test_paths_pass_through_their_anchors_and_stay_in_limits():
    lower, upper = np.array([-1.0, 0.0]), np.array([1.0, 2.0])
    rng = np.random.default_rng(5)
    paths = potential_joint_paths(lower, upper, n=200, samples=4, anchors=4, rng=5)
    anchors = rng.uniform(lower, upper, size=(4, 200, 2))  # the same draws
    np.testing.assert_allclose(paths, np.moveaxis(anchors, 0, 1), atol=1e-12)
    dense = potential_joint_paths(lower, upper, n=200, samples=301, rng=5)
    assert (dense >= lower).all() and (dense <= upper).all()
    # dense samples at 0, 100, 200, 300 are the anchors
    np.testing.assert_allclose(dense[:, ::100], paths, atol=1e-12)


def test_paths_are_smooth():
    paths = potential_joint_paths([-3.0], [3.0], n=100, samples=200, rng=1)[..., 0]
    step = np.abs(np.diff(paths, axis=1)).max()
    # PCHIP slopes are at most 3x the steepest secant: 6 rad over a third of the path
    assert step <= 3 * (6.0 / (1 / 3)) / 199


def test_tool_paths_are_seeded_and_reproducible():
    robot = BaxterRightArm()
    a = robot.potential_trajectories(n=50, samples=30, seed=7)
    b = robot.potential_trajectories(n=50, samples=30, seed=7)
    c = robot.potential_trajectories(n=50, samples=30, seed=8)
    assert a.shape == (50, 30, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    reach = np.linalg.norm(a - robot.fk_all(robot.home)[0, :3, 3], axis=-1)
    # never further from the s0 joint than the sum of the DH lengths
    links = 0.27035 + 0.069 + 0.36435 + 0.069 + 0.37429 + 0.01 + 0.229525
    assert reach.max() <= links
