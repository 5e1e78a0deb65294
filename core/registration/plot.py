"""Figures of a registration: both clouds before and after (like thesis fig. 5.3)."""

from __future__ import annotations

import numpy as np

from ..plotting import equal_axes, pyplot, save_figure

MAX_POINTS = 3000


def plot_registration(path, source, target, transform, labels=("source", "target"),
                      title: str = "", seed: int = 0):
    """Write a PNG (or any matplotlib format, by suffix) with two 3-D panels.

    Left: ``source`` (n, 3) and ``target`` (m, 3) as given, each in its own
    frame; right: ``transform`` (a Sim3) applied to the source, over the
    target. Metres. At most 3,000 points of each cloud are drawn.
    """
    plt = pyplot()
    rng = np.random.default_rng(seed)

    def thin(points):
        points = np.asarray(points, dtype=float)
        if len(points) <= MAX_POINTS:
            return points
        return points[rng.choice(len(points), MAX_POINTS, replace=False)]

    src, dst = thin(source), thin(target)
    fig = plt.figure(figsize=(12, 5.5))
    panels = (("before registration", src), ("after registration", transform.apply(src)))
    for k, (name, moved) in enumerate(panels):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        ax.scatter(*dst.T, s=1, c="tab:blue", alpha=0.35, label=labels[1])
        ax.scatter(*moved.T, s=1, c="tab:red", alpha=0.35, label=labels[0])
        ax.set_title(name)
        equal_axes(ax, dst, moved)
        ax.legend(loc="upper left", markerscale=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)
