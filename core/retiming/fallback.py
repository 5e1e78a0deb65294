"""The last resort for a piece the jerk-limited tracking cannot finish: stop at every knot.

Each spline segment of the piece becomes one Ruckig rest-to-rest move of the
path parameter with constant limits that hold on the whole segment whatever
the state: with ``D1, D2, D3`` the largest ``|q'|, |q''|, |q'''|`` of a joint
on the segment, sdot <= V, |sddot| <= A and |sdddot| <= J keep its velocity
``D1 V``, acceleration ``D1 A + D2 V^2`` and jerk ``D1 J + 3 D2 V A + D3 V^3``
within its limits when each term gets its share below. Slow, but always
feasible and on the path; the 1 kHz check still has the last word.
"""

from __future__ import annotations

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory

from .finish import pieces_of
from .timing import PathTiming

#: Fraction of each joint limit the fallback plans with.
SHARE = 0.9


def segment_maxima(path, k):
    """Largest |q'|, |q''|, |q'''| per joint on spline segment k, each shape (dof,)."""
    c = path.coefficients[:, k]  # (4, dof): c0 h^3 + c1 h^2 + c2 h + c3
    width = path.knots[k + 1] - path.knots[k]
    ends = np.array([0.0, width])
    d1 = np.abs(3 * c[0] * ends[:, None] ** 2 + 2 * c[1] * ends[:, None] + c[2]).max(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c[0] != 0, -c[1] / (3 * c[0]), -1.0)
    inside = (vertex > 0) & (vertex < width)
    at_vertex = np.abs(3 * c[0] * vertex ** 2 + 2 * c[1] * vertex + c[2])
    d1 = np.where(inside, np.maximum(d1, at_vertex), d1)
    d2 = np.abs(6 * c[0] * ends[:, None] + 2 * c[1]).max(axis=0)
    d3 = np.abs(6 * c[0])
    return d1, d2, d3


def segment_limits(d1, d2, d3, velocity, acceleration, jerk):
    """sdot, sddot, sdddot bounds (floats) that keep every joint within its limits."""
    v_lim, a_lim, j_lim = SHARE * velocity, SHARE * acceleration, SHARE * jerk
    tiny = 1e-300
    v = np.min(np.concatenate([v_lim / np.maximum(d1, tiny),
                               np.sqrt(a_lim / 2 / np.maximum(d2, tiny)),
                               np.cbrt(j_lim / 3 / np.maximum(d3, tiny))]))
    a = np.min(np.concatenate([a_lim / 2 / np.maximum(d1, tiny),
                               j_lim / 9 / np.maximum(d2 * v, tiny)]))
    j = np.min(j_lim / 3 / np.maximum(d1, tiny))
    return float(v), float(a), float(j)


def stop_at_knots(path, first: int, last: int, limits) -> PathTiming:
    """s(t) over points first..last of ``path``, at rest at every knot (JointLimits ``limits``)."""
    otg, inp, trajectory = Ruckig(1), InputParameter(1), Trajectory(1)
    inp.current_velocity = inp.current_acceleration = [0.0]
    inp.target_velocity = inp.target_acceleration = [0.0]
    rows, t = [], 0.0
    for k in range(first, last):
        v, a, j = segment_limits(*segment_maxima(path, k), limits.velocity,
                                 limits.acceleration, limits.jerk)
        inp.current_position = [float(path.knots[k])]
        inp.target_position = [float(path.knots[k + 1])]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
        if otg.calculate(inp, trajectory) not in (Result.Working, Result.Finished):
            raise RuntimeError("Ruckig found no rest-to-rest move")  # pragma: no cover
        pieces, t = pieces_of(trajectory, t)
        rows.extend(pieces)
    return PathTiming(*zip(*rows), t)
