"""The swivel (elbow) angle of an arm, for Baxter and for the human it imitates.

Definition (Kreutz-Delgado, Long, Seraji 1992, "arm angle"): with shoulder S,
elbow E and wrist W, let u = (W - S)/|W - S| be the shoulder-wrist line and
n = (E - S) - ((E - S).u) u the elbow's offset from it. The reference plane
contains that line and a fixed reference direction r (straight down in
Baxter's base frame, -z); r_perp = r - (r.u) u, normalized. The swivel angle
is the angle from r_perp to n about u:

    psi = atan2(u . (r_perp x n), r_perp . n)

so psi = 0 when the elbow hangs straight down below the line and psi > 0
when it turns counter-clockwise about u. It is undefined when the arm is
straight (n = 0) or the line is vertical (r_perp = 0): :func:`swivel_confidence`
fades such frames out of the elbow objective.

For Baxter, S, E and W are the s1, e1 and w1 joint positions (the joint
axes of its 69 mm and 10 mm offset links do not intersect, so these are the
points on the axes that the DH frames place). For the human they are the
landmarks ``shoulder``, ``elbow``, ``wrist`` of the path, mapped into
Baxter's frame by the registration. A similarity transform with no
reflection leaves the angle between the planes unchanged, so the two angles
are comparable once both are measured in Baxter's frame.

Arrays: points (n, 3) metres, angles (n,) radians.
"""

from __future__ import annotations

import numpy as np

from .ik_model import ELBOW, REFERENCE, SHOULDER, WRIST

#: sine of the elbow's angle off the shoulder-wrist line below which the
#: human swivel angle counts as less than certain (about 14 degrees)
STRAIGHT_ARM_SINE = 0.25


def _geometry(shoulder, elbow, wrist, reference):
    s, e, w = (np.atleast_2d(np.asarray(p, dtype=float)) for p in (shoulder, elbow, wrist))
    u = w - s
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    ref = np.broadcast_to(np.asarray(reference, dtype=float), u.shape)
    r_perp = ref - np.sum(ref * u, axis=1, keepdims=True) * u
    upper = e - s
    n = upper - np.sum(upper * u, axis=1, keepdims=True) * u
    return u, r_perp, n, upper


def swivel_angle(shoulder, elbow, wrist, reference=REFERENCE) -> np.ndarray:
    """Swivel angle psi (n,) in (-pi, pi] of the arms with the given points (n, 3)."""
    u, r_perp, n, _ = _geometry(shoulder, elbow, wrist, reference)
    r_hat = r_perp / np.maximum(np.linalg.norm(r_perp, axis=1, keepdims=True), 1e-300)
    y = np.sum(u * np.cross(r_hat, n), axis=1)
    x = np.sum(r_hat * n, axis=1)
    return np.arctan2(y, x)


def swivel_confidence(shoulder, elbow, wrist, reference=REFERENCE) -> np.ndarray:
    """Weight (n,) in [0, 1]: 1 where the angle is well defined, falling to 0
    as the arm straightens or the shoulder-wrist line turns parallel to the
    reference direction."""
    u, r_perp, n, upper = _geometry(shoulder, elbow, wrist, reference)
    bend = np.linalg.norm(n, axis=1) / np.maximum(np.linalg.norm(upper, axis=1), 1e-300)
    tilt = np.linalg.norm(r_perp, axis=1) / np.linalg.norm(np.asarray(reference, dtype=float))
    return np.minimum(1.0, (bend / STRAIGHT_ARM_SINE) ** 2) * np.minimum(1.0, (tilt / STRAIGHT_ARM_SINE) ** 2)


def arm_points(platform, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Baxter's shoulder, elbow and wrist points (each (n, 3), metres, base frame)."""
    frames = platform.fk_all(np.atleast_2d(q))
    return frames[:, SHOULDER, :3, 3], frames[:, ELBOW, :3, 3], frames[:, WRIST, :3, 3]


def robot_swivel(platform, q) -> np.ndarray:
    """Swivel angle (n,) of Baxter configurations ``q`` (n, 7), radians."""
    return swivel_angle(*arm_points(platform, q))


def wrap(angle) -> np.ndarray:
    """Angles mapped into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)
