"""Acclaim motion files (AMC): per-frame dof values, parsed by bone name.

Grammar (shared/reference/cmu-asf-amc.md section 2): ``#`` comment lines
and ``:KEYWORD`` lines (``:FULLY-SPECIFIED``, ``:DEGREES`` or ``:RADIANS``)
before the first frame; then each frame is a line holding its number,
followed by one ``<bone> v1 v2 ...`` line per moving bone, values in that
bone's ``dof`` order (the root's in ``:root order``). Frame numbers must be
consecutive. The frame rate is not stored.

Values come back in SI: rotations radians, translations and ``l`` metres
(ASF length units times the skeleton's metres per unit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stx.core.errors import InputError

from .asf import ROTATION_DOFS, AsfSkeleton
from .text import decode_text

#: Largest magnitude of a value in the file (degrees or radians, ASF length units).
#: A million degrees is 2,778 turns and a million CMU units 56 km: beyond it a value is
#: no angle or position a capture produces, and unwrapping it would swamp every later
#: frame's angle in rounding.
MAX_VALUE = 1e6


@dataclass(frozen=True, eq=False)
class AmcMotion:
    """The frames of an AMC file.

    Attributes
    ----------
    source : str
    frames : int
        Number of frames n.
    first_frame : int
        Number of the first frame in the file (CMU: 1).
    dofs : dict of str to tuple
        Each moving bone's dofs (``"root"`` included), value column order.
    values : dict of str to ndarray, shape (n, len(dofs))
        Radians for rotations, metres for translations and ``l``.
    lines : dict of str to ndarray of int, shape (n,)
        File line of each bone's values per frame (0 where a partially
        specified file left the bone out), for messages about frames.
    degrees : bool
        Whether the file stored degrees.
    asf_hint : str
        The ``#!OML:ASF`` path in the header, if any.
    """

    source: str
    frames: int
    first_frame: int
    dofs: dict
    values: dict
    lines: dict
    degrees: bool
    asf_hint: str = ""

    def frame_line(self, bone: str, index: int) -> int:
        """File line of ``bone`` in frame ``index`` (0-based)."""
        return int(self.lines[bone][index])


def _header(lines, source, default_degrees):
    degrees, fully, hint = default_degrees, False, ""
    for i, raw in enumerate(lines):
        text = raw.strip()
        if not text:
            continue
        if text.startswith("#"):
            if text.startswith("#!OML:ASF"):
                hint = text[len("#!OML:ASF"):].strip()
            continue
        if text.startswith(":"):
            key = text.split()[0].upper()
            if key == ":DEGREES":
                degrees = True
            elif key == ":RADIANS":
                degrees = False
            elif key == ":FULLY-SPECIFIED":
                fully = True
            continue
        return i, degrees, fully, hint
    raise InputError("no frames: the file ends after its header", source=source,
                     line=len(lines))


def _frame_number(token: str, source, line: int) -> int:
    try:
        return int(token)
    except ValueError:
        raise InputError(f"expected a frame number, got {token!r}", source=source,
                         line=line) from None


def _bad_value(rows, row_lines, bone, source):
    """Locate the first non-numeric or non-finite value of ``bone``; raise InputError."""
    for row, line in zip(rows, row_lines):
        for token in row:
            try:
                value = float(token)
            except ValueError:
                raise InputError(f"bone {bone!r}: {token!r} is not a number", source=source,
                                 line=line) from None
            if not math.isfinite(value):
                raise InputError(f"bone {bone!r}: value {token!r} is not finite", source=source,
                                 line=line)
            if abs(value) > MAX_VALUE:
                raise InputError(f"bone {bone!r}: value {token!r} is beyond +-{MAX_VALUE:g} "
                                 f"(no motion-capture angle or position is)", source=source,
                                 line=line)
    raise InputError(f"bone {bone!r}: unreadable values", source=source)


def parse_amc_text(text: str, skeleton: AsfSkeleton, source="<amc>") -> AmcMotion:
    """Parse AMC ``text`` against ``skeleton`` (which bones exist and their dofs)."""
    dofs = {"root": tuple(skeleton.root_order)}
    dofs.update({name: bone.dofs for name, bone in skeleton.bones.items() if bone.dofs})
    lines = text.split("\n")
    start, degrees, fully, hint = _header(lines, source, skeleton.angle_unit == "deg")
    parsed = None
    if fully:
        parsed = _parse_regular(lines, start, dofs)
    if parsed is None:
        parsed = _parse_general(lines, start, dofs, fully, skeleton, source)
    first_frame, n, values, line_table = parsed
    for name, bone_dofs in dofs.items():
        scale = np.array([math.pi / 180 if (d in ROTATION_DOFS and degrees) else
                          (1.0 if d in ROTATION_DOFS else skeleton.metres_per_unit)
                          for d in bone_dofs])
        values[name] = values[name] * scale
    return AmcMotion(str(source), n, first_frame, dofs, values, line_table, degrees, hint)


def _parse_regular(lines, start, dofs):
    """Fast path for the common layout: every frame lists the same bones in the same order,
    no blank lines or comments in between. Returns None when the file is not like that
    (the general parser then finds and names the problem)."""
    end = len(lines)
    while end > start and not lines[end - 1].strip():
        end -= 1
    body = lines[start:end]
    if not body or any("#" in line for line in body[:1]):
        return None
    order = []
    for line in body[1:]:
        parts = line.split()
        if not parts or len(parts) == 1:
            break
        order.append(parts[0])
    if sorted(order) != sorted(dofs):
        return None
    period = len(order) + 1
    if len(body) % period:
        return None
    n = len(body) // period
    try:
        numbers = np.array("\n".join(body[0::period]).split(), dtype=np.int64)
    except (ValueError, OverflowError):
        return None
    if numbers.size != n or (n > 1 and not (np.diff(numbers) == 1).all()):
        return None
    values, line_table = {}, {}
    for j, name in enumerate(order, 1):
        count = len(dofs[name])
        tokens = "\n".join(body[j::period]).split()
        if len(tokens) != n * (count + 1) or tokens[0::count + 1].count(name) != n:
            return None
        del tokens[0::count + 1]
        try:
            arr = np.array(tokens, dtype=float).reshape(n, count)
        except ValueError:
            return None
        if not (np.abs(arr) <= MAX_VALUE).all():  # NaN too: the exact line below
            return None
        values[name] = arr
        line_table[name] = start + 1 + j + period * np.arange(n)
    return int(numbers[0]), n, values, line_table


def _parse_general(lines, start, dofs, fully, skeleton, source):
    """Line-by-line parser: any layout, and the exact line of any problem."""
    counts = {name: len(d) for name, d in dofs.items()}
    rows = {name: [] for name in dofs}
    row_lines = {name: [] for name in dofs}
    row_frames = {name: [] for name in dofs}
    last_frame = dict.fromkeys(dofs, -1)
    frame_index, first_frame, expected = -1, None, None
    frame_line, in_frame = 0, 0
    n_moving = len(dofs)

    def close_frame(next_line):
        if fully and in_frame != n_moving:
            missing = [b for b in dofs if last_frame[b] != frame_index]
            end = "the file ends" if next_line is None else "the next frame starts"
            raise InputError(f"frame {first_frame + frame_index} lacks bone(s) "
                             f"{', '.join(missing)} before {end} (truncated file?)",
                             source=source, line=frame_line)

    for number in range(start, len(lines)):
        raw = lines[number]
        if "#" in raw:
            raw = raw[:raw.index("#")]
        parts = raw.split()
        if not parts:
            continue
        head = parts[0]
        lineno = number + 1
        if len(parts) == 1 and (head.isdigit() or head[0] in "+-"):
            value = _frame_number(head, source, lineno)
            if frame_index >= 0:
                close_frame(lineno)
            if expected is not None and value != expected:
                raise InputError(f"frame number {value} follows frame {expected - 1} "
                                 "(frames must be consecutive)", source=source, line=lineno)
            if first_frame is None:
                first_frame = value
            expected = value + 1
            frame_index += 1
            frame_line, in_frame = lineno, 0
            continue
        count = counts.get(head)
        if count is None:
            if head[0] == ":":
                raise InputError(f"header keyword {head!r} after the first frame", source=source,
                                 line=lineno)
            if frame_index < 0:
                raise InputError(f"expected a frame number, got {head!r}", source=source,
                                 line=lineno)
            if len(parts) == 1:  # a lone word: a mistyped frame number as likely as a bone
                raise InputError(f"{head!r} is neither a frame number (an integer) nor a "
                                 f"moving bone of the skeleton {Path(skeleton.source).name}",
                                 source=source, line=lineno)
            raise InputError(f"bone {head!r} is not a moving bone of the skeleton "
                             f"{Path(skeleton.source).name}", source=source, line=lineno)
        if frame_index < 0:
            raise InputError(f"bone {head!r} appears before the first frame number",
                             source=source, line=lineno)
        if len(parts) != count + 1:
            per = (f" (the :root order of {Path(skeleton.source).name})" if head == "root"
                   else f" (its dofs in {Path(skeleton.source).name})")
            raise InputError(f"bone {head!r} has {len(parts) - 1} values, expected {count}{per}",
                             source=source, line=lineno)
        if last_frame[head] == frame_index:
            raise InputError(f"bone {head!r} appears twice in frame {first_frame + frame_index}",
                             source=source, line=lineno)
        last_frame[head] = frame_index
        in_frame += 1
        rows[head].append(parts[1:])
        row_lines[head].append(lineno)
        row_frames[head].append(frame_index)
    if frame_index < 0:
        raise InputError("no frames: the file has no frame number line", source=source,
                         line=len(lines))
    close_frame(None)
    n = frame_index + 1

    values, line_table = {}, {}
    for name in dofs:
        try:
            arr = np.array(rows[name], dtype=float).reshape(-1, counts[name])
        except ValueError:
            _bad_value(rows[name], row_lines[name], name, source)
        if not (np.abs(arr) <= MAX_VALUE).all():
            _bad_value(rows[name], row_lines[name], name, source)
        idx = np.asarray(row_frames[name], dtype=int)
        full = np.zeros((n, counts[name]))
        where = np.zeros(n, dtype=int)
        if idx.size:
            full[idx] = arr
            where[idx] = row_lines[name]
            if idx.size != n:  # partially specified file: a missing bone keeps its value
                held = np.maximum.accumulate(np.where(where > 0, np.arange(n), 0))
                full = full[held]
                full[: idx[0]] = 0.0
        values[name] = full
        line_table[name] = where
    return first_frame, n, values, line_table


def parse_amc(path, skeleton: AsfSkeleton) -> AmcMotion:
    """Parse the AMC file at ``path`` against ``skeleton``; bad content raises InputError."""
    path = Path(path)
    return parse_amc_text(decode_text(path.read_bytes(), path), skeleton, path)
