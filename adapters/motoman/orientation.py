"""Tool orientation policies for the HP3JC (issue 6, requirement 2).

A Cartesian path fixes the tool point; the tool's orientation is a choice:

* ``source``: the path's own orientations (the CMU hand frame mapped through
  the registration's rotation);
* ``fixed``: one rotation for the whole path: the one given, else the path's
  first orientation, else the tool pointing straight down
  (:func:`tool_down_rotation`);
* ``free``: position only; stx picks the orientation per frame to keep the
  joints far from their limits (:func:`free_rotations`).

Each policy returns tool rotations of shape (n, 3, 3) that the closed-form
IK then follows exactly.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError, ValidationError
from stx.core.validation import check_rotations

from .closed_form import HP3JCGeometry, planar_wrist_solutions

ORIENTATIONS = ("source", "fixed", "free")

#: The ``free`` policy tries this many tool pitches per frame (every 7.5 degrees).
FREE_PITCHES = 48
#: ... and smooths its choice over this many seconds (Gaussian sigma).
FREE_SMOOTHING_S = 0.25


def tool_down_rotation(platform) -> np.ndarray:
    """Tool rotation (3, 3) with the tool pointing straight down (approach -z).

    It is the orientation of the pose S = L = U = R = T = 0, B = -90 degrees,
    in which the arm's wrist bends the tool down in the arm's plane.
    """
    return platform.fk(np.radians([0.0, 0.0, 0.0, 0.0, -90.0, 0.0]))[:3, :3]


def target_rotations(platform, path, orientation: str = "fixed", fixed_rotation=None,
                     geometry: HP3JCGeometry | None = None) -> np.ndarray:
    """Tool rotations (n, 3, 3) for ``path`` (a CartesianPath in the HP3JC base frame)."""
    n = len(path)
    if orientation == "source":
        if path.orientations is None:
            raise InputError("orientation 'source' needs a path with orientations; this one has "
                             "none (use 'fixed' or 'free')")
        return np.asarray(path.orientations)
    if orientation == "fixed":
        if fixed_rotation is not None:
            rot = check_rotations(np.asarray(fixed_rotation, dtype=float), "fixed_rotation")
            if rot.shape != (3, 3):
                raise ValidationError(f"fixed_rotation has shape {rot.shape}, expected (3, 3)")
        elif path.orientations is not None:
            rot = np.asarray(path.orientations[0])
        else:
            rot = tool_down_rotation(platform)
        return np.broadcast_to(rot, (n, 3, 3))
    if orientation == "free":
        return free_rotations(platform, path.t, path.positions, geometry)
    raise InputError(f"unknown orientation {orientation!r}; choose one of {', '.join(ORIENTATIONS)}")


def _margins(geom: HP3JCGeometry, q) -> np.ndarray:
    """Smallest joint-limit margin of S, L, U, B (..., 6) as a fraction of each
    joint's range; negative outside the limits (R = T = 0 here, mid-range)."""
    out = None
    for j in (0, 1, 2, 4):
        v = q[..., j]
        m = np.minimum(v - geom.lower[j], geom.upper[j] - v) / (geom.upper[j] - geom.lower[j])
        out = m if out is None else np.minimum(out, m)
    return out


def free_pitches(geom: HP3JCGeometry, t, positions, pitches: int = FREE_PITCHES,
                 smoothing: float = FREE_SMOOTHING_S):
    """The ``free`` policy's choice: per-frame tool pitch and arm branch.

    The wrist is kept planar (R = T = 0, in the middle of their ranges), so
    the tool's pitch in the arm plane is the one orientation freedom that
    matters (:func:`.closed_form.planar_wrist_solutions`). Every candidate
    pitch is scored by the smallest normalized joint-limit margin of S, L,
    U and B; the arm branch (front/back, elbow up/down) reachable on most
    frames with the best margins is used for the whole path. The score is
    smoothed over time (Gaussian, ``smoothing`` seconds), its best pitch per
    frame is smoothed again, and frames where the smoothed pitch would not be
    valid take their own best pitch.

    Returns ``pitch`` (n,) radians and ``q`` (n, 6) the planar joint solution.
    """
    from scipy.ndimage import gaussian_filter1d

    positions = np.asarray(positions, dtype=float)
    n = positions.shape[0]
    grid = np.linspace(-np.pi, np.pi, pitches, endpoint=False)
    # The arm branch: judged on a subsample of frames (it is one choice for the path).
    sub = positions[::max(1, n // 256)]
    q_sub, reach_sub = planar_wrist_solutions(geom, sub, np.broadcast_to(grid, (len(sub), pitches)))
    best_sub = np.where(reach_sub, _margins(geom, q_sub), -1.0).max(axis=1)        # (m, 4)
    served = (best_sub >= 0).sum(axis=0)
    arm = int(np.argmax(served * (len(sub) + 1.0) + best_sub.clip(0).sum(axis=0)))
    q, reach = planar_wrist_solutions(geom, positions, np.broadcast_to(grid, (n, pitches)), (arm,))
    s = np.where(reach[:, :, 0], _margins(geom, q[:, :, 0]), -1.0)                # (n, K)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    sigma = smoothing / dt if dt > 0 else 0.0
    smooth = gaussian_filter1d(s, sigma, axis=0, mode="nearest") if sigma > 0.5 and n > 1 else s
    raw_idx = np.argmax(s, axis=1)
    pitch = np.unwrap(grid[np.argmax(smooth, axis=1)])
    if sigma > 0.5 and n > 1:
        pitch = gaussian_filter1d(pitch, sigma, mode="nearest")
    qs, rs = planar_wrist_solutions(geom, positions, pitch[:, None], (arm,))
    good = rs[:, 0, 0] & (_margins(geom, qs[:, 0, 0]) >= 0)
    pitch = np.where(good, pitch, grid[raw_idx])
    qs, _ = planar_wrist_solutions(geom, positions, pitch[:, None], (arm,))
    q_out = qs[:, 0, 0]
    # Frames the chosen arm branch cannot serve take their best pitch on any branch.
    lost = s.max(axis=1) < 0
    if lost.any():
        q_all, r_all = planar_wrist_solutions(geom, positions[lost],
                                              np.broadcast_to(grid, (int(lost.sum()), pitches)))
        flat = np.where(r_all, _margins(geom, q_all), -1.0).reshape(int(lost.sum()), -1)
        k = np.argmax(flat, axis=1)
        pitch[lost] = grid[k // 4]
        q_out[lost] = q_all.reshape(int(lost.sum()), -1, 6)[np.arange(k.size), k]
    return pitch, q_out


def free_rotations(platform, t, positions, geometry: HP3JCGeometry | None = None) -> np.ndarray:
    """Tool rotations (n, 3, 3) chosen by the ``free`` policy (:func:`free_pitches`)."""
    geom = geometry or HP3JCGeometry(platform)
    _, q = free_pitches(geom, np.asarray(t, dtype=float), positions)
    return platform.fk(q)[:, :3, :3]
