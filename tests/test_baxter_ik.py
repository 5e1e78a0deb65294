"""Baxter IK (issue 7, requirement 1): accuracy, limits, continuity, swivel, reachability."""

import numpy as np
import pytest

from baxter_paths import joint_motion, tool_path
from stx.adapters.baxter import BaxterRightArm
from stx.adapters.baxter.ik import BaxterIK
from stx.adapters.baxter.ik_model import swivel_residual
from stx.adapters.baxter.swivel import (arm_points, human_elbow, human_swivel, robot_swivel,
                                        swivel_angle, wrap)
from stx.core import CartesianPath, InputError, UnreachableError
from stx.core.kinematics import rot_z
from stx.core.symbolic_chain import chain_frames


@pytest.fixture(scope="module")
def arm():
    return BaxterRightArm()


@pytest.fixture(scope="module")
def ik(arm):
    return BaxterIK(arm)


@pytest.fixture(scope="module")
def motion(arm):
    return joint_motion(arm, n=1500, duration=15.0)


def rotation_angle(a, b):
    cos = (np.einsum("nij,nij->n", a, b) - 1) / 2
    return np.arccos(np.clip(cos, -1, 1))


def test_position_path_is_followed_within_limits_and_without_jumps(arm, ik, motion):
    t, q_true = motion
    path = tool_path(arm, t, q_true, orientations=False)
    traj, report = ik.solve(path)
    err = np.linalg.norm(arm.tool_positions(traj.positions) - path.positions, axis=1)
    assert err.max() <= 1e-5                       # 0.01 mm
    steps = np.abs(np.diff(traj.positions, axis=0)).max()
    assert steps <= 0.05
    assert (traj.positions >= arm.limits.lower).all() and (traj.positions <= arm.limits.upper).all()
    assert report["max_position_error"] == pytest.approx(err.max(), abs=1e-12)
    assert report["max_joint_step"] == pytest.approx(steps)
    assert report["unreachable_count"] == 0 and report["reachable_fraction"] == 1.0
    np.testing.assert_array_equal(traj.t, path.t)
    assert traj.joint_names == arm.joint_names


def test_source_orientation_is_followed(arm, ik, motion):
    t, q_true = motion
    path = tool_path(arm, t, q_true)
    traj, report = ik.solve(path, orientation="source")
    pose = arm.fk(traj.positions)
    assert np.linalg.norm(pose[:, :3, 3] - path.positions, axis=1).max() <= 1e-5
    assert rotation_angle(pose[:, :3, :3], path.orientations).max() <= 1e-5
    assert np.abs(np.diff(traj.positions, axis=0)).max() <= 0.05
    assert report["max_orientation_error"] <= 1e-5


def test_fixed_orientation_is_held(arm, ik):
    start = arm.fk(arm.home)
    t = np.linspace(0, 4, 400)
    line = start[:3, 3] + np.outer(np.sin(np.pi * t / 4), [0.08, 0.1, -0.06])
    traj, report = ik.solve(CartesianPath(t, line, frame="baxter"), orientation="fixed")
    pose = arm.fk(traj.positions)
    assert np.linalg.norm(pose[:, :3, 3] - line, axis=1).max() <= 1e-5
    held = np.broadcast_to(start[:3, :3], pose[:, :3, :3].shape)  # neutral pose's orientation
    assert rotation_angle(pose[:, :3, :3], held).max() <= 1e-5
    other = rot_z(0.3) @ start[:3, :3]
    traj, _ = ik.solve(CartesianPath(t, line, frame="baxter"), orientation="fixed", fixed_rotation=other)
    assert rotation_angle(arm.fk(traj.positions)[:, :3, :3],
                          np.broadcast_to(other, (len(t), 3, 3))).max() <= 1e-5


def test_swivel_angle_by_hand():
    s, w = np.zeros(3), np.array([1.0, 0, 0])
    assert swivel_angle(s, [0.5, 0, -0.3], w)[0] == pytest.approx(0.0)          # elbow hangs down
    assert swivel_angle(s, [0.5, 0.3, 0], w)[0] == pytest.approx(np.pi / 2)     # +90 deg about +x
    assert swivel_angle(s, [0.5, -0.3, 0], w)[0] == pytest.approx(-np.pi / 2)
    assert abs(swivel_angle(s, [0.2, 0, 0.4], w)[0]) == pytest.approx(np.pi)    # elbow up
    # invariant under a similarity that keeps the vertical (rotation about z, scale, shift)
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(3, 50, 3))
    r, scale, shift = rot_z(0.7), 1.7, np.array([0.3, -2.0, 0.5])
    moved = [scale * p @ r.T + shift for p in pts]
    np.testing.assert_allclose(swivel_angle(*moved), swivel_angle(*pts), atol=1e-12)


def test_each_arm_measures_from_its_rest_plane_and_outward_is_positive(arm):
    s, w = np.zeros(3), np.array([1.0, 0, 0])      # a right arm reaching forward (+x)
    assert human_swivel(s, [0.5, 0, -0.3], w)[0] == pytest.approx(0.0)         # hanging down
    assert human_swivel(s, [0.5, -0.3, 0], w)[0] == pytest.approx(np.pi / 2)   # out to the right
    assert robot_swivel(arm, arm.home)[0] == pytest.approx(0.0, abs=1e-9)     # neutral: elbow up
    rng = np.random.default_rng(4)
    q = np.asarray(arm.home) + rng.uniform(-0.5, 0.5, size=(40, 7))
    sh, el, wr = arm_points(arm, q)
    psi = robot_swivel(arm, q)
    human = human_elbow(sh, wr, psi, 0.4, 0.4)
    np.testing.assert_allclose(human_swivel(sh, human, wr), psi, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(human - sh, axis=1), 0.4)
    np.testing.assert_allclose(np.linalg.norm(human - wr, axis=1), 0.4)
    # equal swivels mirror the elbow's direction through the horizontal plane of the line
    u = (wr - sh) / np.linalg.norm(wr - sh, axis=1, keepdims=True)

    def offset(e):
        n = (e - sh) - np.sum((e - sh) * u, axis=1, keepdims=True) * u
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    v = np.array([0, 0, 1.0]) - u[:, 2:3] * u
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    robot_dir = offset(el)
    mirrored = robot_dir - 2 * np.sum(robot_dir * v, axis=1, keepdims=True) * v
    np.testing.assert_allclose(offset(human), mirrored, atol=1e-9)


def test_casadi_swivel_residual_matches_the_numpy_angle(arm):
    import casadi as ca

    q_sym = ca.SX.sym("q", 7)
    par = ca.SX.sym("p", 3)
    origins, _, _, _ = chain_frames(arm.chain, q_sym, ca)
    f = ca.Function("r", [q_sym, par], [swivel_residual(origins, par, ca)])
    q = np.array(arm.home) + [0.2, -0.1, 0.4, 0.3, 0.1, 0.2, 0.0]
    psi = robot_swivel(arm, q)[0]
    s, e, w = (p[0] for p in arm_points(arm, q))
    u = (w - s) / np.linalg.norm(w - s)
    n = np.linalg.norm((e - s) - np.dot(e - s, u) * u) / np.linalg.norm(e - s)
    a = n / np.sqrt(n ** 2 + 0.1 ** 2)
    tilt = np.sqrt(1 - u[2] ** 2)
    fade = tilt / np.sqrt(tilt ** 2 + 0.25 ** 2)
    for d in (0.0, 0.3, -1.0):
        got = np.linalg.norm(np.asarray(f(q, [np.cos(psi + d), np.sin(psi + d), 2.0])))
        assert got == pytest.approx(2.0 * fade * np.sqrt(a ** 2 + 1 - 2 * a * np.cos(d)), rel=1e-9)


def test_elbow_follows_the_human_swivel(arm, ik, motion):
    """With orientation fixed by the source, one freedom is left: the swivel.
    Following the true arm's swivel must give back the true joint path."""
    t, q_true = motion
    path = tool_path(arm, t, q_true, landmarks=True)
    traj, report = ik.solve(path, orientation="source")
    psi_err = np.abs(wrap(robot_swivel(arm, traj.positions) - robot_swivel(arm, q_true)))
    assert report["elbow"] == "human"
    assert np.sqrt(np.mean(psi_err ** 2)) < 0.02 and report["swivel_rms_error"] < 0.02
    assert np.abs(traj.positions - q_true)[100:].max() < 0.1
    free, report_none = ik.solve(path, orientation="source", elbow="none")
    assert report_none["elbow"] == "none" and report_none["swivel_rms_error"] is None
    none_err = np.abs(wrap(robot_swivel(arm, free.positions) - robot_swivel(arm, q_true)))
    assert np.sqrt(np.mean(none_err ** 2)) > 5 * np.sqrt(np.mean(psi_err ** 2))


def test_given_swivel_angles_are_followed_with_position_only(arm, ik):
    t = np.linspace(0, 5, 500)
    p0 = arm.tool_positions(arm.home)
    path = CartesianPath(t, p0 + np.outer(np.sin(t), [0.05, 0.05, 0.05]), frame="baxter")
    target = robot_swivel(arm, arm.home)[0] + 0.4 * np.sin(0.8 * t)
    traj, report = ik.solve(path, elbow=target)
    err = np.abs(wrap(robot_swivel(arm, traj.positions) - target))
    assert report["elbow"] == "given" and err[50:].max() < 0.02
    assert report["max_position_error"] <= 1e-5


def test_fast_pass_solves_the_stated_optimization_problem(arm, ik, motion):
    """IPOPT on the same frame problem (anchored at the previous frame) agrees."""
    t, q_true = motion
    path = tool_path(arm, t[:400], q_true[:400], landmarks=True)
    traj, _ = ik.solve(path)
    cols, oriented, _ = ik.targets(path)
    nlp = ik.model.build_nlp(oriented, "secondary")
    for i in (50, 200, 399):
        sol = nlp(x0=traj.positions[i], p=np.concatenate([cols[:, i], traj.positions[i - 1]]),
                  lbx=ik.model.lower, ubx=ik.model.upper, lbg=0, ubg=0)
        np.testing.assert_allclose(np.asarray(sol["x"]).ravel(), traj.positions[i], atol=2e-4)


def test_joint_limits_are_hard_constraints():
    arm = BaxterRightArm()
    arm.limits = arm.limits.with_overrides({"e0": {"lower": -0.05, "upper": 0.05},
                                            "w0": {"lower": -0.05, "upper": 0.05}})
    t, q = joint_motion(BaxterRightArm(), n=600, duration=6.0)
    q[:, 2] = 0.0   # the path is reachable with e0 = w0 = 0 ...
    q[:, 4] = 0.0
    path = tool_path(arm, t, q, orientations=False)
    traj, report = BaxterIK(arm).solve(path)  # ... and the free IK would use them
    assert (traj.positions >= arm.limits.lower).all() and (traj.positions <= arm.limits.upper).all()
    assert np.linalg.norm(arm.tool_positions(traj.positions) - path.positions, axis=1).max() <= 1e-5
    assert report["limit_margin"]["min"] >= 0.0


def test_a_jump_in_the_path_is_rescued(arm, ik, motion):
    t, q_true = motion
    q = q_true[:300].copy()
    q[150:] += np.array([0.6, -0.3, 0.5, 0.4, 0.0, 0.3, 0.0])  # a 20 cm jump at frame 150
    arm.limits.check_positions(q)
    path = tool_path(arm, t[:300], q, orientations=False)
    traj, report = ik.solve(path)
    assert np.linalg.norm(arm.tool_positions(traj.positions) - path.positions, axis=1).max() <= 1e-5
    assert report["refined_frames"] + report["ipopt_frames"] >= 1
    assert report["max_joint_step_frame"] == 150


def test_unreachable_points_are_counted_and_fail(arm, ik):
    t = np.linspace(0, 3, 300)
    p0 = arm.tool_positions(arm.home)
    path = CartesianPath(t, p0 + np.outer(np.linspace(0, 1, 300), [0.6, -0.6, 0.0]), frame="baxter")
    # no pose reaches farther from the s1 joint than the sum of its rigid link lengths
    frames = arm.fk_all(arm.home)
    pts = [frames[1, :3, 3], frames[3, :3, 3], frames[5, :3, 3], frames[7, :3, 3]]
    reach = sum(np.linalg.norm(b - a) for a, b in zip(pts, pts[1:]))
    beyond = np.linalg.norm(path.positions - pts[0], axis=1) - reach
    with pytest.raises(UnreachableError, match=r"path points are out of baxter's reach: worst") as info:
        ik.solve(path)
    assert "--orientation free" not in str(info.value)  # it is free: nothing to suggest
    with pytest.raises(UnreachableError, match=r"out of baxter's reach: worst .* with the tool "
                                               r"turned as asked \(orientation fixed\); "
                                               r"--orientation free leaves the turn to the arm"):
        ik.solve(CartesianPath(t[::10], path.positions[::10], frame="baxter"), orientation="fixed")
    report = info.value.report
    assert report["unreachable_count"] >= (beyond > 0).sum() > 0
    assert report["worst_frame"] == 299
    assert report["worst_distance"] >= beyond.max() - 1e-9
    # three significant figures (a 3 um miss read "worst 0.0 mm"), and the way out
    assert f"worst {1000 * report['worst_distance']:.3g} mm at frame 299" in str(info.value)
    assert str(info.value).endswith("; --fit-workspace scales and shifts the path to fit")
    assert report["worst_distance"] < beyond.max() + 0.05
    traj, report2 = ik.solve(path, allow_unreachable=True)
    got = np.linalg.norm(arm.tool_positions(traj.positions) - path.positions, axis=1)
    assert report2["unreachable_count"] == report["unreachable_count"]
    assert got.max() == pytest.approx(report["worst_distance"])
    assert (got[beyond < -0.05] <= 1e-5).all()  # the near part is still followed


def test_reaches_gives_the_verdict_of_solve_and_stops_at_the_first_miss(arm, ik, motion,
                                                                         monkeypatch):
    t = np.linspace(0, 3, 300)
    p0 = arm.tool_positions(arm.home)
    out = CartesianPath(t, p0 + np.outer(np.linspace(0, 1, 300), [0.6, -0.6, 0.0]), frame="baxter")
    near = tool_path(arm, motion[0][:300], motion[1][:300], orientations=True)
    rescues = []
    real = BaxterIK._rescue
    monkeypatch.setattr(BaxterIK, "_rescue",
                        lambda self, *a, **k: rescues.append(1) or real(self, *a, **k))
    _, report = ik.solve(out, allow_unreachable=True)
    solved = len(rescues)
    assert report["unreachable_count"] > 50 and solved >= report["unreachable_count"]
    rescues.clear()
    assert ik.reaches(out) is False
    assert len(rescues) <= solved - report["unreachable_count"] + 1    # one miss, then it stops
    for orientation in ("free", "source"):
        _, report = ik.solve(near, orientation=orientation, allow_unreachable=True)
        assert report["unreachable_count"] == 0 and ik.reaches(near, orientation=orientation)


def test_a_stretch_out_of_reach_costs_one_least_squares_solve_a_frame(arm, monkeypatch):
    ik = BaxterIK(arm)
    t = np.linspace(0, 1, 100)
    p0 = arm.tool_positions(arm.home)
    out = CartesianPath(t, p0 + np.outer(np.linspace(0, 1, 100), [0.6, -0.6, 0.0]), frame="baxter")
    solves = []
    real = ik._nlp

    def counted(oriented, objective, posture=False):
        solver = real(oriented, objective, posture)
        return lambda **kw: solves.append(objective) or solver(**kw)

    monkeypatch.setattr(ik, "_nlp", counted)
    _, report = ik.solve(out, allow_unreachable=True)
    unreachable, rescued = report["unreachable_count"], report["ipopt_frames"]
    assert unreachable > 20
    # the stretch's first frame: a least-squares solve inside the limit margin and, as it
    # misses the task, one in the whole range; every frame after it, farther than FAR_MISS
    # out of reach: one in the whole range; the rescued ones add one more and a secondary
    assert unreachable + 1 <= solves.count("distance") <= unreachable + 1 + 2 * rescued
    assert solves.count("secondary") == rescued
    assert 1e-3 < report["worst_distance"]


@pytest.mark.parametrize("kwargs, message", [
    ({"orientation": "source"}, "needs a path with orientations"),
    ({"orientation": "sideways"}, "orientation must be one of"),
    ({"elbow": [0.1, 0.2]}, "elbow swivel angles must be 10"),
    ({"elbow": "wobbly"}, "elbow must be"),
    ({"start": [0.0, 0, 0, 3.0, 0, 0, 0]}, "outside the limits of joint 'e1'"),
    ({"start": [0.0] * 6}, "start must be 7 finite joint angles"),
])
def test_bad_arguments_are_refused(arm, ik, kwargs, message):
    path = CartesianPath(np.arange(10) * 0.1, np.tile(arm.tool_positions(arm.home), (10, 1)),
                         frame="baxter")
    with pytest.raises(Exception, match=message):
        ik.solve(path, **kwargs)


def test_a_path_in_another_frame_is_refused(arm, ik):
    path = CartesianPath([0.0, 1.0], [[0.5, 0, 0.2], [0.5, 0, 0.3]], frame="motoman")
    with pytest.raises(InputError, match="in motoman's frame, not baxter's"):
        ik.solve(path)



def test_elbow_follows_a_real_demonstration(arm, ik, shared_data):
    """CMU 14_10 (window washing), mapped into Baxter's frame by a fixed
    similarity (the human's y-up to Baxter's z-up, shoulder on s1, scaled to
    Baxter's reach). Its arm works overhead with the wrist straight, where the
    swivel barely responds: without the wrist term (Weights.wrist = 0) the
    elbow lags, 11 degrees RMS over these frames."""
    from stx.core import Sim3
    from stx.plugins.registry import load_registry

    f = shared_data / "cmu" / "14_10.amc"
    human = load_registry(autoload=False).reader_for(f).read(f).path
    marks = human.landmarks
    scale = 0.95 * 0.97 / np.linalg.norm(human.positions - marks["shoulder"], axis=1).max()
    turn = np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]])
    shift = arm_points(arm, arm.home)[0][0] - scale * turn @ marks["shoulder"][0]
    path = human.transformed(Sim3(scale, turn, shift), "baxter")
    path = path.replace(t=path.t[:1200], positions=path.positions[:1200],
                        orientations=path.orientations[:1200],
                        landmarks={k: v[:1200] for k, v in path.landmarks.items()})
    traj, report = ik.solve(path)
    m = path.landmarks
    err = np.abs(wrap(robot_swivel(arm, traj.positions) - human_swivel(m["shoulder"], m["elbow"], m["wrist"])))
    assert report["unreachable_count"] == 0 and report["max_position_error"] <= 1e-5
    assert np.degrees(np.sqrt(np.mean(err ** 2))) < 3.0
    assert np.degrees(np.percentile(err, 99)) < 10.0


def test_the_limit_margin_gives_way_where_the_pose_needs_the_whole_range(arm, ik):
    """Tool poses of a motion whose w1 runs flat along its upper limit (a 6-D task leaves one
    spare joint: w1 must be at the limit): those frames cannot be met LIMIT_MARGIN inside,
    so they are solved in the whole range, reached within the tolerance, not refused."""
    from stx.adapters.baxter.ik_model import LIMIT_MARGIN

    lim = arm.limits
    t = np.arange(200) / 100.0
    q = np.tile(np.asarray(arm.home, float), (len(t), 1))
    q[:, 5] = np.minimum(1.3 + 1.6 * np.sin(np.pi * t / t[-1]), lim.upper[5])
    q[:, 0] += 0.3 * np.sin(2 * np.pi * t / t[-1])
    pose = arm.fk(q)
    path = CartesianPath(t, pose[:, :3, 3], pose[:, :3, :3], frame="baxter")
    traj, report = ik.solve(path, orientation="source", elbow="none", start=q[0])
    assert report["unreachable_count"] == 0 and report["max_position_error"] <= 1e-5
    w1 = traj.positions[:, 5]
    inside = w1 <= lim.upper[5] - LIMIT_MARGIN + 1e-12
    needed = q[:, 5] > lim.upper[5] - LIMIT_MARGIN
    assert (~inside).sum() >= 0.9 * needed.sum() and report["ipopt_frames"] >= (~inside).sum()
    assert w1.max() <= lim.upper[5] and inside[~needed].all()
    # inside the margin alone IPOPT cannot meet such a frame's task
    i = int(np.argmax(q[:, 5]))
    cols, oriented, _ = ik.targets(path, "source", "none")
    _, status = ik._solve_frame(cols[:, i], q[i], q[i], oriented, ik.model.lower, ik.model.upper)
    assert status == -1
