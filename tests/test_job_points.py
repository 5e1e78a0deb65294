"""INFORM job points: the search that skips known answers picks the points of the plain one."""

import numpy as np
import pytest

from stx.adapters.motoman.inform import select_job_points


def plain_search(t, q, tolerance):
    """Gallop, then bisect, testing every end it visits (the reference)."""
    n = len(t)
    if n <= 2:
        return np.arange(n)

    def fits(i, j):
        if j <= i + 1:
            return True
        s = (t[i + 1:j] - t[i]) / (t[j] - t[i])
        line = q[i] + s[:, None] * (q[j] - q[i])
        return np.abs(q[i + 1:j] - line).max() <= tolerance

    kept, i = [0], 0
    while i < n - 1:
        step = 1
        while i + 2 * step < n and fits(i, i + 2 * step):
            step *= 2
        lo, hi = i + step, min(i + 2 * step, n - 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if fits(i, mid):
                lo = mid
            else:
                hi = mid
        j = hi if fits(i, hi) else lo
        kept.append(j)
        i = j
    return np.asarray(kept)


def trajectories():
    rng = np.random.default_rng(7)
    t = np.linspace(0, 20, 2001)
    smooth = 0.5 * np.sin(np.outer(t, rng.uniform(0.2, 2.0, 6)) + rng.uniform(0, 6, 6))
    yield "smooth", t, smooth
    yield "noisy", t, smooth + rng.normal(scale=5e-4, size=smooth.shape)
    paused = smooth.copy()
    paused[300:1500] = paused[300]              # a long pause: the gallop runs far
    yield "paused", t, paused
    yield "uneven stamps", np.cumsum(rng.uniform(0.001, 0.02, 700)), np.cumsum(
        rng.normal(scale=2e-3, size=(700, 6)), axis=0)
    yield "three samples", t[:3], smooth[:3]
    yield "jumps", t[:400], np.repeat(rng.normal(size=(40, 6)), 10, axis=0)


@pytest.mark.parametrize("tolerance", [0.0, np.radians(0.05), np.radians(0.5), 1.0])
def test_search_picks_the_points_of_the_plain_gallop_and_bisection(tolerance):
    for name, t, q in trajectories():
        keep = select_job_points(t, q, tolerance)
        np.testing.assert_array_equal(keep, plain_search(t, q, tolerance), err_msg=name)
        assert keep[0] == 0 and keep[-1] == len(t) - 1
        interp = np.column_stack([np.interp(t, t[keep], q[keep, k]) for k in range(q.shape[1])])
        assert np.abs(interp - q).max() <= tolerance + 1e-12, name
