"""A Kinect v1 skeleton's right arm, mapped onto the ``human`` platform.

1. Frames without a skeleton inside the recording are interpolated; those
   at its ends are dropped.
2. Handedness from the data: with the sensor at the origin, the subject's
   right is (toward the sensor) x (up, hip centre to shoulder centre); the
   labelled shoulder lying on that side in most frames is the right one.
   MSR Action3D's labels come out swapped (its "left" arm is on the
   subject's right, and is the one raised in a01 "high arm wave"); the
   labels are then exchanged and ``notes["labels_swapped"]`` says so.
3. Time: MSRC-12's microsecond stamps, other formats' frame counts over the
   frame rate (30 Hz by default: Kinect v1's rate; Action3D is sometimes
   quoted at 15 fps, unverified). Irregular stamps are resampled linearly
   onto a uniform grid at the frame rate.
4. Body frame per frame, matching the ASF global frame of the human
   platform: x toward the subject's left (SHOULDER_LEFT - SHOULDER_RIGHT),
   y up (SPINE to SHOULDER_CENTER, made orthogonal to x), z = x cross y
   forward; origin at SHOULDER_CENTER, which stands for the start of the
   clavicle. Sensor tilt, the subject's place and turning drop out.
5. Glitches on the hand path are repaired as for motion capture, then the
   shoulder, elbow, wrist and hand points are low-pass filtered (zero
   phase, ``KINECT_CUTOFF_HZ``).
6. Segment lengths are normalized to the arm model's: the shoulder sits at
   the model's rest shoulder (end of rclavicle), and the elbow, wrist and
   hand follow the filtered directions at the model's upper-arm, forearm
   (rradius + rwrist) and hand lengths.

Kinect v1 gives no hand orientation or forearm roll, so the path has no
orientations and the recording no joint angles.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError
from stx.core.path import CartesianPath
from stx.core.recording import Recording

from .cleaning import find_glitches, lowpass, repair
from .kinect import JOINT, SDK_JOINTS, KinectSkeletons

KINECT_FPS = 30.0
# Kinect v1 joints jitter by about 2 cm frame to frame (MSRC-12: "~2cm
# accuracy"). Winter's residual analysis (as for motion capture, see
# cleaning) on the hand paths of the Kinect files here puts the knee at
# 2.6-4.3 Hz (MSRC-12 2.6-2.7, DailyActivity3D 2.6, Action3D 3.7, UTKinect
# 4.3); 4 Hz keeps the faster gestures (throw, wave) with most of the
# jitter removed.
KINECT_CUTOFF_HZ = 4.0
ARM = ("SHOULDER", "ELBOW", "WRIST", "HAND")
_IRREGULAR = 0.25  # resample when a step differs from the median step by this fraction


def _swap_sides(joints: np.ndarray) -> np.ndarray:
    order = []
    for name in SDK_JOINTS:
        if name.endswith("_LEFT"):
            name = name[:-5] + "_RIGHT"
        elif name.endswith("_RIGHT"):
            name = name[:-6] + "_LEFT"
        order.append(JOINT[name])
    return joints[:, order]


def right_side_is_labelled_right(joints: np.ndarray) -> bool:
    """Whether SHOULDER_RIGHT lies on the subject's right in most frames (see module doc)."""
    centre = joints[:, JOINT["SHOULDER_CENTER"]]
    up = centre - joints[:, JOINT["HIP_CENTER"]]
    toward_sensor = -centre
    right = np.cross(toward_sensor, up)
    side = np.einsum("ij,ij->i", joints[:, JOINT["SHOULDER_RIGHT"]] - joints[:, JOINT["SHOULDER_LEFT"]],
                     right)
    return bool(np.median(side) >= 0)


def _fill_gaps(joints, times):
    """Drop frames without a skeleton at the ends, interpolate those inside."""
    present = ~np.isnan(joints).any(axis=(1, 2))
    first, last = int(np.argmax(present)), len(present) - int(np.argmax(present[::-1])) - 1
    joints, times, present = joints[first:last + 1], times[first:last + 1], present[first:last + 1]
    missing = int((~present).sum())
    if missing:
        flat = joints.reshape(len(joints), -1).copy()
        good = np.flatnonzero(present)
        for k in range(flat.shape[1]):
            flat[~present, k] = np.interp(times[~present], times[good], flat[good, k])
        joints = flat.reshape(joints.shape)
    return joints, times, first, missing


def _uniform(points, times, fps):
    """Points (n, m) at irregular times resampled at ``fps``; (points, times, resampled)."""
    steps = np.diff(times)
    if steps.size == 0:
        return points, times, False
    nominal = 1.0 / fps
    if np.all(np.abs(steps - nominal) <= _IRREGULAR * nominal):
        return points, times, False
    grid = np.arange(times[0], times[-1] + 1e-9, nominal)
    out = np.stack([np.interp(grid, times, points[:, k]) for k in range(points.shape[1])], axis=1)
    return out, grid, True


class DegenerateFrame(Exception):
    """A frame whose shoulders coincide or whose spine is parallel to them (no body frame)."""

    def __init__(self, index: int):
        super().__init__(index)
        self.index = index


def body_frame_points(joints: np.ndarray) -> np.ndarray:
    """Right shoulder, elbow, wrist, hand (n, 4, 3) in the body frame of each frame (metres).

    Raises DegenerateFrame (with the frame index) when a frame has no body frame.
    """
    left, right = joints[:, JOINT["SHOULDER_LEFT"]], joints[:, JOINT["SHOULDER_RIGHT"]]
    centre, spine = joints[:, JOINT["SHOULDER_CENTER"]], joints[:, JOINT["SPINE"]]
    x = left - right
    width = np.linalg.norm(x, axis=1, keepdims=True)
    y = centre - spine
    y -= np.einsum("ij,ij->i", y, x)[:, None] * x / np.maximum(width, 1e-12) ** 2
    height = np.linalg.norm(y, axis=1, keepdims=True)
    degenerate = (width[:, 0] < 1e-6) | (height[:, 0] < 1e-6)
    if degenerate.any():
        raise DegenerateFrame(int(np.argmax(degenerate)))
    x /= width
    y /= height
    z = np.cross(x, y)
    camera2body = np.stack([x, y, z], axis=1)  # rows are the body axes
    arm = joints[:, [JOINT[f"{name}_RIGHT"] for name in ARM]] - centre[:, None]
    return np.einsum("nij,nkj->nki", camera2body, arm)


def normalized_arm(points: np.ndarray, platform, source=None) -> np.ndarray:
    """Shoulder at the model's rest shoulder, segments at the model's lengths: (n, 4, 3)."""
    lengths = platform.segment_lengths
    out = np.empty_like(points)
    out[:, 0] = platform.shoulder_rest
    for k, name in enumerate(("upper_arm", "forearm", "hand"), 1):
        seg = points[:, k] - points[:, k - 1]
        norm = np.linalg.norm(seg, axis=1, keepdims=True)
        if (norm < 1e-9).any():
            raise InputError(f"the {name} has zero length (sample {int(np.argmax(norm < 1e-9))})",
                             source=source)
        out[:, k] = out[:, k - 1] + seg / norm * lengths[name]
    return out


def kinect_recording(skeletons: KinectSkeletons, platform, fps: float, raw: bool = False,
                     repair_glitches: bool = True, cutoff: float | None = None,
                     fps_assumed: bool = True) -> Recording:
    """The right arm of ``skeletons`` as a human-platform Recording (see the module doc)."""
    source = skeletons.source
    joints = np.array(skeletons.joints, dtype=float)
    if skeletons.t is not None:
        times = np.asarray(skeletons.t, dtype=float)
    elif skeletons.frame_numbers is not None:
        times = np.asarray(skeletons.frame_numbers, dtype=float) / fps
    else:
        times = np.arange(len(joints)) / fps
    joints, times, first, missing = _fill_gaps(joints, times)
    if len(joints) < 2:
        raise InputError("fewer than two frames hold a skeleton", source=source)
    swapped = not right_side_is_labelled_right(joints)
    if swapped:
        joints = _swap_sides(joints)
    try:
        measured = body_frame_points(joints)
    except DegenerateFrame as exc:
        line = int(skeletons.lines[first + exc.index])
        raise InputError("the shoulders coincide or line up with the spine: no body frame",
                         source=source, line=line) from None
    flat, t, resampled = _uniform(measured.reshape(len(measured), -1), times - times[0], fps)
    glitches = find_glitches(flat[:, 9:12], t) if repair_glitches else []
    flat = repair(flat, glitches)
    cutoff = KINECT_CUTOFF_HZ if cutoff is None else float(cutoff)
    if not raw:
        flat = lowpass(flat, 1.0 / float(np.median(np.diff(t))), cutoff)
    arm = normalized_arm(flat.reshape(-1, 4, 3), platform, source)
    lengths = np.linalg.norm(np.diff(measured, axis=1), axis=2)
    notes = {
        "format": skeletons.format, "fps": fps, "fps_assumed": fps_assumed and skeletons.t is None,
        "frames": int(len(skeletons.joints)), "samples": int(len(t)),
        "duration": float(t[-1]), "first_frame": int(first),
        "missing_frames_interpolated": missing, "resampled": resampled,
        "labels_swapped": swapped,
        "glitches_repaired": len(glitches), "glitch_samples": [[int(a), int(b)] for a, b in glitches],
        "filtered": not raw, "cutoff_hz": None if raw else cutoff,
        "measured_segment_lengths": dict(zip(("upper_arm", "forearm", "hand"),
                                             np.median(lengths, axis=0).round(4).tolist())),
        "model_segment_lengths": {k: round(v, 4) for k, v in platform.segment_lengths.items()},
        "asf": platform.skeleton_name, "bones": ["shoulder", "elbow", "wrist", "hand"],
        **skeletons.notes,
        "platform_parameters": dict(platform.parameters),
    }
    path = CartesianPath(t, arm[:, 3], None, frame="human",
                         landmarks={"shoulder": arm[:, 0], "elbow": arm[:, 1], "wrist": arm[:, 2]})
    return Recording("human", path, None, source=source, notes=notes)
