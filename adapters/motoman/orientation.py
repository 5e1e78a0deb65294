"""Tool orientation policies for the HP3JC (issue 6, requirement 2).

A Cartesian path fixes the tool point; the tool's orientation is a choice:

* ``source``: the path's own orientations (the CMU hand frame mapped through
  the registration's rotation);
* ``fixed``: one rotation for the whole path: the one given, else the path's
  first orientation, else the tool pointing straight down
  (:func:`tool_down_rotation`);
* ``free``: position only; the IK resolves the orientation along the path,
  continuously and far from the joint limits (:mod:`.free_path`).

``source`` and ``fixed`` give tool rotations of shape (n, 3, 3) that the
closed-form IK then follows exactly.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError, ValidationError
from stx.core.validation import check_rotations

ORIENTATIONS = ("source", "fixed", "free")


def tool_down_rotation(platform) -> np.ndarray:
    """Tool rotation (3, 3) with the tool pointing straight down (approach -z).

    It is the orientation of the pose S = L = U = R = T = 0, B = -90 degrees,
    in which the arm's wrist bends the tool down in the arm's plane.
    """
    return platform.fk(np.radians([0.0, 0.0, 0.0, 0.0, -90.0, 0.0]))[:3, :3]


def target_rotations(platform, path, orientation: str = "fixed", fixed_rotation=None):
    """Tool rotations (n, 3, 3) for ``path`` (a CartesianPath in the HP3JC base frame);
    None for ``free`` (the IK chooses them)."""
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
        return None
    raise InputError(f"unknown orientation {orientation!r}; choose one of {', '.join(ORIENTATIONS)}")
