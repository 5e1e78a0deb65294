"""The HP3JC's standard motions ("sweep", "reach", "raise"), for registration.

The shared meaning of the names is in :mod:`stx.core.registration.motions`.
The HP3JC's "straight arm" is the one whose U angle puts the wrist centre
farthest from the L axis, with R = B = T = 0, so that the tool continues
the forearm; its "shoulder" is the L axis on the S axis; ahead is +x of the
base frame (S = 0), left is +y (positive S).
"""

from __future__ import annotations

import numpy as np

from stx.core.registration.motions import (HALF_SPAN, REACH_START, SAMPLES, maximise, root,
                                           solve_positions, trajectory)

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
    u_straight = maximise(wrist_distance, lower[U], upper[U])

    def height(l_angle):
        q = np.zeros(6)
        q[L], q[U] = l_angle, u_straight
        return robot.tool_positions(q)[2] - shoulder[2]

    # between the arm pointing up (L = 0) and past horizontal (L = 145 deg)
    l_flat = root(height, np.radians(10.0), upper[L], "horizontal straight-arm L angle")
    return shoulder, u_straight, l_flat


def standard_motions(robot) -> dict:
    """``{"sweep", "reach", "raise"}`` of the HP3JC ``robot``, JointTrajectory each."""
    shoulder, u_straight, l_flat = _straight(robot)
    span = np.linspace(-HALF_SPAN, HALF_SPAN, SAMPLES)
    names = robot.joint_names

    sweep = np.zeros((SAMPLES, 6))
    sweep[:, S] = span  # from the right (-y) to the left (+y)
    sweep[:, L], sweep[:, U] = l_flat, u_straight

    raise_ = np.zeros((SAMPLES, 6))
    raise_[:, L] = l_flat - span  # L tilts the arm forward and down: decreasing L raises it
    raise_[:, U] = u_straight

    straight = np.zeros(6)
    straight[L], straight[U] = l_flat, u_straight
    end = robot.tool_positions(straight)
    ahead = np.array([end[0] - shoulder[0], end[1] - shoulder[1], 0.0])
    distance = np.linalg.norm(ahead)
    ahead /= distance
    fractions = np.linspace(REACH_START, 1.0, SAMPLES)
    targets = end - np.outer((1.0 - fractions) * distance, ahead)
    # solved from the straight end backwards; the first guess (U lowered)
    # picks the branch with the elbow above the tool (the other leaves L's range)
    bent = straight.copy()
    bent[U] -= np.radians(10.0)
    reach = solve_positions(robot, targets[::-1], bent, joints=(L, U))[::-1]

    return {"sweep": trajectory(sweep, names), "reach": trajectory(reach, names),
            "raise": trajectory(raise_, names)}
