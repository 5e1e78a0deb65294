"""The sparse autoencoder (thesis 3.3): scikit-learn contract, gradient, what it learns."""

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from stx.core.dictionary.autoencoder import SparseAutoencoder, _Network, _sigmoid

# it follows the API without inheriting BaseEstimator (no scikit-learn import at load time)
pytestmark = pytest.mark.filterwarnings("ignore:Estimator SparseAutoencoder does not inherit")

# Every applicable check of sklearn.utils.estimator_checks runs; none is skipped.
# (check_array_api_input skips itself unless SCIPY_ARRAY_API is set; the pandas
# and polars output checks skip themselves when those libraries are absent.)


@parametrize_with_checks([SparseAutoencoder(n_components=4, max_iter=30, random_state=0),
                          SparseAutoencoder(n_components=3, max_iter=20, solver="sgd",
                                            batch_size=8, random_state=0),
                          SparseAutoencoder(n_components=2, max_iter=30, init="pca",
                                            whiten=2, random_state=0)])
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


def numerical_gradient(net, theta, h=1e-5):
    out = np.empty_like(theta)
    for i in range(theta.size):
        e = np.zeros_like(theta)
        e[i] = h
        out[i] = (net.cost_grad(theta + e)[0] - net.cost_grad(theta - e)[0]) / (2 * h)
    return out


def test_backpropagation_matches_finite_differences():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 5))
    net = _Network(X, 3, rho=0.1, beta=2.0, weight_decay=1e-2, dtype=np.float64)
    theta = rng.normal(scale=0.5, size=2 * 5 * 3 + 3 + 5)
    analytic = net.cost_grad(theta)[1]
    numeric = numerical_gradient(net, theta)
    assert np.abs(analytic - numeric).max() < 1e-7 * max(1.0, np.abs(numeric).max())
    # the float32 network used for training gives the same gradient to float32 precision
    fast = _Network(X, 3, rho=0.1, beta=2.0, weight_decay=1e-2).cost_grad(theta)[1]
    assert np.abs(fast - analytic).max() < 1e-4 * np.abs(analytic).max()


def test_cost_is_eq_3_25():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(30, 4))
    rho, beta, lam = 0.2, 1.5, 0.01
    net = _Network(X, 2, rho, beta, lam, dtype=np.float64)
    theta = rng.normal(scale=0.3, size=2 * 4 * 2 + 2 + 4)
    W1, W2, b1, b2 = net.unpack(theta)
    a = 1 / (1 + np.exp(-(X @ W1 + b1)))
    residual = a @ W2 + b2 - X
    rho_hat = a.mean(axis=0)
    kl = rho * np.log(rho / rho_hat) + (1 - rho) * np.log((1 - rho) / (1 - rho_hat))
    expected = ((residual ** 2).sum() / len(X) + lam / 2 * ((W1 ** 2).sum() + (W2 ** 2).sum())
                + beta * kl.sum())
    assert net.cost_grad(theta)[0] == pytest.approx(expected, rel=1e-12)


def test_sigmoid_does_not_overflow():
    z = np.array([-1000.0, 0.0, 1000.0])
    np.testing.assert_array_equal(_sigmoid(z), [0.0, 0.5, 1.0])


def low_rank_windows(n=400, seed=0):
    rng = np.random.default_rng(seed)
    u = np.linspace(0, 1, 11)
    shapes = np.stack([np.outer(u, [1, 0, 0]), np.outer(u ** 2, [0, 1, 0]),
                       np.outer(np.sin(np.pi * u), [0, 0, 1])]).reshape(3, -1)
    return rng.normal(size=(n, 3)) @ shapes, shapes


def test_learns_the_subspace_of_the_data():
    X, shapes = low_rank_windows()
    sae = SparseAutoencoder(n_components=6, random_state=0, max_iter=300, init="pca").fit(X)
    # every training shape lies (almost) in the span of the learned bases
    Q, _ = np.linalg.qr(sae.components_.T)
    residual = shapes - (shapes @ Q) @ Q.T
    assert np.linalg.norm(residual) / np.linalg.norm(shapes) < 0.02
    # training lowers the cost from its starting point
    short = SparseAutoencoder(n_components=6, random_state=0, max_iter=1, init="pca").fit(X)
    assert sae.loss_ < 0.9 * short.loss_


def test_sparsity_pulls_mean_activation_to_rho():
    X, _ = low_rank_windows()
    deviation = {}
    for beta in (0.0, 5.0):
        sae = SparseAutoencoder(n_components=8, sparsity=0.05, beta=beta, random_state=0,
                                max_iter=300).fit(X)
        deviation[beta] = np.abs(sae.transform(X).mean(axis=0) - 0.05).max()
    assert deviation[5.0] < 0.05 < deviation[0.0]


def test_satisfies_the_dictionary_interface():
    X, _ = low_rank_windows(80)
    sae = SparseAutoencoder(5, max_iter=20, random_state=0).fit(X)
    assert sae.components_.shape == (5, X.shape[1])
    codes = sae.transform(X)
    assert codes.shape == (80, 5) and ((codes > 0) & (codes < 1)).all()
    assert sae.inverse_transform(codes).shape == X.shape
    np.testing.assert_allclose(sae.inverse_transform(codes), codes @ sae.components_ + sae.intercept_)
    with pytest.raises(ValueError, match="features"):
        sae.transform(X[:, :-3])          # windows shorter than the bases
    with pytest.raises(ValueError, match="NaN"):
        sae.transform(np.where(X == X[0, 4], np.nan, X))


def test_seeded_and_reproducible():
    X, _ = low_rank_windows(100)
    a = SparseAutoencoder(4, random_state=3, max_iter=40).fit(X).components_
    b = SparseAutoencoder(4, random_state=3, max_iter=40).fit(X).components_
    c = SparseAutoencoder(4, random_state=4, max_iter=40).fit(X).components_
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_progress_callback_sees_every_iteration():
    X, _ = low_rank_windows(60)
    seen = []
    sae = SparseAutoencoder(3, max_iter=15, tol=0, random_state=0,
                            callback=lambda i, cost: seen.append((i, cost))).fit(X)
    assert [i for i, _ in seen] == list(range(1, sae.n_iter_ + 1))
    assert all(np.isfinite(c) for _, c in seen)


def test_whitened_bases_span_the_principal_subspace():
    X, shapes = low_rank_windows()
    X = X + np.random.default_rng(2).normal(scale=1e-3, size=X.shape)
    sae = SparseAutoencoder(n_components=3, whiten=3, random_state=0, max_iter=200).fit(X)
    Q, _ = np.linalg.qr(sae.components_.T)
    residual = shapes - (shapes @ Q) @ Q.T
    assert np.linalg.norm(residual) / np.linalg.norm(shapes) < 1e-2


@pytest.mark.parametrize("bad", [dict(n_components=0), dict(sparsity=1.0), dict(beta=-1),
                                 dict(solver="adam"), dict(whiten=0), dict(init="zeros")])
def test_bad_parameters_are_refused_at_fit(bad):
    X, _ = low_rank_windows(20)
    with pytest.raises(ValueError):
        SparseAutoencoder(**bad).fit(X)
