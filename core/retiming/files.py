"""Files of ``stx retime``: joint waypoints in, sampled trajectory out, limit overrides.

Waypoint CSV: a header naming the robot's joints (any order), then one row
per waypoint in radians. Trajectory CSV: ``t`` (seconds) and the joint
names, one row per sample (``t`` first when a joint is called ``t``, as the
HP3JC's T is). Limits JSON: ``{joint: {"velocity": .., "acceleration": ..,
"jerk": ..}}``, any subset, SI units, each within
:data:`stx.core.limits.PLAUSIBLE` (velocity 0.01..100 rad/s, acceleration
0.01..1e4 rad/s^2, jerk 0.01..1e6 rad/s^3; the module says why).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_writer
from ..errors import InputError
from ..jsonfile import describe, kind, read_json
from ..limits import UNITS, is_plausible, plausible_range
from ..trajectory import JointTrajectory

LIMIT_KEYS = ("velocity", "acceleration", "jerk")


def read_trajectory_csv(path, joint_names):
    """``(JointTrajectory, lines)`` from a trajectory CSV (what :func:`write_trajectory_csv`
    writes: ``t`` in seconds, then the joints in radians, any column order, but ``t``
    first when a joint is called ``t`` too); ``lines``
    (n,) are the 1-based lines of the samples, for reports. InputError naming the file
    and line as :func:`read_columns` does, and for time stamps that do not increase."""
    # a joint may be called t too (the HP3JC's T axis): then the time must come first
    first = "t" if "t" in joint_names else None
    values, lines = read_columns(path, ("t",) + tuple(joint_names), first=first)
    if len(values) < 2:
        raise InputError(f"a trajectory needs at least two samples, got {len(values)}",
                         source=path)
    t = values[:, 0]
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise InputError(f"t = {t[i]:.6f} s does not increase (previous {t[i - 1]:.6f} s)",
                         source=path, line=lines[i])
    return JointTrajectory(t, values[:, 1:], tuple(joint_names)), lines


def read_columns(path, names, what: str = "columns", first: str | None = None):
    """``(values (n, k), lines (n,))``: the CSV's rows in the order of the columns
    ``names`` (k), and each row's 1-based line; ``what`` names the columns in errors.

    The header must name exactly those columns (any order); InputError naming
    the file and line for a missing, unknown or repeated column, a row of the
    wrong length, or a value that is not a finite number. ``first``, when
    given, is ``names[0]`` and must head the first column; one of the other
    columns may then have the same name (the time ``t`` and the HP3JC's joint ``t``).
    """
    path = Path(path)
    names = tuple(names)
    rows = _rows(path)
    if not rows:
        raise InputError(f"empty file: expected a header of {what} {', '.join(names)}",
                         source=path)
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    lead = 0
    if first is not None:
        if header[0] != first:
            raise InputError(f"the first column must be {first!r} (a joint is called "
                             f"{first!r} too), got {header[0]!r}", source=path, line=header_line)
        lead = 1
    rest, expected = header[lead:], names[lead:]
    unknown = [h for h in rest if h not in expected]
    if unknown or len(set(rest)) != len(rest) or set(rest) != set(expected):
        missing = [n for n in expected if n not in rest]
        wrong = []
        if unknown:
            wrong.append(f"unknown column(s) {unknown}")
        if missing:
            wrong.append(f"missing {what} {missing}")
        if len(set(rest)) != len(rest):
            wrong.append("repeated columns")
        raise InputError(f"header must name the {what} {list(names)}: " + ", ".join(wrong),
                         source=path, line=header_line)
    order = list(range(lead)) + [lead + rest.index(n) for n in expected]
    values, lines = [], []
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise InputError(f"{len(row)} values, expected {len(header)}", source=path, line=line)
        try:
            numbers = [float(c) for c in row]
        except ValueError:
            bad = next(c for c in row if not _is_float(c))
            raise InputError(f"not a number: {describe(bad.strip())}", source=path,
                             line=line) from None
        bad = [k for k, x in enumerate(numbers) if not math.isfinite(x)]
        if bad:
            raise InputError(f"{what[:-1]} {header[bad[0]]!r} is {row[bad[0]].strip()} "
                             f"(not a finite number)", source=path, line=line)
        values.append([numbers[k] for k in order])
        lines.append(line)
    return np.array(values, dtype=float).reshape(len(values), len(names)), lines


def _is_float(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _rows(path) -> list:
    """``(line, cells)`` of the CSV's rows that are not blank or ``#`` comments.

    InputError naming the file for bytes that are not UTF-8, and the line
    for what the csv module refuses (a field over its 128 KiB limit, a NUL).
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not a text file", source=path) from None
    reader = csv.reader(text.splitlines())
    rows = []
    try:
        for row in reader:
            if row and not row[0].lstrip().startswith("#") and any(c.strip() for c in row):
                rows.append((reader.line_num, row))
    except csv.Error as exc:
        raise InputError(f"not a CSV row: {exc}", source=path, line=reader.line_num) from None
    return rows


def read_limit_overrides(path, joint_names) -> dict:
    """``{joint: {"velocity"|"acceleration"|"jerk": value}}`` from a JSON file, validated:
    InputError naming the file (and the joint and value) for a file that is not a JSON
    object of such objects, or a value that is not a number within ``PLAUSIBLE``."""
    path = Path(path)
    data = read_json(path)
    if not isinstance(data, dict):
        raise InputError(f"expected an object mapping joint names to limits, got {kind(data)}",
                         source=path)
    out = {}
    for joint, spec in data.items():
        if joint not in joint_names:
            raise InputError(f"no joint {joint!r}; joints are {list(joint_names)}", source=path)
        if not isinstance(spec, dict):
            raise InputError(f"limits of joint {joint!r} must be an object, got {kind(spec)}",
                             source=path)
        out[joint] = {}
        for key, value in spec.items():
            if key not in LIMIT_KEYS:
                raise InputError(f"joint {joint!r}: unknown limit {describe(key)} "
                                 f"(use {', '.join(LIMIT_KEYS)})", source=path)
            out[joint][key] = _limit_value(value, joint, key, path)
    return out


def _limit_value(value, joint: str, key: str, path) -> float:
    """``value`` as a float within ``PLAUSIBLE[key]``, or InputError naming the joint."""
    number = None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:  # an integer beyond float's range
            pass
    if number is None or not math.isfinite(number) or number <= 0:
        raise InputError(f"joint {joint!r}: {key} must be a positive number, "
                         f"got {describe(value)}", source=path)
    if not is_plausible(key, number):
        raise InputError(f"joint {joint!r}: {key} {number:.15g} {UNITS[key]} is outside "
                         f"{plausible_range(key)}, the range stx accepts", source=path)
    return number


def write_trajectory_csv(path, trajectory) -> Path:
    """Write ``t`` and the joint positions of ``trajectory`` (JointTrajectory) atomically."""
    with atomic_writer(path, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(("t",) + tuple(trajectory.joint_names))
        for t, q in zip(trajectory.t.tolist(), trajectory.positions.tolist()):
            writer.writerow([f"{t:.6f}"] + [repr(round(x, 12) + 0.0) for x in q])
    return Path(path)
