"""Windows (requirement 1): cutting, resampling, references and reassembly."""

import numpy as np
import pytest

from stx.core.dictionary.windows import (WindowSpec, crossfade_weights, reassemble, relative,
                                         resample_windows)
from stx.core.errors import InputError


def test_counts_and_starts_cover_the_span():
    spec = WindowSpec(0.4, 0.0, 33)
    assert spec.count(0.0) == 1 and spec.count(0.4) == 1
    assert spec.count(0.41) == 2 and spec.count(4.0) == 10
    np.testing.assert_allclose(spec.starts(1.0, 1.0), [1.0, 1.4, 1.8])
    overlapped = WindowSpec(0.4, 0.1, 33)
    assert overlapped.hop == pytest.approx(0.3)
    assert overlapped.count(1.0) == 3     # 0-0.4, 0.3-0.7, 0.6-1.0


def test_resampled_windows_follow_the_path_and_hold_the_end():
    t = np.linspace(0.0, 1.0, 121)
    positions = np.stack([t, t ** 2, np.sin(t)], axis=1)
    spec = WindowSpec(0.4, 0.0, 9)
    starts, windows = resample_windows(t, positions, spec)
    assert windows.shape == (3, 9, 3)
    u = starts[1] + 0.4 * np.linspace(0, 1, 9)
    np.testing.assert_allclose(windows[1], np.stack([u, u ** 2, np.sin(u)], 1), atol=1e-6)
    # the third window runs past t = 1 s: the final velocity (1, 2, cos 1) is continued
    np.testing.assert_allclose(windows[2, -1], positions[-1] + 0.2 * np.array([1, 2, np.cos(1)]),
                               atol=1e-4)


def test_relative_to_start_or_mean():
    w = np.arange(2 * 4 * 3, dtype=float).reshape(2, 4, 3)
    shapes, points = relative(w, "start")
    np.testing.assert_array_equal(shapes[:, 0], 0)
    np.testing.assert_array_equal(points, w[:, 0])
    shapes, points = relative(w, "mean")
    np.testing.assert_allclose(shapes.mean(axis=1), 0, atol=1e-12)
    np.testing.assert_allclose(points, w.mean(axis=1))


def test_crossfade_weights_sum_to_one_in_the_overlap():
    spec = WindowSpec(0.4, 0.1, 33)
    u = np.linspace(0, 0.25, 11)               # the overlap, seen from the later window
    rising = crossfade_weights(u, spec, first=False, last=True)
    falling = crossfade_weights(u + 0.75, spec, first=True, last=False)
    np.testing.assert_allclose(rising + falling, 1.0, atol=1e-12)
    assert rising[0] == 0 and falling[0] == 1


@pytest.mark.parametrize("overlap", [0.0, 0.1, 0.2])
def test_reassembly_rebuilds_a_path_from_exact_windows(overlap):
    spec = WindowSpec(0.4, overlap, 33)
    t = np.linspace(0.0, 2.0, 241)
    truth = np.stack([np.cos(3 * t), t, t ** 3], axis=1)
    starts = spec.starts(0.0, 2.0)

    def evaluate(k, u):
        s = starts[k] + 0.4 * u
        return np.stack([np.cos(3 * s), s, s ** 3], axis=1)

    np.testing.assert_allclose(reassemble(t, starts, spec, evaluate), truth, atol=1e-12)


def test_reassembly_refuses_times_outside_the_windows():
    spec = WindowSpec(0.4, 0.0, 9)
    with pytest.raises(InputError, match="outside the windows"):
        reassemble(np.array([0.0, 0.5]), np.array([0.0]), spec, lambda k, u: np.zeros((u.size, 3)))


@pytest.mark.parametrize("kwargs, message", [
    (dict(duration=0), "positive"), (dict(duration=0.4, overlap=0.4), "overlap"),
    (dict(samples=3), "at least 4"), (dict(reference="median"), "reference"),
    (dict(duration=0.4, overlap=0.013), "whole number")])
def test_bad_specs_are_refused(kwargs, message):
    with pytest.raises(InputError, match=message):
        WindowSpec(**kwargs)


def test_a_path_of_one_sample_cannot_be_windowed():
    with pytest.raises(InputError, match="at least 2 samples"):
        resample_windows(np.array([0.0]), np.zeros((1, 3)), WindowSpec())
