"""``--fit-workspace`` for any robot: shrink and shift a registered path until the IK reaches it.

A controller may fit paths itself (the HP3JC's ``fit_workspace`` uses a
distance field of its workspace). For the others this module asks the
controller's own IK, which is exact about what the arm reaches: the
registered path is shrunk about its centroid by ``alpha <= 1`` and its
centroid moved a fraction ``lam`` of the way towards the workspace's centre
(the mean of the robot's potential-trajectory tool points); for each
``lam`` in :data:`SHIFTS` a bisection finds the largest ``alpha`` at which
the IK reaches every frame, and the largest ``alpha`` wins (then the
smallest shift). Only the registration's scale and translation change,
never its rotation.

Units: metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stx.core.errors import UnreachableError
from stx.core.path import CartesianPath
from stx.core.sim3 import Sim3

#: Fractions of the way from the path's centroid to the workspace centre tried.
SHIFTS = (0.0, 0.25, 0.5, 0.75, 1.0)
#: Bisection steps on the shrink factor (its resolution is 2**-STEPS).
STEPS = 8
#: The search runs the IK on about this many frames of the path.
SEARCH_FRAMES = 120
#: Potential trajectories (x 50 samples) that locate the workspace centre.
CENTRE_TRAJECTORIES = 500


@dataclass(frozen=True)
class Reach:
    """How much of a path the IK reached: ``frames``, ``unreachable``, ``worst_distance`` (m)."""

    frames: int
    unreachable: int
    worst_distance: float

    @property
    def reachable_fraction(self) -> float:
        return 1.0 - self.unreachable / self.frames if self.frames else 1.0

    def to_dict(self) -> dict:
        return {"frames": self.frames, "unreachable": self.unreachable,
                "reachable_fraction": self.reachable_fraction,
                "worst_distance": self.worst_distance}


@dataclass(frozen=True, eq=False)
class IKFit:
    """What :func:`fit_by_ik` did: the path was scaled by ``scale_factor`` about
    ``centroid`` and moved by ``shift`` (m); ``transform`` is the adjusted
    source-to-robot similarity."""

    scale_factor: float
    shift: np.ndarray
    centroid: np.ndarray
    transform: Sim3
    before: Reach
    after: Reach

    def message(self) -> str:
        dx, dy, dz = self.shift * 1000
        return (f"fitted the path into the workspace: scaled by {self.scale_factor:.4f} about its "
                f"centroid and shifted by ({dx:.1f}, {dy:.1f}, {dz:.1f}) mm "
                f"({self.before.unreachable} points were out of reach, worst "
                f"{self.before.worst_distance * 1000:.1f} mm)")

    def to_dict(self) -> dict:
        return {"scale_factor": self.scale_factor, "shift": self.shift.tolist(),
                "centroid": self.centroid.tolist(), "transform": self.transform.to_dict(),
                "before": self.before.to_dict(), "after": self.after.to_dict(),
                "method": "ik bisection"}


def every_kth(path: CartesianPath, k: int) -> CartesianPath:
    """Every ``k``-th frame of ``path`` (orientations and landmarks kept)."""
    return CartesianPath(path.t[::k], path.positions[::k],
                         None if path.orientations is None else path.orientations[::k],
                         path.frame, {name: v[::k] for name, v in path.landmarks.items()})


def adjusted(transform: Sim3, alpha: float, centroid, shift) -> Sim3:
    """``x -> alpha (T(x) - centroid) + centroid + shift`` as one similarity."""
    centroid = np.asarray(centroid, dtype=float)
    return Sim3(alpha * transform.scale, transform.rotation,
                alpha * transform.translation + (1 - alpha) * centroid + np.asarray(shift))


def fit_by_ik(controller, registered, transform: Sim3, orientation: str):
    """``(adjusted Sim3, IKFit)`` such that the IK reaches every frame of ``registered(T)``.

    ``registered`` maps a source-to-robot Sim3 to the path in the robot's
    frame (CartesianPath); ``controller.ik(path, orientation=...,
    allow_unreachable=True)`` must report ``unreachable_count`` and
    ``worst_distance``. Raises UnreachableError if even the smallest path
    at the workspace centre is out of reach.
    """
    def reach(sim, every: int = 1, path=None) -> Reach:
        path = registered(sim) if path is None else path
        if every > 1:
            path = every_kth(path, every)
        _, report = controller.ik(path, orientation=orientation, allow_unreachable=True)
        return Reach(len(path), int(report["unreachable_count"]), float(report["worst_distance"]))

    as_registered = registered(transform)
    before = reach(transform, path=as_registered)
    # the search looks at a subsample (IK of out-of-reach frames is the slow
    # case); the result is checked on every frame and shrunk further if needed
    every = max(1, len(as_registered) // SEARCH_FRAMES)
    centroid = as_registered.positions.mean(axis=0)
    cloud = controller.platform.potential_trajectories(CENTRE_TRAJECTORIES, 50, seed=0)
    towards = cloud.reshape(-1, 3).mean(axis=0) - centroid
    best = None
    for lam in SHIFTS:
        shift = lam * towards
        lo, hi = 0.0, 1.0
        if reach(adjusted(transform, hi, centroid, shift), every).unreachable == 0:
            lo = hi
        else:
            if reach(adjusted(transform, 2.0 ** -STEPS, centroid, shift), every).unreachable:
                continue
            lo = 2.0 ** -STEPS
            for _ in range(STEPS):
                mid = 0.5 * (lo + hi)
                if reach(adjusted(transform, mid, centroid, shift), every).unreachable == 0:
                    lo = mid
                else:
                    hi = mid
        if best is None or lo > best[0] + 1e-12:
            best = (lo, shift)
        if lo == 1.0:
            break
    if best is None:
        raise UnreachableError(f"the path does not fit {controller.platform.name}'s workspace "
                               f"even shrunk {2 ** STEPS} times at its centre")
    alpha, shift = best
    for _ in range(STEPS):
        sim = adjusted(transform, alpha, centroid, shift)
        after = reach(sim)
        if after.unreachable == 0:
            return sim, IKFit(alpha, np.asarray(shift, dtype=float), centroid, sim, before, after)
        alpha *= 1.0 - 2.0 ** -STEPS * 4
    raise UnreachableError(f"the path does not fit {controller.platform.name}'s workspace: "
                           f"{after.unreachable} of {after.frames} points stay out of reach")
