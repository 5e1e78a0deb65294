"""Retiming within joint limits: jerk-limited, on the path, close to time-optimal.

``retime(waypoints, limits)`` turns joint waypoints (n, dof; radians) into a
motion that starts and ends at rest, moves along the C2 cubic spline through
the waypoints, never exceeds a joint's position, velocity, acceleration or
jerk limit (checked at 1 kHz before it is returned) and takes little longer
than the time-optimal motion under the velocity and acceleration limits alone.
Ruckig (community version, offline) makes it jerk-limited.
``retime_scaled(waypoints, limits, speed_scale)`` does the same within the
limits scaled by (f, f^2, f^3), a long motion at the cost of the full-speed one.
"""

from ..errors import InputError, LimitError
from .path import WaypointPath
from .result import Retimed
from .retimer import retime
from .scaled import retime_scaled

__all__ = ["InputError", "LimitError", "Retimed", "WaypointPath", "retime", "retime_scaled"]
