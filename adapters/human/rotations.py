"""Elementary rotations and Euler products, single or batched (radians)."""

from __future__ import annotations

import numpy as np

_AXES = {"x": 0, "y": 1, "z": 2}


def axis_rotations(angles, axis: str) -> np.ndarray:
    """Rotations about the global ``axis`` ("x", "y" or "z") by ``angles`` (n,): shape (n, 3, 3)."""
    angles = np.asarray(angles, dtype=float)
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros(angles.shape + (3, 3))
    i = _AXES[axis.lower()]
    j, k = (i + 1) % 3, (i + 2) % 3
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., j, k] = -s
    out[..., k, j] = s
    return out


def euler_matrix(angles, order: str) -> np.ndarray:
    """Rotation for Euler ``angles`` (ax, ay, az), radians, applied in ``order`` about fixed axes.

    ``order`` "XYZ" means X first, so the matrix is Rz(az) Ry(ay) Rx(ax)
    (the ASF ``axis`` convention). Shape (3, 3).
    """
    values = dict(zip("xyz", (float(a) for a in angles)))
    out = np.eye(3)
    for letter in order.lower():
        out = axis_rotations(values[letter], letter) @ out
    return out


def dof_rotations(values: np.ndarray, dofs) -> np.ndarray:
    """Motion matrices M (n, 3, 3) of rotation dofs applied in ``dofs`` order.

    ``values`` (n, len(dofs)) in radians; dofs that are not rx/ry/rz are
    skipped. For CMU's ``rx ry rz`` this is Rz Ry Rx.
    """
    values = np.asarray(values, dtype=float)
    out = np.broadcast_to(np.eye(3), (values.shape[0], 3, 3)).copy()
    for k, dof in enumerate(dofs):
        if dof in ("rx", "ry", "rz"):
            out = axis_rotations(values[:, k], dof[1]) @ out
    return out


def euler_solutions(matrices, sequence: str):
    """The two Euler triples (n, 3) of rotations (n, 3, 3) for an extrinsic ``sequence``.

    ``sequence`` is three distinct axes, first applied first ("xyz": R =
    Rz(c) Ry(b) Rx(a)), as :func:`dof_rotations` builds them. Returns
    (a, b, c) with b in [-pi/2, pi/2], and the other solution
    (a + pi, pi - b, c + pi); at gimbal lock only a +- c is defined.
    """
    i, j, k = (_AXES[letter] for letter in sequence.lower())
    sign = 1.0 if (j - i) % 3 == 1 else -1.0  # even (cyclic) permutation of xyz
    r = np.asarray(matrices, dtype=float)
    b = np.arcsin(np.clip(-sign * r[:, k, i], -1.0, 1.0))
    a = np.arctan2(sign * r[:, k, j], r[:, k, k])
    c = np.arctan2(sign * r[:, j, i], r[:, i, i])
    first = np.stack([a, b, c], axis=1)
    second = np.stack([a + np.pi, np.pi - b, c + np.pi], axis=1)
    return first, second
