"""Figures of the dictionary stage (thesis figs. 5.5, 5.7, 5.8, 5.9), drawn with matplotlib.

matplotlib is optional (:mod:`stx.core.plotting`). Every function writes
one PNG atomically.
"""

from __future__ import annotations

import numpy as np

from ..plotting import equal_axes, pyplot, save_figure


def plot_dictionary(dictionary, errors_m, path):
    """The bases (fig. 5.5: x, y, z of each against window time) and the coding
    error distribution over training windows (fig. 5.8).

    ``errors_m``: per-window RMS coding errors, metres.
    """
    plt = pyplot()
    bases = dictionary.bases()
    K = bases.shape[0]
    cols = int(np.ceil(np.sqrt(K)))
    rows = int(np.ceil(K / cols))
    fig = plt.figure(figsize=(2.1 * cols + 4, 1.7 * rows))
    grid = fig.add_gridspec(rows, cols + 2)
    u = np.linspace(0, 1, dictionary.samples)
    for k in range(K):
        ax = fig.add_subplot(grid[k // cols, k % cols])
        for axis, colour in zip(range(3), ("tab:red", "tab:green", "tab:blue")):
            ax.plot(u, 1000 * bases[k, :, axis], color=colour, lw=1)
        ax.set_xticks([])
        ax.tick_params(labelsize=6)
        ax.set_title(f"basis {k}", fontsize=7)
    ax = fig.add_subplot(grid[:, cols:])
    errors_mm = 1000 * np.asarray(errors_m)
    ax.hist(errors_mm, bins=50, color="tab:gray")
    ax.set_xlabel("RMS coding error per window (mm)")
    ax.set_ylabel("windows")
    ax.set_title(f"{len(errors_mm)} training windows, median {np.median(errors_mm):.2f} mm",
                 fontsize=8)
    fig.suptitle(f"dictionary {dictionary.id} ({dictionary.platform}): {K} bases "
                 "(x red, y green, z blue, mm)", fontsize=9)
    return save_figure(fig, path, tight=True)


def plot_reconstruction(original, decoded, path, title=""):
    """Original against reconstruction (fig. 5.7) and the error distribution (fig. 5.8)."""
    plt = pyplot()
    error_mm = 1000 * np.linalg.norm(decoded.positions - original.positions, axis=1)
    fig = plt.figure(figsize=(13, 4.5))
    fig.subplots_adjust(wspace=0.55)  # room for the 3-D panel's z label
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot(*original.positions.T, color="tab:red", lw=1, label="original")
    ax.plot(*decoded.positions.T, color="tab:blue", lw=1, label="reconstruction")
    equal_axes(ax)
    ax.legend(fontsize=7)
    ax = fig.add_subplot(1, 3, 2)
    for axis, name in enumerate("xyz"):
        ax.plot(original.t, original.positions[:, axis], color="tab:red", lw=1)
        ax.plot(decoded.t, decoded.positions[:, axis], color="tab:blue", lw=0.8, ls="--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x, y, z (m)")
    ax = fig.add_subplot(1, 3, 3)
    ax.hist(error_mm, bins=60, color="tab:gray")
    ax.set_xlabel("error (mm)")
    ax.set_ylabel("samples")
    ax.set_title(f"RMS {np.sqrt(np.mean(error_mm ** 2)):.2f} mm, max {error_mm.max():.2f} mm",
                 fontsize=8)
    fig.suptitle(title, fontsize=9)
    return save_figure(fig, path, tight=True)


def plot_goal_change(decoded, moved, path, title=""):
    """A skill's DMP reproduction and its generalisation to a moved goal (fig. 5.9)."""
    plt = pyplot()
    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(*decoded.positions.T, color="tab:red", lw=1, label="decoded")
    if moved is not None:
        ax.plot(*moved.positions.T, color="tab:blue", lw=1, label="moved goal")
        ax.scatter(*moved.positions[-1], color="tab:blue", s=20)
    ax.scatter(*decoded.positions[-1], color="tab:red", s=20)
    equal_axes(ax)
    ax.legend(fontsize=7)
    ax = fig.add_subplot(1, 2, 2)
    for axis in range(3):
        ax.plot(decoded.t, decoded.positions[:, axis], color="tab:red", lw=1)
        if moved is not None:
            ax.plot(moved.t, moved.positions[:, axis], color="tab:blue", lw=1, ls="--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x, y, z (m)")
    fig.suptitle(title, fontsize=9)
    return save_figure(fig, path, tight=True)
