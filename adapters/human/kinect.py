"""Kinect v1 skeleton recordings: MSRC-12, MSR Action3D, MSR DailyActivity3D, UTKinect.

Layouts: shared/reference/kinect-skeleton.md section 3. Every parser returns
the 20 joints in the Kinect SDK order (NUI_SKELETON_POSITION_INDEX), metres,
in the sensor's skeleton space (right-handed, y up, +z from the sensor toward
the user). Which arm is the subject's right is decided later from the data
(kinect_arm), since Action3D's labels are mirrored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from stx.core.errors import InputError

SDK_JOINTS = ("HIP_CENTER", "SPINE", "SHOULDER_CENTER", "HEAD", "SHOULDER_LEFT", "ELBOW_LEFT",
              "WRIST_LEFT", "HAND_LEFT", "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT",
              "HAND_RIGHT", "HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT", "HIP_RIGHT",
              "KNEE_RIGHT", "ANKLE_RIGHT", "FOOT_RIGHT")
JOINT = {name: k for k, name in enumerate(SDK_JOINTS)}
# Action3D order (third-party loaders; the data fit it): R/L as labelled in that order.
ACTION3D_JOINTS = ("SHOULDER_RIGHT", "SHOULDER_LEFT", "SHOULDER_CENTER", "SPINE", "HIP_RIGHT",
                   "HIP_LEFT", "HIP_CENTER", "ELBOW_RIGHT", "ELBOW_LEFT", "WRIST_RIGHT",
                   "WRIST_LEFT", "HAND_RIGHT", "HAND_LEFT", "KNEE_RIGHT", "KNEE_LEFT",
                   "ANKLE_RIGHT", "ANKLE_LEFT", "FOOT_RIGHT", "FOOT_LEFT", "HEAD")
SDK_FROM_ACTION3D = tuple(ACTION3D_JOINTS.index(name) for name in SDK_JOINTS)
N_JOINTS = 20
PLAUSIBLE_DEPTH_M = (0.3, 8.0)  # Kinect v1 range is about 0.4-4 m
#: A coordinate beyond this (metres) is no position a Kinect reports; a tracking glitch
#: within it is repaired later (cleaning), one beyond it would overflow the statistics.
MAX_COORDINATE_M = 100.0


@dataclass(frozen=True, eq=False)
class KinectSkeletons:
    """Skeleton frames read from a file.

    joints : (n, 20, 3) metres, SDK order, sensor frame; NaN rows for frames
        without a skeleton.
    t : (n,) seconds from the first frame, or None when the file has only
        frame order (then the frame rate decides).
    lines : (n,) file line where each frame starts.
    frame_numbers : (n,) frame counts from the first frame when the file
        numbers its frames with gaps (UTKinect), else None.
    """

    source: str
    format: str
    joints: np.ndarray
    t: np.ndarray | None
    lines: np.ndarray
    notes: dict = field(default_factory=dict)
    frame_numbers: np.ndarray | None = None


def _numbers(parts, source, line, expected=None, what="line"):
    if expected is not None and len(parts) != expected:
        raise InputError(f"{what} has {len(parts)} values, expected {expected}", source=source,
                         line=line)
    try:
        values = [float(p) for p in parts]
    except ValueError:
        bad = next(p for p in parts if not _is_float(p))
        raise InputError(f"{bad!r} is not a number", source=source, line=line) from None
    if not all(math.isfinite(v) for v in values):
        raise InputError("value is NaN or infinite", source=source, line=line)
    return values


def _is_float(token) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _rows(text):
    """(line number, tokens) of the non-blank lines."""
    return [(k, line.split()) for k, line in enumerate(text.split("\n"), 1) if line.strip()]


def _check_plausible(joints, lines, source):
    """InputError unless each frame's median depth is within PLAUSIBLE_DEPTH_M and every
    coordinate within MAX_COORDINATE_M (naming the frame's line)."""
    z = joints[..., 2]
    present = ~np.isnan(z).all(axis=1)
    if not present.any():
        raise InputError("no frame holds a skeleton", source=source)
    median = np.full(len(z), np.nan)
    with np.errstate(over="ignore"):  # the middle two of huge depths: inf, refused below
        median[present] = np.median(z[present], axis=1)
    lo, hi = PLAUSIBLE_DEPTH_M
    bad = present & ~((median > lo) & (median < hi))
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"joint depths around {median[k]:.4g} are not metres in front of a "
                         "Kinect (screen-coordinate file?)", source=source, line=int(lines[k]))
    with np.errstate(invalid="ignore"):
        far = np.abs(joints) > MAX_COORDINATE_M  # NaN (no skeleton) is not far
    if far.any():
        k, j, c = (int(v) for v in np.argwhere(far)[0])
        raise InputError(f"{SDK_JOINTS[j]} {'xyz'[c]} = {joints[k, j, c]:.6g} m is no position "
                         f"a Kinect reports (beyond +-{MAX_COORDINATE_M:g} m)", source=source,
                         line=int(lines[k]))


def _absent(values: np.ndarray) -> bool:
    with np.errstate(over="ignore"):  # a huge value is present (and refused later)
        return float(np.abs(values).sum()) <= 1e-10


def parse_msrc12(text: str, source) -> KinectSkeletons:
    """MSRC-12 ``.csv``: per line a microsecond time stamp then 20 x (x y z w)."""
    rows = _rows(text)
    if not rows:
        raise InputError("the file is empty", source=source)
    joints, stamps, lines = [], [], []
    for line, parts in rows:
        values = _numbers(parts, source, line, 1 + 4 * N_JOINTS, "MSRC-12 frame")
        xyz = np.array(values[1:]).reshape(N_JOINTS, 4)[:, :3]
        joints.append(np.full((N_JOINTS, 3), np.nan) if _absent(xyz) else xyz)
        stamps.append(values[0])
        lines.append(line)
    stamps = np.array(stamps)
    steps = np.diff(stamps)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise InputError(f"time stamp {stamps[k]:.0f} us does not follow {stamps[k - 1]:.0f} us",
                         source=source, line=lines[k])
    out = KinectSkeletons(str(source), "msrc12", np.array(joints), (stamps - stamps[0]) * 1e-6,
                          np.array(lines))
    _check_plausible(out.joints, out.lines, source)
    return out


def parse_action3d(text: str, source) -> KinectSkeletons:
    """MSR Action3D ``*_skeleton3D.txt``: 20 lines of ``x y z c`` per frame, Action3D order."""
    rows = _rows(text)
    if not rows:
        raise InputError("the file is empty", source=source)
    values = [_numbers(parts, source, line, 4, "joint line") for line, parts in rows]
    if len(values) % N_JOINTS:
        raise InputError(f"{len(values)} joint lines are not whole frames of {N_JOINTS} "
                         "(truncated file?)", source=source, line=rows[-1][0])
    frames = np.array(values).reshape(-1, N_JOINTS, 4)[:, :, :3]
    joints = frames[:, SDK_FROM_ACTION3D]
    lines = np.array([rows[k * N_JOINTS][0] for k in range(len(frames))])
    with np.errstate(over="ignore"):
        absent = np.abs(joints).sum(axis=(1, 2)) <= 1e-10
    joints[absent] = np.nan
    out = KinectSkeletons(str(source), "msr-action3d", joints, None, lines)
    _check_plausible(out.joints, out.lines, source)
    return out


def parse_daily_activity(text: str, source) -> KinectSkeletons:
    """MSR DailyActivity3D ``*_skeleton.txt``: ``nFrames 20``, then per frame a row count R
    and R rows of 4 numbers, two per joint (world x y z c, screen u v depth c)."""
    rows = _rows(text)
    if not rows:
        raise InputError("the file is empty", source=source)
    line, parts = rows[0]
    header = _numbers(parts, source, line, 2, "header (nFrames nJoints)")
    n_frames, n_joints = int(header[0]), int(header[1])
    if header[0] != n_frames or n_frames < 1 or n_joints != N_JOINTS:
        raise InputError(f"header must be 'nFrames {N_JOINTS}', got {' '.join(parts)!r}",
                         source=source, line=line)
    joints, lines, k = [], [], 1
    for frame in range(n_frames):
        if k >= len(rows):
            raise InputError(f"the file ends after {frame} of {n_frames} frames (truncated file?)",
                             source=source, line=rows[-1][0])
        line, parts = rows[k]
        (count,) = _numbers(parts, source, line, 1, "row count")
        if count != int(count) or count < 0 or int(count) % (2 * N_JOINTS):
            raise InputError(f"row count {parts[0]!r} is not a multiple of {2 * N_JOINTS}",
                             source=source, line=line)
        count = int(count)
        block = rows[k + 1:k + 1 + count]
        if len(block) < count:
            raise InputError(f"frame {frame + 1} has {len(block)} of its {count} rows "
                             "(truncated file?)", source=source, line=rows[-1][0])
        values = [_numbers(p, source, ln, 4, "joint row") for ln, p in block[:2 * N_JOINTS]]
        world = np.array(values[0::2])[:, :3] if values else np.full((N_JOINTS, 3), np.nan)
        joints.append(world)
        lines.append(line)
        k += 1 + count
    if k < len(rows):
        raise InputError(f"data after the {n_frames} frames the header announces", source=source,
                         line=rows[k][0])
    out = KinectSkeletons(str(source), "msr-daily3d", np.array(joints), None, np.array(lines))
    _check_plausible(out.joints, out.lines, source)
    return out


def parse_utkinect(text: str, source) -> KinectSkeletons:
    """UTKinect-Action3D ``joints_sXX_eYY.txt``: a frame id then 20 x (x y z) per line.

    Frame ids have gaps and some repeat; the first row of a repeated id is kept.
    The ids become ``frame_numbers`` (the frame rate turns them into seconds).
    """
    rows = _rows(text)
    if not rows:
        raise InputError("the file is empty", source=source)
    joints, ids, lines, repeats = [], [], [], 0
    for line, parts in rows:
        values = _numbers(parts, source, line, 1 + 3 * N_JOINTS, "UTKinect frame")
        frame_id = values[0]
        if frame_id != int(frame_id):
            raise InputError(f"frame id {parts[0]!r} is not an integer", source=source, line=line)
        if ids and frame_id <= ids[-1]:
            if frame_id == ids[-1]:
                repeats += 1
                continue
            raise InputError(f"frame id {int(frame_id)} comes after {int(ids[-1])}",
                             source=source, line=line)
        xyz = np.array(values[1:]).reshape(N_JOINTS, 3)
        joints.append(np.full((N_JOINTS, 3), np.nan) if _absent(xyz) else xyz)
        ids.append(frame_id)
        lines.append(line)
    ids = np.array(ids)
    out = KinectSkeletons(str(source), "utkinect", np.array(joints), None, np.array(lines),
                          {"repeated_ids_dropped": repeats}, frame_numbers=ids - ids[0])
    _check_plausible(out.joints, out.lines, source)
    return out


PARSERS = {"msrc12": parse_msrc12, "msr-action3d": parse_action3d,
           "msr-daily3d": parse_daily_activity, "utkinect": parse_utkinect}
