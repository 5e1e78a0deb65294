"""Closed-form inverse kinematics of the HP3JC, all 8 branches, vectorized over a path.

The HP3JC is an S-L-U arm with a spherical wrist (the R, B and T axes meet
in the wrist centre), so the tool pose decouples:

1. wrist centre ``w = p + L6 * z6``: the tool point ``p`` lies ``L6`` (flange
   plus tool, metres) from it along ``-z6`` (the thesis's negative d6);
2. S from the azimuth of ``w`` (front, or back with the arm reaching over);
3. L and U from a planar two-link problem in the arm plane: the L link
   (a2 = 260 mm) and the forearm, whose 30 mm U offset and 270 mm length make
   one link of length ``c = hypot(a3, d4)`` at a fixed angle ``gamma`` (elbow
   up or down);
4. R, B, T from ``R36 = R03^T R06`` (flip or no-flip).

Everything is solved in closed form to machine precision, so no numerical
refinement is needed (tests/test_motoman_ik.py checks FK(IK(x)) = x to
1e-9 m). Branch choice along a path is in :mod:`.branches`.

Units: metres and radians. Shapes: positions (n, 3), rotations (n, 3, 3),
joint vectors (..., 6) in the order S, L, U, R, B, T.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import ValidationError

from .platform import DH_TABLE_MM

TWO_PI = 2.0 * np.pi
#: Below this |sin B| (rad) the wrist is singular: only R + T (or R - T) is defined.
WRIST_SINGULAR = 1e-9

# Branch index bits: 4 = back (S turned by pi), 2 = elbow down, 1 = wrist flip.
BRANCH_NAMES = tuple(f"{'back' if b & 4 else 'front'}/{'down' if b & 2 else 'up'}/"
                     f"{'flip' if b & 1 else 'noflip'}" for b in range(8))


def wrap(angle):
    """Angles mapped into [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % TWO_PI - np.pi


class HP3JCGeometry:
    """The link lengths the closed form needs, read from an HP3JC platform.

    Attributes (metres, radians): ``d1`` base height, ``a2`` L link, ``a3``
    U offset, ``d4`` forearm, ``l6`` wrist centre to tool point, ``c`` and
    ``gamma`` the forearm as one link from the U axis to the wrist centre.
    """

    def __init__(self, platform):
        params = getattr(platform, "parameters", {})
        try:
            self.d1 = float(params["base_height"])
            self.l6 = float(params["flange"]) + float(params["tool_length"])
        except KeyError:
            raise ValidationError(f"{platform!r} is not an HP3JC model (no base_height, "
                                  "flange and tool_length parameters)") from None
        self.a2 = DH_TABLE_MM[1][2] / 1000.0
        self.a3 = DH_TABLE_MM[2][2] / 1000.0
        self.d4 = -DH_TABLE_MM[3][1] / 1000.0
        self.c = float(np.hypot(self.a3, self.d4))
        self.gamma = float(np.arctan2(self.d4, self.a3))
        limits = platform.limits
        self.lower, self.upper, self.velocity = limits.lower, limits.upper, limits.velocity
        self._check_against(platform)

    def _check_against(self, platform) -> None:
        """The closed form must invert the platform's own chain (guards a changed model)."""
        q = np.array([[0.3, 0.4, -0.5, 0.6, 0.7, -0.8], [-1.0, 1.2, 1.9, -2.0, -0.9, 2.5]])
        poses = platform.fk(q)
        sols, _ = all_branches(self, poses[:, :3, 3], poses[:, :3, :3])
        err = np.abs(wrap(sols - q[:, None, :])).min(axis=1).max()
        if not err < 1e-8:
            raise ValidationError(f"{platform!r}: its chain does not match the HP3JC closed-form "
                                  f"inverse kinematics (joint error {err:.3g} rad)")

    def wrist_centres(self, positions, rotations) -> np.ndarray:
        """Wrist centres (n, 3) of tool points (n, 3) with tool rotations (n, 3, 3)."""
        return positions + self.l6 * rotations[..., :, 2]


def arm_branches(geom: HP3JCGeometry, wrist):
    """S, L, U for wrist centres ``wrist`` (n, 3): 4 branches.

    Returns ``q`` (n, 4, 3) radians (branch index 2*back + down), ``reach``
    (n, 4) bool: False where the wrist centre is out of the arm's reach (the
    joint values there are those of the fully stretched or folded arm
    pointing at it, the nearest the arm comes). U is mapped into its limits
    by 2*pi when one representative is inside.
    """
    wrist = np.asarray(wrist, dtype=float)
    n = wrist.shape[0]
    rho = np.hypot(wrist[:, 0], wrist[:, 1])
    azimuth = np.arctan2(wrist[:, 1], wrist[:, 0])
    h = wrist[:, 2] - geom.d1
    k = (rho ** 2 + h ** 2 - geom.a2 ** 2 - geom.c ** 2) / (2 * geom.a2 * geom.c)
    reach = np.abs(k) <= 1.0 + 1e-12
    delta = np.arccos(np.clip(k, -1.0, 1.0))          # gamma - q3, elbow up (+) or down (-)
    q = np.empty((n, 4, 3))
    for back in (0, 1):
        r = -rho if back else rho
        q1 = wrap(azimuth + np.pi) if back else azimuth
        base = np.arctan2(r, h)
        for down in (0, 1):
            d = -delta if down else delta
            b = 2 * back + down
            q[:, b, 0] = q1
            q[:, b, 1] = wrap(base - np.arctan2(geom.c * np.sin(d), geom.a2 + geom.c * np.cos(d)))
            q[:, b, 2] = geom.gamma - d
    # U spans more than pi around gamma: shift by 2 pi into the limits when that helps.
    q3 = q[:, :, 2]
    q[:, :, 2] = np.where(q3 > geom.upper[2], q3 - TWO_PI,
                          np.where(q3 < geom.lower[2], q3 + TWO_PI, q3))
    return q, np.repeat(reach[:, None], 4, axis=1)


def arm_rotations(q1, beta):
    """R03 = Rz(q1) Ry(beta - pi/2), beta = L - U: shape (..., 3, 3)."""
    c1, s1 = np.cos(q1), np.sin(q1)
    phi = beta - np.pi / 2
    cp, sp = np.cos(phi), np.sin(phi)
    r = np.empty(np.shape(q1) + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 0, 2] = c1 * cp, -s1, c1 * sp
    r[..., 1, 0], r[..., 1, 1], r[..., 1, 2] = s1 * cp, c1, s1 * sp
    r[..., 2, 0], r[..., 2, 1], r[..., 2, 2] = -sp, 0.0, cp
    return r


def wrist_branches(r36):
    """R, B, T for wrist rotations ``r36`` (..., 3, 3): returns (..., 2, 3).

    Index 0 is no-flip (B >= 0), 1 is flip (B < 0). At the singularity
    (|sin B| < WRIST_SINGULAR) R is set to 0 (no-flip) or pi (flip) and T
    carries the whole R + T rotation.
    """
    h02, h12, h20, h21, h22 = (r36[..., 0, 2], r36[..., 1, 2], r36[..., 2, 0],
                               r36[..., 2, 1], r36[..., 2, 2])
    s5 = np.hypot(h02, h12)
    singular = s5 < WRIST_SINGULAR
    out = np.empty(r36.shape[:-2] + (2, 3))
    for flip, sign in ((0, 1.0), (1, -1.0)):
        q4 = np.arctan2(-sign * h12, -sign * h02)
        q5 = np.arctan2(sign * s5, h22)
        q6 = np.arctan2(-sign * h21, sign * h20)
        if singular.any():
            # B = 0: R36 = Rz(R + T); choose R = 0 / pi, T takes the rest.
            q4_s = 0.0 if flip == 0 else np.pi
            total = np.arctan2(r36[..., 1, 0], r36[..., 0, 0])
            q4 = np.where(singular, q4_s, q4)
            q6 = np.where(singular, wrap(total - q4_s), q6)
        out[..., flip, 0], out[..., flip, 1], out[..., flip, 2] = q4, q5, q6
    return out


def all_branches(geom: HP3JCGeometry, positions, rotations):
    """All 8 closed-form solutions of tool poses.

    Parameters
    ----------
    positions : array, shape (n, 3)
        Tool points, metres, base frame.
    rotations : array, shape (n, 3, 3)
        Tool rotations (columns: tool axes in the base frame).

    Returns
    -------
    q : ndarray, shape (n, 8, 6)
        Joint vectors, radians; branch index ``4*back + 2*down + flip``
        (:data:`BRANCH_NAMES`). R and T are in [-pi, pi); U is shifted by
        2*pi into its limits where possible.
    reach : ndarray, shape (n, 8), bool
        The wrist centre is within the arm's reach.
    """
    positions = np.asarray(positions, dtype=float)
    rotations = np.asarray(rotations, dtype=float)
    wrist = geom.wrist_centres(positions, rotations)
    arm, reach = arm_branches(geom, wrist)                           # (n, 4, 3)
    r03 = arm_rotations(arm[:, :, 0], arm[:, :, 1] - arm[:, :, 2])  # (n, 4, 3, 3)
    r36 = np.einsum("nbji,njk->nbik", r03, rotations)
    wrist_q = wrist_branches(r36)                                    # (n, 4, 2, 3)
    n = positions.shape[0]
    q = np.empty((n, 4, 2, 6))
    q[..., :3] = arm[:, :, None, :]
    q[..., 3:] = wrist_q
    return q.reshape(n, 8, 6), np.repeat(reach, 2, axis=1)


def within_limits(geom: HP3JCGeometry, q, periodic=(3, 5)) -> np.ndarray:
    """True where every joint of ``q`` (..., 6) is inside its limits; for the
    ``periodic`` joints (R, T) any 2*pi equivalent inside counts."""
    ok = np.ones(q.shape[:-1], dtype=bool)
    for j in range(6):
        v = q[..., j]
        if j in periodic:
            ok &= np.ceil((geom.lower[j] - v) / TWO_PI) <= np.floor((geom.upper[j] - v) / TWO_PI)
        else:
            ok &= (v >= geom.lower[j]) & (v <= geom.upper[j])
    return ok


def planar_wrist_solutions(geom: HP3JCGeometry, positions, pitch, branches=(0, 1, 2, 3)):
    """Joint vectors that put the tool point at ``positions`` with R = T = 0.

    With R = 0 the B axis is parallel to L and U, so the whole arm moves in
    one vertical plane and the tool's direction in that plane (``pitch``,
    radians from straight up towards the arm's reach direction) is the only
    orientation freedom that moves the tool point. Used by the ``free``
    orientation policy.

    Parameters
    ----------
    positions : array, shape (n, 3)
    pitch : array, shape (n, m)
        m candidate pitches per point.
    branches : sequence of int
        Arm branches wanted, ``2*back + down``.

    Returns
    -------
    q : ndarray, shape (n, m, len(branches), 6)
    reach : ndarray, shape (n, m, len(branches)), bool
    """
    positions = np.asarray(positions, dtype=float)
    pitch = np.asarray(pitch, dtype=float)
    n, m = pitch.shape
    rho = np.hypot(positions[:, 0], positions[:, 1])
    azimuth = np.arctan2(positions[:, 1], positions[:, 0])
    q = np.zeros((n, m, len(branches), 6))
    reach = np.empty((n, m, len(branches)), dtype=bool)
    for back in sorted({b // 2 for b in branches}):
        # Arm-plane coordinates: radial r (negative when reaching over the back), height.
        r = (-rho if back else rho)[:, None] - geom.l6 * np.sin(pitch)
        h = (positions[:, 2] - geom.d1)[:, None] - geom.l6 * np.cos(pitch)
        k = (r ** 2 + h ** 2 - geom.a2 ** 2 - geom.c ** 2) / (2 * geom.a2 * geom.c)
        delta = np.arccos(np.clip(k, -1.0, 1.0))
        q1 = wrap(azimuth + np.pi) if back else azimuth
        for down in sorted({b % 2 for b in branches if b // 2 == back}):
            b = list(branches).index(2 * back + down)
            d = -delta if down else delta
            q2 = wrap(np.arctan2(r, h) - np.arctan2(geom.c * np.sin(d), geom.a2 + geom.c * np.cos(d)))
            q3 = geom.gamma - d
            q3 = np.where(q3 > geom.upper[2], q3 - TWO_PI, q3)
            q[:, :, b, 0] = q1[:, None]
            q[:, :, b, 1] = q2
            q[:, :, b, 2] = q3
            # Forearm direction is (L - U) + pi/2 from vertical; B turns the tool
            # back from it (B's axis is -y in the zero pose).
            q[:, :, b, 4] = wrap(q2 - q3 + np.pi / 2 - pitch)
            reach[:, :, b] = np.abs(k) <= 1.0 + 1e-12
    return q, reach
