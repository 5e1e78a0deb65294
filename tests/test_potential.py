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


def test_a_joint_of_more_than_one_and_a_half_turns_is_sampled_in_the_turn_at_its_middle():
    from stx.core.limits import JointLimits
    from stx.core.potential import WIDE_RANGE, anchor_ranges, sampling_key

    two_pi = 2 * np.pi
    lower = np.array([-two_pi, -0.5, -3.0, -6.1959])     # a UR5 joint, two others, HP3JC's T
    upper = np.array([two_pi, 1.5, 3.0, 6.1959])
    low, high = anchor_ranges(lower, upper)
    np.testing.assert_allclose(low, [-np.pi, -0.5, -3.0, -np.pi])
    np.testing.assert_allclose(high, [np.pi, 1.5, 3.0, np.pi])
    assert upper[2] - lower[2] < WIDE_RANGE < upper[3] - lower[3]
    paths = potential_joint_paths(lower, upper, n=300, samples=50, rng=3)
    assert (np.abs(paths[..., [0, 3]]) <= np.pi).all()      # never winds beyond one turn
    assert np.ptp(paths[..., 0]) > 0.9 * two_pi              # and covers it
    # the joints of ordinary range draw as before, number for number
    rng = np.random.default_rng(3)
    anchors = rng.uniform(low, high, size=(4, 300, 4))
    np.testing.assert_allclose(paths[:, 0], anchors[0], atol=1e-12)
    limits = JointLimits(tuple("abcd"), lower, upper, np.ones(4), np.ones(4), np.ones(4))
    assert sampling_key(limits) == {"one_turn_joints": [0, 3]}
    ordinary = JointLimits(("b", "c"), lower[1:3], upper[1:3], np.ones(2), np.ones(2), np.ones(2))
    assert sampling_key(ordinary) == {}


def test_the_window_changes_the_cache_keys_of_only_the_platforms_it_applies_to():
    from stx.adapters.motoman import MotomanHP3JC
    from stx.core.dictionary.learning import learning_params
    from stx.core.dictionary.model import VERSION
    from stx.core.dictionary.store import dictionary_key
    from stx.core.hashing import content_hash

    params = learning_params()
    for robot, windowed in ((BaxterRightArm(), False), (MotomanHP3JC(), True)):   # T: 710 deg
        plain = content_hash({"platform": robot.definition(), "params": params,
                              "version": VERSION})
        assert (dictionary_key(robot, params) != plain) == windowed
