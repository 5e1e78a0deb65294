"""Figures of a registration: the source cloud in its own frame, both clouds after it, and
how far each registered source point lies from the target cloud (like thesis fig. 5.3)."""

from __future__ import annotations

import numpy as np

from ..plotting import equal_axes, frame_view, pyplot, save_figure

MAX_POINTS = 3000


def plot_registration(path, source, target, transform, labels=("source", "target"),
                      title: str = "", seed: int = 0):
    """Write a PNG (or any matplotlib format, by suffix) with three panels.

    Left: ``source`` (n, 3) in its own frame (named ``labels[0]``: a person's is
    drawn y up); middle: ``transform`` (a Sim3) applied to the source, over
    ``target`` (m, 3) in the target's frame; right: the distribution of each
    registered source point's distance to the nearest target point (mm), with
    its median. Metres. At most 3,000 points of each cloud are drawn; the
    distances are of every source point.
    """
    return save_figure(draw_registration(source, target, transform, labels, title, seed),
                       path)


def draw_registration(source, target, transform, labels=("source", "target"),
                      title: str = "", seed: int = 0):
    """The figure of :func:`plot_registration` (a matplotlib Figure, not yet saved)."""
    from scipy.spatial import cKDTree

    plt = pyplot()
    rng = np.random.default_rng(seed)

    def thin(points):
        if len(points) <= MAX_POINTS:
            return points
        return points[rng.choice(len(points), MAX_POINTS, replace=False)]

    source = np.asarray(source, dtype=float)
    target = np.asarray(target, dtype=float)
    moved = transform.apply(source)
    fig = plt.figure(figsize=(15, 5.4))
    grid = fig.add_gridspec(1, 3, width_ratios=(1, 1, 0.8), wspace=0.2)
    ax = fig.add_subplot(grid[0], projection="3d")
    view = frame_view(labels[0])
    shown = view.points(thin(source))
    ax.scatter(*shown.T, s=1, c="tab:red", alpha=0.35)
    equal_axes(ax, shown, labels=view.labels)
    ax.set_title(f"before: {labels[0]} in its own frame", fontsize=9)
    ax = fig.add_subplot(grid[1], projection="3d")
    dst, src = thin(target), thin(moved)
    ax.scatter(*dst.T, s=1, c="tab:blue", alpha=0.3, label=labels[1])
    ax.scatter(*src.T, s=1, c="tab:red", alpha=0.3, label=f"{labels[0]}, registered")
    equal_axes(ax, dst, src)
    ax.set_title(f"after: in {labels[1]}'s frame", fontsize=9)
    ax.legend(loc="upper left", markerscale=8, fontsize=8)
    ax = fig.add_subplot(grid[2])
    distance_mm = 1000 * cKDTree(target).query(moved)[0]
    ax.hist(distance_mm, bins=60, color="tab:gray")
    median = float(np.median(distance_mm))
    ax.axvline(median, color="black", ls="--", lw=1, label=f"median {median:.1f} mm")
    ax.set_xlabel(f"distance to the nearest {labels[1]} point (mm)", fontsize=9)
    ax.set_ylabel("points")
    ax.legend(fontsize=8)
    ax.set_title(f"the {len(distance_mm)} registered {labels[0]} points", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.97, top=0.84, bottom=0.12)
    return fig
