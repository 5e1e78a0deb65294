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


def test_pairs_store_their_offset_and_chains_compose_it(tmp_path):
    """A registered pair carries the offset fitted on its motions; the reversed
    edge carries its transpose and a chain multiplies them in order."""
    from stx.core.registration.graph import Edge, RegistrationGraph
    from stx.core.sim3 import Sim3
    from stx.plugins.chains import register_pair
    from stx.plugins.registry import load_registry

    reg = load_registry(autoload=False)
    pair, _ = register_pair(reg, "motoman", "baxter", store=tmp_path,
                            settings={"trajectories": 200, "samples": 10})
    # the HP3JC's tool z points back into the flange, Baxter's out of it: close to a half turn
    angle = np.degrees(np.arccos((np.trace(pair.tool_offset) - 1) / 2))
    assert 170 < angle <= 180 and pair.tool_offset_residual < np.radians(10)
    again, origin = register_pair(reg, "motoman", "baxter", store=tmp_path,
                                  settings={"trajectories": 200, "samples": 10})
    assert origin == "cached"
    np.testing.assert_allclose(again.tool_offset, pair.tool_offset)
    np.testing.assert_allclose(pair.inverse().tool_offset, pair.tool_offset.T)

    xa, xb = rotation_about((0, 0, 1), 0.3), rotation_about((1, 0, 0), 0.2)
    graph = RegistrationGraph([Edge("a", "b", Sim3.identity(), 0.0, 0.0, tool_offset=xa),
                               Edge("c", "b", Sim3.identity(), 0.0, 0.0, tool_offset=xb)])
    np.testing.assert_allclose(graph.compose(["a", "b", "c"]).tool_offset, xa @ xb.T, atol=1e-12)
