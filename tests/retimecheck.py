"""Independent checks of a retimed motion (tests only).

Nothing here uses the retimer's own check: the motion is sampled at 1 kHz
through its public ``sample``, limits are compared sample by sample, jerk and
the derivatives are checked by finite differences, and positions are compared
with a spline built here from the waypoints with scipy.
"""

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial import cKDTree

RATE = 1000.0
H = 1.0 / RATE


def distinct(waypoints, tol=1e-6):
    """Waypoints without points within ``tol`` of the previous kept one (the last kept)."""
    q = np.asarray(waypoints, float)
    keep = [0]
    for i in range(1, len(q)):
        if np.linalg.norm(q[i] - q[keep[-1]]) > tol:
            keep.append(i)
    if len(keep) > 1:
        keep[-1] = len(q) - 1
    elif np.any(q[-1] != q[0]):
        keep.append(len(q) - 1)
    return q[keep]


def reference_polyline(points, stops, per_segment=60):
    """Dense samples (m, dof) of the natural chord-length cubic spline through
    ``points``, one spline per piece between consecutive ``stops`` (indices).

    Each segment is sampled finely enough for its curvature that the
    polyline's chords stay within 1e-5 rad of the curve.
    """
    dense = []
    for a, b in zip(stops[:-1], stops[1:]):
        p = points[a:b + 1]
        knots = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        if len(p) == 2:
            s = np.linspace(0, knots[-1], max(per_segment, int(knots[-1] / 2e-3)))
            dense.append(p[0] + (s / knots[-1])[:, None] * (p[1] - p[0]))
            continue
        spline = CubicSpline(knots, p, bc_type="natural")
        bend = np.linalg.norm(spline(knots, 2), axis=1)  # |q''| is linear on each segment
        parts = []
        for k in range(len(knots) - 1):
            length = knots[k + 1] - knots[k]
            step = np.sqrt(8e-5 / max(bend[k], bend[k + 1], 1e-12))
            count = int(min(max(per_segment, length / min(step, 2e-3)), 200_000))
            parts.append(np.linspace(knots[k], knots[k + 1], count, endpoint=False))
        dense.append(spline(np.concatenate(parts + [knots[-1:]])))
    return np.concatenate(dense)


def distance_to_polyline(q, poly):
    """Distance of each row of ``q`` to the polyline through the rows of ``poly``."""
    tree = cKDTree(poly)
    # several nearest vertices: a path that passes near itself (a reversal)
    # has its nearest vertex on the wrong pass now and then
    _, nearest = tree.query(q, k=min(128, len(poly)))
    nearest = nearest.reshape(len(q), -1)
    best = np.full(len(q), np.inf)
    for column in nearest.T:
        for offset in (-1, 0):
            i = np.clip(column + offset, 0, len(poly) - 2)
            a, b = poly[i], poly[i + 1]
            d = b - a
            w = np.clip(np.sum((q - a) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300),
                        0, 1)
            best = np.minimum(best, np.linalg.norm(q - (a + w[:, None] * d), axis=1))
    return best


def sample(result):
    """Times (1 kHz, through the end) and positions, velocities, accelerations there."""
    n = int(np.ceil(result.duration * RATE))
    t = np.arange(n + 1) * H
    return (t,) + tuple(result.sample(t))


def assert_within_limits(result, limits, waypoints, stops=None):
    """Every property requirement 2 names, checked independently; returns the samples."""
    t, q, v, a = sample(result)
    assert np.all(np.diff(result.timing.state(t)[0]) >= -1e-12), "the motion moves back along the path"
    lo, hi = np.asarray(limits.lower), np.asarray(limits.upper)
    assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), "position outside the limits"
    for name, values, limit, tol in (("velocity", v, limits.velocity, 1e-6),
                                     ("acceleration", a, limits.acceleration, 1e-6)):
        worst = np.max(np.abs(values) / limit)
        assert worst <= 1 + tol, f"{name} reaches {worst:.9f} of its limit"
    # mean velocity, acceleration and jerk over each 1 ms never exceed their maxima
    for name, values, limit, tol in (("velocity", q, limits.velocity, 1e-6),
                                     ("acceleration", v, limits.acceleration, 1e-6),
                                     ("jerk", a, limits.jerk, 1e-3)):
        worst = np.max(np.abs(np.diff(values, axis=0)) / H / limit)
        assert worst <= 1 + tol, f"{name} (finite differences) reaches {worst:.6f} of its limit"
    # the derivatives are the motion's own: central differences agree to
    # within what the next derivative's limit allows
    central_v = (q[2:] - q[:-2]) / (2 * H)
    assert np.all(np.abs(central_v - v[1:-1]) <= limits.jerk * H * H / 6 + 1e-9)
    central_a = (v[2:] - v[:-2]) / (2 * H)
    assert np.all(np.abs(central_a - a[1:-1]) <= limits.jerk * H + 1e-9)
    # from rest to rest, from the first waypoint to the last
    np.testing.assert_allclose(q[0], waypoints[0], atol=1e-9)
    np.testing.assert_allclose(q[-1], waypoints[-1], atol=1e-9)
    for x in (v[0], a[0], v[-1], a[-1]):
        np.testing.assert_allclose(x, 0, atol=1e-9)
    # on the spline through the waypoints
    points = distinct(waypoints)
    stops = [0, len(points) - 1] if stops is None else list(stops)
    deviation = distance_to_polyline(q, reference_polyline(points, stops))
    assert deviation.max() <= 1e-3, f"{deviation.max():.3g} rad from the path"
    # at rest wherever the path stops
    for i in stops:
        k = int(np.argmin(np.linalg.norm(q - points[i], axis=1)))
        assert np.linalg.norm(v[k]) <= np.linalg.norm(limits.acceleration) * H + 1e-9
    return t, q, v, a, deviation
