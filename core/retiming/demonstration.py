"""Retime a joint path that comes from a demonstration (IK of a recorded motion).

Two things differ from retiming a handful of planned waypoints: there is one
waypoint per frame (thinned first, :mod:`.thin`), and the frames carry the
demonstration's timing, which the motion follows where the limits allow
(``times`` of :func:`.retimer.retime`): a slow demonstration is not sped up
to the robot's limits, a fast one is slowed down and the time scale says by
how much.
"""

from __future__ import annotations

from ..errors import ValidationError
from ..trajectory import JointTrajectory
from .result import Retimed
from .scaled import retime_scaled
from .thin import thin_waypoints

#: Joint-space tolerance (rad) of the thinning: dropped frames lie at most
#: this far from the path through the kept ones.
WAYPOINT_TOLERANCE = 1e-3


def retime_demonstration(trajectory: JointTrajectory, limits, *, tolerance=WAYPOINT_TOLERANCE,
                         pace: bool = True, progress=None, speed_scale: float = 1.0,
                         slowed_beyond: float | None = None) -> tuple[Retimed, dict]:
    """``(Retimed, notes)`` for the frames of ``trajectory`` within ``limits``.

    Parameters
    ----------
    trajectory : JointTrajectory
        The frames (n, dof), radians, at their time stamps (s).
    limits : JointLimits
        Of the same joints, in any order: the result has the limits' order.
    tolerance : float
        Thinning tolerance, radians (see :func:`.thin.thin_waypoints`).
    pace : bool
        Follow the frames' timing where the limits allow (default); False
        moves as fast as the limits allow.
    speed_scale, slowed_beyond : within ``limits.scaled(speed_scale)``, see
        :func:`.scaled.retime_scaled`.

    ``notes``: ``waypoints`` (kept), ``thinning_tolerance`` (rad),
    ``time_scale`` (the motion's duration over the frames').
    """
    if not isinstance(trajectory, JointTrajectory):
        raise ValidationError(f"retime_demonstration needs a JointTrajectory (times, positions "
                              f"and joint names), got {type(trajectory).__name__}")
    if tuple(trajectory.joint_names) != tuple(limits.joint_names):
        # the limits are matched to the columns by name, never by position
        trajectory = trajectory.reordered(limits.joint_names, "the limits' joints")
    q, t = trajectory.positions, trajectory.t
    keep = thin_waypoints(q, tolerance, limits.lower, limits.upper)
    retimed = retime_scaled(q[keep], limits, speed_scale, times=t[keep] if pace else None,
                            progress=progress, slowed_beyond=slowed_beyond)
    span = float(t[-1] - t[0])
    notes = {"waypoints": int(len(keep)), "thinning_tolerance": float(tolerance),
             "time_scale": retimed.duration / span if span > 0 else float("inf")}
    return retimed, notes
