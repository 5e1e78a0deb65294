"""matplotlib for ``--plot``: optional, imported when a figure is drawn, written atomically.

matplotlib is not a dependency of stx (the extra ``plot`` installs it): a
missing matplotlib is an InputError saying how to install it. Figures use
the non-interactive Agg backend; the format follows the file's suffix
(PNG without one).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .atomic import write_bytes_atomic
from .errors import InputError


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend, or InputError if matplotlib is missing."""
    try:
        import matplotlib
    except ImportError:
        raise InputError("--plot needs matplotlib: pip install 'stx[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, dpi: int = 110, tight: bool = False) -> Path:
    """Write ``fig`` to ``path`` atomically (format by suffix) and close it."""
    plt = pyplot()
    suffix = Path(path).suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format=suffix, dpi=dpi, bbox_inches="tight" if tight else None)
    except ValueError as exc:
        raise InputError(f"cannot draw this format: {exc}", source=path) from None
    finally:
        plt.close(fig)
    return write_bytes_atomic(path, buffer.getvalue())


XYZ_LABELS = ("x (m)", "y (m)", "z (m)")
#: Ticks per axis of a 3-D panel: more run into each other ("0.700.750.80").
TICKS_3D = 5
#: Above this many samples a joint's trace is drawn as its envelope (the band between
#: the least and the largest value per bin of time): 35,000 segments of seven joints
#: are a solid carpet otherwise.
ENVELOPE_ABOVE = 2000
ENVELOPE_BINS = 800


class FrameView:
    """How a frame's points are drawn in a 3-D panel: which coordinate goes along the
    panel's x, y and z (the vertical) axes, and their labels.

    Robots' base frames are z up, drawn as they are. The human platform's frame is
    the ASF's, y up (x to the subject's left, z forward): it is drawn with y
    vertical, so a person's motion stands upright as it does in the recording.
    """

    def __init__(self, order=(0, 1, 2), labels=XYZ_LABELS):
        self.order, self.labels = tuple(order), tuple(labels)

    def points(self, points) -> np.ndarray:
        """``points`` (..., 3), metres, in the panel's axis order."""
        return np.asarray(points, dtype=float)[..., list(self.order)]


Y_UP = FrameView((0, 2, 1), ("x (m, left)", "z (m, forward)", "y (m, up)"))
#: Frames drawn with another axis vertical than z (by frame name).
FRAME_VIEWS = {"human": Y_UP}


def frame_view(frame) -> FrameView:
    """The :class:`FrameView` of frame ``frame`` (a name; z up unless listed)."""
    return FRAME_VIEWS.get(frame, FrameView())


def equal_axes(ax, *points, labels=XYZ_LABELS) -> None:
    """Draw a metre as long on each axis of the 3-D ``ax``: its limits a cube.

    The cube is centred on the middle of ``points`` (arrays (n, 3), metres;
    by default the axes' present limits) and as wide as their widest span, so
    a path keeps its shape (matplotlib otherwise stretches each axis to the box).
    The axes are labelled ``labels`` (x, y, z).
    """
    for setter, label in zip((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), labels):
        setter(label)
    if points:
        both = np.vstack([np.asarray(p, dtype=float).reshape(-1, 3) for p in points])
        low, high = both.min(axis=0), both.max(axis=0)
    else:
        low, high = (np.array(v) for v in zip(ax.get_xlim(), ax.get_ylim(), ax.get_zlim()))
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 1e-6)
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(TICKS_3D))


def draw_cell_sides(ax, cell: dict) -> None:
    """The cell's closed sides (``{"lower": [...], "upper": [...]}``, None for open;
    metres) as translucent planes, named in the legend (``z >= 0`` ...).

    mplot3d does not clip a surface to the axes, so the view (a cube, as
    :func:`equal_axes` leaves it) is widened to take in the sides that lie within
    one view's width of it; a side farther away is named in the legend but not drawn,
    as it would shrink the path to a dot.
    """
    limits = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()], dtype=float)
    width = float((limits[:, 1] - limits[:, 0]).max())
    sides, drawn = [], []
    for side, sign in (("lower", ">="), ("upper", "<=")):
        for k, value in enumerate(cell[side]):
            if value is None:
                continue
            near = limits[k, 0] - width <= value <= limits[k, 1] + width
            sides.append(f"{'xyz'[k]} {sign} {value:g}" + ("" if near else " (out of view)"))
            if near:
                drawn.append((k, value))
                limits[k] = min(limits[k, 0], value), max(limits[k, 1], value)
    half = float((limits[:, 1] - limits[:, 0]).max()) / 2
    centre = limits.mean(axis=1)
    limits = np.column_stack([centre - half, centre + half])
    for k, value in drawn:
        i, j = (a for a in range(3) if a != k)
        u, v = np.meshgrid(limits[i], limits[j])
        coords = [None, None, None]
        coords[i], coords[j], coords[k] = u, v, np.full_like(u, value)
        ax.plot_surface(*coords, color="tab:gray", alpha=0.2)
    if sides:  # a proxy line: surfaces have no legend entry
        ax.plot([], [], [], color="tab:gray", alpha=0.5, lw=6,
                label=f"cell: {', '.join(sides)} (m)")
    ax.set_xlim(limits[0])
    ax.set_ylim(limits[1])
    ax.set_zlim(limits[2])


def joint_traces(ax, t, values, names) -> None:
    """One line per joint against time: ``t`` (n,) seconds, ``values`` (n, dof), labelled
    ``names``; over ENVELOPE_ABOVE samples each joint as its envelope (ENVELOPE_BINS
    bins: the band between the least and the largest value, its edges as lines)."""
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    if len(t) > ENVELOPE_ABOVE:
        edges = np.linspace(t[0], t[-1], ENVELOPE_BINS + 1)
        bins = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, ENVELOPE_BINS - 1)
        centres = (edges[1:] + edges[:-1]) / 2
        for j, name in enumerate(names):
            top = np.full(ENVELOPE_BINS, -np.inf)
            low = np.full(ENVELOPE_BINS, np.inf)
            np.maximum.at(top, bins, values[:, j])
            np.minimum.at(low, bins, values[:, j])
            empty = ~np.isfinite(top)
            top[empty], low[empty] = np.nan, np.nan
            line, = ax.plot(centres, top, lw=0.8, label=name)
            ax.plot(centres, low, lw=0.8, color=line.get_color())
            ax.fill_between(centres, low, top, color=line.get_color(), alpha=0.25, lw=0)
    else:
        for j, name in enumerate(names):
            ax.plot(t, values[:, j], lw=1, label=name)
    ax.grid(alpha=0.3)
