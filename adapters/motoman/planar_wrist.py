"""The HP3JC with a planar wrist (R = T = 0): closed-form S, L, U for a tool point and B.

With R = 0 the B axis is parallel to L and U, so the arm moves in one
vertical plane; with B also given, the forearm, wrist and tool are one rigid
link from the U axis to the tool point. Used by the ``free`` orientation
policy (:mod:`.free_path`). Units: metres, radians; joint vectors (..., 6)
S, L, U, R, B, T.
"""

from __future__ import annotations

import numpy as np

from .closed_form import HP3JCGeometry, wrap

#: The joints the planar wrist moves (S, L, U, B); R and T stay at 0.
ARM_JOINTS = (0, 1, 2, 4)


def planar_arm(geom: HP3JCGeometry, points, bend, back):
    """Closed-form S, L, U that put the tool point on ``points`` with R = T = 0 and B = ``bend``.

    With R = T = 0 and B given, the forearm, the wrist and the tool are one
    rigid link from the U axis to the tool point (length ``c'``, at angle
    ``epsilon`` from the forearm), so L and U solve a two-link problem in the
    arm plane (elbow up: ``gamma - U + epsilon > 0``; down: < 0).

    Parameters
    ----------
    points : array, shape (n, 3)
        Tool points, metres, base frame.
    bend : array, shape (n, m) or (n,)
        B per point, radians.
    back : bool or array (n,) of bool
        Reach over the back (S turned by pi).

    Returns
    -------
    s : ndarray, shape (n,)
        S, radians.
    lu : ndarray, shape (2, 2) + bend.shape
        L and U for the extended elbow up (index 0) and down (1), radians; U
        mapped by 2*pi into its limits where that helps.
    gap : ndarray, shape bend.shape
        How far (metres) the tool point is outside the extended arm's reach
        (<= 0: reachable); there the arm stretches (or folds) towards it.
    """
    points = np.asarray(points, dtype=float)
    bend = np.asarray(bend, dtype=float)
    rho = np.hypot(points[:, 0], points[:, 1])
    azimuth = np.arctan2(points[:, 1], points[:, 0])
    back = np.asarray(back, dtype=bool)
    s = np.where(back, wrap(azimuth + np.pi), azimuth)
    column = (slice(None),) + (None,) * (bend.ndim - 1)
    r = np.where(back, -rho, rho)[column]
    h = (points[:, 2] - geom.d1)[column]
    # the tool point from the U axis, in the forearm's frame: c along it, l6 at psi from it
    psi = np.pi / 2 - geom.gamma - bend
    across, along = geom.l6 * np.sin(psi), geom.c + geom.l6 * np.cos(psi)
    link = np.hypot(across, along)
    epsilon = np.arctan2(across, along)
    dist = np.hypot(r, h)
    gap = np.maximum(dist - (geom.a2 + link), np.abs(geom.a2 - link) - dist)
    k = np.clip((dist * dist - geom.a2 ** 2 - link * link) / (2 * geom.a2 * link), -1.0, 1.0)
    delta = np.arccos(k)
    base = np.arctan2(r, h)
    e = np.arctan2(link * np.sqrt(1.0 - k * k), geom.a2 + link * k)
    lu = np.empty((2, 2) + bend.shape)
    lu[0, 0] = wrap(base - e)
    lu[1, 0] = wrap(base + e)
    centre = (geom.lower[2] + geom.upper[2]) / 2
    lu[0, 1] = wrap(geom.gamma + epsilon - delta - centre) + centre
    lu[1, 1] = wrap(geom.gamma + epsilon + delta - centre) + centre
    return s, lu, gap


def arm_joints(geom: HP3JCGeometry, points, bend, arm):
    """Joint vectors (n, 6) at one B and arm branch per frame, and their
    feasibility (inside the limits and in reach)."""
    s, lu, gap = planar_arm(geom, points, bend, arm // 2 == 1)
    down = arm % 2 == 1
    q = np.zeros((len(points), 6))
    q[:, 0] = s
    q[:, 1:3] = np.where(down[:, None], lu[1].T, lu[0].T)
    q[:, 4] = bend
    inside = ((q >= geom.lower) & (q <= geom.upper)).all(axis=1)
    return q, inside & (gap <= 0.0)


def limit_margin(geom: HP3JCGeometry, q) -> np.ndarray:
    """Smallest joint-limit margin over S, L, U, B as a fraction of the range, (...)."""
    j = list(ARM_JOINTS)
    span = geom.upper[j] - geom.lower[j]
    return (np.minimum(q[..., j] - geom.lower[j], geom.upper[j] - q[..., j]) / span).min(axis=-1)
