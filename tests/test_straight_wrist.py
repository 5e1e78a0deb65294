"""HP3JC poses near the wrist singularity: R held continuous, the tool point exact (straight_wrist)."""

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.closed_form import (TWO_PI, HP3JCGeometry, all_branches, arm_rotations,
                                              wrap)
from stx.adapters.motoman.ik import solve_poses
from stx.adapters.motoman.straight_wrist import NEAR_STRAIGHT, held_r, wrist_for_r

ROBOT = MotomanHP3JC()
GEOM = HP3JCGeometry(ROBOT)


def _angle(a, b):
    """Angle (rad) between unit vectors a and b (n, 3), accurate for tiny angles."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ni,ni->n", a, b))


def straight_wrist_program(n=400):
    """A program made with the wrist straight (R = B = T = 0, as the ``free`` policy makes
    them) between two stretches bent by 0.3 rad, read back as tool poses; then the
    points moved by a smooth 1 mm, as decoding a skill moves them, the rotations kept."""
    t = np.linspace(0.0, 8.0, n)
    q = np.zeros((n, 6))
    q[:, 0] = 0.4 * np.sin(0.5 * t)
    q[:, 1] = 0.5 + 0.2 * np.sin(0.7 * t)
    q[:, 2] = -0.3 + 0.2 * np.cos(0.6 * t)     # so that no other arm branch is inside the limits
    q[:, 3] = 0.2
    q[:, 4] = 0.3 * np.clip(np.abs(t - 4.0) - 2.0, 0.0, 1.0)     # 0 for 2 <= t <= 6
    poses = ROBOT.fk(q)
    rng = np.random.default_rng(5)
    noise = sum(np.outer(np.sin(w * t + rng.uniform(0, 6)), rng.normal(0, 1, 3))
                for w in rng.uniform(2.0, 9.0, 4))
    noise *= 1e-3 / np.abs(noise).max()
    return t, q, poses[:, :3, 3] + noise, poses[:, :3, :3]


def test_wrist_for_r_inverts_the_wrist_when_r_is_the_true_one():
    rng = np.random.default_rng(1)
    q = rng.uniform(ROBOT.limits.lower, ROBOT.limits.upper, (500, 6))
    rotations = ROBOT.fk(q)[:, :3, :3]
    r03 = arm_rotations(q[:, 0], q[:, 1] - q[:, 2])
    b, t, achieved = wrist_for_r(r03, rotations, q[:, 3])
    np.testing.assert_allclose(wrap(b - q[:, 4]), 0.0, atol=1e-12)
    np.testing.assert_allclose(wrap(t - q[:, 5]), 0.0, atol=1e-12)
    np.testing.assert_allclose(achieved, rotations, atol=1e-12)


def test_holding_another_r_turns_the_tool_by_at_most_the_tilt_left_out():
    rng = np.random.default_rng(2)
    n = 2000
    q = rng.uniform(ROBOT.limits.lower, ROBOT.limits.upper, (n, 6))
    q[:, 4] = rng.uniform(-NEAR_STRAIGHT, NEAR_STRAIGHT, n)
    rotations = ROBOT.fk(q)[:, :3, :3]
    r03 = arm_rotations(q[:, 0], q[:, 1] - q[:, 2])
    delta = rng.uniform(-np.pi, np.pi, n)
    b, t, achieved = wrist_for_r(r03, rotations, q[:, 3] + delta)
    turned = _angle(achieved[:, :, 2], rotations[:, :, 2])
    # the tilt B splits into the part in R's plane, kept (tan b = tan B cos delta), and
    # the part across it, left out (sin turned = sin B sin delta): spherical right triangle
    np.testing.assert_allclose(np.sin(turned), np.abs(np.sin(q[:, 4]) * np.sin(delta)),
                               rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(np.tan(b), np.tan(q[:, 4]) * np.cos(delta), rtol=1e-9, atol=1e-15)
    assert (turned <= np.abs(q[:, 4]) + 1e-15).all()


def test_held_r_eases_between_regular_frames_and_holds_past_the_ends():
    def ease(u):
        return u * u * (3 - 2 * u)

    r = np.array([9.0, 1.0, 9.0, 9.0, 9.0, 3.0, 9.0])
    near = np.array([True, False, True, True, True, False, True])
    np.testing.assert_allclose(held_r(r, near), [1.0, 1.0, 1.0 + 2 * ease(0.25), 2.0,
                                                 1.0 + 2 * ease(0.75), 3.0, 3.0])
    np.testing.assert_allclose(held_r(r, near, wrapped=False), held_r(r, near))
    # across the seam at +-pi the shorter way round: 3.0 -> -3.0 passes pi, not 0
    r = np.array([3.0, 0.0, 0.0, -3.0])
    across = held_r(r, np.array([False, True, True, False]))
    gap = TWO_PI - 6.0
    np.testing.assert_allclose(wrap(across - np.array([3.0, 3.0 + gap * ease(1 / 3),
                                                       3.0 + gap * ease(2 / 3), -3.0])),
                               0.0, atol=1e-12)
    everywhere = np.ones(4, dtype=bool)
    np.testing.assert_allclose(held_r(r, everywhere), 0.0)
    np.testing.assert_allclose(held_r(r, everywhere, np.pi), -np.pi)


def test_a_straight_wrist_program_moved_by_decoding_keeps_its_wrist_still():
    t, q_true, points, rotations = straight_wrist_program()
    result = solve_poses(ROBOT, points, rotations, t=t, start=q_true[0])
    assert result.ok
    assert result.position_error.max() < 1e-9                       # the tool point exact
    run = (t > 2.2) & (t < 5.8)
    # R stays where the program had it; the largest joint step is the arm's own
    np.testing.assert_allclose(result.q[run, 3], 0.2, atol=0.05)
    assert np.abs(np.diff(result.q[run, 3])).max() < 1e-3
    true_step = np.abs(np.diff(q_true, axis=0)).max()
    assert result.largest_step()["value"] < 2 * true_step
    assert result.straightened[run].all()
    assert not result.straightened[(t < 1.0) | (t > 7.0)].any()     # bent: exact poses
    assert result.orientation_error[~result.straightened].max() < 1e-7   # arccos resolution
    assert result.orientation_error.max() <= NEAR_STRAIGHT
    # the exact solution of the same poses swings R through most of a turn
    sols, reach = all_branches(GEOM, points, rotations)
    r_exact = wrap(sols[run, 0, 3])
    assert np.ptp(r_exact) > 2.0


def test_the_summary_counts_the_straightened_frames():
    t, q_true, points, rotations = straight_wrist_program()
    result = solve_poses(ROBOT, points, rotations, t=t, start=q_true[0])
    summary = result.to_dict()
    assert summary["straightened"] == int(result.straightened.sum()) > 100
    assert summary["max_orientation_error"] == pytest.approx(result.orientation_error.max())


def test_a_straight_wrist_job_back_to_the_hp3jc_through_the_dictionary(tmp_path):
    """The case that needed it: an HP3JC job with the wrist straight, transferred back to
    the HP3JC through a dictionary, whose decoding moves the points by about a millimetre."""
    from clihelpers import run
    from dictionary_helpers import small_dictionary

    from stx.core.recording import Recording
    from stx.core.trajectory import JointTrajectory
    from stx.plugins.registry import load_registry
    from stx.plugins.transfer import Transfer

    t, q, _, _ = straight_wrist_program()
    program = Recording.of_program(JointTrajectory(t, q, ROBOT.joint_names), ROBOT, "made", {})
    transfer = Transfer(load_registry(), store=tmp_path / "store")
    job = tmp_path / "STRAIGHT.JBI"
    transfer.run(program, "motoman", job, direct=True)
    dictionary = tmp_path / "dictionary.npz"
    small_dictionary().save(dictionary)
    back = tmp_path / "BACK.JBI"
    result = run("transfer", job, "--from", "motoman", "--to", "motoman", "-o", back,
                 "--dictionary", dictionary, env={"STX_HOME": str(tmp_path / "home")})
    assert result.exit_code == 0, result.stderr
    report = Transfer(load_registry(), store=tmp_path / "store").run(
        transfer.load(job, platform="motoman"), "motoman", tmp_path / "API.JBI",
        dictionary=small_dictionary()).report
    assert report["largest_joint_step"] < 0.1 and report["time_scale"] < 1.2
    assert report["straightened"] > 10
    assert 0 < report["max_orientation_error"] <= NEAR_STRAIGHT
    assert (f"wrist near straight at {report['straightened']} frames: R held there, the tool "
            f"turned up to {np.degrees(report['max_orientation_error']):.2f} deg") in result.stdout
