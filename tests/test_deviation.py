import numpy as np

from stx.core.deviation import densify, path_deviation, segment_fractions


def test_distances_to_a_polyline_by_hand():
    tool = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], dtype=float)
    target = np.array([[0.5, 0.1, 0], [1.2, 0.5, 0], [0.5, 0, 0.3], [2, 2, 0]])
    want = [0.1, 0.2, 0.3, np.hypot(1, 1)]
    np.testing.assert_allclose(path_deviation(target, tool, spacing=1e-4), want, atol=6e-5)


def test_densify_keeps_the_vertices_and_bounds_the_gaps():
    pts = np.array([[0, 0, 0], [0.01, 0, 0], [0.01, 0.0035, 0]])
    dense = densify(pts, 1e-3)
    assert np.linalg.norm(np.diff(dense, axis=0), axis=1).max() <= 1e-3 + 1e-15
    for p in pts:
        assert np.isclose(np.linalg.norm(dense - p, axis=1).min(), 0)


def test_segment_fractions_split_each_segment_evenly():
    np.testing.assert_array_equal(segment_fractions([1, 3, 2]), [0, 0, 1 / 3, 2 / 3, 0, 0.5])
    assert segment_fractions(np.zeros(0, dtype=int)).shape == (0,)
