"""The ``human`` platform: a right arm from an ASF skeleton (CMU or stx's generic adult).

Frame: origin at the start of ``rclavicle``, axes of the ASF global rest
frame (y up, x toward the subject's left, z forward), root and spine held at
rest, so body sway and walking do not enter the arm's motion. The end
effector is the end point of ``rhand``, oriented as the hand's axes
G_rhand C_rhand. Joints are the arm's nine ASF dofs, radians, in ASF order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from stx.core.errors import InputError
from stx.core.limits import JointLimits
from stx.core.platform import ChainPlatform

from .arm import ARM_BONES, JOINT_NAMES, JOINT_SOURCES, arm_chain
from .asf import AsfSkeleton, parse_asf
from .generic import GENERIC_SOURCE, generic_skeleton

# stx's choice of human speed limits (the ASF has none), per joint in JOINT_NAMES
# order: an envelope of fast voluntary arm motion (punching, reaching, waving);
# peak elbow extension in punches is around 15-20 rad/s and shoulder rotation
# around 10-15 rad/s. Ballistic throws exceed them (the pitch in 124_01), which
# is fine: recorded data are never clamped or refused for exceeding limits.
VELOCITY = (3.0, 3.0, 15.0, 15.0, 15.0, 20.0, 20.0, 20.0, 20.0)       # rad/s
ACCELERATION = (50.0, 50.0, 300.0, 300.0, 300.0, 400.0, 400.0, 400.0, 400.0)  # rad/s^2
JERK = (2000.0,) * 2 + (15000.0,) * 3 + (20000.0,) * 4                  # rad/s^3
UNLIMITED = np.pi  # an ASF limit of +-inf (or none) becomes +-pi rad

_HOME_CACHE: dict = {}


def load_skeleton(asf) -> AsfSkeleton:
    """An ASF given as None (the built-in generic adult), a path, or an AsfSkeleton."""
    if asf is None:
        return generic_skeleton()
    if isinstance(asf, AsfSkeleton):
        return asf
    path = Path(asf)
    if not path.is_file():
        raise InputError("no such ASF file", source=path)
    return parse_asf(path)


def _limits(skeleton: AsfSkeleton) -> JointLimits:
    lower, upper = [], []
    for bone, dof in JOINT_SOURCES:
        b = skeleton.bones[bone]
        lo, hi = b.limits[b.dofs.index(dof)]
        lower.append(max(lo, -UNLIMITED) if np.isfinite(lo) else -UNLIMITED)
        upper.append(min(hi, UNLIMITED) if np.isfinite(hi) else UNLIMITED)
        if not lower[-1] < upper[-1]:
            raise InputError(f"bone {bone!r}: limits of {dof} give an empty range",
                             source=skeleton.source, line=b.line)
    return JointLimits(JOINT_NAMES, lower, upper, VELOCITY, ACCELERATION, JERK)


class HumanArm(ChainPlatform):
    """The right arm of a human skeleton.

    Parameters
    ----------
    asf : str or path-like or AsfSkeleton, optional
        The subject's ASF (CMU: ``13.asf``); None uses stx's built-in generic
        adult (see :mod:`stx.adapters.human.generic`).

    Attributes
    ----------
    skeleton : AsfSkeleton
    segment_lengths : dict
        ``upper_arm`` (rhumerus), ``forearm`` (rradius + rwrist) and ``hand``
        (rhand), metres: what Kinect skeletons are normalized to.
    shoulder_rest : ndarray, shape (3,)
        The shoulder (end of rclavicle) at rest, metres, platform frame.
    """

    name = "human"
    aliases = ()
    joint_names = JOINT_NAMES
    description = ("Human right arm from an ASF skeleton (CMU mocap, Kinect v1), 9 dofs, "
                   "frame at the clavicle")
    controller_rate = 120.0  # CMU's capture rate
    programmable = False     # a person runs no programs

    def __init__(self, asf=None):
        skeleton = load_skeleton(asf)
        chain = arm_chain(skeleton)
        limits = _limits(skeleton)
        # the built-in skeleton however given (a reader passes it parsed) is no file's
        source = None if asf is None or skeleton.source == GENERIC_SOURCE else skeleton.source
        self.skeleton = skeleton
        bones = skeleton.bones
        self.segment_lengths = {
            "upper_arm": bones["rhumerus"].length,
            "forearm": bones["rradius"].length + bones["rwrist"].length,
            "hand": bones["rhand"].length,
        }
        self.shoulder_rest = np.array(bones["rclavicle"].offset)
        self.raise_plane_azimuth = None
        super().__init__(chain, limits, {"asf": source})
        self.home = self._hanging_home()
        self._motions = None

    def definition(self) -> dict:
        """What keys this arm's dictionaries and registrations in a store: its chain and
        limits, which the ASF's bones make, and not the ASF's path. The same ASF named
        from another folder, or a copy of it, is the same arm and finds the same cache."""
        return {**super().definition(), "parameters": {}}

    @property
    def skeleton_name(self) -> str:
        return GENERIC_SOURCE if self.parameters["asf"] is None else self.skeleton.source

    def _hanging_home(self) -> np.ndarray:
        from stx.core.validation import frozen

        from .motions import hanging_home

        key = self.definition_hash()
        if key not in _HOME_CACHE:
            _HOME_CACHE[key] = hanging_home(self)
        return frozen(_HOME_CACHE[key])

    def standard_motions(self):
        """``sweep``, ``reach`` and ``raise`` (see :mod:`stx.adapters.human.motions`)."""
        from .motions import standard_motions

        if self._motions is None:
            self._motions = standard_motions(self)
        return dict(self._motions)

    def landmark_positions(self, q) -> dict:
        """Shoulder, elbow and wrist of joint vectors ``q`` (..., 9): dict of (..., 3), metres.

        Shoulder = end of rclavicle, elbow = end of rhumerus, wrist = end of
        rwrist (CMU's rwrist bone is the distal forearm; its end is where the
        hand's dofs act, the point a Kinect reports as WRIST).
        """
        return self.landmarks_of(self.fk_all(q))

    def landmarks_of(self, frames) -> dict:
        """Shoulder, elbow and wrist (see :meth:`landmark_positions`) from frames
        (..., dof + 1, 4, 4) that :meth:`fk_all` computed: dict of (..., 3), metres."""
        names = self.joint_names
        return {"shoulder": frames[..., names.index("rhumerus_rx"), :3, 3],
                "elbow": frames[..., names.index("rradius_rx"), :3, 3],
                "wrist": frames[..., names.index("rhand_rx"), :3, 3]}


__all__ = ["ARM_BONES", "HumanArm", "load_skeleton"]
