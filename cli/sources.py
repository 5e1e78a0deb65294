"""Helpers of ``stx inspect`` and ``stx export``: read a clip, summarize it, plot its path.

Imported inside the commands (numpy and the readers are heavy); matplotlib
only inside :func:`plot_path`.
"""

from __future__ import annotations

from pathlib import Path


def read_clip(clip, asf=None, fps=None, raw=False, format=None):
    """The Recording of ``clip`` from the reader that claims it (``format`` forces one)."""
    from .common import registry

    reader = registry().reader_for(clip, platform_name="human", format=format)
    return reader.read(Path(clip), asf=asf, fps=fps, raw=raw)


def summary(recording) -> dict:
    """The JSON facts of ``stx inspect``: frames, fps, duration, bones, glitches_repaired,
    hand_range (min, max, span per axis, metres, human frame) and the rest of the notes."""
    import numpy as np

    notes = dict(recording.notes)
    hand = recording.path.positions
    low, high = hand.min(axis=0), hand.max(axis=0)
    out = {
        "clip": recording.source, "format": notes.get("format"),
        "frames": int(notes.get("frames", len(recording.path))),
        # a path CSV has no frame rate of its own: its mean sample rate
        "fps": float(notes.get("fps", (len(recording.path) - 1) / recording.path.duration
                               if recording.path.duration > 0 else 0.0)),
        "duration": float(recording.path.duration),
        "bones": list(notes.get("bones", [])),
        "glitches_repaired": int(notes.get("glitches_repaired", 0)),
        "hand_range": {"min": low.tolist(), "max": high.tolist(), "span": (high - low).tolist()},
    }
    shoulder = recording.path.landmarks.get("shoulder")
    if shoulder is not None:
        out["hand_range"]["reach_max"] = float(np.linalg.norm(hand - shoulder, axis=1).max())
    out["notes"] = {k: v for k, v in notes.items() if k not in out}
    return out


def plot_path(recording, png, title: str = "") -> Path:
    """Draw the hand path (and the arm's landmarks at the first sample) in 3D into ``png``."""
    from stx.core.plotting import equal_axes, pyplot, save_figure

    plt = pyplot()
    path = recording.path
    hand = path.positions
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    # ASF frame is y up: draw x (left), z (forward) on the floor and y upward
    ax.plot(hand[:, 0], hand[:, 2], hand[:, 1], lw=0.8, label="hand")
    arm = [path.landmarks[k][0] for k in ("shoulder", "elbow", "wrist") if k in path.landmarks]
    if arm:
        xs, ys, zs = zip(*(arm + [hand[0]]))
        ax.plot(xs, zs, ys, "o-", color="grey", label="arm at t = 0")
    equal_axes(ax, labels=("x (m, left)", "z (m, forward)", "y (m, up)"))
    ax.set_title(title or Path(recording.source).name)
    ax.legend(loc="upper left")
    return save_figure(fig, png, dpi=100)
