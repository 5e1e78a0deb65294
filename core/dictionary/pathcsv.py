"""Paths as CSV ``t,x,y,z`` (seconds, metres): what ``stx decode`` writes and ``stx encode`` reads.

The header names the columns; extra columns (``elbow_x`` ...) are ignored
when reading. Writing is atomic.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_writer
from ..errors import InputError
from ..path import CartesianPath

COLUMNS = ("t", "x", "y", "z")
#: Largest coordinate (metres) a path may have: a robot cell or a motion-capture room is
#: metres across; far beyond, the coding's arithmetic overflows (1e5 m made the Lasso NaN).
MAX_COORDINATE = 1000.0
#: Largest time stamp magnitude (seconds): a Unix time (1.7e9 s) is still exact to 1e-7 s.
MAX_TIME = 1e10

#: A path file holds at least this many samples (a motion, not a point).
MIN_SAMPLES = 2


def looks_like_path_csv(head: bytes) -> bool:
    """True when ``head`` (a file's first bytes) starts with a ``t,x,y,z`` header."""
    first = head.split(b"\n", 1)[0].strip().lstrip(b"\xef\xbb\xbf").decode("ascii", "replace")
    names = [c.strip().lower() for c in first.split(",")]
    return all(c in names for c in COLUMNS)


def read_path_csv(path, frame: str = "") -> CartesianPath:
    """Read a ``t,x,y,z`` CSV into a CartesianPath in ``frame``; bad lines raise InputError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("is not a text CSV file", source=path) from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError("the file is empty", source=path)
    names = [c.strip().lower() for c in lines[0].split(",")]
    missing = [c for c in COLUMNS if c not in names]
    if missing:
        raise InputError(f"the header lacks column(s) {', '.join(missing)} (need t,x,y,z)",
                         source=path, line=1)
    index = [names.index(c) for c in COLUMNS]
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(names):
            raise InputError(f"has {len(cells)} values, expected {len(names)}", source=path,
                             line=number)
        try:
            values = [float(cells[i]) for i in index]
        except ValueError:
            raise InputError(f"a value is not a number: {line.strip()[:60]!r}", source=path,
                             line=number) from None
        if not all(math.isfinite(v) for v in values):
            raise InputError("a value is NaN or infinite", source=path, line=number)
        if abs(values[0]) > MAX_TIME:
            raise InputError(f"time {values[0]:g} s is beyond +-{MAX_TIME:g} s", source=path,
                             line=number)
        far = max(abs(v) for v in values[1:])
        if far > MAX_COORDINATE:
            raise InputError(f"coordinate {far:g} m is beyond +-{MAX_COORDINATE:g} m, "
                             "implausible for a path in a platform's frame", source=path,
                             line=number)
        if rows and values[0] <= rows[-1][0]:
            raise InputError(f"time {values[0]!r} does not increase", source=path, line=number)
        rows.append(values)
    if len(rows) < MIN_SAMPLES:
        raise InputError(f"the path has {len(rows)} samples; at least {MIN_SAMPLES} are needed",
                         source=path)
    data = np.array(rows)
    return CartesianPath(data[:, 0], data[:, 1:], frame=frame)


def write_path_csv(path_obj: CartesianPath, destination) -> Path:
    """Write ``t,x,y,z`` rows (seconds with 6 decimals, metres with 7) atomically."""
    lines = ["t,x,y,z"]
    lines.extend(f"{t:.6f},{x:.7f},{y:.7f},{z:.7f}"
                 for t, (x, y, z) in zip(path_obj.t, path_obj.positions))
    with atomic_writer(destination, "w", newline="\n") as handle:
        handle.write("\n".join(lines) + "\n")
    return Path(destination)
