"""HP3JC inverse kinematics: closed form (all 8 branches), branch continuity, limits, reach."""

import numpy as np
import pytest

from stx.adapters.baxter import BaxterRightArm
from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.closed_form import (BRANCH_NAMES, HP3JCGeometry, all_branches,
                                              planar_wrist_solutions, within_limits, wrap)
from stx.adapters.motoman.ik import solve_path, solve_poses
from stx.adapters.motoman.orientation import tool_down_rotation
from stx.core import CartesianPath, InputError, ValidationError

ROBOT = MotomanHP3JC()
GEOM = HP3JCGeometry(ROBOT)
TOL = 1e-5 * 1e-3      # 0.01 mm is the requirement; the closed form does far better


def random_configs(n, seed=0, robot=ROBOT):
    return np.random.default_rng(seed).uniform(robot.limits.lower, robot.limits.upper, (n, 6))


def smooth_joint_path(n=3000, seed=3, fraction=0.6, robot=ROBOT):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 30, n)
    lo, hi = robot.limits.lower, robot.limits.upper
    q = (lo + hi) / 2 + (hi - lo) / 2 * fraction * np.sin(
        np.outer(t, rng.uniform(0.05, 0.3, 6)) + rng.uniform(0, 6, 6))
    return t, q


def test_every_branch_round_trips_fk_ik_fk():
    q = random_configs(3000, seed=1)
    poses = ROBOT.fk(q)
    sols, reach = all_branches(GEOM, poses[:, :3, 3], poses[:, :3, :3])
    assert reach.all()                               # each pose came from a configuration
    back = ROBOT.fk(sols)                            # (n, 8, 4, 4)
    pos_err = np.linalg.norm(back[..., :3, 3] - poses[:, None, :3, 3], axis=-1)
    rot_err = np.abs(back[..., :3, :3] - poses[:, None, :3, :3]).max(axis=(-1, -2))
    assert pos_err.max() < TOL
    assert rot_err.max() < 1e-7
    # the configuration the pose came from is one of the 8 (R, T modulo 2 pi)
    assert np.abs(wrap(sols - q[:, None, :])).max(axis=2).min(axis=1).max() < 1e-8
    # and the 8 are distinct solutions: no two coincide away from singularities
    pair = np.abs(wrap(sols[:, :, None] - sols[:, None, :])).max(axis=-1)
    pair[:, np.arange(8), np.arange(8)] = np.inf
    assert np.median(pair.min(axis=(1, 2))) > 0.1


def test_every_in_limit_branch_is_found_by_the_path_solver():
    q = random_configs(500, seed=2)
    poses = ROBOT.fk(q)
    result = solve_poses(ROBOT, poses[:, :3, 3], poses[:, :3, :3])
    assert result.valid.all()
    assert result.position_error.max() < TOL
    assert (result.q >= ROBOT.limits.lower).all() and (result.q <= ROBOT.limits.upper).all()


def test_zero_pose_and_the_reach_by_hand():
    pose = ROBOT.fk(np.zeros(6))
    sols, reach = all_branches(GEOM, pose[None, :3, 3], pose[None, :3, :3])
    assert np.abs(wrap(sols[0, 0])).max() < 1e-12          # front / elbow up / no-flip = zeros
    assert BRANCH_NAMES[0] == "front/up/noflip"
    # The forearm as one link: 270 mm with the 30 mm U offset, hypot = 271.66 mm.
    assert GEOM.c == pytest.approx(np.hypot(0.03, 0.27))
    # A wrist centre just inside / outside a2 + c from the L axis (0, 0, 0.157).
    rot = np.broadcast_to(tool_down_rotation(ROBOT), (2, 3, 3))
    reach_r = 0.26 + GEOM.c
    wrist = np.array([[reach_r - 1e-6, 0, 0.157], [reach_r + 1e-6, 0, 0.157]])
    tool = wrist - GEOM.l6 * rot[:, :, 2]
    _, reach = all_branches(GEOM, tool, rot)
    assert reach[0].all() and not reach[1].any()


def test_tool_down_points_the_approach_along_minus_z():
    rot = tool_down_rotation(ROBOT)
    np.testing.assert_allclose(-rot[:, 2], [0, 0, -1], atol=1e-12)   # approach is -z6


def test_smooth_path_is_followed_without_jumps_through_singularities():
    t, q = smooth_joint_path()
    poses = ROBOT.fk(q)
    result = solve_poses(ROBOT, poses[:, :3, 3], poses[:, :3, :3], t=t)
    assert result.ok
    # this path crosses the elbow, shoulder and wrist singularities (labels switch) ...
    assert len(np.unique(result.branch)) >= 4
    # ... and the solver stays on the same continuous joint path
    assert np.abs(wrap(result.q - q)).max() < 1e-7
    true_step = np.abs(np.diff(q, axis=0)).max()
    assert result.largest_step()["value"] <= true_step + 1e-7
    traj = result.to_trajectory()
    np.testing.assert_array_equal(traj.t, t)
    assert traj.joint_names == ROBOT.joint_names


def test_start_configuration_selects_the_branch():
    t, q = smooth_joint_path(n=400, seed=5, fraction=0.3)
    poses = ROBOT.fk(q)
    sols, _ = all_branches(GEOM, poses[:1, :3, 3], poses[:1, :3, :3])
    ok = within_limits(GEOM, sols[0])
    assert ok.sum() >= 2
    for b in np.nonzero(ok)[0]:
        result = solve_poses(ROBOT, poses[:, :3, 3], poses[:, :3, :3], t=t, start=sols[0, b])
        assert result.branch[0] == b
        if np.abs(wrap(sols[0, b] - q[0])).max() < 1e-9:     # the path's own branch
            assert np.abs(wrap(result.q - q)).max() < 1e-7


def test_limits_are_respected_and_blocked_frames_flagged():
    # Drive L beyond its upper limit on the middle frames: the other branches
    # cannot reach those poses within the limits either (S, L, U fixed by the pose).
    robot = MotomanHP3JC(limit_margin_deg=5)
    t = np.linspace(0, 2, 201)
    q = np.zeros((201, 6))
    q[:, 1] = np.radians(np.linspace(100, 148, 201))      # L upper limit is 145 deg
    q[:, 4] = np.radians(-60)
    poses = robot.fk(q)
    result = solve_poses(robot, poses[:, :3, 3], poses[:, :3, :3], t=t)
    over = np.degrees(q[:, 1]) > 145
    assert result.reachable.all()
    np.testing.assert_array_equal(result.valid, ~over)
    inside = result.q[result.valid]
    assert (inside >= robot.limits.lower).all() and (inside <= robot.limits.upper).all()
    report = result.to_dict()
    assert report["outside_limits"] == over.sum() and report["unreachable"] == 0


def test_r_and_t_use_2pi_equivalents_inside_their_limits():
    t = np.linspace(0, 4, 401)
    q = np.zeros((401, 6))
    q[:, 1], q[:, 2], q[:, 4] = 0.3, 0.2, -0.8
    q[:, 5] = np.radians(np.linspace(-300, 300, 401))     # T spans 600 degrees
    poses = ROBOT.fk(q)
    result = solve_poses(ROBOT, poses[:, :3, 3], poses[:, :3, :3], t=t)
    assert result.ok
    np.testing.assert_allclose(result.q[:, 5], q[:, 5], atol=1e-9)
    assert result.largest_step()["value"] < np.radians(2)


def test_r_at_its_limit_flips_the_wrist_once_rather_than_unwinding():
    # R climbs past its upper limit (185 deg with the 5 deg margin) and then hovers on
    # both sides of it. Folding each frame outside on its own unwinds R by a full turn
    # once per swing; one unwinding would do (0.96 s at R's 375 deg/s); flipping the
    # wrist once (R - 180, -B, T + 180: 0.48 s) takes R away from its limit for good;
    # it flips where R would come near the limit (an equal time, with more margin).
    # Started on this branch: from any start the solver takes the flipped wrist.
    robot = MotomanHP3JC(limit_margin_deg=5)
    t = np.linspace(0, 6, 601)
    r = np.radians(np.where(t < 4, 90 + 24 * t, 186 + 3 * np.sin(5 * (t - 4))))
    q = np.zeros((601, 6))
    q[:, 1], q[:, 2], q[:, 4], q[:, 3] = 0.3, 0.2, -0.8, r
    poses = robot.fk(q)
    result = solve_poses(robot, poses[:, :3, 3], poses[:, :3, :3], t=t, start=q[0])
    assert result.ok
    np.testing.assert_allclose(robot.fk(result.q), poses, atol=1e-9)
    steps = np.abs(np.diff(result.q, axis=0)) / robot.limits.velocity
    jump = steps.max(axis=1) > 0.1
    assert jump.sum() == 1
    k = int(np.argmax(jump))
    np.testing.assert_allclose(result.q[:k + 1], q[:k + 1], atol=1e-9)    # its own branch...
    assert np.argmax(r > np.radians(185) - 0.2) == k + 1      # ... until 0.2 rad from the limit
    np.testing.assert_allclose(result.q[k + 1:, 4], 0.8, atol=1e-9)       # then flipped
    np.testing.assert_allclose(np.abs(wrap(result.q[k + 1:, 3] - r[k + 1:])), np.pi, atol=1e-9)
    assert np.abs(result.q[k + 1:, 3]).max() < np.radians(10)
    np.testing.assert_allclose(steps.max(), np.pi / robot.limits.velocity[3], rtol=0.02)


def test_windings_change_as_few_times_as_possible():
    # The helper against an exhaustive count over windings (dynamic programming).
    from stx.adapters.motoman.branches import _fewest_unwinds
    rng = np.random.default_rng(4)
    two_pi = 2 * np.pi
    for trial in range(40):
        lo, hi = -np.radians(rng.uniform(181, 200)), np.radians(rng.uniform(181, 200))
        col = np.cumsum(rng.normal(0, 0.4, 200)) + rng.uniform(-3, 3)
        out = _fewest_unwinds(col, lo, hi, np.arange(-5, 6))
        k = np.round((out - col) / two_pi)
        np.testing.assert_allclose(out, col + two_pi * k, atol=1e-12)
        assert ((out >= lo) & (out <= hi)).all()
        ks = np.arange(-40, 41)
        inside = (col[:, None] + two_pi * ks >= lo) & (col[:, None] + two_pi * ks <= hi)
        cost = np.where(inside[0], 0.0, np.inf)
        for row in inside[1:]:
            cost = np.where(row, np.minimum(cost, cost.min() + 1), np.inf)
        assert (np.diff(k) != 0).sum() == cost.min()


def test_unreachable_points_are_detected():
    t = np.linspace(0, 1, 50)
    points = np.column_stack([np.linspace(0.3, 1.2, 50), np.zeros(50), np.full(50, 0.3)])
    result = solve_path(ROBOT, CartesianPath(t, points), orientation="fixed")
    wrist = points + GEOM.l6 * tool_down_rotation(ROBOT)[:, 2]
    dist = np.hypot(np.hypot(wrist[:, 0], wrist[:, 1]), wrist[:, 2] - GEOM.d1)
    expected = dist <= GEOM.a2 + GEOM.c
    np.testing.assert_array_equal(result.reachable, expected)
    assert not result.valid[~expected].any()
    assert result.to_dict()["unreachable"] == (~expected).sum()


def test_orientation_policies():
    t = np.linspace(0, 10, 1000)
    points = np.column_stack([0.35 + 0.1 * np.cos(t), 0.25 * np.sin(t), 0.1 + 0.05 * np.sin(2 * t)])
    path = CartesianPath(t, points)
    with pytest.raises(InputError, match="needs a path with orientations"):
        solve_path(ROBOT, path, orientation="source")
    with pytest.raises(InputError, match="unknown orientation"):
        solve_path(ROBOT, path, orientation="sideways")
    fixed = solve_path(ROBOT, path, orientation="fixed")
    assert fixed.ok
    rot = ROBOT.fk(fixed.q)[:, :3, :3]
    np.testing.assert_allclose(rot, np.broadcast_to(tool_down_rotation(ROBOT), rot.shape), atol=1e-9)
    # source: the orientations of a known joint path are reproduced
    _, q = smooth_joint_path(n=1000, seed=7, fraction=0.3)
    poses = ROBOT.fk(q)
    source = solve_path(ROBOT, CartesianPath(t, poses[:, :3, 3], poses[:, :3, :3]), "source")
    assert source.ok and source.orientation_error.max() < 1e-7
    # fixed without a rotation on a path with orientations holds its first one
    held = solve_path(ROBOT, CartesianPath(t, poses[:, :3, 3], poses[:, :3, :3]), "fixed")
    np.testing.assert_allclose(held.rotations, np.broadcast_to(poses[0, :3, :3], (1000, 3, 3)))
    # free: position exact, R = T = 0, and more joint-limit margin than tool-down
    free = solve_path(ROBOT, path, orientation="free")
    assert free.ok and free.position_error.max() < TOL
    assert free.to_dict()["min_margin_fraction"] > fixed.to_dict()["min_margin_fraction"]
    assert free.largest_step()["value"] < 0.05       # the orientation changes smoothly


def test_free_policy_reaches_points_a_fixed_orientation_cannot():
    # Low and close to the base: pointing down would put the wrist centre where
    # the arm cannot fold; the free pitch finds a valid pose.
    t = np.linspace(0, 1, 20)
    points = np.column_stack([np.linspace(0.55, 0.62, 20), np.zeros(20), np.full(20, 0.05)])
    path = CartesianPath(t, points)
    assert not solve_path(ROBOT, path, "fixed").ok
    free = solve_path(ROBOT, path, "free")
    assert free.ok and free.position_error.max() < TOL


def test_planar_wrist_solutions_put_the_tool_on_the_point():
    q = random_configs(200, seed=9)
    points = ROBOT.tool_positions(q)
    pitch = np.random.default_rng(9).uniform(-np.pi, np.pi, (200, 3))
    sols, reach = planar_wrist_solutions(GEOM, points, pitch)
    err = np.linalg.norm(ROBOT.tool_positions(sols) - points[:, None, None], axis=-1)
    assert reach.any() and err[reach].max() < TOL
    assert (sols[..., 3] == 0).all() and (sols[..., 5] == 0).all()


def test_other_platforms_are_refused():
    with pytest.raises(ValidationError, match="not an HP3JC"):
        HP3JCGeometry(BaxterRightArm())


def test_elbow_singularity_is_crossed_not_bounced_off():
    # U sweeps through gamma (forearm straight out from the L link): the elbow-up and
    # elbow-down solutions touch there; the joints must carry on, not reflect.
    t = np.linspace(0, 2, 201)
    q = np.zeros((201, 6))
    q[:, 1] = 0.4
    q[:, 2] = GEOM.gamma + np.radians(np.linspace(-20, 20, 201)) + 1e-4
    q[:, 4] = -0.7
    poses = ROBOT.fk(q)
    result = solve_poses(ROBOT, poses[:, :3, 3], poses[:, :3, :3], t=t, start=q[0])
    assert result.ok
    assert len(set(result.branch[:50]) ^ set(result.branch[-50:])) == 2   # labels switch
    np.testing.assert_allclose(result.q, q, atol=1e-7)
