"""Baxter's standard motions ("sweep", "reach", "raise"), for registration.

The shared meaning of the names is in :mod:`stx.core.registration.motions`.
Baxter's right arm is straight with e0 = e1 = w0 = w1 = w2 = 0; its
"shoulder" is the s1 joint; ahead is +x of the base frame, reached at
s0 = pi/4 (the arm mount is turned -45 degrees); left is +y (positive s0).
Positive s1 lowers the arm.
"""

from __future__ import annotations

import numpy as np

from stx.core.registration import motions as shared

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

    return shoulder, shared.root(height, -0.6, 0.6, "horizontal straight-arm s1 angle")


def standard_motions(arm) -> dict:
    """``{"sweep", "reach", "raise"}`` of the Baxter right arm ``arm``, JointTrajectory each."""
    shoulder, s1_flat = _straight(arm)
    phase = shared.progress()
    straight = np.zeros(7)
    straight[S0], straight[S1] = AHEAD_S0, s1_flat

    sweep = np.tile(straight, (len(phase), 1))
    sweep[:, S0] = AHEAD_S0 + shared.SWEEP_FROM + (shared.SWEEP_TO - shared.SWEEP_FROM) * phase

    raise_ = np.tile(straight, (len(phase), 1))
    raise_[:, S1] = s1_flat - (shared.RAISE_FROM + (shared.RAISE_TO - shared.RAISE_FROM) * phase)

    targets = shared.reach_targets(shoulder, arm.tool_positions(straight), phase)
    # solved from the straight end backwards; e1 only bends one way, and
    # Baxter's link offsets make the tool's farthest point one with the
    # elbow bent (about 20 degrees), which is where the reach ends
    bent = straight.copy()
    bent[E1] = 0.2
    reach = shared.solve_positions(arm, targets[::-1], bent, joints=(S1, E1))[::-1]

    names = arm.joint_names
    return {"sweep": shared.trajectory(sweep, names), "reach": shared.trajectory(reach, names),
            "raise": shared.trajectory(raise_, names)}
