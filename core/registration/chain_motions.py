"""Standard motions of any serial arm, for a platform that brings none of its own.

The motions of :mod:`.motions` ("sweep", "reach", "raise"), built from the
chain alone: the shoulder is the origin of the second joint's frame
(``ChainPlatform.shoulder_joint``; the L axis of an S-L-U arm, s1 of
Baxter's) with every joint at zero (within its limits), "ahead" is the
platform's ``ahead`` direction in its base frame (+x by default, as in ROS),
"up" is +z. The arm's length is the farthest the tool gets from the shoulder
over :data:`LENGTH_SAMPLES` random configurations; the motions keep the tool
at :data:`STRETCH` of it (the straight arm is a singular pose, with no room
for the IK). Each motion's tool points are then solved by the chain IK
(position only, from the home pose, continuous), so the joints stay within
their limits; a motion the arm cannot make is left out.

Such motions are as good as the platform's ``ahead``: a robot whose straight
arm at zero joints points elsewhere should set it, and one with its own
gestures should override ``standard_motions``.
"""

from __future__ import annotations

import numpy as np

from ..errors import StxError
from ..path import CartesianPath
from . import motions as shared

#: Random configurations the arm's length is taken over, and their seed.
LENGTH_SAMPLES, SEED = 20_000, 0
#: The motions' distance from the shoulder, a share of the arm's length.
STRETCH = 0.95


def arm_frame(platform):
    """``(pivot, shoulder, ahead, length)``: the first joint's position and the
    shoulder (3,) m at zero joints, the unit horizontal ``ahead`` (3,) and the
    arm's length (m, :data:`LENGTH_SAMPLES` configurations)."""
    limits = platform.limits
    zero = np.clip(np.zeros(platform.dof), limits.lower, limits.upper)
    frames = platform.fk_all(zero)
    k = int(getattr(platform, "shoulder_joint", 1))
    pivot, shoulder = frames[0, :3, 3], frames[k, :3, 3]
    ahead = np.array(getattr(platform, "ahead", (1.0, 0.0, 0.0)), dtype=float)
    ahead[2] = 0.0
    ahead /= np.linalg.norm(ahead)
    rng = np.random.default_rng(SEED)
    q = rng.uniform(limits.lower, limits.upper, (LENGTH_SAMPLES, platform.dof))
    every = platform.fk_all(q)
    length = float(np.linalg.norm(every[:, -1, :3, 3] - every[:, k, :3, 3], axis=1).max())
    return pivot, shoulder, ahead, length


def motion_targets(platform) -> dict:
    """Tool targets (SAMPLES, 3) m of each standard motion, in the base frame."""
    pivot, shoulder, ahead, length = arm_frame(platform)
    reach = STRETCH * length
    up = np.array([0.0, 0.0, 1.0])
    left = np.cross(up, ahead)
    phase = shared.progress()
    end = shoulder + reach * ahead

    def turned(point, azimuth):  # about the vertical through the first joint
        rel = point - pivot
        a, b = rel @ ahead, rel @ left
        c, s = np.cos(azimuth)[:, None], np.sin(azimuth)[:, None]
        return pivot + (a * c - b * s) * ahead + (a * s + b * c) * left + (rel @ up) * up

    azimuth = shared.SWEEP_FROM + (shared.SWEEP_TO - shared.SWEEP_FROM) * phase
    elevation = shared.RAISE_FROM + (shared.RAISE_TO - shared.RAISE_FROM) * phase
    return {
        "sweep": turned(end, azimuth),
        "reach": shared.reach_targets(shoulder, end, phase),
        "raise": shoulder + reach * (np.cos(elevation)[:, None] * ahead
                                     + np.sin(elevation)[:, None] * up),
    }


def chain_standard_motions(platform) -> dict:
    """``{name: JointTrajectory}`` of the motions the arm can make (see the module)."""
    from ..chain_ik import ChainIK

    ik = ChainIK(platform)
    out = {}
    for name, targets in motion_targets(platform).items():
        t = np.linspace(0.0, shared.DURATION, len(targets))
        try:
            joints, _ = ik.solve(CartesianPath(t, targets, frame=platform.name))
        except StxError:  # out of reach or beyond the limits: not one of this arm's motions
            continue
        out[name] = shared.trajectory(joints.positions, platform.joint_names)
    return out
