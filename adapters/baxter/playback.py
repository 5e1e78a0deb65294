"""Baxter's joint trajectory CSV: what ``joint_recorder.py`` writes and the
``joint_trajectory_file_playback.py`` / ``joint_position_file_playback.py``
scripts of ``baxter_examples`` read (shared/reference/baxter.md section 4).

One header line, then one row per sample with 17 columns::

    time,left_s0,...,left_w2,left_gripper,right_s0,...,right_w2,right_gripper

``time`` is seconds from the start of the file, printed with ``%f`` (6
decimals) as the recorder does; joint angles in radians (written with
Python's shortest round-trip repr); grippers in percent, 0 closed to 100
open. stx moves the right arm; the left arm holds one pose (by default
``move_to_neutral``'s) and both grippers hold one value (by default 100.0,
open, which is also what the playback script needs when there is no gripper).

Bounds the reader (and the writer) hold a file to: at least 2 samples; time
finite, from 0 s, increasing, and at most :data:`MAX_TIME` (one day; the
recorder would write 8.6 million rows for it, so a later time is a broken
cell, not a recording); grippers within [0, 100] percent (what
``Gripper.position()`` reports and the writer accepts). The playback script
sends the left-arm columns to the real left arm, so they must keep within
the left arm's limits, which are the right arm's (the URDF gives both arms
the same ranges in joint coordinates, shared/reference/baxter.md section 1;
the 45 degree mount mirrors the arms' frames, not their joint ranges):
positions, and the speed between consecutive rows, with ``stx verify``'s
relative tolerance.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from stx.core.atomic import write_text_atomic
from stx.core.errors import InputError, LimitError
from stx.core.jsonfile import describe
from stx.core.trajectory import JointTrajectory
from stx.core.verification import check_writable

from .platform import JOINT_NAMES, LOWER, NEUTRAL, UPPER, VELOCITY

ARM_JOINTS = JOINT_NAMES
COLUMNS = ("time",) + tuple(f"left_{j}" for j in ARM_JOINTS) + ("left_gripper",) \
    + tuple(f"right_{j}" for j in ARM_JOINTS) + ("right_gripper",)
HEADER = ",".join(COLUMNS)
TIME_DECIMALS = 6  # %f
MAX_TIME = 86400.0  # s, one day: the latest time a playback file may hold
#: A joint cell beyond this (rad) is no angle at all (a stray exponent): refused at its line,
#: where margins and speeds computed from it would overflow.
MAX_ANGLE = 1000.0
MIN_SAMPLES = 2     # a trajectory is at least a start and an end
REL_TOL = 1e-6      # of a joint's range or speed limit, as stx.core.verification's


def right_arm_names(platform) -> tuple:
    """File names (``right_s0``...) of the platform's joints, in its order."""
    return tuple(f"right_{j}" for j in platform.joint_names)


def arm_trajectory(trajectory: JointTrajectory, platform) -> JointTrajectory:
    """``trajectory`` with the platform's joint names and order.

    Accepts the platform's names (``s0``...) or the files' (``right_s0``...),
    in any order; anything else is an InputError.
    """
    bare = tuple(n[len("right_"):] if n.startswith("right_") else n
                 for n in trajectory.joint_names)
    if sorted(bare) != sorted(platform.joint_names):
        raise InputError(f"trajectory joints {list(trajectory.joint_names)} are not "
                         f"{platform.name}'s right arm {list(platform.joint_names)}")
    return trajectory.replace(joint_names=bare).reordered(platform.joint_names)


def check_extent(t, what: str) -> None:
    """InputError unless time stamps ``t`` (s) are at least MIN_SAMPLES over at most
    MAX_TIME: the bounds the readers hold ``what`` (a file about to be written) to."""
    if len(t) < MIN_SAMPLES:
        raise InputError(f"{what} needs at least {MIN_SAMPLES} samples, got {len(t)}")
    if t[-1] - t[0] > MAX_TIME:
        raise InputError(f"{what} lasts at most {MAX_TIME:g} s (one day), this trajectory "
                         f"{t[-1] - t[0]:.6g} s")


def _pose(values, name: str, platform) -> np.ndarray:
    q = np.asarray(values, dtype=float)
    if q.shape != (platform.dof,) or not np.isfinite(q).all():
        raise InputError(f"{name} must be {platform.dof} finite joint angles (rad)")
    platform.limits.check_positions(q, what=name)  # Baxter's arms have the same limits
    return q


def _gripper(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number in [0, 100], got {value!r}") from None
    if not 0.0 <= v <= 100.0:
        raise InputError(f"{name} must be in [0, 100] percent, got {v!r}")
    return v


def format_playback(trajectory: JointTrajectory, platform, left=NEUTRAL,
                    left_gripper: float = 100.0, right_gripper: float = 100.0) -> str:
    """The CSV text for ``trajectory`` (the right arm, radians, seconds).

    Time is written from 0 (the first sample) with 6 decimals. Raises
    LimitError when the trajectory, as written, breaks the limits, and
    InputError for samples closer than the 1 microsecond the time column resolves.
    """
    traj = arm_trajectory(trajectory, platform)
    check_extent(traj.t, "a playback file")
    left_q = _pose(left, "left arm pose", platform)
    grips = (_gripper(left_gripper, "left gripper"), _gripper(right_gripper, "right gripper"))
    t = np.round(traj.t - traj.t[0], TIME_DECIMALS)
    if (np.diff(t) <= 0).any():
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(f"samples {i - 1} and {i} are closer than the CSV's 1 us time resolution")
    check_writable(JointTrajectory(t, traj.positions, traj.joint_names), platform,
                   "to write the playback file")
    left_cells = ",".join(repr(float(v)) for v in left_q)
    out = io.StringIO()
    out.write(HEADER + "\n")
    for ti, row in zip(t, traj.positions):
        right = ",".join(repr(float(v)) for v in row)
        out.write(f"{ti:.{TIME_DECIMALS}f},{left_cells},{grips[0]!r},{right},{grips[1]!r}\n")
    return out.getvalue()


def write_playback(trajectory: JointTrajectory, destination, platform, **options) -> Path:
    """Write the playback CSV atomically; returns its path. Options as :func:`format_playback`."""
    return write_text_atomic(destination, format_playback(trajectory, platform, **options),
                             newline="\n")


class PlaybackFile:
    """A parsed playback CSV: time (n,), every column by name (n,), line numbers."""

    def __init__(self, t, columns: dict, source: str, lines=None):
        self.t = t
        self.columns = columns
        self.source = source
        self.lines = list(range(2, 2 + len(t))) if lines is None else list(lines)

    def right_arm(self, platform) -> JointTrajectory:
        q = np.column_stack([self.columns[n] for n in right_arm_names(platform)])
        return JointTrajectory(self.t, q, platform.joint_names)

    def notes(self) -> dict:
        left = [float(self.columns[f"left_{j}"][0]) for j in ARM_JOINTS]
        return {"format": "baxter-csv", "samples": int(self.t.size),
                "rate": float(1 / np.median(np.diff(self.t))) if self.t.size > 1 else None,
                "left_start": left,
                "left_moves": bool(any(np.ptp(self.columns[f"left_{j}"]) > 0 for j in ARM_JOINTS)),
                "grippers": {g: [float(self.columns[g].min()), float(self.columns[g].max())]
                             for g in ("left_gripper", "right_gripper")}}


def header_columns(first_line: str) -> list:
    return [c.strip() for c in first_line.strip().lstrip("\ufeff").split(",")]


def looks_like_playback(first_line: str) -> bool:
    """True when a header line has ``time`` and every right-arm column."""
    cols = set(header_columns(first_line))
    return "time" in cols and all(f"right_{j}" in cols for j in ARM_JOINTS)


def _row_values(cells, names, index, path, number) -> list:
    """The cells of ``index`` as finite floats, the time within [0, MAX_TIME], the
    grippers within [0, 100] % and the left arm within its limits; InputError or
    LimitError naming the line."""
    values = []
    for k in index:
        try:
            values.append(float(cells[k]))
        except ValueError:
            raise InputError(f"{names[k]}: {describe(cells[k].strip())} is not a number",
                             source=path, line=number) from None
        if not math.isfinite(values[-1]):
            raise InputError(f"{names[k]}: {values[-1]} is not a finite number",
                             source=path, line=number)
        if abs(values[-1]) > MAX_ANGLE and names[k].startswith("right_") \
                and names[k] != "right_gripper":
            raise InputError(f"{names[k]}: {values[-1]:.6g} is no joint angle (more than "
                             f"{MAX_ANGLE:g} rad)", source=path, line=number)
    if not 0.0 <= values[0] <= MAX_TIME:
        raise InputError(f"time {values[0]:.6g} s is not within [0, {MAX_TIME:g}] s (a playback "
                         "file runs from 0 s for at most a day)", source=path, line=number)
    for name in ("left_gripper", "right_gripper"):
        g = values[COLUMNS.index(name)]
        if not 0.0 <= g <= 100.0:
            raise InputError(f"{name} {g:.6g} % is not within [0, 100] percent (0 closed, "
                             "100 open)", source=path, line=number)
    for j, (name, lo, hi) in enumerate(zip(ARM_JOINTS, LOWER, UPPER)):
        q, slack = values[1 + j], REL_TOL * (hi - lo)
        if not lo - slack <= q <= hi + slack:
            raise LimitError(f"{path}:{number}: left_{name} {q:.6g} rad is outside the left "
                             f"arm's limits [{lo:.6g}, {hi:.6g}] rad (the playback script "
                             "sends the left arm too)")
    return values


def _check_left_speed(t, left, lines, path) -> None:
    """LimitError naming the line where the left arm first moves faster than its limits."""
    speed = np.abs(np.diff(left, axis=0)) / np.diff(t)[:, None]
    over = speed > np.asarray(VELOCITY) * (1 + REL_TOL)
    if over.any():
        i, j = (int(v) for v in np.argwhere(over)[0])
        raise LimitError(f"{path}:{lines[i + 1]}: left_{ARM_JOINTS[j]} moves at "
                         f"{speed[i, j]:.6g} rad/s since the previous row, beyond the left arm's "
                         f"{VELOCITY[j]:g} rad/s (the playback script sends the left arm too)")


def parse_playback(path) -> PlaybackFile:
    """Read a playback CSV (the bounds are in the module's docstring).

    InputError (file and line) for a missing column, a short row, a
    non-numeric or non-finite cell, a time outside [0, MAX_TIME] or not
    increasing, a gripper outside [0, 100] %, fewer than 2 rows; LimitError
    (file and line) for a left-arm position or speed beyond the left arm's limits.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a text file ({exc.reason})", source=path) from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError("the file is empty (no header line)", source=path, line=1)
    names = header_columns(lines[0])
    missing = [c for c in COLUMNS if c not in names]
    if missing:
        raise InputError(f"missing column{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(missing)} (a Baxter playback file has 17: time, left_s0..left_w2, "
                         "left_gripper, right_s0..right_w2, right_gripper)",
                         source=path, line=1)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"column {dup[0]!r} appears twice", source=path, line=1)
    index = [names.index(c) for c in COLUMNS]
    rows, numbers, prev = [], [], -math.inf
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(names):
            raise InputError(f"{len(cells)} values, expected {len(names)} (one per column)",
                             source=path, line=number)
        values = _row_values(cells, names, index, path, number)
        if values[0] <= prev:
            raise InputError(f"time {values[0]:.6f} s does not increase (previous row "
                             f"{prev:.6f} s)", source=path, line=number)
        prev = values[0]
        rows.append(values)
        numbers.append(number)
    if not rows:
        raise InputError("no data rows after the header", source=path, line=2)
    if len(rows) < MIN_SAMPLES:
        raise InputError(f"a trajectory needs at least {MIN_SAMPLES} samples, this file has "
                         f"{len(rows)} data row", source=path, line=numbers[0])
    data = np.array(rows)
    _check_left_speed(data[:, 0], data[:, 1:1 + len(ARM_JOINTS)], numbers, path)
    return PlaybackFile(data[:, 0], {c: data[:, k] for k, c in enumerate(COLUMNS) if k},
                        str(path), numbers)


def read_playback(path, platform) -> JointTrajectory:
    """The right arm's trajectory (rad, s from the file's time column) of a playback CSV."""
    return parse_playback(path).right_arm(platform)
