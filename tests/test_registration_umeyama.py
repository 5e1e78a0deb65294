"""Umeyama's closed form, the initial guesses, and their refusal of bad input."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stx.core import InputError, Sim3
from stx.core.registration import (extent_scale, guess_from_correspondences, guess_from_extents,
                                   principal_extent, umeyama)


def random_similarity(rng, scale=(0.5, 3.0)):
    return Sim3(rng.uniform(*scale), Rotation.random(random_state=rng).as_matrix(),
                rng.uniform(-0.5, 0.5, 3))


@pytest.mark.parametrize("seed", range(5))
def test_recovers_a_known_similarity_exactly(seed):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(40, 3))
    true = random_similarity(rng)
    est = umeyama(p, true.apply(p))
    assert est.allclose(true, atol=1e-10)


def test_scale_is_umeyamas_trace_formula_not_the_ratio_of_spreads():
    # With noise the least-squares scale is trace(D S) / sigma_p^2, which is
    # smaller than the ratio of RMS spreads (the latter ignores misfit).
    rng = np.random.default_rng(1)
    p = rng.normal(size=(200, 3))
    q = 2.0 * p + rng.normal(scale=0.5, size=p.shape)
    est = umeyama(p, q)
    pc, qc = p - p.mean(0), q - q.mean(0)
    u, d, vt = np.linalg.svd(qc.T @ pc / len(p))
    expected = d.sum() / (pc ** 2).sum(1).mean()  # det(U V^T) = +1 here
    assert est.scale == pytest.approx(expected, rel=1e-12)
    assert est.scale < np.sqrt((qc ** 2).sum(1).mean() / (pc ** 2).sum(1).mean())
    # and it minimises the squared error: nudging the scale only makes it worse
    def cost(s):
        return ((s * p @ est.rotation.T + q.mean(0) - s * est.rotation @ p.mean(0) - q) ** 2).sum()
    assert cost(est.scale) < min(cost(est.scale * 1.01), cost(est.scale / 1.01))


def test_a_reflection_is_never_returned():
    rng = np.random.default_rng(2)
    p = rng.normal(size=(30, 3))
    q = p * np.array([1.0, 1.0, -1.0])  # a mirror image
    est = umeyama(p, q)
    assert np.linalg.det(est.rotation) == pytest.approx(1.0)


def test_weights_ignore_zero_weighted_outliers():
    rng = np.random.default_rng(3)
    p = rng.normal(size=(30, 3))
    true = random_similarity(rng)
    q = true.apply(p)
    q[:5] += 10.0
    weights = np.ones(30)
    weights[:5] = 0
    assert umeyama(p, q, weights=weights).allclose(true, atol=1e-10)


@pytest.mark.parametrize("points, message", [
    (np.zeros((2, 3)) + [[0, 0, 0], [1, 0, 0]], "at least 3"),
    (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 0, 1]]), "not finite"),
    (np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3.0]]), "collinear"),
    (np.ones((5, 3)), "coincid"),
    (np.zeros((4, 2)), "shape"),
])
def test_bad_point_sets_are_clear_errors(points, message):
    with pytest.raises(InputError, match=message):
        umeyama(points, points)
    with pytest.raises(InputError, match=message):
        guess_from_extents(points, points)


def test_mismatched_correspondence_counts_are_an_error():
    rng = np.random.default_rng(4)
    with pytest.raises(InputError, match="equal counts"):
        umeyama(rng.normal(size=(10, 3)), rng.normal(size=(11, 3)))
    with pytest.raises(InputError, match="equal counts"):
        guess_from_correspondences(rng.normal(size=(10, 3)), rng.normal(size=(9, 3)))


def test_extent_is_measured_along_the_principal_axis_whatever_the_frame():
    rng = np.random.default_rng(5)
    line = np.outer(np.linspace(0, 2.0, 50), [1, 0, 0]) + rng.normal(scale=1e-3, size=(50, 3))
    rotated = Sim3(1.0, Rotation.random(random_state=rng).as_matrix(), [1, 2, 3]).apply(line)
    assert principal_extent(line) == pytest.approx(principal_extent(rotated), rel=1e-9)
    assert principal_extent(line) == pytest.approx(2.0, abs=0.01)
    assert extent_scale(line, 3 * rotated) == pytest.approx(3.0, rel=1e-9)


def test_guess_from_correspondences_uses_the_extent_ratio_and_umeyamas_rotation():
    rng = np.random.default_rng(6)
    p = rng.normal(size=(60, 3)) * [3, 1, 0.5]
    true = random_similarity(rng)
    guess = guess_from_correspondences(p, true.apply(p) + rng.normal(scale=1e-3, size=p.shape))
    assert guess.scale == pytest.approx(true.scale, rel=0.01)
    assert np.degrees(Sim3(1, guess.rotation @ true.rotation.T, np.zeros(3)).rotation_angle()) < 0.1
    # the translation maps the source centroid onto the target centroid
    np.testing.assert_allclose(guess.apply(p.mean(0)), true.apply(p).mean(0), atol=0.01)


def test_guess_from_extents_aligns_centroids_with_no_rotation():
    rng = np.random.default_rng(7)
    p = rng.normal(size=(100, 3)) * [2, 1, 1]
    q = 2.5 * p + [1, -1, 0.5]
    guess = guess_from_extents(p, q)
    np.testing.assert_allclose(guess.rotation, np.eye(3))
    assert guess.scale == pytest.approx(2.5)
    np.testing.assert_allclose(guess.apply(p).mean(0), q.mean(0), atol=1e-12)
