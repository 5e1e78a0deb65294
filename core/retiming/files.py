"""Files of ``stx retime``: joint waypoints in, sampled trajectory out, limit overrides.

Waypoint CSV: a header naming the robot's joints (any order), then one row
per waypoint in radians. Trajectory CSV: ``t`` (seconds) and the joint
names, one row per sample. Limits JSON: ``{joint: {"velocity": ..,
"acceleration": .., "jerk": ..}}``, any subset, SI units.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_writer
from ..errors import InputError

LIMIT_KEYS = ("velocity", "acceleration", "jerk")


def read_waypoints_csv(path, joint_names) -> np.ndarray:
    """Waypoints (n, dof) in the order of ``joint_names`` from a CSV file, radians.

    Raises InputError naming the file and line for a missing or unknown
    column, a row of the wrong length, or a value that is not a finite number.
    """
    path = Path(path)
    names = tuple(joint_names)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not a text file", source=path) from None
    rows = [(i + 1, row) for i, row in enumerate(csv.reader(text.splitlines()))
            if row and not row[0].lstrip().startswith("#") and any(c.strip() for c in row)]
    if not rows:
        raise InputError("empty file: expected a header of joint names", source=path)
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    unknown = [h for h in header if h not in names]
    if unknown or len(set(header)) != len(header) or set(header) != set(names):
        missing = [n for n in names if n not in header]
        what = []
        if unknown:
            what.append(f"unknown column(s) {unknown}")
        if missing:
            what.append(f"missing joint(s) {missing}")
        if len(set(header)) != len(header):
            what.append("repeated columns")
        raise InputError(f"header must name the joints {list(names)}: " + ", ".join(what),
                         source=path, line=header_line)
    order = [header.index(n) for n in names]
    values = []
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise InputError(f"{len(row)} values, expected {len(header)}", source=path, line=line)
        try:
            numbers = [float(c) for c in row]
        except ValueError as exc:
            raise InputError(f"not a number: {exc}", source=path, line=line) from None
        bad = [header[k] for k, x in enumerate(numbers) if not math.isfinite(x)]
        if bad:
            raise InputError(f"joint {bad[0]!r} is {row[header.index(bad[0])].strip()} "
                             f"(not a finite number)", source=path, line=line)
        values.append([numbers[k] for k in order])
    if len(values) < 2:
        raise InputError(f"retiming needs at least two waypoints, got {len(values)}", source=path)
    return np.array(values, dtype=float)


def waypoint_lines(path) -> list:
    """1-based line number of each waypoint row of a waypoint CSV (for error messages)."""
    text = Path(path).read_text(encoding="utf-8-sig")
    lines = [i + 1 for i, row in enumerate(csv.reader(text.splitlines()))
             if row and not row[0].lstrip().startswith("#") and any(c.strip() for c in row)]
    return lines[1:]


def read_limit_overrides(path, joint_names) -> dict:
    """``{joint: {"velocity"|"acceleration"|"jerk": value}}`` from a JSON file, validated."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", source=path, line=exc.lineno) from None
    if not isinstance(data, dict):
        raise InputError("expected an object mapping joint names to limits", source=path)
    out = {}
    for joint, spec in data.items():
        if joint not in joint_names:
            raise InputError(f"no joint {joint!r}; joints are {list(joint_names)}", source=path)
        if not isinstance(spec, dict):
            raise InputError(f"limits of joint {joint!r} must be an object", source=path)
        for key, value in spec.items():
            if key not in LIMIT_KEYS:
                raise InputError(f"joint {joint!r}: unknown limit {key!r} "
                                 f"(use {', '.join(LIMIT_KEYS)})", source=path)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value) or value <= 0:
                raise InputError(f"joint {joint!r}: {key} must be a positive number, "
                                 f"got {value!r}", source=path)
        out[joint] = {k: float(v) for k, v in spec.items()}
    return out


def write_trajectory_csv(path, trajectory) -> Path:
    """Write ``t`` and the joint positions of ``trajectory`` (JointTrajectory) atomically."""
    with atomic_writer(path, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(("t",) + tuple(trajectory.joint_names))
        for t, q in zip(trajectory.t.tolist(), trajectory.positions.tolist()):
            writer.writerow([f"{t:.6f}"] + [repr(round(x, 12) + 0.0) for x in q])
    return Path(path)
