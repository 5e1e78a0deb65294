"""The tool-frame offset between two platforms, from their matched standard motions.

A registration ``a2b`` maps positions. Orientations need one more constant:
each platform's tool frame has its own axes (the HP3JC's tool z points back
into the flange, Baxter's out of it; a human hand frame is the ASF bone's).
Over matched standard motions, where both platforms perform the same
gesture, the tool orientations satisfy ``R_b ≈ a2b.R @ R_a @ X``; the
constant ``X`` is the rotation closest to that in the least-squares sense
(orthogonal Procrustes). A source orientation then transfers as
``a2b.R @ R_a @ X``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError


def tool_offset(source_rotations, target_rotations, rotation) -> tuple[np.ndarray, np.ndarray]:
    """The offset ``X`` (3, 3) and each sample's residual angle (n,) in radians.

    Parameters
    ----------
    source_rotations, target_rotations : array-like, shape (n, 3, 3)
        Tool orientations of the two platforms at matched samples.
    rotation : array-like, shape (3, 3)
        The registration's rotation, source frame -> target frame.
    """
    ra = np.asarray(source_rotations, dtype=float)
    rb = np.asarray(target_rotations, dtype=float)
    if ra.shape != rb.shape or ra.ndim != 3 or ra.shape[1:] != (3, 3) or len(ra) == 0:
        raise ValidationError(f"matched orientations have shapes {ra.shape} and {rb.shape}, "
                              "expected two equal (n, 3, 3)")
    mapped = np.einsum("ij,njk->nik", np.asarray(rotation, dtype=float), ra)
    # maximize sum trace(X^T mapped^T rb): X = U diag(1, 1, det) V^T of sum mapped^T rb
    u, _, vt = np.linalg.svd(np.einsum("nji,njk->ik", mapped, rb))
    x = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    predicted = mapped @ x
    cos = (np.einsum("nij,nij->n", predicted, rb) - 1.0) / 2.0
    return x, np.arccos(np.clip(cos, -1.0, 1.0))


def transfer_orientations(orientations, rotation, offset) -> np.ndarray:
    """Source orientations (n, 3, 3) as target tool orientations: ``R @ R_a @ X``."""
    return np.einsum("ij,njk,kl->nil", rotation, np.asarray(orientations, dtype=float), offset)
