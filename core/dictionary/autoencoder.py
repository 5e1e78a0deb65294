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

Windows are centred on the training mean and divided by one global scale
before training, so the hyper-parameters do not depend on the workspace's
size; :attr:`components_` are given back in metres.
"""

from __future__ import annotations

import numbers

import numpy as np

from ._estimator import TransformerAPI


def _sigmoid(z):
    # exp of a large negative argument overflows harmlessly to inf -> 0
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.exp(-z))


def _kl(rho, rho_hat):
    """Elementwise KL(rho || rho_hat) of Bernoulli means (eq. 3.24)."""
    return rho * np.log(rho / rho_hat) + (1 - rho) * np.log((1 - rho) / (1 - rho_hat))


class _Network:
    """Cost and gradient of the sparse autoencoder on standardised data ``X`` (m, F).

    The matrix products run in float32 (twice as fast, and the data are
    standardised so float32's 7 digits are ample); costs and gradients are
    returned in float64 for the optimiser.
    """

    def __init__(self, X, n_hidden, rho, beta, weight_decay):
        self.X = np.ascontiguousarray(X, dtype=np.float32)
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
        W1, W2, b1, b2 = (np.asarray(p, dtype=np.float32) for p in self.unpack(theta))
        a = _sigmoid(X @ W1 + b1)                       # (m, K) hidden activations
        residual = a @ W2 + b2 - X                      # (m, F) reconstruction error
        rho_hat = np.clip(a.mean(axis=0, dtype=np.float64), 1e-12, 1 - 1e-12)
        cost = (float(np.einsum("ij,ij->", residual, residual, dtype=np.float64)) / m
                + 0.5 * self.lam * (float(np.vdot(W1, W1)) + float(np.vdot(W2, W2)))
                + self.beta * float(_kl(self.rho, rho_hat).sum()))
        delta3 = residual * np.float32(2.0 / m)         # dJ/d(output)
        sparse = (self.beta * (-self.rho / rho_hat + (1 - self.rho) / (1 - rho_hat)) / m)
        delta2 = (delta3 @ W2.T + sparse.astype(np.float32)) * a * (1 - a)  # eq. 3.27 + KL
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
    encoder_weights_ : ndarray, shape (n_features, n_components)
    encoder_bias_ : ndarray, shape (n_components,)
        The encoder, acting on standardised windows ``(X - mean_) / scale_``.
    mean_ : ndarray, shape (n_features,)
    scale_ : float
    n_iter_ : int
    loss_ : float
        Final value of the cost J.
    n_features_in_ : int
    """

    def __init__(self, n_components=25, *, sparsity=0.05, beta=3.0, weight_decay=1e-4,
                 solver="lbfgs", max_iter=400, tol=1e-7, batch_size=256, learning_rate=0.05,
                 momentum=0.9, random_state=None, callback=None):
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
        if self.solver not in ("lbfgs", "sgd"):
            raise ValueError(f"solver must be 'lbfgs' or 'sgd', got {self.solver!r}")

    def fit(self, X, y=None):
        """Learn the bases from windows ``X`` (n_windows, n_features); returns self."""
        from sklearn.utils.validation import validate_data

        self._check_params()
        X = validate_data(self, X, dtype=np.float64, ensure_min_samples=2)
        rng = np.random.default_rng(self.random_state)
        self.mean_ = X.mean(axis=0)
        spread = float(np.sqrt(np.mean((X - self.mean_) ** 2)))
        self.scale_ = spread if spread > 0 else 1.0
        Xs = (X - self.mean_) / self.scale_
        F, K = X.shape[1], int(self.n_components)
        net = _Network(Xs, K, float(self.sparsity), float(self.beta), float(self.weight_decay))
        # Glorot-uniform weights, zero biases (Ng's notes: r = sqrt(6 / (F + K + 1)))
        r = np.sqrt(6.0 / (F + K + 1))
        theta0 = np.concatenate([rng.uniform(-r, r, F * K), rng.uniform(-r, r, K * F),
                                 np.zeros(K), np.zeros(F)])
        if self.solver == "lbfgs":
            theta, self.loss_, self.n_iter_ = self._lbfgs(net, theta0)
        else:
            theta, self.loss_, self.n_iter_ = self._sgd(net, theta0, rng)
        W1, W2, b1, b2 = net.unpack(theta)
        self.encoder_weights_ = W1.copy()
        self.encoder_bias_ = b1.copy()
        self.components_ = W2 * self.scale_
        self.intercept_ = b2 * self.scale_ + self.mean_
        return self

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
        return _sigmoid(((X - self.mean_) / self.scale_) @ self.encoder_weights_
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
