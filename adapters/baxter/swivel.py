"""The swivel (elbow) angle of an arm, for Baxter and for the human it imitates.

Geometry (Kreutz-Delgado, Long, Seraji 1992, "arm angle"): with shoulder S,
elbow E and wrist W, let u = (W - S)/|W - S| be the shoulder-wrist line and
n = (E - S) - ((E - S).u) u the elbow's offset from it. A reference
direction r gives the reference plane (the one through the line and r),
r_perp = r - (r.u) u normalized, and the angle from r_perp to n about u is

    swivel_angle(S, E, W, r) = atan2(u . (r_perp x n), r_perp . n)

It is undefined when the arm is straight (n = 0) or the line is parallel to
r: :func:`swivel_confidence` fades such frames out of the elbow objective.

Each arm measures from its own rest plane, and positive means the elbow
swings outward (away from the body; to the right of a right arm reaching
forward):

* the human's elbow rests hanging below the line: reference straight down,
  ``human_swivel = -swivel_angle(S, E, W, down)``;
* Baxter's rests above it (its neutral pose has the elbow straight up, and
  turning it down needs e0 at its +-175 degree limit, as ``tuck_arms`` does):
  reference straight up, ``robot_swivel = swivel_angle(S, E, W, up)``.

"Baxter's swivel close to the human's" therefore mirrors the human elbow's
direction through the horizontal plane of the shoulder-wrist line: out to
the side stays out to the side (both at +90 degrees), hanging down becomes
Baxter's neutral elbow-up. Up and down are Baxter's base frame z, into which
the human landmarks are mapped by the registration; a similarity transform
(rotation, scale, shift) that keeps the vertical leaves both angles unchanged.

For Baxter, S, E and W are the s1, e1 and w1 joint positions (the DH frame
origins; its 69 mm and 10 mm offset links keep the axes from intersecting).
Arrays: points (n, 3) metres, angles (n,) radians.
"""

from __future__ import annotations

import numpy as np

from .ik_model import ELBOW, ROBOT_REFERENCE, SHOULDER, WRIST

HUMAN_REFERENCE = (0.0, 0.0, -1.0)
#: sine of the human elbow's angle off the shoulder-wrist line below which the
#: swivel angle counts as less than certain (about 14 degrees)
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


def swivel_angle(shoulder, elbow, wrist, reference=HUMAN_REFERENCE) -> np.ndarray:
    """Angle (n,) in (-pi, pi] from the reference plane to the elbow, counter-clockwise
    about the shoulder-wrist line, of arms with the given points (n, 3)."""
    u, r_perp, n, _ = _geometry(shoulder, elbow, wrist, reference)
    r_hat = r_perp / np.maximum(np.linalg.norm(r_perp, axis=1, keepdims=True), 1e-300)
    y = np.sum(u * np.cross(r_hat, n), axis=1)
    x = np.sum(r_hat * n, axis=1)
    return np.arctan2(y, x)


def human_swivel(shoulder, elbow, wrist) -> np.ndarray:
    """The human arm's swivel (n,): 0 hanging down, positive outward."""
    return wrap(-swivel_angle(shoulder, elbow, wrist, HUMAN_REFERENCE))


def swivel_confidence(shoulder, elbow, wrist, reference=HUMAN_REFERENCE) -> np.ndarray:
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
    """Baxter's swivel (n,) for configurations ``q`` (n, 7): 0 elbow up, positive outward."""
    return swivel_angle(*arm_points(platform, q), ROBOT_REFERENCE)


def human_elbow(shoulder, wrist, psi, upper_arm: float, forearm: float) -> np.ndarray:
    """Elbow points (n, 3) of a two-link human arm with the given shoulder and
    wrist (n, 3) and swivel ``psi`` (n,) in :func:`human_swivel`'s convention.
    Wrists beyond reach are treated as at full stretch."""
    s, w = np.atleast_2d(shoulder), np.atleast_2d(wrist)
    d = np.linalg.norm(w - s, axis=1, keepdims=True)
    u = (w - s) / d
    reach = np.minimum(d, (upper_arm + forearm) * (1 - 1e-9))
    along = (upper_arm ** 2 - forearm ** 2 + reach ** 2) / (2 * reach)
    radius = np.sqrt(np.maximum(upper_arm ** 2 - along ** 2, 0.0))
    down = np.asarray(HUMAN_REFERENCE)
    r_perp = down - (u @ down)[:, None] * u
    r_hat = r_perp / np.linalg.norm(r_perp, axis=1, keepdims=True)
    angle = -np.asarray(psi, dtype=float)[:, None]  # counter-clockwise from down
    direction = np.cos(angle) * r_hat + np.sin(angle) * np.cross(u, r_hat)
    return s + along * u + radius * direction


def wrap(angle) -> np.ndarray:
    """Angles mapped into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)
