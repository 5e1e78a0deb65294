"""The HP3JC's standard motions ("sweep", "reach", "raise"), for registration.

The shared meaning of the names is in :mod:`stx.core.registration.motions`.
The HP3JC's "straight arm" is the one whose U angle puts the wrist centre
farthest from the L axis, with R = B = T = 0, so that the tool continues
the forearm; its "shoulder" is the L axis on the S axis; ahead is +x of the
base frame (S = 0), left is +y (positive S). Positive L tilts the arm
forward and down.
"""

from __future__ import annotations

import numpy as np

from stx.core.registration import motions as shared

S, L, U = 0, 1, 2


def _straight(robot):
    """(shoulder point (3,), U angle of the straight arm, L angle making it horizontal)."""
    lower, upper = robot.limits.lower, robot.limits.upper
    shoulder = robot.fk_all(np.zeros(6))[1, :3, 3]

    def wrist_distance(u):
        q = np.zeros(6)
        q[U] = u
        return np.linalg.norm(robot.fk_all(q)[4, :3, 3] - shoulder)

    # the distance has one maximum on U's range (the arm's other straight
    # pose, folded back, is the minimum)
    u_straight = shared.maximise(wrist_distance, lower[U], upper[U])

    def height(l_angle):
        q = np.zeros(6)
        q[L], q[U] = l_angle, u_straight
        return robot.tool_positions(q)[2] - shoulder[2]

    # between the arm pointing up (L = 0) and past horizontal (L = 145 deg)
    l_flat = shared.root(height, np.radians(10.0), upper[L], "horizontal straight-arm L angle")
    return shoulder, u_straight, l_flat


def standard_motions(robot) -> dict:
    """``{"sweep", "reach", "raise"}`` of the HP3JC ``robot``, JointTrajectory each."""
    shoulder, u_straight, l_flat = _straight(robot)
    phase = shared.progress()
    straight = np.zeros(6)
    straight[L], straight[U] = l_flat, u_straight

    sweep = np.tile(straight, (len(phase), 1))
    sweep[:, S] = shared.SWEEP_FROM + (shared.SWEEP_TO - shared.SWEEP_FROM) * phase

    raise_ = np.tile(straight, (len(phase), 1))
    raise_[:, L] = l_flat - (shared.RAISE_FROM + (shared.RAISE_TO - shared.RAISE_FROM) * phase)

    targets = shared.reach_targets(shoulder, robot.tool_positions(straight), phase)
    # solved from the straight end backwards; the first guess (U lowered)
    # picks the branch with the elbow above the tool (the other leaves L's range)
    bent = straight.copy()
    bent[U] -= np.radians(10.0)
    reach = shared.solve_positions(robot, targets[::-1], bent, joints=(L, U))[::-1]

    names = robot.joint_names
    return {"sweep": shared.trajectory(sweep, names), "reach": shared.trajectory(reach, names),
            "raise": shared.trajectory(raise_, names)}
