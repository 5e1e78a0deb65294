"""The built-in demonstration: the built-in arm wiping a window pane in loops.

``stx transfer`` uses it when no clip is given, so a first command works on
a fresh machine with no data. It is generated, not recorded: the upper arm
and forearm directions trace ellipses (three 2.5 s wiping loops in front of
the chest), solved by the arm's direction IK at 15 Hz (the loops are 0.4 Hz) and interpolated to
120 Hz, the CMU capture rate.
"""

from __future__ import annotations

import numpy as np

from stx.core.recording import Recording

FPS = 120.0
SOLVE_FPS = 15.0
LOOPS = 3
LOOP_SECONDS = 2.5
SOURCE = "built-in demonstration (window wiping)"


def _directions(t: np.ndarray):
    """Upper-arm and forearm unit directions (n, 3) at times t (n,) s."""
    from .motions import planar

    phase = 2 * np.pi * t / LOOP_SECONDS
    upper = np.stack([planar(np.radians(-30 + 12 * np.cos(p)), [np.radians(-35 + 10 * np.sin(p))])[0]
                      for p in phase])
    fore = np.stack([planar(np.radians(-5 + 14 * np.cos(p)), [np.radians(25 + 12 * np.sin(p))])[0]
                     for p in phase])
    return upper, fore


def builtin_demonstration(platform=None) -> Recording:
    """The demonstration as a Recording of the ``human`` platform (900 samples, 7.5 s).

    Parameters
    ----------
    platform : HumanArm, optional
        Arm model (the built-in generic arm by default).
    """
    from scipy.interpolate import CubicSpline

    from .cmu import arm_recording
    from .motions import ArmDirectionIK
    from .platform import HumanArm

    platform = platform or HumanArm()
    duration = LOOPS * LOOP_SECONDS
    coarse = np.arange(0.0, duration + 1e-9, 1.0 / SOLVE_FPS)
    q, worst = ArmDirectionIK(platform).track(*_directions(coarse))
    t = np.arange(0.0, duration - 1e-9, 1.0 / FPS)
    dense = np.clip(CubicSpline(coarse, q, axis=0)(t), platform.limits.lower, platform.limits.upper)
    return arm_recording(platform, dense, t, SOURCE,
                         {"format": "builtin", "fps": FPS, "frames": len(t), "duration": float(t[-1]),
                          "glitches_repaired": 0, "filtered": False,
                          "direction_error_deg": float(worst)})
