"""Closed-form similarity between corresponding point sets, and initial guesses.

:func:`umeyama` is the least-squares similarity of Umeyama (1991), "Least-
squares estimation of transformation parameters between two point patterns",
IEEE PAMI 13(4): with centred sets, covariance ``Sigma = U D V^T``,
``R = U S V^T``, ``s = trace(D S) / sigma_p^2`` and ``t = mu_q - s R mu_p``
(the thesis's eq. 3.14 is garbled; this is the paper's statement).

All points are metres, arrays of shape (n, 3).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..sim3 import Sim3

#: Relative size of the second singular value below which a point set (or
#: the cross-covariance) counts as collinear: its rotation is then undefined.
DEGENERACY_TOL = 1e-9


def check_cloud(points, name: str = "points", min_points: int = 3) -> np.ndarray:
    """Validate an (n, 3) float array of at least ``min_points`` finite points.

    Raises InputError naming ``name`` and the first bad row.
    """
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"points are not numeric: {exc}", source=name) from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"points have shape {p.shape}, expected (n, 3)", source=name)
    if len(p) < min_points:
        raise InputError(f"{len(p)} points, at least {min_points} are needed", source=name)
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        row = int(np.argmax(bad))
        raise InputError(f"point {row} is not finite: {p[row].tolist()}", source=name)
    return p


def check_spread(points: np.ndarray, name: str = "points") -> None:
    """Raise InputError when ``points`` (n, 3) are coincident or collinear."""
    centred = points - points.mean(axis=0)
    # singular values of the centred points, from the 3x3 scatter matrix
    sv = np.sqrt(np.clip(np.linalg.eigvalsh(centred.T @ centred), 0.0, None))[::-1]
    if sv[0] <= 1e-12 * max(1.0, np.abs(points).max()) * np.sqrt(len(points)):
        raise InputError("all points coincide; registration needs a spread-out set", source=name)
    if sv[1] <= 1e-6 * sv[0]:
        raise InputError("the points are collinear; rotation about their line is undefined",
                         source=name)


def umeyama(source, target, weights=None, with_scale: bool = True,
            scale: float | None = None) -> Sim3:
    """Least-squares similarity ``source2target`` from ordered correspondences.

    Parameters
    ----------
    source, target : array-like, shape (n, 3)
        Corresponding points, metres; row i of ``source`` maps to row i of ``target``.
    weights : array-like, shape (n,), optional
        Non-negative weights of the correspondences (default equal).
    with_scale : bool
        Estimate the scale (Umeyama); False gives the rigid (Kabsch) solution.
    scale : float, optional
        Use this fixed scale instead (the rotation does not depend on it).

    Returns
    -------
    Sim3 minimising ``sum w_i |s R p_i + t - q_i|^2``.

    Raises InputError for fewer than 3 points, non-finite values, mismatched
    lengths, and coincident or collinear configurations.
    """
    p = check_cloud(source, "source")
    q = check_cloud(target, "target")
    if len(p) != len(q):
        raise InputError(f"source has {len(p)} points and target {len(q)}; "
                         "ordered correspondences need equal counts")
    return _umeyama(p, q, weights, with_scale, scale)


def _umeyama(p: np.ndarray, q: np.ndarray, weights=None, with_scale: bool = True,
             scale: float | None = None) -> Sim3:
    """:func:`umeyama` without input validation."""
    return Sim3(*similarity_tuple(p, q, weights, with_scale, scale))


def similarity_tuple(p: np.ndarray, q: np.ndarray, weights=None, with_scale: bool = True,
                     scale: float | None = None):
    """Umeyama's solution as a tuple ``(s, R, t)``; the ICP inner loop calls this.

    ``p``, ``q``: (n, 3) float arrays, already validated. Raises InputError
    when the configuration is degenerate.
    """
    if weights is None:
        n = len(p)
        mu_p, mu_q = p.sum(axis=0) / n, q.sum(axis=0) / n
        pc, qc = p - mu_p, q - mu_q
        var_p = float(np.einsum("ij,ij->", pc, pc)) / n
        cov = qc.T @ pc / n
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (len(p),) or not np.isfinite(w).all() or (w < 0).any() or w.sum() <= 0:
            raise InputError("weights must be n non-negative finite numbers, not all zero")
        w = w / w.sum()
        mu_p, mu_q = w @ p, w @ q
        pc, qc = p - mu_p, q - mu_q
        var_p = float(np.einsum("i,ij,ij->", w, pc, pc))
        cov = (qc * w[:, None]).T @ pc
    u, d, vt = np.linalg.svd(cov)
    if var_p <= 0 or d[0] <= 0:
        raise InputError("all source points coincide; registration needs a spread-out set")
    if d[1] <= DEGENERACY_TOL * d[0]:
        raise InputError("the correspondences are collinear or coincident; "
                         "the rotation is undefined")
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        u[:, 2] = -u[:, 2]
        d[2] = -d[2]
    rotation = u @ vt
    if scale is None:
        scale = float(d.sum()) / var_p if with_scale else 1.0
    if not np.isfinite(scale) or scale <= 0:
        raise InputError("the correspondences give a non-positive scale "
                         "(the target is coincident or mirrored)")
    return scale, rotation, mu_q - scale * rotation @ mu_p


def principal_extent(points) -> float:
    """``max - min`` of ``points`` (n, 3) along their principal axis, metres.

    The extent of eq. 3.16, made independent of the frame's orientation:
    the coordinates are measured along the direction of largest spread.
    """
    p = check_cloud(points, "points", min_points=2)
    centred = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    along = centred @ vt[0]
    return float(along.max() - along.min())


def extent_scale(source, target) -> float:
    """Initial scale of eq. 3.16: ``extent(target) / extent(source)``."""
    e_p, e_q = principal_extent(source), principal_extent(target)
    if e_p <= 0 or e_q <= 0:
        raise InputError("a point set has zero extent; its points coincide")
    return e_q / e_p


def guess_from_correspondences(source, target, weights=None) -> Sim3:
    """Initial guess from ordered correspondences (thesis section 3.2).

    Scale from the ratio of extents (eq. 3.16); rotation and translation
    from Umeyama's closed form with that scale. ``source``, ``target``:
    (n, 3) metres, row i corresponds to row i (for instance two platforms'
    standard motions concatenated in the same order).
    """
    p = check_cloud(source, "source")
    q = check_cloud(target, "target")
    if len(p) != len(q):
        raise InputError(f"source has {len(p)} points and target {len(q)}; "
                         "ordered correspondences need equal counts")
    check_spread(p, "source")
    check_spread(q, "target")
    return _umeyama(p, q, weights, scale=extent_scale(p, q))


def guess_from_extents(source, target) -> Sim3:
    """Initial guess without correspondences: identity rotation, centroids and
    extents aligned (eq. 3.16). ``source`` (n, 3), ``target`` (m, 3), metres."""
    p = check_cloud(source, "source")
    q = check_cloud(target, "target")
    check_spread(p, "source")
    check_spread(q, "target")
    s = extent_scale(p, q)
    return Sim3(s, np.eye(3), q.mean(axis=0) - s * p.mean(axis=0))
