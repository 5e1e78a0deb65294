"""Scale-ICP: the similarity that lays one point cloud onto another (thesis Algorithm 1).

Each iteration pairs points with their closest points (scipy KD-trees, built
once per fit), keeps the trusted pairs (trimming, :mod:`.trimming`) and
solves the similarity in closed form (Umeyama 1991, :mod:`.umeyama`).
Corrected from the thesis: the loop runs until the relative change of the
error falls below ``tol`` or ``max_iter`` is reached (the printed ``while
error < eps`` is inverted), and the scale is Umeyama's ``trace(D S) /
sigma_p^2`` (eq. 3.14 is garbled).

What makes it reliable on clouds that overlap only partly:

* **Pairs both ways.** Source points are paired with target points and
  target points with source points (the second tree holds the untransformed
  source: a similarity keeps closest points closest). One-way pairs let the
  scale shrink the source into the target's interior, or bias it toward
  the edge of a cut; pairs both ways leave no part of either cloud unheard.
* **Trimming in two stages.** A coarse stage on a small random subset
  (queried against trees of every point, so the true counterparts are
  there) keeps a fixed share of the closest pairs (``coarse_overlap``),
  which is robust while the clouds are still far apart; it ends when the
  error has nearly stopped changing *and* the transform has stopped moving.
  The fine stage, on a larger subset, estimates each direction's overlap by
  FRMSD until the estimate settles, then keeps the counts fixed: with fixed
  counts the trimmed error can only decrease (trimmed ICP), so the stage
  converges without cycling, and it stops on ``tol`` alone.
* **Line search.** When two successive steps point the same way (ICP's slow
  creep along a near-symmetry, such as a robot workspace's symmetry about
  its first axis) the step is doubled while the error keeps falling
  (in the spirit of Besl and McKay's accelerated ICP, 1992).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, RegistrationError
from ..sim3 import Sim3
from .steps import Move
from .trimming import frmsd_overlap, smallest
from .umeyama import check_cloud, check_spread, guess_from_extents, similarity_tuple

#: A step at least this long (log scale, radians, translation / cloud size)
#: is still a move: the coarse stage does not stop on it, and only such
#: steps are extended by the line search.
CREEP = 5e-4
#: Smallest overlap the FRMSD estimate may choose.
MIN_OVERLAP = 0.1
#: The fine stage fixes its overlaps once they move less than this between
#: evaluations, or after SETTLE_EVALUATIONS evaluations.
SETTLE_CHANGE = 0.01
SETTLE_EVALUATIONS = 5
#: ... and estimates them again once the error has fallen below this share
#: of the error at which they were fixed.
REESTIMATE_DROP = 0.5


class ScaleICP:
    """Scale-ICP estimator (``stx.core.interfaces.Registrar``), scikit-learn style.

    Parameters
    ----------
    max_iter : int
        Iteration cap of each of the two stages.
    tol : float
        The fine stage stops when the relative change of the trimmed RMS
        error is below this.
    trim : "auto", float in (0, 1] or None
        "auto": a fixed share (``coarse_overlap``) in the coarse stage, then
        overlaps estimated by FRMSD; a float: that share of the closest pairs
        kept throughout; None: every pair kept (the thesis's plain Scale-ICP).
    coarse_overlap : float in (0, 1]
        Share of pairs kept in each direction in the coarse stage ("auto").
    symmetric : bool
        Pair target points with source points too (recommended).
    with_scale : bool
        Estimate the scale; False gives rigid ICP.
    coarse_points, fine_points : int or None
        Points of each cloud used by the stages (random subsets; None: all).
        The KD-trees always hold every point.
    coarse_tol : float
        Relative error change that, with a step shorter than :data:`CREEP`,
        ends the coarse stage.
    line_search : float
        Largest multiple of a step the line search tries (1 disables it).
    max_scale_change : float
        Divergence guard: the scale may move from the initial guess's by at
        most this factor either way.
    min_inlier_fraction : float
        Divergence guard: fewer source inliers than this share is an error.
    random_state : int or numpy Generator
        Seeds the subsets.

    The defaults register 5,000-point clouds in about 10-15 ms (see
    benchmarks/bench_registration.py).

    Attributes (after :meth:`fit`)
    ------------------------------
    transform_ : Sim3
        Source frame to target frame.
    rms_ : float
        RMS distance of the kept pairs at ``transform_``, metres (target frame).
    inlier_fraction_ : float
        Share of source points kept.
    target_inlier_fraction_ : float
        Share of target points kept (NaN when not symmetric).
    n_iter_ : int
        Similarity updates over both stages.
    converged_ : bool
        Whether the fine stage met ``tol`` within ``max_iter``.
    init_ : Sim3
        The starting guess.
    history_ : list of float
        Trimmed RMS at each iteration, metres.
    """

    def __init__(self, max_iter: int = 100, tol: float = 1e-6, trim="auto",
                 coarse_overlap: float = 0.5, symmetric: bool = True, with_scale: bool = True,
                 coarse_points: int | None = 300, fine_points: int | None = 1000,
                 coarse_tol: float = 1e-2, line_search: float = 32.0,
                 max_scale_change: float = 10.0, min_inlier_fraction: float = 0.25,
                 random_state=0):
        self.max_iter = max_iter
        self.tol = tol
        self.trim = trim
        self.coarse_overlap = coarse_overlap
        self.symmetric = symmetric
        self.with_scale = with_scale
        self.coarse_points = coarse_points
        self.fine_points = fine_points
        self.coarse_tol = coarse_tol
        self.line_search = line_search
        self.max_scale_change = max_scale_change
        self.min_inlier_fraction = min_inlier_fraction
        self.random_state = random_state

    _PARAMS = ("max_iter", "tol", "trim", "coarse_overlap", "symmetric", "with_scale",
               "coarse_points", "fine_points", "coarse_tol", "line_search",
               "max_scale_change", "min_inlier_fraction", "random_state")

    # -- public ---------------------------------------------------------------
    def fit(self, source, target, init: Sim3 | None = None) -> "ScaleICP":
        """Register ``source`` (n, 3) onto ``target`` (m, 3), metres; returns self.

        ``init`` defaults to :func:`~.umeyama.guess_from_extents` (centroids
        and extents aligned, identity rotation). Raises InputError for bad
        clouds (fewer than 3 points, NaN, collinear or coincident points) and
        RegistrationError when the scale collapses or explodes or too few
        points remain inliers.
        """
        from scipy.spatial import cKDTree

        self._check_params()
        p = check_cloud(source, "source")
        q = check_cloud(target, "target")
        check_spread(p, "source")
        check_spread(q, "target")
        if init is None:
            init = guess_from_extents(p, q)
        elif not isinstance(init, Sim3):
            raise InputError(f"init must be a Sim3, got {type(init).__name__}")
        self.init_ = init
        self.history_ = []
        self._s0 = init.scale
        self._p, self._q = p, q
        self._size = float(np.sqrt(((q - q.mean(axis=0)) ** 2).sum(axis=1).mean()))
        self._tree_q = cKDTree(q)
        self._tree_p = cKDTree(p) if self.symmetric else None
        rng = np.random.default_rng(self.random_state)
        try:
            T = (init.scale, init.rotation, init.translation)
            coarse = 1.0 if self.trim is None else (
                self.coarse_overlap if self.trim == "auto" else float(self.trim))
            T, pairs, n1, settled = self._stage(T, self._subset(p, self.coarse_points, rng),
                                                self._subset(q, self.coarse_points, rng),
                                                self.coarse_tol, coarse, still=CREEP)
            fine = "frmsd" if self.trim == "auto" else coarse
            # after a converged coarse stage the first overlap estimate is
            # already the settled one
            T, pairs, n2, converged = self._stage(T, self._subset(p, self.fine_points, rng),
                                                  self._subset(q, self.fine_points, rng),
                                                  self.tol, fine, bounds=pairs.bounds(10.0),
                                                  settle=1 if settled else SETTLE_EVALUATIONS)
        finally:
            del self._p, self._q, self._tree_p, self._tree_q
        self._finish(T, pairs, n1 + n2, converged)
        return self

    def transform(self, points) -> np.ndarray:
        """Map ``points`` (..., 3) from the source frame into the target frame."""
        return self.transform_.apply(points)

    def get_params(self, deep: bool = True) -> dict:
        return {n: getattr(self, n) for n in self._PARAMS}

    def set_params(self, **params) -> "ScaleICP":
        for key, value in params.items():
            if key not in self._PARAMS:
                raise InputError(f"ScaleICP has no parameter {key!r}")
            setattr(self, key, value)
        return self

    # -- the loop ---------------------------------------------------------------
    def _stage(self, T, p, q, tol, rule, bounds=(np.inf, np.inf), still: float = 0.0,
               settle: int = SETTLE_EVALUATIONS):
        """Iterate from ``T`` on the subsets ``p``, ``q``.

        ``rule`` chooses the kept pairs: a share (float), "frmsd" (estimated
        until it settles, then fixed counts) or fixed counts (n_f, n_b).
        ``still``: the stage also waits until the next step is smaller than
        this (norm of its log-scale, rotation vector and translation over
        the cloud size): a creeping transform changes the error very little.
        ``settle``: most FRMSD estimates before the overlaps are fixed.
        Returns (T, pairs at T, updates, converged).
        """
        centre = p.mean(axis=0)
        errors, shares = [], []
        pairs, last_move = None, None
        multiple = 2.0
        estimate = rule == "frmsd"
        fixed_at = np.inf
        for k in range(self.max_iter + 1):
            if pairs is None:
                pairs = self._pairs(T, p, q, rule, bounds)
            if estimate and isinstance(rule, tuple) and pairs.rms < REESTIMATE_DROP * fixed_at:
                # the clouds came much closer since the overlaps were fixed:
                # estimate them again
                rule, shares, settle = "frmsd", [], SETTLE_EVALUATIONS
                pairs = self._pairs(T, p, q, rule, bounds)
            if rule == "frmsd":
                shares.append(pairs.shares())
                if len(shares) >= settle or (
                        len(shares) > 1 and np.abs(np.subtract(*shares[-2:])).max() <= SETTLE_CHANGE):
                    rule, fixed_at = (pairs.n_f, pairs.n_b), pairs.rms
            errors.append(pairs.rms)
            self.history_.append(pairs.rms)
            step = self._update(pairs)
            move = Move(T, step, centre, self._size)
            if _converged(errors, tol) and (not still or move.length < still):
                return T, pairs, k, True
            if k == self.max_iter:
                break
            bounds = pairs.bounds(3.0 if isinstance(rule, tuple) else 10.0)
            current, T, pairs = pairs, step, None
            if (self.line_search > 1 and last_move is not None and move.length > CREEP
                    and move.aligned(last_move)):
                # a creep: try the step taken several times, keeping the
                # current counts so that the errors compare
                trial_T = move.power(multiple)
                self._check_scale(trial_T[0])
                trial = self._pairs(trial_T, p, q, (current.n_f, current.n_b), bounds)
                if trial.rms < current.rms:
                    T = trial_T
                    pairs = None if rule == "frmsd" else trial
                    multiple = min(2.0 * multiple, self.line_search)
                else:
                    multiple = max(2.0, multiple / 4.0)
            last_move = move
        return T, pairs, self.max_iter, False

    def _pairs(self, T, p, q, rule, bounds) -> "_Pairs":
        """Closest pairs at ``T``, searched within ``bounds`` (metres, per direction)."""
        try:
            return self._pairs_within(T, p, q, rule, bounds)
        except _TooFar:  # the clouds moved apart: search without a bound
            return self._pairs_within(T, p, q, rule, (np.inf, np.inf))

    def _pairs_within(self, T, p, q, rule, bounds) -> "_Pairs":
        s, R, t = T
        fixed = rule if isinstance(rule, tuple) else (None, None)
        d_f, j_f = self._tree_q.query(s * p @ R.T + t, distance_upper_bound=bounds[0])
        i_f = smallest(d_f, self._count(d_f, len(p), rule, fixed[0]))
        src, dst, dist = [p[i_f]], [self._q[j_f[i_f]]], [d_f[i_f]]
        i_b, n_q = (), 0
        if self.symmetric:
            n_q = len(q)
            d_b, j_b = self._tree_p.query((q - t) @ R / s, distance_upper_bound=bounds[1] / s)
            d_b = d_b * s
            i_b = smallest(d_b, self._count(d_b, n_q, rule, fixed[1]))
            src.append(self._p[j_b[i_b]])
            dst.append(q[i_b])
            dist.append(d_b[i_b])
        dist = np.concatenate(dist)
        return _Pairs(np.concatenate(src), np.concatenate(dst),
                      float(np.sqrt(np.mean(dist ** 2))), len(i_f), len(p), len(i_b), n_q,
                      float(d_f[i_f].max()), float(dist[len(i_f):].max()) if len(i_b) else 0.0)

    def _count(self, d, total, rule, fixed):
        finite = np.isfinite(d)
        n_finite = int(finite.sum())
        if fixed is not None:
            wanted = fixed
        elif rule == "frmsd":
            # distances below the numbers' resolution are all alike (exact data)
            return frmsd_overlap(np.maximum(d[finite], 1e-9 * self._size), total, MIN_OVERLAP)
        else:
            wanted = max(3, int(round(rule * total)))
        if n_finite < wanted:
            raise _TooFar()
        return wanted

    def _update(self, pairs):
        try:
            step = similarity_tuple(pairs.src, pairs.dst, with_scale=self.with_scale)
        except InputError as exc:
            raise RegistrationError(f"registration diverged: {exc}") from None
        self._check_scale(step[0])
        return step

    def _check_scale(self, scale):
        ratio = scale / self._s0
        if not 1 / self.max_scale_change <= ratio <= self.max_scale_change:
            what = "collapsed" if ratio < 1 else "exploded"
            raise RegistrationError(
                f"registration diverged: the scale {what} from {self._s0:.6g} to {scale:.6g} "
                f"(more than x{self.max_scale_change:g}); give a better initial guess or "
                "check that the clouds overlap")

    def _finish(self, T, pairs, n_iter, converged):
        self.transform_ = Sim3(*T)
        self.rms_ = pairs.rms
        self.inlier_fraction_ = pairs.n_f / pairs.total_f
        self.target_inlier_fraction_ = pairs.n_b / pairs.total_b if pairs.total_b else np.nan
        self.n_iter_ = int(n_iter)
        self.converged_ = bool(converged)
        if self.inlier_fraction_ < self.min_inlier_fraction:
            raise RegistrationError(
                f"registration diverged: only {self.inlier_fraction_:.0%} of the source points "
                f"are inliers (at least {self.min_inlier_fraction:.0%} needed)")

    # -- helpers --------------------------------------------------------------
    def _subset(self, points, size, rng):
        if size is None or len(points) <= size:
            return points
        return points[np.sort(rng.choice(len(points), size, replace=False))]

    def _check_params(self) -> None:
        if not (isinstance(self.max_iter, (int, np.integer)) and self.max_iter >= 1):
            raise InputError(f"max_iter must be a positive integer, got {self.max_iter!r}")
        if not (self.tol > 0 and self.coarse_tol > 0):
            raise InputError("tol and coarse_tol must be positive")
        if self.trim not in ("auto", None) and not (
                isinstance(self.trim, (int, float)) and 0 < self.trim <= 1):
            raise InputError(f"trim must be 'auto', None or a share in (0, 1], got {self.trim!r}")
        if not 0 < self.coarse_overlap <= 1:
            raise InputError("coarse_overlap must be in (0, 1]")
        for name in ("coarse_points", "fine_points"):
            value = getattr(self, name)
            if value is not None and value < 3:
                raise InputError(f"{name} must be at least 3 or None")
        if not self.max_scale_change > 1:
            raise InputError("max_scale_change must be greater than 1")
        if not 0 <= self.min_inlier_fraction <= 1:
            raise InputError("min_inlier_fraction must be in [0, 1]")


class _Pairs:
    """Kept closest-point pairs at one transform (internal)."""

    __slots__ = ("src", "dst", "rms", "n_f", "total_f", "n_b", "total_b", "max_f", "max_b")

    def __init__(self, src, dst, rms, n_f, total_f, n_b, total_b, max_f, max_b):
        self.src, self.dst, self.rms = src, dst, rms
        self.n_f, self.total_f, self.n_b, self.total_b = n_f, total_f, n_b, total_b
        self.max_f, self.max_b = max_f, max_b

    def shares(self):
        return (self.n_f / self.total_f, self.n_b / self.total_b if self.total_b else 0.0)

    def bounds(self, factor):
        """Search radii for the next evaluation: ``factor`` times the farthest kept pair."""
        return (factor * self.max_f + 1e-12, factor * self.max_b + 1e-12)


class _TooFar(Exception):
    """A bounded search found fewer points than the pairs to keep (internal)."""


def _converged(errors, tol) -> bool:
    if len(errors) < 2:
        return False
    last = errors[-1]
    if abs(errors[-2] - last) <= tol * errors[-2] + 1e-15:
        return True
    # a stage whose kept sets change can cycle between two of them
    return len(errors) > 2 and abs(errors[-3] - last) <= tol * errors[-3] + 1e-15
