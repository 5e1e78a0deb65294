"""Choosing which closest-point pairs to trust when clouds overlap only partly.

A registration between two workspaces (or a scan and a partial scan) has
points without a counterpart; their closest points are wrong and pull the
scale and pose toward the overlap's boundary. Trimmed ICP (Chetverikov et
al. 2005, "Robust Euclidean alignment of 3D point sets: the trimmed
iterative closest point algorithm", Image and Vision Computing 23) keeps the
``xi * n`` closest pairs, and chooses the overlap ``xi`` by minimising
``FRMSD(xi) = e(xi) / xi**lambda``, where ``e(xi)`` is the RMS of the kept
pairs; it is used here with ``lambda = 2`` as in the paper.
"""

from __future__ import annotations

import numpy as np

#: Exponent of the overlap penalty in FRMSD (Chetverikov et al. use 2).
FRMSD_LAMBDA = 2.0


def frmsd_overlap(distances: np.ndarray, total: int, min_overlap: float) -> int:
    """Number of pairs to keep: the FRMSD-optimal overlap.

    Parameters
    ----------
    distances : ndarray, shape (k,)
        Finite closest-point distances (metres); pairs beyond a search bound
        are left out but still count in ``total``.
    total : int
        Number of query points (the denominator of the overlap ``xi``).
    min_overlap : float
        Smallest overlap considered, in (0, 1].

    Returns
    -------
    int, the count ``m`` of smallest distances to keep (at least 3 when
    ``distances`` has 3).
    """
    k = len(distances)
    if k == 0:
        return 0
    d2 = np.sort(distances) ** 2
    counts = np.arange(1, k + 1)
    rms = np.sqrt(np.cumsum(d2) / counts)
    lo = min(k, max(3, int(np.ceil(min_overlap * total))))
    xi = counts[lo - 1:] / total
    psi = rms[lo - 1:] / xi ** FRMSD_LAMBDA
    # ties (exact data: every error zero) go to the largest overlap
    return lo + (len(psi) - 1 - int(np.argmin(psi[::-1])))


def smallest(distances: np.ndarray, count: int) -> np.ndarray:
    """Indices of the ``count`` smallest ``distances`` (any order)."""
    if count >= len(distances):
        return np.arange(len(distances))
    return np.argpartition(distances, count - 1)[:count]
