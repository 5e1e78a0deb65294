"""Skills: encode a path on a dictionary, decode it back, move its goal, scale its time."""

import numpy as np
import pytest
from dictionary_helpers import reach_path, robot_path, small_dictionary

from stx.core.dictionary.model import MotionDictionary
from stx.core.dictionary.skill import decode_skill, encode_path
from stx.core.errors import InputError
from stx.core.path import CartesianPath


def rms(a, b):
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def test_round_trip_error_is_the_reported_one_and_within_tolerance():
    d = small_dictionary()
    path = robot_path()
    skill = encode_path(path, d, tol=0.001)
    decoded = decode_skill(skill, d)
    np.testing.assert_allclose(decoded.t, path.t, rtol=0, atol=1e-12)   # the original stamps
    assert decoded.frame == path.frame
    assert rms(decoded.positions, path.positions) == pytest.approx(skill.stats["rmse"], rel=1e-9)
    # closed-loop windows: every window within 1 mm, so the whole path too (up to resampling)
    assert skill.stats["rmse"] < 0.0015
    assert skill.stats["max_error"] == pytest.approx(
        np.linalg.norm(decoded.positions - path.positions, axis=1).max())


def test_a_smaller_tolerance_costs_more_bytes_and_errs_less():
    d = small_dictionary()
    path = robot_path()
    loose, tight = encode_path(path, d, tol=0.005), encode_path(path, d, tol=0.0005)
    assert tight.payload_bytes > loose.payload_bytes
    assert tight.stats["rmse"] < loose.stats["rmse"]


def test_nnz_budget_caps_every_window():
    d = small_dictionary()
    skill = encode_path(robot_path(), d, nnz=3)
    assert skill.support.sum(axis=1).max() <= 3
    assert skill.budget == {"nnz": 3}
    assert encode_path(robot_path(), d, nnz=0).nnz == 0


def test_payload_bytes_count_support_bits_values_start_and_time():
    d = small_dictionary()
    skill = encode_path(robot_path(), d, tol=0.002)
    expected = int(np.ceil(skill.n_windows * d.n_bases / 8)) + 2 * skill.nnz + 24 + 24
    assert skill.payload_bytes == expected


def test_codes_are_float16_and_windows_chain_in_closed_loop():
    d = small_dictionary()
    path = robot_path()
    skill = encode_path(path, d, tol=0.001)
    assert skill.values.dtype == np.float16
    # decoding with the unquantised codes of an open-loop coder would drift; closed loop
    # keeps the end within a few tolerances of the true end
    decoded = decode_skill(skill, d)
    assert np.linalg.norm(decoded.positions[-1] - path.positions[-1]) < 0.005


def test_new_goal_keeps_the_shape_as_a_similarity():
    d = small_dictionary()
    path = reach_path()
    skill = encode_path(path, d, tol=0.0005)
    plain = decode_skill(skill, d)
    goal = plain.positions[-1] + np.array([0.0, 0.0, 0.10])
    moved = decode_skill(skill, d, goal=goal)
    np.testing.assert_allclose(moved.positions[-1], goal, atol=1e-7)
    np.testing.assert_allclose(moved.positions[0], plain.positions[0], atol=1e-7)
    # every point is the plain path turned and scaled about the start
    p0 = plain.positions[0]
    old, new = plain.positions[-1] - p0, goal - p0
    offsets_old = np.linalg.norm(plain.positions - p0, axis=1)
    offsets_new = np.linalg.norm(moved.positions - p0, axis=1)
    np.testing.assert_allclose(offsets_new, offsets_old * np.linalg.norm(new) / np.linalg.norm(old),
                               atol=1e-7)


def test_new_start_alone_translates():
    d = small_dictionary()
    skill = encode_path(reach_path(), d, tol=0.001)
    plain = decode_skill(skill, d)
    shift = np.array([0.1, -0.05, 0.02])
    moved = decode_skill(skill, d, start=plain.positions[0] + shift)
    np.testing.assert_allclose(moved.positions, plain.positions + shift, atol=1e-7)


def test_time_scale_and_rate():
    d = small_dictionary()
    path = reach_path()
    skill = encode_path(path, d, tol=0.001)
    plain = decode_skill(skill, d)
    slow = decode_skill(skill, d, time_scale=2.0)
    np.testing.assert_allclose(slow.t, path.t[0] + 2 * (path.t - path.t[0]))
    np.testing.assert_allclose(slow.positions, plain.positions, atol=1e-9)
    at50 = decode_skill(skill, d, rate=50.0)
    assert len(at50) == 101 and at50.t[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(at50.positions[::5], plain.positions[::12][:21], atol=1e-9)


def test_a_goal_for_a_cyclic_skill_translates_instead_of_scaling():
    d = small_dictionary()
    t = np.linspace(0, 4, 401)
    wipe = CartesianPath(t, np.stack([0.5 + 0.15 * np.sin(2 * np.pi * t), 0.02 * t,
                                      0.3 + 0.05 * np.cos(2 * np.pi * t)], 1), frame="motoman")
    skill = encode_path(wipe, d, tol=0.001)
    plain = decode_skill(skill, d)
    offset = np.array([0.0, 0.2, 0.1])
    moved = decode_skill(skill, d, goal=plain.positions[-1] + offset)
    np.testing.assert_allclose(moved.positions[-1], plain.positions[-1] + offset, atol=1e-9)
    # the wiping keeps its size: the path moves by at most the offset
    shift = np.linalg.norm(moved.positions - plain.positions, axis=1)
    assert shift.max() <= np.linalg.norm(offset) + 1e-9
    np.testing.assert_allclose(np.ptp(moved.positions[:, 0]), np.ptp(plain.positions[:, 0]),
                               rtol=1e-6)


def test_a_goal_for_a_skill_that_returns_to_its_start():
    d = small_dictionary()
    t = np.linspace(0, 2, 201)
    loop = CartesianPath(t, np.stack([0.5 + 0.1 * np.sin(np.pi * t), 0.1 * (1 - np.cos(np.pi * t)),
                                      0.3 + 0 * t], 1), frame="motoman")
    skill = encode_path(loop, d, tol=0.001)
    goal = loop.positions[0] + np.array([0.05, 0.0, 0.0])
    moved = decode_skill(skill, d, goal=goal)
    np.testing.assert_allclose(moved.positions[-1], goal, atol=2e-3)
    assert np.isfinite(moved.positions).all()


@pytest.mark.parametrize("reference", ["mean"])
def test_windows_relative_to_their_mean(reference):
    d = small_dictionary(reference=reference)
    path = robot_path()
    skill = encode_path(path, d, tol=0.001)
    assert skill.offsets is not None and skill.offsets.shape == (skill.n_windows, 3)
    assert skill.stats["rmse"] < 0.002
    assert skill.payload_bytes == (int(np.ceil(skill.n_windows * d.n_bases / 8)) + 2 * skill.nnz
                                   + 12 * skill.n_windows + 24)


def test_overlapping_windows():
    d = small_dictionary()
    path = robot_path()
    skill = encode_path(path, d, tol=0.001, window=0.4, overlap=0.1)
    assert skill.window.overlap == pytest.approx(0.1)
    assert skill.stats["rmse"] < 0.002


def test_a_path_shorter_than_one_window():
    d = small_dictionary()
    path = CartesianPath([0.0, 0.02, 0.05], [[0.5, 0.0, 0.3], [0.501, 0.001, 0.3],
                                            [0.503, 0.002, 0.301]], frame="motoman")
    skill = encode_path(path, d, tol=0.0001)
    assert skill.n_windows == 1
    decoded = decode_skill(skill, d)
    np.testing.assert_allclose(decoded.t, path.t, atol=1e-12)
    np.testing.assert_allclose(decoded.positions, path.positions, atol=2e-4)


def test_automatic_window_skips_durations_an_overlap_does_not_fit():
    d = small_dictionary()
    skill = encode_path(robot_path(), d, tol=0.001, overlap=0.1)   # fits 0.2 s and 0.4 s only
    assert skill.window.duration in (0.2, 0.4)


def test_non_uniform_time_stamps_are_kept():
    d = small_dictionary()
    base = robot_path(2.0)
    t = base.t + 0.002 * np.sin(np.arange(len(base)))
    path = CartesianPath(t, base.positions, frame="motoman")
    skill = encode_path(path, d, tol=0.001)
    assert skill.times is not None
    np.testing.assert_array_equal(decode_skill(skill, d).t, t)


def test_another_dictionary_is_refused():
    d = small_dictionary()
    other = small_dictionary(seed=1)
    skill = encode_path(robot_path(), d, tol=0.002)
    with pytest.raises(InputError, match=f"coded with dictionary {d.id}"):
        decode_skill(skill, other)


def test_bad_requests_are_refused():
    d = small_dictionary()
    path = robot_path()
    with pytest.raises(InputError, match="not both"):
        encode_path(path, d, nnz=2, tol=0.001)
    with pytest.raises(InputError, match="at least 2 samples"):
        encode_path(CartesianPath([0.0], [[0.0, 0.0, 0.0]]), d)
    skill = encode_path(path, d, tol=0.002)
    with pytest.raises(InputError, match="3 finite"):
        decode_skill(skill, d, goal=[0.0, np.nan, 0.0])
    with pytest.raises(InputError, match="time scale"):
        decode_skill(skill, d, time_scale=0.0)
    with pytest.raises(InputError, match="rate"):
        decode_skill(skill, d, rate=-5.0)


def test_dictionary_bases_and_their_dmps_agree():
    d = small_dictionary()
    overall = np.linalg.norm(d.atoms - d.components) / np.linalg.norm(d.components)
    assert overall < 0.01
    relative = np.linalg.norm(d.atoms - d.components, axis=1) / np.linalg.norm(d.components, axis=1)
    assert np.median(relative) < 1e-3 and relative.max() < 0.1
    assert isinstance(d, MotionDictionary) and d.atoms.shape == d.components.shape


def test_plain_rollouts_are_integrated_once_per_window_duration(monkeypatch):
    from stx.core.dictionary.dmp import DMP

    d = MotionDictionary(small_dictionary().components, dmp=small_dictionary().dmp_settings)
    calls = []
    real = DMP.rollout_function
    monkeypatch.setattr(DMP, "rollout_function",
                        lambda self, *a, **k: calls.append(a) or real(self, *a, **k))
    u = np.linspace(0.0, 1.0, d.samples)
    short = d.rollouts(u, duration=0.3)
    np.testing.assert_array_equal(d.rollouts(u, duration=0.3), short)
    assert len(calls) == 1
    # kept, not changed: the same as integrating again
    again = real(d.dmp, None, None, 0.3)(u * 0.3).reshape(u.size, d.n_bases, 3)
    np.testing.assert_array_equal(again.transpose(1, 0, 2), short)
    # DMP time scaling: another duration has the same shapes (to rounding)
    np.testing.assert_allclose(d.rollouts(u, duration=0.5), short, rtol=0, atol=1e-12)
    turned = d.rollouts(u, transform=np.diag([1.0, -1.0, 1.0]), duration=0.3)
    assert len(calls) == 3           # another duration and a transform are integrated anew
    np.testing.assert_allclose(turned[:, :, 1], -short[:, :, 1], atol=1e-12)


def test_stamps_rounded_to_a_microsecond_are_uniform_and_jitter_is_kept():
    """A path CSV's 6-decimal stamps (120 Hz: steps of 0.008333 and 0.008334 s) are a
    uniform grid (24 bytes, not 8 a sample); stamps off the grid by more are stored."""
    from stx.core.dictionary.skill import _time_base

    t = np.round(np.arange(600) / 120.0, 6)
    t0, dt, times = _time_base(t)
    assert times is None and t0 == 0.0 and abs(dt - 1 / 120) < 1e-8
    assert np.abs(t0 + dt * np.arange(600) - t).max() <= 1e-6
    jittered = t + np.where(np.arange(600) % 7 == 3, 2e-5, 0.0)
    assert np.array_equal(_time_base(jittered)[2], jittered)


@pytest.mark.parametrize("rate", [7.0, 50.0, 33.3])
def test_at_any_rate_the_decoded_path_ends_at_the_end_and_on_its_goal(rate):
    """A rate whose period does not divide the duration still samples the end, so a new
    goal is reached (at 50 Hz the grid used to stop 17 ms short, 19 mm off the goal)."""
    d = small_dictionary()
    path = reach_path()
    skill = encode_path(path, d, tol=0.001)
    goal = path.positions[-1] + [0.02, -0.01, 0.015]
    moved = decode_skill(skill, d, goal=goal, rate=rate, time_scale=1.013)
    span = skill.duration * 1.013
    assert moved.t[-1] == pytest.approx(moved.t[0] + span, abs=1e-12)
    np.testing.assert_allclose(moved.positions[-1], goal, atol=1e-9)
    steps = np.diff(moved.t)
    np.testing.assert_allclose(steps[:-1], 1 / rate, rtol=1e-9)
    assert 0 < steps[-1] <= 1 / rate + 1e-12
