import numpy as np
import pytest

from stx.core import CartesianPath, JointLimits, JointTrajectory, LimitError, Sim3, ValidationError
from stx.core.sim3 import rotation_about


def make_path(n=5, **kw):
    t = np.linspace(0, 1, n)
    return CartesianPath(t, np.c_[t, t ** 2, np.zeros(n)], frame="human", **kw)


def test_path_holds_read_only_copies():
    pos = np.zeros((3, 3))
    path = CartesianPath([0, 1, 2], pos)
    pos[0, 0] = 9.0
    assert path.positions[0, 0] == 0.0
    with pytest.raises(ValueError):
        path.positions[0, 0] = 1.0
    assert len(path) == 3 and path.duration == 2.0


@pytest.mark.parametrize("t, positions, message", [
    ([0, 1, 1], np.zeros((3, 3)), "not increasing"),
    ([0, 2, 1], np.zeros((3, 3)), "not increasing"),
    ([0, np.nan, 2], np.zeros((3, 3)), "non-finite"),
    ([0, 1, 2], np.zeros((3, 2)), "shape"),
    ([0, 1, 2], np.zeros((4, 3)), "shape"),
    ([0, 1, 2], [[0, 0, 0], [0, np.inf, 0], [0, 0, 0]], "non-finite value inf at index \\(1, 1\\)"),
    ([], np.zeros((0, 3)), "empty"),
    ([0, 1, 2], [["a", 0, 0]] * 3, "not numeric"),
])
def test_path_rejects_bad_arrays(t, positions, message):
    with pytest.raises(ValidationError, match=message):
        CartesianPath(t, positions)


def test_path_rejects_non_orthonormal_orientations():
    rot = np.repeat(np.eye(3)[None], 5, axis=0)
    make_path(orientations=rot)  # valid
    rot = rot.copy()
    rot[2] *= 1.1
    with pytest.raises(ValidationError, match="orientations at index 2 is not orthonormal"):
        make_path(orientations=rot)


def test_path_landmarks_are_checked_and_transformed():
    path = make_path(landmarks={"elbow": np.ones((5, 3))})
    with pytest.raises(ValidationError, match="landmark 'elbow'"):
        make_path(landmarks={"elbow": np.ones((4, 3))})
    t = Sim3(2.0, rotation_about((0, 0, 1), np.pi / 2), (1, 0, 0))
    moved = path.transformed(t, "baxter")
    assert moved.frame == "baxter"
    np.testing.assert_allclose(moved.positions, t.apply(path.positions))
    np.testing.assert_allclose(moved.landmarks["elbow"], t.apply(np.ones((5, 3))))


def test_path_resampling_interpolates_linearly():
    path = make_path(n=3)  # t = 0, .5, 1 ; x = t, y = t^2
    r = path.resampled([0.25, 0.75])
    np.testing.assert_allclose(r.positions[:, 0], [0.25, 0.75])
    np.testing.assert_allclose(r.positions[:, 1], [0.125, 0.625])
    with pytest.raises(ValidationError, match="leave the path's span"):
        path.resampled([0.5, 2.0])


def test_joint_trajectory_validation():
    traj = JointTrajectory([0, 1], [[0, 1], [2, 3]], ("a", "b"))
    np.testing.assert_array_equal(traj.column("b"), [1, 3])
    with pytest.raises(ValidationError, match="not unique"):
        JointTrajectory([0, 1], [[0, 1], [2, 3]], ("a", "a"))
    with pytest.raises(ValidationError, match="shape"):
        JointTrajectory([0, 1], [[0, 1, 2], [2, 3, 4]], ("a", "b"))
    with pytest.raises(ValidationError, match="velocities"):
        JointTrajectory([0, 1], [[0, 1], [2, 3]], ("a", "b"), velocities=[[0, np.nan], [0, 0]])


def make_limits():
    return JointLimits(("a", "b"), [-1, -2], [1, 2], [1, 2], [3, 4], [10, 20])


def test_joint_trajectory_reordered_moves_every_column_with_its_joint():
    t = np.array([0.0, 1.0])
    q = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    traj = JointTrajectory(t, q, ("a", "b", "c"), 10 * q, 100 * q)
    back = traj.reordered(("c", "a", "b"))
    assert back.joint_names == ("c", "a", "b")
    np.testing.assert_array_equal(back.positions, [[3.0, 1.0, 2.0], [6.0, 4.0, 5.0]])
    np.testing.assert_array_equal(back.velocities, 10 * back.positions)
    np.testing.assert_array_equal(back.accelerations, 100 * back.positions)
    with pytest.raises(ValidationError, match=r"trajectory joints \['a', 'b', 'c'\] are not "
                                              r"ur5's \['a', 'b', 'd'\]"):
        traj.reordered(("a", "b", "d"), "ur5's")


def test_limits_validation_and_scaling():
    lim = make_limits()
    with pytest.raises(ValidationError, match="joint 'b': lower limit"):
        JointLimits(("a", "b"), [-1, 2], [1, 2], [1, 2], [3, 4], [10, 20])
    with pytest.raises(ValidationError, match="joint 'a': velocity limit must be positive"):
        JointLimits(("a", "b"), [-1, -2], [1, 2], [0, 2], [3, 4], [10, 20])
    half = lim.scaled(0.5)
    np.testing.assert_allclose(half.velocity, [0.5, 1])
    np.testing.assert_allclose(half.acceleration, [0.75, 1])
    np.testing.assert_allclose(half.jerk, [1.25, 2.5])
    with pytest.raises(ValidationError):
        lim.scaled(1.5)
    over = lim.with_overrides({"b": {"velocity": 0.1}})
    assert over.velocity[1] == 0.1 and over.velocity[0] == 1
    with pytest.raises(ValidationError, match="no joint 'c'"):
        lim.with_overrides({"c": {"velocity": 1}})


def test_limits_name_the_first_violation():
    lim = make_limits()
    lim.check_positions([[0, 0], [1, 2]])
    with pytest.raises(LimitError, match="waypoint 1 is outside the limits of joint 'b'"):
        lim.check_positions([[0, 0], [0.5, 2.5], [3, 3]])
