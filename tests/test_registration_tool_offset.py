import numpy as np
import pytest

from stx.core import ValidationError
from stx.core.registration.tool_offset import tool_offset, transfer_orientations
from stx.core.sim3 import rotation_about


def random_rotations(rng, n):
    return np.stack([rotation_about(rng.normal(size=3), rng.uniform(0, np.pi)) for _ in range(n)])


def test_recovers_a_known_offset_exactly():
    rng = np.random.default_rng(0)
    ra = random_rotations(rng, 30)
    r = rotation_about((1, 2, 3), 0.7)
    x = rotation_about((0, 1, 0), np.pi)  # the HP3JC-Baxter kind of flip
    rb = transfer_orientations(ra, r, x)
    got, residual = tool_offset(ra, rb, r)
    np.testing.assert_allclose(got, x, atol=1e-12)
    assert residual.max() < 1e-6


def test_noisy_samples_give_the_least_squares_offset_and_their_residuals():
    rng = np.random.default_rng(1)
    ra = random_rotations(rng, 200)
    x = rotation_about((1, 0, 0), 0.4)
    noise = np.stack([rotation_about(rng.normal(size=3), 0.05) for _ in range(200)])
    rb = np.einsum("nij,njk->nik", transfer_orientations(ra, np.eye(3), x), noise)
    got, residual = tool_offset(ra, rb, np.eye(3))
    angle = np.arccos((np.trace(got.T @ x) - 1) / 2)
    assert angle < 0.01
    np.testing.assert_allclose(residual, 0.05, atol=0.02)  # each sample is 0.05 rad off


def test_shapes_are_checked():
    with pytest.raises(ValidationError, match="matched orientations"):
        tool_offset(np.zeros((3, 3, 3)), np.zeros((2, 3, 3)), np.eye(3))
