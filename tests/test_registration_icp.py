"""Scale-ICP: exact recovery, partial overlap, divergence, bad input, estimator conventions."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from stx.adapters.motoman import MotomanHP3JC
from stx.core import InputError, RegistrationError, Sim3
from stx.core.registration import ScaleICP
from stx.core.sim3 import rotation_about


@pytest.fixture(scope="module")
def workspace():
    """2,000 HP3JC tool points from random joint angles within the limits (metres)."""
    robot = MotomanHP3JC()
    q = np.random.default_rng(0).uniform(robot.limits.lower, robot.limits.upper, size=(2000, 6))
    return robot.tool_positions(q)


def similarity(seed):
    rng = np.random.default_rng(seed)
    return Sim3(rng.uniform(0.5, 3.0), Rotation.random(random_state=rng).as_matrix(),
                rng.uniform(-0.5, 0.5, 3))


def perturbed(true, points, degrees, scale, seed):
    """``true`` with its rotation off by ``degrees`` and its scale by ``scale``, about the centroid."""
    rng = np.random.default_rng(seed)
    c = points.mean(axis=0)
    r = rotation_about(rng.normal(size=3), np.radians(degrees))
    return true @ Sim3(scale, r, c - scale * r @ c)


def errors(est, true):
    angle = np.degrees(Sim3(1.0, est.rotation @ true.rotation.T, np.zeros(3)).rotation_angle())
    return angle, abs(est.scale / true.scale - 1), np.linalg.norm(est.translation - true.translation)


@pytest.mark.parametrize("seed", range(3))
def test_recovers_a_known_similarity_exactly_from_a_perturbed_start(workspace, seed):
    true = similarity(seed)
    icp = ScaleICP().fit(workspace, true.apply(workspace), perturbed(true, workspace, 10, 1.05, seed))
    assert icp.transform_.allclose(true, atol=1e-9)
    assert icp.rms_ < 1e-9
    assert icp.inlier_fraction_ > 0.99 and icp.converged_
    assert icp.transform_ is not icp.init_ and icp.n_iter_ >= 1


@pytest.mark.parametrize("cut", ["plane", "thinning"])
def test_partial_overlap_does_not_bias_the_scale(workspace, cut):
    rng = np.random.default_rng(11)
    true = similarity(11)
    target = true.apply(workspace) + rng.normal(scale=0.001, size=workspace.shape)
    if cut == "plane":
        height = target @ np.array([0.6, 0.0, 0.8])
        target = target[height < np.quantile(height, 0.7)]  # 30 % cut away
    else:
        target = target[rng.permutation(len(target))[:1400]]
    init = perturbed(true, workspace, 15, 0.92, 11)
    icp = ScaleICP().fit(workspace, target, init)
    angle, scale, shift = errors(icp.transform_, true)
    assert angle < 0.2 and scale < 0.002 and shift < 0.002
    assert icp.inlier_fraction_ == pytest.approx(0.7, abs=0.06)
    assert icp.target_inlier_fraction_ > 0.9
    # the plain Scale-ICP of the thesis (every pair kept, one direction) is biased here
    plain = ScaleICP(trim=None, symmetric=False).fit(workspace, target, init)
    if cut == "plane":
        assert errors(plain.transform_, true)[1] > 5 * scale


def test_a_collapsing_scale_is_an_error_not_a_transform(workspace):
    true = Sim3(0.005, np.eye(3), np.zeros(3))
    with pytest.raises(RegistrationError, match="collapsed"):
        ScaleICP().fit(workspace, true.apply(workspace), Sim3.identity())


def test_an_exploding_scale_is_an_error(workspace):
    true = Sim3(3.0, np.eye(3), np.zeros(3))
    with pytest.raises(RegistrationError, match="exploded"):
        ScaleICP(max_scale_change=1.5).fit(workspace, true.apply(workspace), Sim3.identity())


def test_too_few_inliers_is_an_error(workspace):
    target = workspace[workspace[:, 0] < np.quantile(workspace[:, 0], 0.5)]
    with pytest.raises(RegistrationError, match="inliers"):
        ScaleICP(min_inlier_fraction=0.8).fit(workspace, target, Sim3.identity())


@pytest.mark.parametrize("bad, message", [
    (np.zeros((2, 3)) + [[0, 0, 0], [0, 1, 0]], "at least 3"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, np.inf, 0], [0, 0, 1.0]]), "not finite"),
    (np.outer(np.arange(10.0), [1, 2, 3]), "collinear"),
    (np.zeros((10, 3)), "coincide"),
])
def test_bad_clouds_are_input_errors_naming_the_cloud(workspace, bad, message):
    with pytest.raises(InputError, match=message) as info:
        ScaleICP().fit(bad, workspace)
    assert "source" in str(info.value)
    with pytest.raises(InputError, match=message) as info:
        ScaleICP().fit(workspace, bad)
    assert "target" in str(info.value)


def test_bad_parameters_are_input_errors(workspace):
    for params in ({"trim": 1.5}, {"max_iter": 0}, {"tol": 0}, {"max_scale_change": 1},
                   {"coarse_overlap": 0}):
        with pytest.raises(InputError):
            ScaleICP(**params).fit(workspace, workspace)
    with pytest.raises(InputError, match="Sim3"):
        ScaleICP().fit(workspace, workspace, init=np.eye(4))


def test_follows_scikit_learn_conventions(workspace):
    icp = ScaleICP(tol=1e-7, random_state=3)
    assert icp.get_params()["tol"] == 1e-7 and icp.set_params(max_iter=20) is icp
    assert not hasattr(icp, "transform_")
    true = similarity(5)
    assert icp.fit(workspace, true.apply(workspace), perturbed(true, workspace, 5, 1.0, 5)) is icp
    for attr in ("transform_", "rms_", "inlier_fraction_", "n_iter_"):  # Registrar's attributes
        assert hasattr(icp, attr)
    np.testing.assert_allclose(icp.transform(workspace[:5]), true.apply(workspace[:5]), atol=1e-8)
    with pytest.raises(InputError):
        icp.set_params(nonsense=1)


def test_is_reproducible_for_a_seed(workspace):
    true = similarity(7)
    target = true.apply(workspace)[::2]
    a = ScaleICP(random_state=1).fit(workspace, target, perturbed(true, workspace, 12, 1.08, 7))
    b = ScaleICP(random_state=1).fit(workspace, target, perturbed(true, workspace, 12, 1.08, 7))
    assert a.transform_.allclose(b.transform_, atol=0) and a.history_ == b.history_


def test_without_a_guess_it_aligns_centroids_and_extents(workspace):
    # a pure scaling and shift is found from the default guess (no rotation to find)
    true = Sim3(2.0, np.eye(3), [0.3, -0.2, 0.1])
    icp = ScaleICP().fit(workspace, true.apply(workspace))
    assert icp.transform_.allclose(true, atol=1e-8)
