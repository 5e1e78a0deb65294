import dataclasses

import numpy as np
import pytest

from stx.core import Sim3, ValidationError
from stx.core.sim3 import rotation_about


def random_sim3(rng) -> Sim3:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return Sim3(rng.uniform(0.2, 5.0), rot, rng.normal(size=3))


def test_apply_compose_inverse_agree_with_homogeneous_matrices():
    rng = np.random.default_rng(1)
    for _ in range(20):
        a, b = random_sim3(rng), random_sim3(rng)
        p = rng.normal(size=(10, 3))
        ph = np.c_[p, np.ones(10)]
        np.testing.assert_allclose(a.apply(p), (ph @ a.as_matrix().T)[:, :3], atol=1e-12)
        np.testing.assert_allclose((a @ b).as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-12)
        np.testing.assert_allclose(a.inverse().apply(a.apply(p)), p, atol=1e-10)
        assert (a.inverse() @ a).allclose(Sim3.identity(), atol=1e-12)
        assert Sim3.from_matrix(a.as_matrix()).allclose(a, atol=1e-10)
        assert Sim3.from_dict(a.to_dict()).allclose(a, atol=0)


def test_hand_derived_example():
    # 2 * Rz(90 deg) * (1, 0, 0) + (0, 0, 1) = (0, 2, 1)
    t = Sim3(2.0, rotation_about((0, 0, 1), np.pi / 2), (0, 0, 1))
    np.testing.assert_allclose(t.apply([1, 0, 0]), [0, 2, 1], atol=1e-12)
    assert t.rotation_angle() == pytest.approx(np.pi / 2)
    np.testing.assert_allclose(t.inverse().apply([0, 2, 1]), [1, 0, 0], atol=1e-12)


@pytest.mark.parametrize("scale, rotation, translation, message", [
    (0.0, np.eye(3), np.zeros(3), "scale"),
    (-1.0, np.eye(3), np.zeros(3), "scale"),
    (np.nan, np.eye(3), np.zeros(3), "scale"),
    (1.0, np.diag([1, 1, -1]), np.zeros(3), "reflection"),
    (1.0, np.eye(3) * 1.01, np.zeros(3), "orthonormal"),
    (1.0, np.eye(2), np.zeros(3), "shape"),
    (1.0, np.eye(3), [0, np.inf, 0], "non-finite"),
    (1.0, np.eye(3), [0, 0], "shape"),
])
def test_rejects_invalid_transforms(scale, rotation, translation, message):
    with pytest.raises(ValidationError, match=message):
        Sim3(scale, rotation, translation)


def test_is_immutable():
    t = Sim3.identity()
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.scale = 2.0
    with pytest.raises(ValueError):
        t.rotation[0, 0] = 5.0
