"""Reading a CMU (Acclaim) clip into a Recording of the ``human`` platform's right arm.

Pipeline: ASF (given, the subject's beside the clip, or the built-in generic
adult) -> AMC frames -> the arm's 9 angles, unwrapped -> glitches found on the
hand path and repaired -> zero-phase low-pass per bone (unless ``raw``) ->
forward kinematics of the arm with root and spine at rest.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from stx.core.errors import InputError
from stx.core.path import CartesianPath
from stx.core.recording import Recording
from stx.core.trajectory import JointTrajectory

from .amc import parse_amc
from .arm import ARM_BONES, ARM_DOFS, arm_angles
from .asf import parse_asf
from .cleaning import (CUTOFF_HZ, check_filterable, find_glitches, lowpass_bone_angles, repair,
                       unwrap_angles)
from .generic import GENERIC_SOURCE, generic_skeleton

AMC_FPS = 120.0  # CMU's capture rate; AMC files do not store it


def check_fps(fps, default: float, source) -> float:
    """The frame rate to use: ``fps`` or ``default``; positive and finite, Hz."""
    value = default if fps is None else fps
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"frame rate {fps!r} is not a number", source=source) from None
    if not math.isfinite(value) or value <= 0:
        raise InputError(f"frame rate must be a positive number of Hz, got {fps!r}", source=source)
    return value


def subject_asf(clip: Path):
    """The subject's ASF beside a CMU clip (``13.asf`` for ``13_17.amc``), or None."""
    match = re.match(r"(.+?)_\d+$", clip.stem)
    names = [clip.stem] + ([match.group(1)] if match else [])
    try:
        siblings = {p.name.lower(): p for p in clip.parent.iterdir() if p.is_file()}
    except OSError:
        return None
    for name in names:
        found = siblings.get(f"{name.lower()}.asf")
        if found is not None:
            return found
    return None


def _skeleton(path: Path, asf, platform):
    if asf is not None:
        return parse_asf(asf), f"{asf}", "given"
    sibling = subject_asf(path)
    if sibling is not None:
        return parse_asf(sibling), str(sibling), "found beside the clip"
    if platform is not None:
        return platform.skeleton, platform.skeleton.source, "the platform's skeleton"
    return generic_skeleton(), GENERIC_SOURCE, "none found: built-in generic adult arm used"


def filter_arm(q, fps: float, cutoff: float) -> np.ndarray:
    """Low-pass the platform joint vectors (n, 9) bone by bone (see cleaning)."""
    out = np.array(q, dtype=float, copy=True)
    k = 0
    for bone in ARM_BONES:
        width = len(ARM_DOFS[bone])
        out[:, k:k + width] = lowpass_bone_angles(out[:, k:k + width], ARM_DOFS[bone], fps, cutoff)
        k += width
    return out


def arm_recording(platform, q, t, source, notes) -> Recording:
    """A Recording of the arm at joint vectors ``q`` (n, 9) rad and times ``t`` (n,) s."""
    frames = platform.fk_all(q)
    hand = frames[:, -1]
    marks = platform.landmarks_of(frames)
    path = CartesianPath(t, hand[:, :3, 3], hand[:, :3, :3], frame="human", landmarks=marks)
    joints = JointTrajectory(t, q, platform.joint_names)
    notes = {**notes, "platform_parameters": dict(platform.parameters)}
    return Recording("human", path, joints, source=str(source), notes=notes)


def read_amc(path, platform=None, asf=None, fps=None, raw: bool = False, repair_glitches=True,
             cutoff: float | None = None) -> Recording:
    """Read a CMU AMC clip as the right arm's motion.

    Parameters
    ----------
    path : path-like
        The AMC file.
    platform : HumanArm, optional
        Arm model for the path; by default built from the clip's skeleton.
    asf : path-like, optional
        The subject's ASF; by default ``<subject>.asf`` beside the clip, else
        the built-in generic adult (``notes["asf_source"]`` says which).
    fps : float, optional
        Frame rate, Hz (default 120, CMU's capture rate).
    raw : bool
        Skip the low-pass filter (unwrapping and glitch repair still happen).
    repair_glitches : bool
        Find and repair glitches (default True).
    cutoff : float, optional
        Filter cut-off, Hz (default :data:`~stx.adapters.human.cleaning.CUTOFF_HZ`).

    Returns
    -------
    Recording
        platform "human"; path: hand end point and hand frame in the human
        frame (m), landmarks shoulder, elbow, wrist; joints: the 9 arm angles
        (rad); notes: format, fps, frames, duration, first_frame,
        glitches_repaired, glitch_frames (file frame numbers, inclusive
        pairs), filtered, cutoff_hz, asf, asf_source, bones.
    """
    from .platform import HumanArm

    path = Path(path)
    fps_assumed = fps is None
    fps = check_fps(fps, AMC_FPS, path)
    skeleton, asf_name, asf_how = _skeleton(path, asf, platform)
    motion = parse_amc(path, skeleton)
    if platform is None:
        platform = HumanArm(skeleton)
    q = unwrap_angles(arm_angles(motion))
    t = np.arange(motion.frames) / fps
    glitches = find_glitches(platform.tool_positions(q), t) if repair_glitches else []
    q = repair(q, glitches)
    cutoff = CUTOFF_HZ if cutoff is None else float(cutoff)
    if not raw:
        check_filterable(fps, cutoff, path)
        q = filter_arm(q, fps, cutoff)
    notes = {
        "format": "amc", "fps": fps, "frames": motion.frames,
        "duration": float(t[-1]) if len(t) else 0.0, "first_frame": motion.first_frame,
        "glitches_repaired": len(glitches),
        "glitch_frames": [[int(motion.first_frame + a), int(motion.first_frame + b)]
                          for a, b in glitches],
        "filtered": not raw, "cutoff_hz": None if raw else cutoff,
        "asf": asf_name, "asf_source": asf_how, "bones": list(ARM_BONES),
        "fps_assumed": fps_assumed,
    }
    return arm_recording(platform, q, t, path, notes)
