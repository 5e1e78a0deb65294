"""Sparse coding of windows on a dictionary by the Lasso (thesis eq. 3.32).

For each window the Lasso path (scikit-learn's LARS-Lasso, on the Gram
matrix of the unit-norm atoms) is followed from the empty code towards the
full one; at each breakpoint the active atoms are refitted by least squares
(the "relaxed Lasso": the L1 penalty chooses *which* atoms, the fit then
removes its shrinkage). The budget picks the breakpoint:

* ``nnz=k``: the last breakpoint with at most k non-zero weights;
* ``tol=e``: the first breakpoint whose window error is at most ``e``
  (RMS over the window's samples of the 3-D distance, metres). When no
  breakpoint is that good, the least-squares fit on every atom is used.
  Every support on the path is a subset of all atoms, so no refit is
  better than the fit on every atom: when that fit misses the tolerance
  (by more than rounding), the path is not followed at all.

Codes are returned in units of the given atoms (not of the normalised ones).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

#: condition number of the atoms' Gram matrix below which the shortcut of :meth:`SparseCoder.code`
#: is taken (least squares then never drops a direction; learned dictionaries are near 1.4)
WELL_POSED_CONDITION = 1e6
#: relative rounding error of a squared residual ``x.x - 2 w.b + w.G.w`` (a bound, generously)
ROUNDING = 1e-9


def _check(X, atoms):
    X = np.asarray(X, dtype=float)
    atoms = np.asarray(atoms, dtype=float)
    if X.ndim != 2 or atoms.ndim != 2:
        raise InputError(f"windows and atoms must be 2-D arrays, got {X.shape} and {atoms.shape}")
    if X.shape[1] != atoms.shape[1]:
        raise InputError(f"windows have {X.shape[1]} values but the dictionary's bases have "
                         f"{atoms.shape[1]} ({atoms.shape[1] // 3} samples x 3)")
    if not np.isfinite(X).all():
        bad = int(np.argwhere(~np.isfinite(X))[0, 0])
        raise InputError(f"window {bad} contains NaN or infinite values")
    return X, atoms


class SparseCoder:
    """Lasso coder for one dictionary; reuses the atoms' Gram matrix across windows.

    Parameters
    ----------
    atoms : ndarray, shape (n_atoms, n_features)
        Dictionary atoms (any non-zero norms); a window is a flattened
        (samples, 3) array, so ``n_features = 3 * samples``.
    """

    def __init__(self, atoms):
        atoms = np.asarray(atoms, dtype=float)
        norms = np.linalg.norm(atoms, axis=1)
        if (norms <= 0).any() or not np.isfinite(atoms).all():
            raise InputError("dictionary atoms must be finite and non-zero")
        self.atoms = atoms
        self.norms = norms
        self.unit = atoms / norms[:, None]
        self.gram = self.unit @ self.unit.T
        self.samples = atoms.shape[1] // 3
        # least squares on any subset of the atoms is then solved without truncating a
        # singular value, so a subset's residual is never below the residual on all atoms
        self.well_posed = bool(np.linalg.cond(self.gram) < WELL_POSED_CONDITION)
        # the least-squares fit on every atom, the same for every window: x -> weights
        self._every_inverse = np.linalg.inv(self.gram) if self.well_posed else None

    def code(self, x, nnz: int | None = None, tol: float | None = None) -> np.ndarray:
        """Code one window ``x`` (n_features,); returns weights (n_atoms,) of ``atoms``."""
        from sklearn import config_context
        from sklearn.linear_model import lars_path_gram

        if (nnz is None) == (tol is None):
            raise InputError("give exactly one budget: a number of non-zeros or a tolerance")
        K = self.unit.shape[0]
        xx = float(x @ x)
        # nnz mode: never "good enough" before the budget is spent (unless exact)
        allowed = 0.0 if tol is None else float(tol) ** 2 * self.samples
        codes = np.zeros(K)
        if xx <= allowed or nnz == 0 or xx == 0.0:
            return codes
        xy = self.unit @ x
        if tol is not None and self.well_posed:
            weights = self._every_inverse @ xy
            err2 = xx - 2 * weights @ xy + weights @ self.gram @ weights
            if err2 > allowed + ROUNDING * xx:   # no breakpoint can meet the tolerance
                return weights / self.norms
        # the arrays are ours and checked: scikit-learn's own validation of them would
        # cost a tenth of the coding (CMU 13_17: 1.30 s -> 1.15 s)
        with config_context(skip_parameter_validation=True):
            _, _, path = lars_path_gram(xy, self.gram, n_samples=x.size, method="lasso",
                                        max_iter=4 * K)
        supports = path[:, 1:].T != 0                       # (breakpoints, K)
        weights, err2 = self._refits(supports, xy, xx)
        best = np.zeros(K)
        for j, support in enumerate(supports):
            if nnz is not None and support.sum() > nnz:
                break
            best = weights[j]
            if err2[j] <= allowed:
                break
        else:
            if tol is not None:  # the path never met the tolerance: fit every atom
                best = self._every_inverse @ xy if self.well_posed else \
                    self._refit(np.arange(K), xy, xx)[0]
        return best / self.norms

    def _refits(self, supports, xy, xx):
        """Least squares on the unit atoms of each support (m, K) bool at once:
        weights (m, K), zero off the support, and squared residuals (m,)."""
        if not self.well_posed:
            weights = np.zeros(supports.shape)
            err2 = np.zeros(len(supports))
            for j, support in enumerate(supports):
                index = np.flatnonzero(support)
                weights[j, index], err2[j] = self._refit(index, xy, xx)
            return weights, err2
        # each support's Gram block, padded to K x K with the identity off the support
        # (whose right-hand side is 0): one batched solve, the same solution on the support
        both = supports[:, :, None] & supports[:, None, :]
        G = np.where(both, self.gram, 0.0)
        diagonal = np.arange(supports.shape[1])
        G[:, diagonal, diagonal] = np.where(supports, self.gram[diagonal, diagonal], 1.0)
        b = np.where(supports, xy, 0.0)
        weights = np.linalg.solve(G, b[:, :, None])[:, :, 0]
        err2 = xx - 2 * np.sum(weights * b, axis=1) + np.einsum("mi,mij,mj->m", weights, G,
                                                                  weights)
        return weights, np.maximum(err2, 0.0)

    def _refit(self, support, xy, xx):
        """Least squares on the unit atoms in ``support``: (weights, squared residual)."""
        G = self.gram[np.ix_(support, support)]
        b = xy[support]
        weights = np.linalg.lstsq(G, b, rcond=None)[0]
        err2 = xx - 2 * weights @ b + weights @ G @ weights
        return weights, max(float(err2), 0.0)

    def code_all(self, X, nnz: int | None = None, tol: float | None = None) -> np.ndarray:
        """Codes of windows ``X`` (n, n_features): shape (n, n_atoms)."""
        X, _ = _check(X, self.atoms)
        return np.array([self.code(x, nnz, tol) for x in X]).reshape(len(X), -1)


def sparse_code(X, atoms, nnz: int | None = None, tol: float | None = None) -> np.ndarray:
    """Lasso codes of windows ``X`` (n, F) on ``atoms`` (K, F): shape (n, K).

    ``nnz``: at most that many non-zero weights per window; ``tol``: the
    largest RMS window error, metres. Exactly one must be given.
    """
    X, atoms = _check(X, atoms)
    if nnz is not None and (int(nnz) != nnz or nnz < 0):
        raise InputError(f"the number of non-zeros must be a whole number >= 0, got {nnz!r}")
    if tol is not None and not (np.isfinite(tol) and tol >= 0):
        raise InputError(f"the error tolerance must be a finite number >= 0, got {tol!r}")
    return SparseCoder(atoms).code_all(X, None if nnz is None else int(nnz), tol)
