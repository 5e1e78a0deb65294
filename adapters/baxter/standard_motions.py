"""Baxter's standard motions ("sweep", "reach", "raise"), for registration.

The shared meaning of the names is in :mod:`stx.core.registration.motions`.
Baxter's right arm is straight with e0 = e1 = w0 = w1 = w2 = 0; its
"shoulder" is the s1 joint; ahead is +x of the base frame, reached at
s0 = pi/4 (the arm mount is turned -45 degrees); left is +y (positive s0).
Positive s1 lowers the arm.
"""

from __future__ import annotations

import numpy as np

from stx.core.registration.motions import (HALF_SPAN, REACH_START, SAMPLES, root,
                                           solve_positions, trajectory)

S0, S1, E1 = 0, 1, 3
AHEAD_S0 = np.pi / 4


def _straight(arm):
    """(shoulder point (3,), s1 angle that makes the straight arm horizontal)."""
    q = np.zeros(7)
    q[S0] = AHEAD_S0
    shoulder = arm.fk_all(q)[1, :3, 3]

    def height(s1):
        q[S1] = s1
        return arm.tool_positions(q)[2] - shoulder[2]

    s1_flat = root(height, -0.6, 0.6, "horizontal straight-arm s1 angle")
    return shoulder, s1_flat


def standard_motions(arm) -> dict:
    """``{"sweep", "reach", "raise"}`` of the Baxter right arm ``arm``, JointTrajectory each."""
    shoulder, s1_flat = _straight(arm)
    span = np.linspace(-HALF_SPAN, HALF_SPAN, SAMPLES)
    names = arm.joint_names

    sweep = np.zeros((SAMPLES, 7))
    sweep[:, S0] = AHEAD_S0 + span  # from the right (-y) to the left (+y)
    sweep[:, S1] = s1_flat

    raise_ = np.zeros((SAMPLES, 7))
    raise_[:, S0] = AHEAD_S0
    raise_[:, S1] = s1_flat - span  # decreasing s1 raises the arm

    straight = np.zeros(7)
    straight[S0], straight[S1] = AHEAD_S0, s1_flat
    end = arm.tool_positions(straight)
    ahead = np.array([end[0] - shoulder[0], end[1] - shoulder[1], 0.0])
    distance = np.linalg.norm(ahead)
    ahead /= distance
    fractions = np.linspace(REACH_START, 1.0, SAMPLES)
    targets = end - np.outer((1.0 - fractions) * distance, ahead)
    # solved from the straight end backwards; e1 only bends one way
    bent = straight.copy()
    bent[E1] = 0.2
    reach = solve_positions(arm, targets[::-1], bent, joints=(S1, E1))[::-1]

    return {"sweep": trajectory(sweep, names), "reach": trajectory(reach, names),
            "raise": trajectory(raise_, names)}
