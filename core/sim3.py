"""Similarity transforms Sim(3): x -> s R x + t.

Naming follows the ``A2B`` convention: ``human2baxter`` maps points given in
the human platform's frame into Baxter's base frame. Translations are metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ValidationError
from .validation import check_finite_array, check_rotations, frozen


@dataclass(frozen=True, eq=False)
class Sim3:
    """A similarity transform ``p -> scale * rotation @ p + translation``.

    Parameters
    ----------
    scale : float
        Positive, dimensionless.
    rotation : array-like, shape (3, 3)
        Proper rotation (orthonormal, det +1).
    translation : array-like, shape (3,)
        Metres.
    """

    scale: float
    rotation: np.ndarray
    translation: np.ndarray

    def __post_init__(self):
        try:
            scale = float(self.scale)
        except (TypeError, ValueError):
            raise ValidationError(f"scale must be a positive finite number, got "
                                  f"{self.scale!r}") from None
        if np.shape(self.rotation) != (3, 3):
            raise ValidationError(f"rotation must be one 3x3 matrix, got shape "
                                  f"{np.shape(self.rotation)}")
        if not np.isfinite(scale) or scale <= 0:
            raise ValidationError(f"scale must be a positive finite number, got {self.scale!r}")
        object.__setattr__(self, "scale", scale)
        object.__setattr__(self, "rotation", check_rotations(self.rotation, "rotation"))
        object.__setattr__(self, "translation",
                           check_finite_array(self.translation, "translation", (3,)))

    @classmethod
    def identity(cls) -> "Sim3":
        return cls(1.0, np.eye(3), np.zeros(3))

    @classmethod
    def from_matrix(cls, matrix) -> "Sim3":
        """Build from a 4x4 matrix ``[[s R, t], [0, 1]]``."""
        m = check_finite_array(matrix, "matrix", (4, 4))
        if not np.allclose(m[3], [0, 0, 0, 1]):
            raise ValidationError("matrix last row must be (0, 0, 0, 1)")
        scale = np.cbrt(np.linalg.det(m[:3, :3]))
        if scale <= 0:
            raise ValidationError("matrix has a non-positive determinant")
        return cls(scale, m[:3, :3] / scale, m[:3, 3])

    def as_matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix, shape (4, 4)."""
        m = np.eye(4)
        m[:3, :3] = self.scale * self.rotation
        m[:3, 3] = self.translation
        return m

    def apply(self, points) -> np.ndarray:
        """Map points of shape (..., 3) (metres); returns the same shape."""
        p = np.asarray(points, dtype=float)
        if p.shape[-1:] != (3,):
            raise ValidationError(f"points have shape {p.shape}, expected (..., 3)")
        return self.scale * p @ self.rotation.T + self.translation

    def apply_rotation(self, rotations) -> np.ndarray:
        """Rotate orientations (..., 3, 3) into the target frame: ``R @ rotations``."""
        return np.einsum("ij,...jk->...ik", self.rotation, np.asarray(rotations, dtype=float))

    def compose(self, other: "Sim3") -> "Sim3":
        """``self ∘ other``: apply ``other`` first, then ``self``.

        With ``a2b`` and ``b2c``, ``b2c.compose(a2b)`` (or ``b2c @ a2b``) is ``a2c``.
        """
        return Sim3(self.scale * other.scale,
                    self.rotation @ other.rotation,
                    self.scale * self.rotation @ other.translation + self.translation)

    __matmul__ = compose

    def inverse(self) -> "Sim3":
        r_t = self.rotation.T
        return Sim3(1.0 / self.scale, r_t, -(r_t @ self.translation) / self.scale)

    def rotation_angle(self) -> float:
        """Angle of the rotation in radians, in [0, pi]."""
        c = (np.trace(self.rotation) - 1.0) / 2.0
        return float(np.arccos(np.clip(c, -1.0, 1.0)))

    def to_dict(self) -> dict:
        """JSON-ready: ``scale``, ``rotation`` (3x3 list), ``translation`` (metres)."""
        return {"scale": self.scale,
                "rotation": self.rotation.tolist(),
                "translation": self.translation.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> "Sim3":
        try:
            return cls(data["scale"], data["rotation"], data["translation"])
        except KeyError as exc:
            raise ValidationError(f"similarity transform lacks the key {exc}") from None

    def allclose(self, other: "Sim3", atol: float = 1e-9) -> bool:
        return (abs(self.scale - other.scale) <= atol
                and np.allclose(self.rotation, other.rotation, atol=atol)
                and np.allclose(self.translation, other.translation, atol=atol))

    def __repr__(self) -> str:
        return (f"Sim3(scale={self.scale:.6g}, angle={np.degrees(self.rotation_angle()):.3f} deg, "
                f"translation={np.round(self.translation, 6).tolist()})")


def rotation_about(axis, angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) about a unit ``axis`` by ``angle`` radians (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return frozen(np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k))
