"""A platform read from a URDF file: a robot with no code beyond its description.

Subclass :class:`UrdfPlatform` with the registry's class attributes and the
file::

    class MH5(UrdfPlatform):
        name = "mh5"
        description = "Yaskawa Motoman MH5 (from its ROS-Industrial URDF)"
        urdf = "/path/to/mh5.urdf"        # base_link, tip_link: optional
        ahead = (1.0, 0.0, 0.0)           # what the arm calls ahead, for registration

and return it from a plugin's ``stx_platforms`` hook (with a registration pair
in ``stx_registration_pairs`` so that the human reaches it). The chain, the
joint names, position and speed limits are the file's (:func:`~.urdf.read_urdf_arm`,
read when the class is defined). A URDF has no acceleration or jerk limits:
unless the class sets ``acceleration`` and ``jerk`` (rad/s^2, rad/s^3, one value
or one per joint), every joint reaches full speed in :data:`ACCELERATION_TIME`
and full acceleration in :data:`JERK_TIME`, which is stx's choice (Baxter's
figures: 0.375 s and 0.1 s), not the robot maker's. Such a platform has no
controller of its own, so the generic one drives it
(:mod:`stx.adapters.generic.controller`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from .errors import InputError
from .limits import JointLimits
from .platform import ChainPlatform
from .urdf import read_urdf_arm

#: Seconds from rest to full speed, and from zero to full acceleration, when the
#: class gives no acceleration and jerk limits.
ACCELERATION_TIME = 0.375
JERK_TIME = 0.1
#: The tip must sweep farther than this (m) over random joint configurations: an arm
#: whose tip stays put (it lies on every joint axis) has nothing to move a tool with.
LEAST_REACH = 1e-3


def _check_tip_moves(arm) -> None:
    """InputError naming the file when ``arm``'s tip point hardly moves with its joints."""
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (200, len(arm.lower)))
    tips = arm.chain.fk(q)[:, :3, 3]
    spread = float(np.linalg.norm(tips - tips.mean(axis=0), axis=1).max())
    if spread < LEAST_REACH:
        raise InputError(f"tip link {arm.tip_link!r} stays within {spread * 1000:.2g} mm of one "
                         f"point whatever the joints do: no arm to move a tool "
                         f"(choose another tip link)", arm.source)


class UrdfPlatform(ChainPlatform):
    """A :class:`ChainPlatform` whose chain and limits come from the file ``urdf``.

    Class attributes (beyond ``name``, ``description`` and the like):
    ``urdf`` (path), ``base_link`` and ``tip_link`` (None: the file's root and
    its longest chain, see :func:`~.urdf.read_urdf_arm`), ``acceleration`` and
    ``jerk`` (None: from the speed limits, see the module). The instance's
    ``arm`` is the :class:`~.urdf.UrdfArm` read.
    """

    urdf: ClassVar = None
    base_link: ClassVar = None
    tip_link: ClassVar = None
    acceleration: ClassVar = None
    jerk: ClassVar = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.urdf is not None:
            cls._arm = read_urdf_arm(cls.urdf, cls.base_link, cls.tip_link)
            cls.joint_names = cls._arm.chain.joint_names
            _check_tip_moves(cls._arm)

    def __init__(self):
        arm = getattr(type(self), "_arm", None)
        if arm is None:
            raise TypeError(f"{type(self).__name__} names no urdf file")
        self.arm = arm
        velocity = np.asarray(arm.velocity, dtype=float)
        dof = velocity.size
        acceleration = velocity / ACCELERATION_TIME if self.acceleration is None else \
            np.broadcast_to(np.asarray(self.acceleration, dtype=float), (dof,))
        jerk = acceleration / JERK_TIME if self.jerk is None else \
            np.broadcast_to(np.asarray(self.jerk, dtype=float), (dof,))
        limits = JointLimits(arm.chain.joint_names, arm.lower, arm.upper, velocity,
                             acceleration, jerk)
        # no parameters: the class is the model (its chain and limits are the definition)
        super().__init__(arm.chain, limits, {})
