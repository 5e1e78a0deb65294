"""DMPs (thesis 3.4): fitting by locally weighted regression, rollouts, goal and time scaling."""

import numpy as np
import pytest

from stx.core.dictionary.dmp import DMP, smallest_rotation
from stx.core.errors import InputError


def reach(n=400, duration=2.0):
    t = np.linspace(0.0, duration, n)
    s = t / duration
    mj = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    y = np.stack([0.30 * mj, 0.15 * mj + 0.05 * np.sin(np.pi * mj),
                  0.02 * mj + 0.08 * np.sin(np.pi * mj)], axis=1)
    return t, y


def test_reproduces_the_demonstration_closely():
    t, y = reach()
    dmp = DMP(50).fit(t, y)
    error = np.linalg.norm(dmp.rollout(t) - y, axis=1)
    assert error.max() < 1e-4          # 0.1 mm on a 300 mm reach
    np.testing.assert_allclose(dmp.rollout(t)[0], y[0], atol=1e-12)


def test_constant_weight_lwr_is_eq_3_37_when_slopes_are_zero():
    # with the slopes removed the forcing term is eq. 3.37's normalised kernel average
    t, y = reach()
    dmp = DMP(20).fit(t, y)
    dmp.slopes_ = np.zeros_like(dmp.slopes_)
    s = 0.37
    psi = np.exp(-(s - dmp.centers) ** 2 / (2 * dmp.sigmas ** 2))
    expected = psi @ dmp.weights_ / psi.sum() * s
    np.testing.assert_allclose(dmp.forcing(np.array(s)), expected, rtol=1e-12)


def test_canonical_system_decays_as_eq_3_36():
    dmp = DMP(10, alpha_s=2.0)
    tau = 1.5
    t = np.linspace(0, tau, 7)
    np.testing.assert_allclose(dmp.phase(t, tau), np.exp(-2.0 * t / tau))


def test_more_kernels_fit_better():
    t, y = reach()
    errors = [np.abs(DMP(n).fit(t, y).rollout(t) - y).max() for n in (5, 15, 50)]
    assert errors[0] > errors[1] > errors[2]


def test_time_scaling_keeps_the_path():
    t, y = reach()
    dmp = DMP(50).fit(t, y)
    slow = dmp.rollout(2 * t, tau=2 * dmp.duration_)
    np.testing.assert_allclose(slow, dmp.rollout(t), atol=1e-9)


def test_similarity_goal_change_turns_and_scales_the_demonstration():
    t, y = reach()
    dmp = DMP(50).fit(t, y)
    new_start = np.array([0.1, -0.2, 0.3])
    new_goal = new_start + np.array([0.05, 0.35, -0.1])
    moved = dmp.rollout(t, start=new_start, goal=new_goal)
    M = dmp.transform_for(new_start, new_goal)
    expected = new_start + (dmp.rollout(t) - y[0]) @ M.T
    np.testing.assert_allclose(moved, expected, atol=1e-9)
    np.testing.assert_allclose(moved[-1], new_goal, atol=2e-4)
    # M is a rotation times the ratio of displacement lengths
    scale = np.linalg.norm(new_goal - new_start) / np.linalg.norm(y[-1] - y[0])
    np.testing.assert_allclose(M @ M.T, scale ** 2 * np.eye(3), atol=1e-12)


def test_axis_scaling_is_the_thesis_per_axis_amplitude():
    t, y = reach()
    dmp = DMP(50, scaling="axis").fit(t, y)
    goal = y[-1] + np.array([0.0, 0.0, 0.1])     # z moved 20 mm, must move 120 mm
    M = dmp.transform_for(y[0], goal)
    np.testing.assert_allclose(np.diag(M), [1.0, 1.0, 6.0], rtol=1e-9)
    moved = dmp.rollout(t, goal=goal)
    # the 80 mm arch on z is blown up six times: the path swings far off
    assert moved[:, 2].max() - y[:, 2].max() > 0.3


def test_goal_change_on_a_barely_moving_axis_does_not_swing_with_similarity():
    t, y = reach()
    dmp = DMP(50).fit(t, y)
    goal = y[-1] + np.array([0.0, 0.0, 0.1])
    moved = dmp.rollout(t, goal=goal)
    chord = y[-1] - y[0]
    progress = (y - y[0]) @ chord / (chord @ chord)
    reference = y + np.outer(progress, goal - y[-1])
    assert np.linalg.norm(moved - reference, axis=1).max() < 0.04   # pydmps: about 0.36 m


def test_return_to_start_demonstration_has_no_rotation():
    t = np.linspace(0, 1, 200)
    y = np.stack([np.sin(2 * np.pi * t) * 0.1, np.zeros_like(t), 1 - np.cos(2 * np.pi * t)], 1)
    dmp = DMP(40).fit(t, y)
    np.testing.assert_allclose(dmp.transform_for(y[0], y[0] + [0.2, 0, 0]), np.eye(3))
    assert np.isfinite(dmp.rollout(t, goal=y[0] + [0.2, 0, 0])).all()


def test_starts_with_the_demonstrated_velocity():
    t, y = reach()
    part = slice(100, 300)         # a stretch cut from the middle: it starts moving
    dmp = DMP(50).fit(t[part], y[part])
    out = dmp.rollout(t[part] - t[part][0])
    np.testing.assert_allclose(out, y[part], atol=1e-5)


@pytest.mark.parametrize("a, b", [([1, 0, 0], [0, 1, 0]), ([1, 2, 3], [-1, 0.5, 2]),
                                  ([1, 0, 0], [-1, 0, 0]), ([0, 0, 2], [0, 0, 5])])
def test_smallest_rotation_is_a_rotation_taking_a_to_b(a, b):
    R = smallest_rotation(a, b)
    a, b = np.array(a, float), np.array(b, float)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R @ (a / np.linalg.norm(a)), b / np.linalg.norm(b), atol=1e-12)


def test_bad_demonstrations_are_refused():
    t, y = reach(50)
    with pytest.raises(InputError, match="NaN"):
        DMP(5).fit(t, np.where(np.arange(50)[:, None] == 7, np.nan, y))
    with pytest.raises(InputError, match="increase"):
        DMP(5).fit(t[::-1], y)
    with pytest.raises(InputError, match="n >= 4"):
        DMP(5).fit(t[:3], y[:3])
    with pytest.raises(InputError, match="not been fitted"):
        DMP(5).rollout()
    with pytest.raises(InputError, match="scaling"):
        DMP(5, scaling="bogus")


def test_forcing_of_many_phases_is_that_of_each_phase_alone():
    t, y = reach()
    dmp = DMP(30).fit(t, y)
    s = dmp.phase(np.linspace(0.0, 2.0, 257), 2.0)
    one_by_one = np.array([dmp.forcing(np.array([v]))[0] for v in s])
    # the same products sample by sample (on numpy's stacked matmul: bit for bit)
    np.testing.assert_allclose(dmp.forcing(s), one_by_one, rtol=1e-14, atol=0)
    # eq. 3.37 with the local models, written out
    psi = np.exp(-((s[:, None] - dmp.centers) ** 2) / (2 * dmp.sigmas ** 2))
    local = psi @ dmp.weights_ + (psi * (s[:, None] - dmp.centers)) @ dmp.slopes_
    np.testing.assert_allclose(dmp.forcing(s), local / psi.sum(1, keepdims=True) * s[:, None],
                               rtol=1e-10)
