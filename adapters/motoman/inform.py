"""INFORM job writer for the NX100 (issue 6, requirement 5).

Follows ``shared/reference/inform-jbi.md``: a PULSE job per file, ASCII,
CRLF line endings (with a final CRLF)::

    /JOB
    //NAME XFER01
    //POS
    ///NPOS 3,0,0,0,0,0
    ///TOOL 0
    ///POSTYPE PULSE
    ///PULSE
    C00000=0,0,0,0,0,0
    ...
    //INST
    ///DATE 2024/01/15 10:30
    ///ATTR SC,RW
    ///GROUP1 RB1
    NOP
    MOVJ C00000 VJ=10.00 PL=0
    MOVJ C00001 VJ=11.12 PL=3
    ...
    END

Job points. A retimed trajectory is dense (100 Hz); the writer keeps the
fewest samples such that moving between consecutive kept samples linearly
*in time* reproduces every dropped sample within ``tolerance`` radians on
every joint (greedy, error-bounded selection). Because the bound is on
position at each sample's own time stamp, it bounds both the path and its
timing.

Speeds. A MOVJ's VJ is the percentage of the axis speed limits its segment
needs: ``VJ = 100 * max_i |dtheta_i| / (dt * vmax_i)``, with ``dtheta`` from
the pulses actually written, rounded up to 2 decimals and clamped to
0.01..100. ``dt`` is counted from the time the job itself implies for the
previous point, so the rounding never accumulates: the job's implied time
of every point is at most the trajectory's and within one segment's
rounding of it. A segment that would need more than 100 % at its nominal
duration is a LimitError and nothing is written. When VJ = 0.01 is still
too fast (a pause), a ``TIMER T=..`` after the move makes up the time
(several, when the pause is longer than MAX_TIMER seconds).

Splitting. More than ``max_points`` positions are split into part jobs
``<BASE>_<k>`` (zero-padded, the base shortened to keep 8 characters) and a
main job ``<NAME>`` that CALLs them in order. Each part starts with the last
point of the previous one, moved to with PL=0, so that the call boundary is
a defined stop. The main job and its parts are written all-or-nothing
(:func:`stx.core.atomic.write_files_atomic`): on a failure no new file is
left behind and files of the same names that existed before are restored.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np

from stx.core.atomic import write_files_atomic
from stx.core.cell import check_program
from stx.core.errors import InputError, LimitError

NAME_RULE = re.compile(r"^[A-Z][A-Z0-9_]{0,7}$")
MAX_POINTS = 999
APPROACH_VJ = 10.0        # first move, from wherever the robot stands: slow
DEFAULT_PL = 3            # blending between interior points
DEFAULT_TOLERANCE = np.radians(0.05)
MAX_TIMER = 655.35        # the longest TIMER T= the reader accepts (see inform_reader)


def check_job_name(name: str) -> str:
    """The NX100 job-name rules: 1-8 characters of [A-Z0-9_], starting with a letter."""
    if not isinstance(name, str) or not NAME_RULE.match(name):
        raise InputError(f"job name {name!r} is not valid on an NX100: use 1-8 characters "
                         "A-Z, 0-9 or _, starting with a letter")
    return name


def job_folder_and_name(destination, name: str | None = None) -> tuple:
    """``(folder, job name)`` of a destination ``OUT.JBI`` (the name defaults to its stem
    in upper case) or a folder (``name`` required); InputError if the name breaks the rules."""
    destination = Path(destination)
    if destination.suffix.lower() == ".jbi":
        folder, name = destination.parent, name or destination.stem.upper()
    elif name is None:
        raise InputError("give a job name or a destination ending in .JBI", source=destination)
    else:
        folder = destination
    return folder, check_job_name(name)


def select_job_points(t, q, tolerance: float = DEFAULT_TOLERANCE) -> np.ndarray:
    """Indices of the samples kept as job points (first and last always).

    ``t`` (n,) seconds, ``q`` (n, dof) radians. Between two kept samples,
    linear interpolation in time deviates from every dropped sample by at
    most ``tolerance`` radians on every joint.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    n = len(t)
    if n <= 2:
        return np.arange(n)

    def fits(i, j):
        if j <= i + 1:
            return True
        s = (t[i + 1:j] - t[i]) / (t[j] - t[i])
        line = q[i] + s[:, None] * (q[j] - q[i])
        return np.abs(q[i + 1:j] - line).max() <= tolerance

    kept = [0]
    i = 0
    while i < n - 1:
        step = 1
        while i + 2 * step < n and fits(i, i + 2 * step):   # gallop, then bisect
            step *= 2
        lo, hi = i + step, min(i + 2 * step, n - 1)
        hi_fails = i + 2 * step < n     # the gallop stopped because hi does not fit
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if fits(i, mid):
                lo = mid
            else:
                hi, hi_fails = mid, True
        j = lo if hi_fails or not fits(i, hi) else hi
        kept.append(j)
        i = j
    return np.asarray(kept)


def _ceil2(value: float) -> float:
    """Round up to 2 decimals (a hair of tolerance against float noise)."""
    return math.ceil(value * 100.0 - 1e-6) / 100.0


@dataclass(frozen=True)
class Move:
    """One MOVJ: target point index within its job, VJ %, PL (None: omitted), pause after."""

    point: int
    vj: float
    pl: int | None
    timer: float = 0.0


def plan_moves(platform, t, pulses, approach_vj: float = APPROACH_VJ):
    """VJ and pauses for job points ``pulses`` (m, 6) at times ``t`` (m,).

    Returns (vj (m,), timers (m,), implied (m,)): VJ of the move to each point
    (the first is ``approach_vj``), the TIMER after it (0: none), and the
    time the job implies for each point (seconds from the first).
    Raises LimitError for a segment needing more than 100 %.
    """
    angles = platform.pulses_to_angles(pulses)
    vmax = platform.limits.velocity
    names = platform.joint_names
    m = len(t)
    vj = np.empty(m)
    timers = np.zeros(m)
    implied = np.zeros(m)
    vj[0] = approach_vj
    for k in range(1, m):
        need = np.abs(angles[k] - angles[k - 1]) / vmax        # seconds at full speed, per joint
        nominal = t[k] - t[k - 1]
        j = int(np.argmax(need))
        if need[j] > nominal * (1 + 1e-9):
            raise LimitError(f"segment {k} (t = {t[k - 1]:.3f}..{t[k]:.3f} s) needs "
                             f"{100 * need[j] / nominal:.2f} % of joint {names[j]!r}'s speed "
                             f"limit ({vmax[j]:.4g} rad/s); a job needs VJ <= 100")
        available = t[k] - implied[k - 1]
        vj[k] = min(100.0, max(0.01, _ceil2(100.0 * need[j] / available)))
        implied[k] = implied[k - 1] + need[j] * 100.0 / vj[k]
        gap = math.floor((t[k] - implied[k]) * 100.0 + 1e-6) / 100.0
        if gap >= 0.01:
            timers[k] = gap
            implied[k] += gap
    return vj, timers, implied


def _header(name: str, pulses) -> list:
    lines = ["/JOB", f"//NAME {name}", "//POS", f"///NPOS {len(pulses)},0,0,0,0,0"]
    if len(pulses):
        lines += ["///TOOL 0", "///POSTYPE PULSE", "///PULSE"]
        lines += [f"C{i:05d}=" + ",".join(str(int(v)) for v in p) for i, p in enumerate(pulses)]
    return lines


def _inst_header(date: datetime, comment: str | None) -> list:
    lines = ["//INST", f"///DATE {date:%Y/%m/%d %H:%M}"]
    if comment:
        lines.append(f"///COMM {comment}")
    return lines + ["///ATTR SC,RW", "///GROUP1 RB1", "NOP"]


def _timers(seconds: float) -> list:
    """``TIMER`` lines for a pause of ``seconds`` (2 decimals), none longer than MAX_TIMER."""
    hundredths, lines = round(seconds * 100), []
    while hundredths > 0:
        chunk = min(hundredths, round(MAX_TIMER * 100))
        lines.append(f"TIMER T={chunk / 100:.2f}")
        hundredths -= chunk
    return lines


def format_job(name: str, pulses, moves, date: datetime, comment: str | None = None) -> str:
    """The text of one job: CRLF line endings, final CRLF."""
    lines = _header(name, pulses) + _inst_header(date, comment)
    for mv in moves:
        pl = "" if mv.pl is None else f" PL={mv.pl}"
        lines.append(f"MOVJ C{mv.point:05d} VJ={mv.vj:.2f}{pl}")
        lines += _timers(mv.timer)
    lines.append("END")
    return "\r\n".join(lines) + "\r\n"


def format_main(name: str, parts, date: datetime, comment: str | None = None) -> str:
    lines = _header(name, []) + _inst_header(date, comment)
    lines += [f"CALL JOB:{p}" for p in parts] + ["END"]
    return "\r\n".join(lines) + "\r\n"


def part_names(name: str, count: int) -> list:
    """``count`` part-job names for main job ``name``, at most 8 characters, none equal
    to ``name`` or to each other."""
    digits = len(str(count))
    keep = 8 - 1 - digits
    while keep >= 1:
        names = [f"{name[:keep]}_{k:0{digits}d}" for k in range(1, count + 1)]
        if name not in names:
            return names
        keep -= 1
    raise InputError(f"job name {name!r}: no room for {count} part-job suffixes in 8 characters")


def _split(m: int, max_points: int) -> list:
    """Index ranges [start, end] (inclusive) of the parts; each part after the first
    repeats the previous part's last point."""
    if m <= max_points:
        return [(0, m - 1)]
    ranges, start = [], 0
    while start < m - 1:
        end = min(start + max_points - 1, m - 1)
        ranges.append((start, end))
        start = end
    return ranges


def write_jobs(platform, trajectory, destination, name: str | None = None, *,
               max_points: int = MAX_POINTS, tolerance: float = DEFAULT_TOLERANCE,
               pl: int = DEFAULT_PL, approach_vj: float = APPROACH_VJ,
               date: datetime | None = None, comment: str | None = None, cell=None) -> list:
    """Write ``trajectory`` (a JointTrajectory of the HP3JC, radians, seconds) as INFORM jobs.

    ``destination`` is ``OUT.JBI`` (the job name defaults to its stem in upper
    case and the file is written as ``NAME.JBI`` beside it) or a folder
    (``name`` required). Returns the paths written, main job first. Nothing
    is written when a position is outside the joint limits, a segment
    needs more than 100 % speed or, given a :class:`~stx.core.cell.Cell`, the
    joint moves between the job's points take the arm out of it (LimitError).
    """
    folder, name = job_folder_and_name(destination, name)
    if not 2 <= max_points <= 99999:
        raise InputError(f"max_points must be in 2..99999, got {max_points}")
    if not 0 <= pl <= 8:
        raise InputError(f"PL must be in 0..8, got {pl}")
    if not 0.01 <= approach_vj <= 100:
        raise InputError(f"approach VJ must be in 0.01..100, got {approach_vj}")
    if comment is not None and (len(comment) > 32 or not comment.isascii()):
        raise InputError("a job comment is at most 32 ASCII characters")
    if tuple(trajectory.joint_names) != tuple(platform.joint_names):
        raise InputError(f"trajectory joints {list(trajectory.joint_names)} are not "
                         f"{platform.name}'s {list(platform.joint_names)}")
    platform.limits.check_positions(trajectory.positions, what="trajectory sample")
    date = date or datetime.now()
    keep = select_job_points(trajectory.t, trajectory.positions, tolerance)
    t = trajectory.t[keep]
    pulses = platform.angles_to_pulses(trajectory.positions[keep])
    angles = platform.pulses_to_angles(pulses)
    platform.limits.check_positions(angles, tol=1e-6, what="job point")
    check_program(platform, angles, cell, "job point")
    vj, timers, _ = plan_moves(platform, t, pulses, approach_vj)
    ranges = _split(len(t), max_points)
    names = [name] if len(ranges) == 1 else part_names(name, len(ranges))
    texts = {}
    for part, (start, end) in zip(names, ranges):
        moves = []
        for k in range(start, end + 1):
            first, last = k == start, k == len(t) - 1
            # A later part's first move repeats the point the previous part ended on:
            # no time passes there, so its pause (already in the previous part) is not repeated.
            moves.append(Move(k - start, vj[k] if k else approach_vj,
                              0 if first or last else pl, 0.0 if first else timers[k]))
        texts[part] = format_job(part, pulses[start:end + 1], moves, date, comment)
    if len(ranges) > 1:
        texts = {name: format_main(name, names, date, comment), **texts}
    # All files or none: the parts are renamed into place first, the main job that calls them last.
    files = {folder / f"{job}.JBI": text for job, text in reversed(texts.items())}
    return write_files_atomic(files, newline="")[::-1]
