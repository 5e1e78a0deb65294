"""Dictionary learning by a sparse autoencoder (thesis section 3.3, eqs. 3.18-3.31).

Three layers: the input window, ``n_components`` sigmoid hidden units and a
linear output layer. The decoder's weights are the dictionary's bases.

The cost minimised is the thesis's eq. 3.25 with the L2 term of eq. 3.21
applied to the network weights (the usual sparse-autoencoder form, Ng's
CS294A notes, the thesis's reference [18])::

    J = 1/m sum_j ||x_j - x^_j||^2 + lambda/2 (||W1||^2 + ||W2||^2)
        + beta sum_k KL(rho || rho^_k)

    a_j  = S(W1 x_j + b1)        (eqs. 3.22, 3.23; S the sigmoid)
    x^_j = W2 a_j + b2           (linear decoder)
    rho^_k = mean_j a_jk         (the hidden unit's mean activation)

Its gradient is backpropagation (eqs. 3.26-3.31) in matrix form: the output
error, passed back through W2 and scaled by S'(z) = S (1 - S), plus the KL
and weight-decay terms. Eq. 3.26 multiplies the output error by S'(z)
because the thesis's output units are sigmoids; here they are linear (window
coordinates are signed metres, which a sigmoid output could not reach), so
that factor is 1.

Windows are centred on the training mean and either divided by one global
scale or PCA-whitened before training, so the hyper-parameters do not
depend on the workspace's size; :attr:`components_` are given back in
metres.
"""

from __future__ import annotations

import numbers

import numpy as np

from ._estimator import TransformerAPI


def _sigmoid(z):
    # exp of a large negative argument overflows harmlessly to inf -> 0
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.exp(-z))


def _single_threaded_blas():
    """A context that runs BLAS on one thread.

    The products here are small (10,000 x 99 by 99 x 25); on a busy
    machine, multi-threaded BLAS spends far more time synchronising than
    computing (measured: 66 ms against 2.5 ms per cost evaluation on two
    shared cores). threadpoolctl comes with scikit-learn; without it the
    context does nothing.
    """
    import contextlib

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - scikit-learn always brings it
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _kl(rho, rho_hat):
    """Elementwise KL(rho || rho_hat) of Bernoulli means (eq. 3.24)."""
    return rho * np.log(rho / rho_hat) + (1 - rho) * np.log((1 - rho) / (1 - rho_hat))


class _Network:
    """Cost and gradient of the sparse autoencoder on standardised data ``X`` (m, F).

    The matrix products run in float32 (twice as fast, and the data are
    standardised so float32's 7 digits are ample); costs and gradients are
    returned in float64 for the optimiser.
    """

    def __init__(self, X, n_hidden, rho, beta, weight_decay, dtype=np.float32):
        self.dtype = np.dtype(dtype)
        self.X = np.ascontiguousarray(X, dtype=self.dtype)
        self.m, self.F = X.shape
        self.K = n_hidden
        self.rho, self.beta, self.lam = rho, beta, weight_decay

    def unpack(self, theta):
        F, K = self.F, self.K
        W1 = theta[:F * K].reshape(F, K)
        W2 = theta[F * K:2 * F * K].reshape(K, F)
        b1 = theta[2 * F * K:2 * F * K + K]
        b2 = theta[2 * F * K + K:]
        return W1, W2, b1, b2

    def cost_grad(self, theta, X=None):
        X = self.X if X is None else X
        m = X.shape[0]
        W1, W2, b1, b2 = (np.asarray(p, dtype=self.dtype) for p in self.unpack(theta))
        a = _sigmoid(X @ W1 + b1)                       # (m, K) hidden activations
        residual = a @ W2 + b2 - X                      # (m, F) reconstruction error
        rho_hat = np.clip(a.mean(axis=0, dtype=np.float64), 1e-12, 1 - 1e-12)
        cost = (float(np.einsum("ij,ij->", residual, residual, dtype=np.float64)) / m
                + 0.5 * self.lam * (float(np.vdot(W1, W1)) + float(np.vdot(W2, W2)))
                + self.beta * float(_kl(self.rho, rho_hat).sum()))
        delta3 = residual * self.dtype.type(2.0 / m)    # dJ/d(output)
        sparse = (self.beta * (-self.rho / rho_hat + (1 - self.rho) / (1 - rho_hat)) / m)
        delta2 = (delta3 @ W2.T + sparse.astype(self.dtype)) * a * (1 - a)  # eq. 3.27 + KL
        grad = np.concatenate([
            (X.T @ delta2 + self.lam * W1).ravel(),
            (a.T @ delta3 + self.lam * W2).ravel(),
            delta2.sum(axis=0),
            delta3.sum(axis=0),
        ]).astype(np.float64)
        return cost, grad


class SparseAutoencoder(TransformerAPI):
    """Sparse autoencoder whose decoder weights are a motion dictionary.

    A scikit-learn transformer: ``fit`` learns from windows ``X`` of shape
    (n_windows, n_features); ``transform`` gives the hidden activations
    (n_windows, n_components), each in (0, 1); ``inverse_transform`` decodes
    activations (or any codes) back into windows as
    ``codes @ components_ + intercept_``.

    Parameters
    ----------
    n_components : int
        Hidden units = bases (the thesis uses 25).
    sparsity : float in (0, 1)
        Target mean activation rho of each hidden unit (eq. 3.24).
    beta : float >= 0
        Weight of the KL sparsity penalty (eq. 3.25).
    weight_decay : float >= 0
        L2 weight decay lambda (eq. 3.21).
    solver : {"lbfgs", "sgd"}
        scipy's L-BFGS-B on the full batch, or minibatch gradient descent
        with momentum.
    max_iter : int
        L-BFGS iterations, or epochs of minibatch descent.
    tol : float
        Relative change of the cost at which L-BFGS stops.
    batch_size, learning_rate, momentum :
        Minibatch descent only.
    whiten : int or None
        None: the network sees the centred windows divided by one global
        scale. P: it sees their top P principal components, each scaled to
        unit variance (PCA whitening); the bases then span that principal
        subspace.
    whiten_epsilon : float
        Regularisation of the whitening, a fraction of the largest variance.
    init : {"random", "pca"}
        Initial weights: Glorot-uniform, or the principal-component
        autoencoder in the sigmoid's near-linear range.
    init_gain : float
        Spread of the hidden pre-activations at a "pca" start.
    random_state : int, numpy Generator or None
        Seeds the initial weights (and the minibatch order).
    callback : callable or None
        Called as ``callback(iteration, cost)`` after each iteration
        (progress reporting); not part of the learned model.

    Attributes
    ----------
    components_ : ndarray, shape (n_components, n_features)
        The bases: decoder weights, in the units of ``X`` (metres).
    intercept_ : ndarray, shape (n_features,)
        Decoder bias b (eq. 3.18) in the units of ``X``.
    encoder_weights_ : ndarray, shape (P, n_components)
    encoder_bias_ : ndarray, shape (n_components,)
        The encoder, acting on the network's inputs ``(X - mean_) @ input_map_``.
    mean_ : ndarray, shape (n_features,)
    input_map_ : ndarray, shape (n_features, P)
    output_map_ : ndarray, shape (P, n_features)
        Preprocessing (global scale or PCA whitening) and its inverse.
    n_iter_ : int
    loss_ : float
        Final value of the cost J.
    n_features_in_ : int
    """

    def __init__(self, n_components=25, *, sparsity=0.05, beta=3.0, weight_decay=1e-4,
                 solver="lbfgs", max_iter=400, tol=1e-7, batch_size=256, learning_rate=0.05,
                 momentum=0.9, whiten=None, whiten_epsilon=1e-4, init="random",
                 init_gain=0.5, random_state=None, callback=None):
        self.n_components = n_components
        self.sparsity = sparsity
        self.beta = beta
        self.weight_decay = weight_decay
        self.solver = solver
        self.max_iter = max_iter
        self.tol = tol
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.momentum = momentum
        self.whiten = whiten
        self.whiten_epsilon = whiten_epsilon
        self.init = init
        self.init_gain = init_gain
        self.random_state = random_state
        self.callback = callback

    def _check_params(self):
        def positive_int(name):
            v = getattr(self, name)
            if not isinstance(v, numbers.Integral) or isinstance(v, bool) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")

        def number(name, low, high, closed_low=True):
            v = getattr(self, name)
            if not isinstance(v, numbers.Real) or isinstance(v, bool) or not np.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
            if (v < low if closed_low else v <= low) or v > high:
                raise ValueError(f"{name} must be in {'[' if closed_low else '('}{low}, {high}], "
                                 f"got {v!r}")

        positive_int("n_components")
        positive_int("max_iter")
        positive_int("batch_size")
        if not (isinstance(self.sparsity, numbers.Real) and 0 < self.sparsity < 1):
            raise ValueError(f"sparsity must be in (0, 1), got {self.sparsity!r}")
        number("beta", 0, np.inf)
        number("weight_decay", 0, np.inf)
        number("tol", 0, np.inf)
        number("learning_rate", 0, np.inf, closed_low=False)
        number("momentum", 0, 1)
        if self.whiten is not None and (not isinstance(self.whiten, numbers.Integral)
                                        or isinstance(self.whiten, bool) or self.whiten < 1):
            raise ValueError(f"whiten must be None or a positive integer, got {self.whiten!r}")
        number("whiten_epsilon", 0, np.inf)
        number("init_gain", 0, np.inf, closed_low=False)
        if self.init not in ("random", "pca"):
            raise ValueError(f"init must be 'random' or 'pca', got {self.init!r}")
        if self.solver not in ("lbfgs", "sgd"):
            raise ValueError(f"solver must be 'lbfgs' or 'sgd', got {self.solver!r}")

    def fit(self, X, y=None):
        """Learn the bases from windows ``X`` (n_windows, n_features); returns self."""
        from sklearn.utils.validation import validate_data

        self._check_params()
        X = validate_data(self, X, dtype=np.float64, ensure_min_samples=2)
        rng = np.random.default_rng(self.random_state)
        self.mean_ = X.mean(axis=0)
        self.input_map_, self.output_map_ = self._preprocessing(X - self.mean_)
        Xs = (X - self.mean_) @ self.input_map_
        K = int(self.n_components)
        net = _Network(Xs, K, float(self.sparsity), float(self.beta), float(self.weight_decay))
        theta0 = self._initial_weights(Xs, K, rng)
        with _single_threaded_blas():
            if self.solver == "lbfgs":
                theta, self.loss_, self.n_iter_ = self._lbfgs(net, theta0)
            else:
                theta, self.loss_, self.n_iter_ = self._sgd(net, theta0, rng)
        W1, W2, b1, b2 = net.unpack(theta)
        self.encoder_weights_ = W1.copy()
        self.encoder_bias_ = b1.copy()
        self.components_ = W2 @ self.output_map_
        self.intercept_ = b2 @ self.output_map_ + self.mean_
        return self

    def _initial_weights(self, Xs, K, rng):
        """Initial (W1, W2, b1, b2), flattened.

        ``init="random"``: Glorot-uniform weights and zero biases (Ng's notes,
        r = sqrt(6 / (F + K + 1))). ``init="pca"``: the network starts in the
        sigmoid's near-linear range as the principal-component autoencoder:
        hidden unit k reads the k-th principal direction (pre-activation
        spread ``init_gain``) around the bias logit(rho), so its mean
        activation is rho, and the decoder maps it back; training then moves
        it by the full cost (sparsity, decay, the sigmoid's curvature).
        """
        F = Xs.shape[1]
        if self.init == "random":
            r = np.sqrt(6.0 / (F + K + 1))
            return np.concatenate([rng.uniform(-r, r, F * K), rng.uniform(-r, r, K * F),
                                   np.zeros(K), np.zeros(F)])
        _, singular, vt = np.linalg.svd(Xs - Xs.mean(axis=0), full_matrices=False)
        spread_all = singular / np.sqrt(max(len(Xs) - 1, 1))
        floor = 1e-9 * max(float(spread_all[0]), 1e-300)
        # units beyond the data's (numerical) rank read random directions, at the spread of
        # the weakest real one
        n = int(min(K, np.count_nonzero(spread_all > floor)))
        directions = np.zeros((K, F))
        spread = np.full(K, float(spread_all[max(n - 1, 0)]) if n else 1.0)
        directions[:n] = vt[:n]
        spread[:n] = spread_all[:n]
        if n < K:
            extra = rng.normal(size=(K - n, F))
            directions[n:] = extra / np.linalg.norm(extra, axis=1, keepdims=True)
        rho, gain = float(self.sparsity), float(self.init_gain)
        slope = rho * (1 - rho)
        W1 = (directions * (gain / spread)[:, None]).T
        W2 = directions * (spread / (gain * slope))[:, None]
        b1 = np.full(K, np.log(rho / (1 - rho)))
        b2 = -rho * W2.sum(axis=0)
        return np.concatenate([W1.ravel(), W2.ravel(), b1, b2])

    def _preprocessing(self, centred):
        """Input map (F, P) to the network's inputs and output map (P, F) back to X's units.

        Without whitening: one global scale (the RMS of the centred data).
        With ``whiten=P``: the top P principal directions, each divided by
        the square root of its variance plus ``whiten_epsilon`` times the
        largest variance (PCA whitening, Ng's UFLDL notes).
        """
        F = centred.shape[1]
        if self.whiten is None:
            spread = float(np.sqrt(np.mean(centred ** 2)))
            spread = spread if spread > 0 else 1.0
            return np.eye(F) / spread, np.eye(F) * spread
        _, singular, vt = np.linalg.svd(centred, full_matrices=False)
        P = min(int(self.whiten), vt.shape[0])
        variance = singular[:P] ** 2 / max(len(centred) - 1, 1)
        std = np.sqrt(variance + self.whiten_epsilon * max(float(variance[0]), 1e-300))
        return vt[:P].T / std, std[:, None] * vt[:P]

    def _lbfgs(self, net, theta0):
        from scipy.optimize import minimize

        count = [0]

        def report(xk):
            count[0] += 1
            if self.callback is not None:
                self.callback(count[0], float(net.cost_grad(xk)[0]))

        result = minimize(net.cost_grad, theta0, jac=True, method="L-BFGS-B",
                          callback=report if self.callback is not None else None,
                          options={"maxiter": int(self.max_iter), "ftol": float(self.tol),
                                   "gtol": 1e-10, "maxcor": 20})
        return result.x, float(result.fun), int(result.nit)

    def _sgd(self, net, theta, rng):
        velocity = np.zeros_like(theta)
        m = net.X.shape[0]
        batch = min(int(self.batch_size), m)
        for epoch in range(int(self.max_iter)):
            order = rng.permutation(m)
            for start in range(0, m - batch + 1, batch):
                _, grad = net.cost_grad(theta, net.X[order[start:start + batch]])
                velocity = self.momentum * velocity - self.learning_rate * grad
                theta = theta + velocity
            if self.callback is not None:
                self.callback(epoch + 1, float(net.cost_grad(theta)[0]))
        return theta, float(net.cost_grad(theta)[0]), int(self.max_iter)

    def _validate(self, X, n_columns, what):
        from sklearn.utils.validation import check_array, check_is_fitted

        check_is_fitted(self, "components_")
        X = check_array(X, dtype=np.float64)
        if X.shape[1] != n_columns:
            raise ValueError(f"{what} has {X.shape[1]} features, but {type(self).__name__} "
                             f"is expecting {n_columns} features as input")
        return X

    def transform(self, X):
        """Hidden activations of windows ``X`` (n, n_features): shape (n, n_components)."""
        from sklearn.utils.validation import check_is_fitted, validate_data

        check_is_fitted(self, "components_")
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return _sigmoid(((X - self.mean_) @ self.input_map_) @ self.encoder_weights_
                        + self.encoder_bias_)

    def inverse_transform(self, X):
        """Windows rebuilt from codes ``X`` (n, n_components): shape (n, n_features), metres."""
        codes = self._validate(X, self.components_.shape[0], "codes")
        return codes @ self.components_ + self.intercept_

    def get_feature_names_out(self, input_features=None):
        from sklearn.utils.validation import check_is_fitted

        check_is_fitted(self, "components_")
        name = type(self).__name__.lower()
        return np.asarray([f"{name}{k}" for k in range(self.components_.shape[0])], dtype=object)
