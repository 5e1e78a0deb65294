"""A joint trajectory as JSON shaped like ROS ``trajectory_msgs/JointTrajectory``.

The message's fields, as ``rospy_message_converter`` or ``rosbridge`` spell
them, so a few lines of Python on the robot's side turn the file into a
``FollowJointTrajectory`` goal::

    {"header": {"seq": 0, "stamp": {"secs": 0, "nsecs": 0}, "frame_id": "base"},
     "joint_names": [...],
     "points": [{"positions": [...], "velocities": [...], "accelerations": [...],
                 "effort": [], "time_from_start": {"secs": 0, "nsecs": 10000000}}, ...]}

Units as in ROS: radians, rad/s, rad/s^2; ``time_from_start`` is seconds
plus nanoseconds from the first point (0). Velocities and accelerations are
the trajectory's own (a retimed trajectory has them); when it has none they
are estimated by central differences (``numpy.gradient``).

A file holds at least :data:`MIN_POINTS` points, ``time_from_start``
increasing and at most :data:`MAX_TIME` (one day).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .atomic import write_text_atomic
from .errors import InputError
from .jsonfile import describe, kind, read_json
from .trajectory import JointTrajectory

NANO = 1_000_000_000
MAX_TIME = 86400.0  # s, one day
MIN_POINTS = 2      # a trajectory is at least a start and an end


def _duration(seconds: float) -> dict:
    ns = int(round(seconds * NANO))
    return {"secs": ns // NANO, "nsecs": ns % NANO}


def to_message(trajectory: JointTrajectory, file_names, frame_id: str = "base",
               check=None) -> dict:
    """The JointTrajectory message (a dict) of ``trajectory``, whose columns are the
    joints ``file_names`` (the names written). ``check(as_written)``, when given, is
    called with the trajectory at the time stamps as written (nanoseconds) and raises
    what it refuses (limits). InputError for fewer than MIN_POINTS samples, more than
    MAX_TIME, or two samples closer than a nanosecond."""
    t = trajectory.t - trajectory.t[0]
    if len(t) < MIN_POINTS:
        raise InputError(f"a trajectory JSON needs at least {MIN_POINTS} samples, got {len(t)}")
    if t[-1] > MAX_TIME:
        raise InputError(f"a trajectory JSON lasts at most {MAX_TIME:g} s (one day), this "
                         f"trajectory {t[-1]:.6g} s")
    stamps = [_duration(v) for v in t]
    as_written = np.array([s["secs"] + s["nsecs"] / NANO for s in stamps])
    if (np.diff(as_written) <= 0).any():
        raise InputError("two samples are closer than a nanosecond")
    if check is not None:
        check(JointTrajectory(as_written, trajectory.positions, trajectory.joint_names,
                              trajectory.velocities))
    vel = trajectory.velocities
    if vel is None:
        vel = np.gradient(trajectory.positions, t, axis=0)
    acc = trajectory.accelerations
    if acc is None:
        acc = np.gradient(vel, t, axis=0)
    points = [{"positions": [float(v) for v in q], "velocities": [float(v) for v in qd],
               "accelerations": [float(v) for v in qdd], "effort": [], "time_from_start": s}
              for q, qd, qdd, s in zip(trajectory.positions, vel, acc, stamps)]
    return {"header": {"seq": 0, "stamp": {"secs": 0, "nsecs": 0}, "frame_id": frame_id},
            "joint_names": list(file_names), "points": points}


def write_ros_json(trajectory: JointTrajectory, destination, file_names, indent=None,
                   check=None) -> Path:
    """Write :func:`to_message` of ``trajectory`` to ``destination`` atomically; its path."""
    text = json.dumps(to_message(trajectory, file_names, check=check), indent=indent) + "\n"
    return write_text_atomic(destination, text, newline="\n")


def _numbers(values, what: str, count: int, source, frame: int) -> list:
    if not isinstance(values, list) or len(values) != count:
        raise InputError(f"{what} must be a list of {count} numbers", source=source, frame=frame)
    out = []
    for v in values:
        try:
            x = float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
        except OverflowError:  # an integer beyond float's range
            x = None
        if x is None or not np.isfinite(x):
            raise InputError(f"{what} has {describe(v)}, not a finite number", source=source,
                             frame=frame)
        out.append(x)
    return out


def _seconds(stamp, source, frame: int) -> float:
    if not isinstance(stamp, dict) or not {"secs", "nsecs"} <= set(stamp):
        raise InputError("time_from_start must be {secs, nsecs}", source=source, frame=frame)
    secs, nsecs = stamp["secs"], stamp["nsecs"]
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in (secs, nsecs)) \
            or not 0 <= secs <= MAX_TIME or not 0 <= nsecs < NANO:
        raise InputError(f"time_from_start {{secs: {describe(secs)}, nsecs: {describe(nsecs)}}} "
                         f"is not whole secs in [0, {MAX_TIME:g}] (a day) and nsecs in [0, 1e9)",
                         source=source, frame=frame)
    seconds = secs + nsecs / NANO
    if seconds > MAX_TIME:
        raise InputError(f"time_from_start {seconds:.9f} s is beyond {MAX_TIME:g} s (a day)",
                         source=source, frame=frame)
    return seconds


def load_message(path) -> dict:
    """The JSON object in ``path``, with ``joint_names`` and ``points``; InputError naming
    the file for anything else (see :func:`stx.core.jsonfile.read_json`)."""
    msg = read_json(path)
    if not isinstance(msg, dict):
        raise InputError(f"expected a JSON object (ROS JointTrajectory) with joint_names and "
                         f"points, got {kind(msg)}", source=path)
    if "joint_names" not in msg or "points" not in msg:
        raise InputError("not a JointTrajectory: needs joint_names and points", source=path)
    return msg


def read_ros_json(path, file_names, joint_names=None, arm: str | None = None) -> JointTrajectory:
    """The trajectory in a JSON file :func:`write_ros_json` writes (or ROS tools dump in
    the same shape), columns in the order of ``file_names`` (the joints' names in the
    file, which may list them in any order), called ``joint_names`` (default the same).
    ``arm`` names the joints in errors. Frames are points, numbered from 0 in errors."""
    path = Path(path)
    want = tuple(file_names)
    msg = load_message(path)
    names = msg["joint_names"]
    if not isinstance(names, list) or sorted(map(str, names)) != sorted(want):
        raise InputError(f"joint_names {describe(names, 200)} are not "
                         f"{arm or 'the joints'} {list(want)}", source=path)
    order = [names.index(n) for n in want]
    points = msg["points"]
    if not isinstance(points, list) or not points:
        raise InputError(f"points must be a non-empty list, got {describe(points)}", source=path)
    t, q, qd, qdd = [], [], [], []
    dof = len(want)
    for i, point in enumerate(points):
        if not isinstance(point, dict) or "positions" not in point:
            raise InputError("point has no positions", source=path, frame=i)
        t.append(_seconds(point.get("time_from_start"), path, i))
        if i and t[-1] <= t[-2]:
            raise InputError(f"time_from_start {t[-1]:.9f} s does not increase "
                             f"(previous {t[-2]:.9f} s)", source=path, frame=i)
        q.append(_numbers(point["positions"], "positions", dof, path, i))
        for key, store in (("velocities", qd), ("accelerations", qdd)):
            values = point.get(key, [])
            store.append(None if values == [] else _numbers(values, key, dof, path, i))

    if len(t) < MIN_POINTS:
        raise InputError(f"a trajectory needs at least {MIN_POINTS} points, this file has "
                         f"{len(t)}", source=path)

    def arr(rows):
        return None if any(r is None for r in rows) else np.array(rows)[:, order]

    return JointTrajectory(np.array(t), np.array(q)[:, order], tuple(joint_names or want),
                           arr(qd), arr(qdd))
