"""Cleaning recorded human motion: unwrapping, glitch repair, zero-phase low-pass filtering.

Order matters and is fixed: Euler angles are unwrapped first (CMU stores
358 degrees next to -1), glitches are found on the hand path and repaired by
interpolating the joint angles, and only then is anything filtered.

Glitches. Motion-capture solvers sometimes put the arm somewhere else for
a few frames (14_10: frames 3096-3112 are displaced, the hand leaves at
27 m/s and comes back at 28 m/s) or freeze it and then snap to the live pose
(13_17: frames 698-715 repeat one pose exactly, then the hand jumps at
15.5 m/s). A step between two frames is a *jump* when the hand's speed over
it is at least ``JUMP_SPEED`` and at least ``JUMP_RATIO`` times the median
speed of the surrounding steps: a hand cannot reach such a speed from its
neighbours' within one frame (at 120 Hz, 0 to 15 m/s in 8 ms is about 190 g).
A fast real motion builds its speed up over many frames, so the baseball
pitch of 124_01 (hand to 13 m/s) has no jump. A glitch is then

* a jump away and a jump back to within half the jump's distance of where
  it left, at most ``MAX_GLITCH_SECONDS`` later (the frames in between);
* a frozen run (hand speed below ``FROZEN_SPEED``, below any live motion or
  capture noise, for at least ``MIN_FROZEN`` steps) that ends in a jump (the
  frozen frames);
* otherwise a lone jump, whose step is spread over the frames around it.

Repair interpolates every joint angle linearly across the glitch frames
from the good frames on either side; the filter then rounds the corners.

Filter. A Butterworth low-pass of order 2 run forward and backward
(``scipy.signal.sosfiltfilt``: zero phase, effective order 4), applied to
the joint angles (three-dof bones as rotations, see
:func:`lowpass_bone_angles`). Cut-off ``CUTOFF_HZ`` = 12 Hz for motion
capture: voluntary arm motion, punches included, carries its power below
about 10 Hz while marker noise is broadband. Winter's residual analysis
(*Biomechanics and Motor Control of Human Movement*, ch. 3: RMS of raw minus
filtered hand path against cut-off; the noise line's intercept marks the
knee) gives 13-14 Hz on the everyday clips here (13_17, 14_10, 13_29,
14_20) and 22 Hz on the pitch 124_01; 12 Hz sits just below the knee and
moves the hand path by 1.7 mm RMS (13_17) and 2.7 mm RMS (124_01). Kinect v1
skeletons are far noisier (about 2 cm) and sampled at 30 Hz (Nyquist 15 Hz),
so they use ``KINECT_CUTOFF_HZ`` (see kinect_arm). The design frequency is
corrected so that the two passes together are -3 dB at the cut-off
(:func:`_two_pass_factor`, 0.802 for order 2).
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError

from .rotations import dof_rotations, euler_solutions

CUTOFF_HZ = 12.0
FILTER_ORDER = 2
JUMP_SPEED = 5.0         # m/s
JUMP_RATIO = 4.0         # jump speed / median speed of the neighbouring steps
NEIGHBOURS = 5           # steps on each side for that median
MAX_GLITCH_SECONDS = 0.5
FROZEN_SPEED = 0.002     # m/s
MIN_FROZEN = 3           # steps


def unwrap_angles(q) -> np.ndarray:
    """Angles (n, k) in radians with 2 pi jumps between frames removed, column by column."""
    return np.unwrap(np.asarray(q, dtype=float), axis=0)


def step_speeds(positions, t) -> np.ndarray:
    """Speed over each step, (n - 1,) m/s, of positions (n, 3) m at times t (n,) s."""
    positions = np.asarray(positions, dtype=float)
    return np.linalg.norm(np.diff(positions, axis=0), axis=1) / np.diff(t)


def find_jumps(speeds) -> np.ndarray:
    """Indices of steps (into ``speeds``) that are jumps (see the module docstring)."""
    n = speeds.size
    if n == 0:
        return np.zeros(0, dtype=int)
    padded = np.pad(speeds, NEIGHBOURS, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * NEIGHBOURS + 1)
    baseline = np.median(windows, axis=1)
    return np.flatnonzero((speeds >= JUMP_SPEED) & (speeds >= JUMP_RATIO * baseline))


def find_glitches(positions, t) -> list:
    """Glitches of a path: list of (first, last) frame indices (0-based, inclusive) to repair.

    ``positions`` (n, 3) metres, ``t`` (n,) seconds; see the module docstring.
    """
    positions = np.asarray(positions, dtype=float)
    n = len(positions)
    speeds = step_speeds(positions, t)
    jumps = list(find_jumps(speeds))  # step k joins frames k and k + 1
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    max_steps = max(1, int(round(MAX_GLITCH_SECONDS / dt)))
    glitches, used = [], set()
    for i, a in enumerate(jumps):
        if a in used:
            continue
        out = np.linalg.norm(positions[a + 1] - positions[a])
        for b in jumps[i + 1:]:
            if b - a > max_steps:
                break
            back = np.linalg.norm(positions[b + 1] - positions[b])
            if np.linalg.norm(positions[b + 1] - positions[a]) <= 0.5 * min(out, back):
                glitches.append((a + 1, b))
                used.update(j for j in jumps if a <= j <= b)
                break
        if a in used:
            continue
        used.add(a)
        run = 0
        while a - 1 - run >= 0 and speeds[a - 1 - run] < FROZEN_SPEED:
            run += 1
        if run >= MIN_FROZEN:
            glitches.append((a - run, a))  # the frozen frames, up to the one before the jump
            continue
        run = 0
        while a + 1 + run < speeds.size and speeds[a + 1 + run] < FROZEN_SPEED:
            run += 1
        if run >= MIN_FROZEN:
            glitches.append((a + 1, a + 1 + run))
            continue
        glitches.append((max(a - 1, 1), min(a + 2, n - 2)))  # spread a lone jump
    return _merge([(f, l) for f, l in glitches if f <= l], n)


def _merge(intervals, n) -> list:
    out = []
    for first, last in sorted(intervals):
        first, last = max(first, 0), min(last, n - 1)
        if out and first <= out[-1][1] + 1:
            out[-1] = (out[-1][0], max(out[-1][1], last))
        else:
            out.append((first, last))
    return out


def repair(values, intervals) -> np.ndarray:
    """``values`` (n, k) with the rows of each (first, last) interval interpolated linearly
    from the rows around it (held constant at the ends of the recording)."""
    out = np.array(values, dtype=float, copy=True)
    n = len(out)
    bad = np.zeros(n, dtype=bool)
    for first, last in intervals:
        bad[first:last + 1] = True
    good = np.flatnonzero(~bad)
    if good.size == 0:
        raise InputError("every frame of the recording is a glitch; nothing to repair from")
    idx = np.flatnonzero(bad)
    for k in range(out.shape[1]):
        out[idx, k] = np.interp(idx, good, out[good, k])
    return out


def check_filterable(fps: float, cutoff: float, source) -> None:
    """InputError naming ``source`` if a clip at ``fps`` Hz cannot be low-passed at
    ``cutoff`` Hz (at or above its Nyquist frequency, fps / 2), saying what to do."""
    if cutoff >= fps / 2:
        raise InputError(f"at {fps:g} Hz the low-pass filter's {cutoff:g} Hz cut-off is not "
                         f"below the clip's Nyquist frequency {fps / 2:g} Hz: give its true "
                         f"--fps, or --raw to read it unfiltered", source=source)


def lowpass(values, fps: float, cutoff: float = CUTOFF_HZ) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``values`` (n, k) sampled at ``fps`` Hz.

    Returns the filtered copy, same shape; sequences too short for the filter's
    padding are filtered with shorter padding, and below 4 samples returned as
    they are. ``cutoff`` must be below the Nyquist frequency fps / 2. The two
    passes together are -3 dB at ``cutoff`` exactly (the design frequency is
    raised to make up for the second pass).
    """
    from scipy.signal import butter, sosfiltfilt

    values = np.asarray(values, dtype=float)
    if not 0 < cutoff:
        raise InputError(f"the filter cut-off must be positive, got {cutoff} Hz")
    n = len(values)
    if n < 4:
        return values.copy()
    if cutoff >= fps / 2:
        raise InputError(f"the filter cut-off {cutoff:g} Hz is not below the Nyquist frequency "
                         f"{fps / 2:g} Hz of {fps:g} Hz data")
    # Digital Butterworth: |H|^2 = 1 / (1 + (tan(w/2) / tan(wd/2))^2N) per pass; two passes
    # are -3 dB at the cut-off when tan(wd/2) = tan(pi cutoff / fps) / factor.
    design = 2 / np.pi * np.arctan(np.tan(np.pi * cutoff / fps) / _two_pass_factor(FILTER_ORDER))
    sos = butter(FILTER_ORDER, design, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), n - 1)
    return sosfiltfilt(sos, values, axis=0, padlen=padlen)


def _two_pass_factor(order: int) -> float:
    """Ratio of the -3 dB frequency of a Butterworth run twice to its design frequency.

    |H|^2 = 1 / (1 + (f/fc)^(2N)) per pass, so two passes are -3 dB where
    (1 + x^(2N))^2 = 2: x = (sqrt(2) - 1)^(1 / 2N) (0.802 for N = 2).
    """
    return (2 ** 0.5 - 1) ** (1 / (2 * order))


def lowpass_bone_angles(values, dofs, fps: float, cutoff: float = CUTOFF_HZ) -> np.ndarray:
    """Low-pass one bone's rotation angles (n, len(dofs)) rad, as rotations, not as numbers.

    A bone with three rotation dofs is an Euler-angle triple, which swings
    wildly near gimbal lock (middle angle near +-90 degrees: 124_01's rhumerus
    turns 100 degrees in three frames while the hand moves smoothly). Filtering
    such angles one by one moves the hand by up to 18 cm there; so the bone's
    rotation matrix is filtered element-wise, projected back onto the nearest
    rotation (SVD) and turned into the Euler triple nearest the original
    angles. One- and two-dof bones have no such singularity and are filtered
    angle by angle.
    """
    values = np.asarray(values, dtype=float)
    rotations = [d for d in dofs if d in ("rx", "ry", "rz")]
    if len(rotations) < 3 or len(values) < 4:
        return lowpass(values, fps, cutoff)
    cols = [dofs.index(d) for d in rotations]
    angles = values[:, cols]
    matrices = dof_rotations(angles, rotations)
    smooth = lowpass(matrices.reshape(-1, 9), fps, cutoff).reshape(-1, 3, 3)
    u, _, vt = np.linalg.svd(smooth)
    det = np.linalg.det(u @ vt)
    u[:, :, 2] *= det[:, None]
    first, second = euler_solutions(u @ vt, "".join(d[1] for d in rotations))
    out = values.copy()
    out[:, cols] = _nearest_angles(first, second, angles)
    return out


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _nearest_angles(first, second, reference) -> np.ndarray:
    """Per frame, the Euler solution closer to ``reference``, each angle shifted by 2 pi k
    to lie nearest the reference value."""
    d1 = np.sum(_wrap(first - reference) ** 2, axis=1)
    d2 = np.sum(_wrap(second - reference) ** 2, axis=1)
    chosen = np.where((d2 < d1)[:, None], second, first)
    return reference + _wrap(chosen - reference)
