"""Time-optimal velocity profile along a path under velocity and acceleration bounds.

A reachability pass in the style of TOPP-RA (Pham and Pham, "A new approach
to time-optimal path parameterization based on reachability analysis",
IEEE T-RO 2018) over a grid of the path parameter ``s``. With ``x = sdot^2``
and ``a = sddot``, joint velocity limits are a ceiling on ``x`` and joint
acceleration limits are bounds on ``a`` that are affine in ``x``::

    l0_k + l1_k x  <=  a  <=  h0_k + h1_k x        (one pair per bound k)

``x`` is piecewise linear in ``s`` (constant ``a`` between grid points,
``x_{i+1} = x_i + 2 (s_{i+1} - s_i) a_i``). A backward pass computes the
largest ``x`` at each grid point from which the end can still be reached at
rest; a forward pass then accelerates as hard as that allows. Everything that
does not depend on the recursion is computed for all grid points at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SpeedProfile:
    """Squared path speed at grid points; between them x is linear in s.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Grid of the path parameter, radians, strictly increasing.
    x : ndarray, shape (N,)
        sdot^2 at the grid points, (rad/s)^2; zero at both ends.
    ceiling : ndarray, shape (N,)
        Largest x with an admissible sddot at each grid point, ignoring the
        need to stop (the maximum velocity curve), (rad/s)^2.
    """

    s: np.ndarray
    x: np.ndarray
    ceiling: np.ndarray

    @property
    def duration(self) -> float:
        """Time along the profile, seconds (constant sddot between grid points)."""
        v = np.sqrt(np.maximum(self.x, 0.0))
        return float(np.sum(2.0 * np.diff(self.s) / np.maximum(v[1:] + v[:-1], 1e-300)))


@dataclass(frozen=True)
class AffineBounds:
    """Bounds ``l0 + l1 x <= sddot <= h0 + h1 x``, one column per bound.

    All arrays have shape (N, m); ``l0 = -inf`` or ``h0 = +inf`` switches a
    bound off (with its slope 0).
    """

    l0: np.ndarray
    l1: np.ndarray
    h0: np.ndarray
    h1: np.ndarray

    def combined(self, other: "AffineBounds") -> "AffineBounds":
        return AffineBounds(*(np.concatenate([a, b], axis=1) for a, b in
                              zip((self.l0, self.l1, self.h0, self.h1),
                                  (other.l0, other.l1, other.h0, other.h1))))

    def ceiling(self) -> np.ndarray:
        """Largest x (N,) at which every lower bound is below every upper bound."""
        alpha = self.l1[:, :, None] - self.h1[:, None, :]
        beta = self.h0[:, None, :] - self.l0[:, :, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            pair = np.where((alpha > 0) & np.isfinite(beta), beta / alpha, np.inf)
        return pair.reshape(len(alpha), -1).min(axis=1)


def time_optimal_profile(s, bounds: AffineBounds, ceiling) -> SpeedProfile:
    """Time-optimal sdot^2 along grid ``s`` from rest to rest.

    Parameters
    ----------
    s : ndarray, shape (N,)
        Grid of the path parameter, radians, strictly increasing, N >= 2.
    bounds : AffineBounds
        sddot bounds at the grid points; ``a = 0`` must be admissible for every
        ``x`` below ``ceiling`` (true for joint acceleration limits).
    ceiling : ndarray, shape (N,)
        Upper bound on sdot^2 per grid point (velocity limits and any other
        caps), (rad/s)^2; combined here with the bounds' own ceiling.
    """
    s = np.asarray(s, dtype=float)
    n = len(s)
    ceiling = np.minimum(np.asarray(ceiling, dtype=float), bounds.ceiling())
    step = 2.0 * np.diff(s)  # x_{i+1} = x_i + step_i * a_i
    l0, l1, h0, h1 = (b[:-1] for b in (bounds.l0, bounds.l1, bounds.h0, bounds.h1))

    # Stepping down to x_{i+1} >= 0 must be allowed by the upper bounds,
    # -x/step <= hi(x): (-h1 - 1/step) x <= h0 where that factor is positive.
    alpha = -h1 - 1.0 / step[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        down = np.where(alpha > 0, h0 / alpha, np.inf).min(axis=1)
    cap = np.minimum(ceiling[:-1], down)
    # Reaching x_{i+1} <= K_{i+1} needs lo(x_i) <= (K_{i+1} - x_i)/step, i.e.
    # (l1 + 1/step) x <= K/step - l0 for every finite lower bound.
    up = l1 + 1.0 / step[:, None]
    active = np.isfinite(l0) & (up > 0)
    inv = np.where(active, 1.0 / np.where(active, up, 1.0), 0.0)
    offset = np.where(active, -np.where(active, l0, 0.0) * inv, np.inf)
    gain = inv / step[:, None]

    reach = np.zeros(n)
    k_next = 0.0
    for i, (best, g, o) in enumerate(zip(cap[::-1].tolist(), gain[::-1].tolist(),
                                         offset[::-1].tolist())):
        for gj, oj in zip(g, o):
            value = k_next * gj + oj
            if value < best:
                best = value
        k_next = best if best > 0.0 else 0.0
        reach[n - 2 - i] = k_next

    x = np.zeros(n)
    xi = 0.0
    rl = reach.tolist()
    for i, (a0, a1, st) in enumerate(zip(h0.tolist(), h1.tolist(), step.tolist())):
        hi = min(p + q * xi for p, q in zip(a0, a1))
        xn = xi + st * hi
        if xn > rl[i + 1]:
            xn = rl[i + 1]
        xi = xn if xn > 0.0 else 0.0
        x[i + 1] = xi
    x[-1] = 0.0
    return SpeedProfile(s, x, ceiling)
