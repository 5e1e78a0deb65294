import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.core import ValidationError


def test_zero_pose_tool_point_is_405_0_447_mm():
    np.testing.assert_allclose(MotomanHP3JC().tool_positions(np.zeros(6)) * 1000,
                               [405, 0, 447], atol=1e-9)


def test_joint_origins_and_axes_match_the_reference_table():
    # shared/reference/hp3jc.md section 3.2 (corrected table, alpha2 = pi)
    robot = MotomanHP3JC()
    frames = robot.fk_all(np.zeros(6))
    origins_mm = [(0, 0, 0), (0, 0, 157), (0, 0, 417), (0, 0, 447), (270, 0, 447), (270, 0, 447)]
    axes = [(0, 0, 1), (0, 1, 0), (0, -1, 0), (-1, 0, 0), (0, -1, 0), (-1, 0, 0)]
    np.testing.assert_allclose(frames[:6, :3, 3] * 1000, origins_mm, atol=1e-9)
    np.testing.assert_allclose(robot.chain.joint_axes(np.zeros(6)), axes, atol=1e-12)


def test_l_and_u_axes_stay_parallel_in_every_pose():
    # the thesis's printed alpha2 = +pi/2 would make them perpendicular
    robot = MotomanHP3JC()
    q = np.random.default_rng(0).uniform(robot.limits.lower, robot.limits.upper, (100, 6))
    axes = robot.chain.joint_axes(q)
    np.testing.assert_allclose(np.abs(np.einsum("ni,ni->n", axes[:, 1], axes[:, 2])), 1, atol=1e-12)


def test_base_height_and_tool_are_parameters():
    robot = MotomanHP3JC(base_height=0.0, tool_length=0.1)
    np.testing.assert_allclose(robot.tool_positions(np.zeros(6)), [0.27 + 0.09 + 0.1, 0, 0.29],
                               atol=1e-12)
    bare = MotomanHP3JC(tool_length=0.0)
    # folding the L axis forward by 90 degrees swings the whole arm about (0, 0, 0.157)
    q = np.radians([0, 90, 0, 0, 0, 0])
    np.testing.assert_allclose(bare.tool_positions(q), [0.26 + 0.03, 0, 0.157 - 0.36], atol=1e-12)


def test_limits_are_the_hp3_drawing_minus_the_margin():
    robot = MotomanHP3JC(limit_margin_deg=5)
    np.testing.assert_allclose(np.degrees(robot.limits.lower), [-165, -40, -147, -185, -120, -355])
    np.testing.assert_allclose(np.degrees(robot.limits.upper), [165, 145, 205, 185, 120, 355])
    np.testing.assert_allclose(np.degrees(robot.limits.velocity), [210, 180, 225, 375, 375, 500])
    full = MotomanHP3JC(limit_margin_deg=0)
    np.testing.assert_allclose(np.degrees(full.limits.upper), [170, 150, 210, 190, 125, 360])


def test_pulses_match_the_reference_example():
    # shared/reference/inform-jbi.md section 6: (10, -10, 10, 0, -10, 0) degrees
    robot = MotomanHP3JC()
    pulses = robot.angles_to_pulses(np.radians([10, -10, 10, 0, -10, 0]))
    np.testing.assert_array_equal(pulses, [11378, -25467, 13132, 0, -11380, 0])
    np.testing.assert_allclose(np.degrees(robot.pulses_to_angles(pulses)),
                               [10, -10, 10, 0, -10, 0], atol=1e-3)
    flipped = MotomanHP3JC(pulse_signs=(1, -1, 1, 1, 1, 1))
    assert flipped.angles_to_pulses(np.radians([0, 10, 0, 0, 0, 0]))[1] == -25467


def test_definition_changes_with_parameters():
    assert MotomanHP3JC().definition_hash() == MotomanHP3JC().definition_hash()
    assert MotomanHP3JC().definition_hash() != MotomanHP3JC(tool_length=0.05).definition_hash()


def test_bad_parameters_are_refused():
    with pytest.raises(ValidationError, match="pulses_per_degree"):
        MotomanHP3JC(pulses_per_degree=(1, 2, 3))
    with pytest.raises(ValidationError, match="pulse_signs"):
        MotomanHP3JC(pulse_signs=(1, 0, 1, 1, 1, 1))
