"""Validators that return cleaned, read-only float arrays or raise ValidationError.

They are used by the core types; adapters and readers use them too so that
every stage rejects bad arrays the same way.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ValidationError

ORTHONORMAL_TOL = 1e-6


def is_real_number(value) -> bool:
    """Whether ``value`` is one finite real number (numpy's scalars too), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and \
        math.isfinite(value)


def frozen(array: np.ndarray) -> np.ndarray:
    """Return ``array`` as a read-only C-contiguous float64 copy."""
    out = np.array(array, dtype=float, copy=True, order="C")
    out.setflags(write=False)
    return out


def check_finite_array(value, name: str, shape: tuple) -> np.ndarray:
    """Check that ``value`` is a finite float array of ``shape``.

    ``shape`` entries are ints (exact) or None (any length); the number of
    dimensions must match. Returns a read-only float64 copy.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"{name} is not numeric: {exc}") from None
    if arr.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(arr.shape, shape)
    ):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise ValidationError(f"{name} has shape {arr.shape}, expected {want}")
    bad = ~np.isfinite(arr)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValidationError(f"{name} has a non-finite value {arr[index]} at index {index}")
    return frozen(arr)


def check_times(value, name: str = "t") -> np.ndarray:
    """Check a 1-D array of strictly increasing, finite time stamps in seconds."""
    t = check_finite_array(value, name, (None,))
    if t.size == 0:
        raise ValidationError(f"{name} is empty")
    steps = np.diff(t)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ValidationError(
            f"{name} is not increasing: sample {i + 1} at {t[i + 1]!r} s "
            f"follows {t[i]!r} s")
    return t


def check_rotations(value, name: str = "rotation") -> np.ndarray:
    """Check rotation matrices of shape (..., 3, 3): orthonormal with det +1."""
    arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value
    if arr.ndim < 2 or arr.shape[-2:] != (3, 3):
        raise ValidationError(f"{name} has shape {np.shape(arr)}, expected (..., 3, 3)")
    arr = check_finite_array(arr, name, (None,) * (arr.ndim - 2) + (3, 3))
    gram = np.einsum("...ji,...jk->...ik", arr, arr)
    err = np.abs(gram - np.eye(3)).reshape(-1, 9).max(axis=1) if arr.ndim > 2 \
        else np.array([np.abs(gram - np.eye(3)).max()])
    det = np.linalg.det(arr).reshape(-1)
    bad = (err > ORTHONORMAL_TOL) | (det < 0)
    if bad.any():
        i = int(np.argmax(bad))
        where = f" at index {i}" if arr.ndim > 2 else ""
        if det[i] < 0:
            raise ValidationError(f"{name}{where} is a reflection (det {det[i]:.6f}), not a rotation")
        raise ValidationError(
            f"{name}{where} is not orthonormal (|R^T R - I| = {err[i]:.2e} > {ORTHONORMAL_TOL:g})")
    return arr
