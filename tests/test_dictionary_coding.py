"""Sparse coding by the Lasso (requirement 3): budgets by non-zeros or by tolerance."""

import numpy as np
import pytest
from sklearn.linear_model import Lasso

from stx.core.dictionary.coding import SparseCoder, sparse_code
from stx.core.errors import InputError

RNG = np.random.default_rng(0)
ATOMS = RNG.normal(size=(20, 3 * 16)) * RNG.uniform(0.5, 2.0, size=(20, 1))


def test_recovers_an_exactly_sparse_window():
    codes = np.zeros(20)
    codes[[2, 9, 15]] = [0.7, -1.3, 0.4]
    x = codes @ ATOMS
    np.testing.assert_allclose(sparse_code(x[None], ATOMS, nnz=3)[0], codes, atol=1e-9)
    np.testing.assert_allclose(sparse_code(x[None], ATOMS, tol=1e-9)[0], codes, atol=1e-9)


def test_weights_are_least_squares_on_the_lasso_support():
    x = RNG.normal(size=48)
    codes = sparse_code(x[None], ATOMS, nnz=5)[0]
    support = np.flatnonzero(codes)
    assert support.size == 5
    refit = np.linalg.lstsq(ATOMS[support].T, x, rcond=None)[0]
    np.testing.assert_allclose(codes[support], refit, rtol=1e-9)
    # the support is one the Lasso itself selects for some penalty
    unit = ATOMS / np.linalg.norm(ATOMS, axis=1, keepdims=True)
    found = False
    for alpha in np.geomspace(1e-4, 1.0, 200):
        lasso = Lasso(alpha=alpha, fit_intercept=False, max_iter=100000, tol=1e-10)
        if set(np.flatnonzero(lasso.fit(unit.T, x).coef_)) == set(support):
            found = True
            break
    assert found


def test_more_nonzeros_never_fit_worse():
    x = RNG.normal(size=48)
    errors = [np.linalg.norm(x - sparse_code(x[None], ATOMS, nnz=k)[0] @ ATOMS)
              for k in range(0, 21, 2)]
    assert all(a >= b - 1e-12 for a, b in zip(errors, errors[1:]))
    assert errors[0] == pytest.approx(np.linalg.norm(x))


@pytest.mark.parametrize("tol", [0.05, 0.2, 0.5])
def test_tolerance_is_met_with_the_fewest_path_atoms(tol):
    x = RNG.normal(size=20) @ ATOMS * 0.3 + RNG.normal(size=48) * 0.01
    coder = SparseCoder(ATOMS)
    codes = coder.code(x, tol=tol)
    rms = np.sqrt(np.sum((x - codes @ ATOMS) ** 2) / 16)
    assert rms <= tol + 1e-12
    k = np.count_nonzero(codes)
    if k > 1:   # one fewer (the previous breakpoint's budget) misses the tolerance
        fewer = coder.code(x, nnz=k - 1)
        assert np.sqrt(np.sum((x - fewer @ ATOMS) ** 2) / 16) > tol


def test_an_unreachable_tolerance_gives_the_least_squares_fit_on_every_atom():
    x = RNG.normal(size=48)
    codes = SparseCoder(ATOMS).code(x, tol=1e-6)
    np.testing.assert_allclose(codes, np.linalg.lstsq(ATOMS.T, x, rcond=None)[0], rtol=1e-8)



def test_the_lasso_path_is_skipped_only_when_every_atom_misses_the_tolerance(monkeypatch):
    import sklearn.linear_model

    noise = np.linspace(0.005, 0.1, 12)[:, None]
    windows = RNG.normal(size=(12, 20)) @ ATOMS * 0.3 + RNG.normal(size=(12, 48)) * noise
    along_path = SparseCoder(ATOMS)
    along_path.well_posed = False   # always follows the path, refits one by one (the reference)
    coder = SparseCoder(ATOMS)
    assert coder.well_posed
    calls = []
    real = sklearn.linear_model.lars_path_gram
    monkeypatch.setattr(sklearn.linear_model, "lars_path_gram",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    seen = set()
    for tol in (1e-6, 0.02, 0.05, 0.2, 2.0):
        for x in windows:
            reference = along_path.code(x, tol=tol)
            before = len(calls)
            codes = coder.code(x, tol=tol)
            assert np.array_equal(codes != 0, reference != 0)
            np.testing.assert_allclose(codes, reference, rtol=1e-10, atol=1e-12)
            every = np.linalg.lstsq(ATOMS.T, x, rcond=None)[0]
            fits = np.sqrt(np.sum((x - every @ ATOMS) ** 2) / 16) <= tol
            needs_codes = np.sqrt(np.sum(x ** 2) / 16) > tol
            # the path is followed iff the window needs codes and some fit can meet the tolerance
            assert (len(calls) > before) == (fits and needs_codes)
            seen.add((bool(fits), bool(needs_codes)))
    assert {(True, True), (False, True), (True, False)} <= seen



def test_batched_refits_match_refitting_each_breakpoint_by_least_squares():
    one_by_one = SparseCoder(ATOMS)
    one_by_one.well_posed = False
    coder = SparseCoder(ATOMS)
    for x in RNG.normal(size=(6, 48)):
        for k in (1, 3, 7, 20):
            reference = one_by_one.code(x, nnz=k)
            codes = coder.code(x, nnz=k)
            assert np.array_equal(codes != 0, reference != 0) and np.count_nonzero(codes) <= k
            np.testing.assert_allclose(codes, reference, rtol=1e-10, atol=1e-12)

def test_an_ill_conditioned_dictionary_always_follows_the_path():
    atoms = ATOMS.copy()
    atoms[1] = atoms[0] + 1e-5 * atoms[1]
    assert not SparseCoder(atoms).well_posed

def test_a_window_within_tolerance_needs_no_weights():
    x = np.full(48, 1e-4)
    assert not sparse_code(x[None], ATOMS, tol=1e-3).any()


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="48"):
        sparse_code(np.zeros((1, 30)), ATOMS, nnz=2)      # a window shorter than the bases
    bad = np.zeros((2, 48))
    bad[1, 4] = np.nan
    with pytest.raises(InputError, match="window 1"):
        sparse_code(bad, ATOMS, nnz=2)
    with pytest.raises(InputError, match="exactly one"):
        SparseCoder(ATOMS).code(np.zeros(48))
    with pytest.raises(InputError, match="whole number"):
        sparse_code(np.zeros((1, 48)), ATOMS, nnz=1.5)
    with pytest.raises(InputError, match="non-zero"):
        SparseCoder(np.zeros((3, 48)))
