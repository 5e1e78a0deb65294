"""How far a program's tool leaves the target path, and the bound that refuses a swing.

A robot that changes posture (an elbow or wrist flip where the IK finds no
continuous branch), or whose joint turns fast between two close frames,
swings its tool off the demonstrated path between two frames: 450 mm on
CMU 14_10 to the HP3JC with the hand's orientation. The tool positions of
the motion are compared with the target path (:class:`PathDistance`) before
the program is written, and again as written; beyond ``max_excursion`` the
program is not written (:func:`check_excursion`).

Units: metres, seconds, radians.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import LimitError

#: The default bound (m). Above what clean transfers show (up to 53 mm, Kinect a09 at
#: 15 Hz with --orientation free, fast joint turns between its sparse frames), below the
#: posture changes' swings (125 mm Kinect a12 with a fixed orientation, 450 mm CMU 14_10).
MAX_EXCURSION = 0.1
#: A joint step between frames at least this large (rad) is named as the likely cause.
POSTURE_STEP = 0.5


class PathDistance:
    """Distance from points to a polyline, the target path: a KD-tree over it densified.

    Parameters
    ----------
    points : array-like, shape (n, 3)
        The target path, metres.
    spacing : float
        The polyline is densified to this spacing; distances are exact to within half of it.
    """

    def __init__(self, points, spacing: float = 2e-4):
        from scipy.spatial import cKDTree

        from stx.core.deviation import densify

        self.tree = cKDTree(densify(np.asarray(points, dtype=float), spacing))

    def __call__(self, points) -> np.ndarray:
        """Metres (m,) from each of ``points`` (m, 3) to the path."""
        return self.tree.query(np.asarray(points, dtype=float))[0]


def largest_step(joints) -> dict | None:
    """The largest joint step between consecutive frames of ``joints`` (a JointTrajectory):
    ``{"value" (rad), "joint", "frame" (the earlier one), "t" (s, the later's)}``; None
    for fewer than 2 frames."""
    step = joints.largest_step()
    return None if step is None else {**step, "frame": step["frame"] - 1}


def posture_change(step: dict | None) -> str:
    """``step`` (:func:`largest_step`) in words where it is a posture change, else ''."""
    if step is None or step["value"] < POSTURE_STEP:
        return ""
    return (f"{step['joint']!r} turns {np.degrees(step['value']):.0f} deg between frames "
            f"{step['frame']} and {step['frame'] + 1}, t = {step['t']:.3f} s of the path")


def check_excursion(away, when, limit: float | None, joints, orientation: str) -> None:
    """LimitError if the tool leaves the path by more than ``limit`` (m; None: no bound).

    ``away`` (m,) are the tool samples' distances to the target path (m), ``when`` (m,)
    their times in the program (s); ``joints`` is the IK's JointTrajectory at the
    target path's frames, whose largest step is named when it is a posture change.
    """
    if limit is None or len(away) == 0:
        return
    farthest = int(np.argmax(away))
    if not away[farthest] > limit:
        return
    cause, hint = posture_change(largest_step(joints)), ""
    if cause:
        cause = f"; the arm changes posture on the way (the largest joint step: {cause})"
    if orientation != "free":
        hint = "; --orientation free lets the arm keep its posture"
    raise LimitError(f"the tool would leave the path by up to {1000 * away[farthest]:.3g} mm "
                     f"(t = {when[farthest]:.2f} s of the program), more than the "
                     f"{1000 * limit:g} mm allowed{cause}; nothing written{hint}, "
                     f"--max-excursion MM allows more")
