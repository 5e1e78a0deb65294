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
    """Draw the hand path, its start, and the arm's landmarks at the first sample in 3D
    into ``png``; the title names the clip, its format, frames and duration."""
    from stx.core.plotting import equal_axes, frame_view, pyplot, save_figure

    plt = pyplot()
    path = recording.path
    view = frame_view(path.frame)   # a person's frame is y up: drawn upright
    hand = view.points(path.positions)
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*hand.T, lw=0.8, label="hand")
    ax.scatter(*hand[0], color="tab:blue", s=25, label="hand at t = 0")
    arm = [path.landmarks[k][0] for k in ("shoulder", "elbow", "wrist") if k in path.landmarks]
    if arm:
        points = view.points(arm + [path.positions[0]])
        ax.plot(*points.T, "o-", color="grey", label="shoulder, elbow, wrist at t = 0")
    equal_axes(ax, hand, *([points] if arm else []), labels=view.labels)
    name = title or Path(recording.source).name
    fmt = recording.notes.get("format")
    ax.set_title(f"{name}\n{fmt + ', ' if fmt else ''}{len(path)} frames, "
                 f"{path.duration:.1f} s ({path.frame} frame)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    return save_figure(fig, png, dpi=110)
