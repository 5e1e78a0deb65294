"""Figures of the dictionary stage (thesis figs. 5.5, 5.7, 5.8, 5.9), drawn with matplotlib.

matplotlib is optional (:mod:`stx.core.plotting`). Each ``draw_*`` function
returns the figure (for tests to inspect); each ``plot_*`` draws it and writes
one PNG atomically. 3-D panels draw a frame as :func:`~stx.core.plotting.frame_view`
says (the human frame with y vertical); time panels show x, y and z one under
the other on a shared time axis.
"""

from __future__ import annotations

import numpy as np

from ..plotting import equal_axes, frame_view, pyplot, save_figure

#: Colours of the x, y and z coordinates (bases figure): told apart without red-green vision.
XYZ_COLOURS = ("tab:blue", "tab:orange", "black")
#: Colours of the first (original, decoded) and second (reconstruction, moved) path.
FIRST, SECOND = "tab:red", "tab:blue"
FONT = 9            # points: tick labels and legends at the saved size (110 dpi)
#: The cube of a 3-D panel shrunk inside its axes so that its tick and axis labels stay
#: inside them too (the layout makes room for the axes, not for what sticks out).
ZOOM_3D = 0.85
#: Window boundaries drawn as lines up to this many windows (more are a grey wash).
MAX_BOUNDARIES = 80


def coordinate_labels(frame) -> list[str]:
    """The axis label of ``frame``'s x, y and z (``"y (m, up)"`` in the human frame)."""
    view = frame_view(frame)
    return [view.labels[view.order.index(i)] for i in range(3)]


def _style(ax) -> None:
    ax.tick_params(labelsize=FONT)


def _draw_3d(ax, frame, paths) -> None:
    """``paths``: ``(points (n, 3) m, style dict)`` drawn in ``frame``'s view, axes equal."""
    view = frame_view(frame)
    for points, style in paths:
        ax.plot(*view.points(points).T, **style)
    equal_axes(ax, *(view.points(p) for p, _ in paths), labels=view.labels)
    ax.set_box_aspect((1, 1, 1), zoom=ZOOM_3D)
    ax.tick_params(labelsize=FONT - 1)


def _time_panels(fig, spec, frame, extra=0) -> list:
    """x, y, z (and ``extra`` more) axes stacked in gridspec cell ``spec``, sharing time;
    time ticks on the bottom one only."""
    grid = spec.subgridspec(3 + extra, 1, hspace=0.08)
    axes = []
    for k in range(3 + extra):
        axes.append(fig.add_subplot(grid[k], sharex=axes[0] if axes else None))
        _style(axes[-1])
        axes[-1].tick_params(labelbottom=k == 2 + extra)
    for ax, label in zip(axes, coordinate_labels(frame)):
        ax.set_ylabel(label, fontsize=FONT)
    axes[-1].set_xlabel("t (s)", fontsize=FONT)
    return axes


def _legend_above(ax, ncols) -> None:
    """``ax``'s legend in one row just above it (the layout makes room for it)."""
    ax.legend(loc="lower left", bbox_to_anchor=(0, 1.02), ncols=ncols, fontsize=FONT,
              frameon=False, borderaxespad=0)


def _coordinates(axes, path, **style) -> None:
    """``path``'s x, y, z (m) against time (s) on the first three ``axes``."""
    for axis, ax in enumerate(axes[:3]):
        ax.plot(path.t, path.positions[:, axis], **style)


# -- stx learn --plot ------------------------------------------------------------------
def draw_dictionary(dictionary, errors_m, windows: str = "", tolerance_m=None):
    """The bases (fig. 5.5) and the coding errors of a set of windows (fig. 5.8).

    Each basis is drawn scaled to unit peak (its shape only: a coded window
    scales it by its weight, so its own size means nothing); x, y, z against
    the window's time as a fraction 0..1 of its duration.

    Parameters
    ----------
    errors_m : array-like
        RMS coding error of each window, metres.
    windows : str
        What those windows are (held-out or training, how many, how coded).
    tolerance_m : float, optional
        The coding tolerance they were coded to, metres (a line on the histogram).
    """
    plt = pyplot()
    bases = dictionary.bases()
    K = len(bases)
    cols = int(np.ceil(np.sqrt(K)))
    rows = int(np.ceil(K / cols))
    fig = plt.figure(figsize=(2.0 * cols + 4.8, 1.45 * rows + 1.2), layout="constrained")
    # a narrow empty column keeps the histogram's y ticks and label off the bases
    grid = fig.add_gridspec(rows, cols + 2, width_ratios=[1] * cols + [0.12, 2.6])
    u = np.linspace(0.0, 1.0, dictionary.samples)
    names = [label.replace(" (m)", "").replace("m, ", "")
             for label in coordinate_labels(dictionary.platform)]
    first = None
    for k, basis in enumerate(bases):
        ax = fig.add_subplot(grid[k // cols, k % cols], sharex=first, sharey=first)
        first = first or ax
        shape = basis / np.abs(basis).max()
        for axis in range(3):
            ax.plot(u, shape[:, axis], color=XYZ_COLOURS[axis], lw=1.2, label=names[axis])
        ax.set_title(f"basis {k}", fontsize=FONT, pad=2)
        ax.set_xticks([0, 0.5, 1])
        ax.set_yticks([-1, 0, 1])
        ax.set_ylim(-1.15, 1.15)
        _style(ax)
        bottom = k + cols >= K     # no basis below: its time axis is shown
        ax.tick_params(labelbottom=bottom, labelleft=k % cols == 0)
        if bottom:
            ax.set_xlabel("window time (0..1)", fontsize=FONT)
    fig.legend(*first.get_legend_handles_labels(), loc="outside lower center", ncols=3,
               fontsize=FONT + 1, frameon=False, title="basis coordinate",
               title_fontsize=FONT + 1)
    _draw_errors(fig.add_subplot(grid[:, cols + 1]), errors_m, windows, tolerance_m)
    fig.suptitle(f"dictionary {dictionary.id} ({dictionary.platform}): {K} bases, "
                 "each scaled to unit peak (shape only)", fontsize=FONT + 2)
    return fig


def _draw_errors(ax, errors_m, windows, tolerance_m) -> None:
    """Histogram of per-window RMS errors (m, drawn in mm) and the tolerance line."""
    errors_mm = 1000 * np.asarray(errors_m, dtype=float)
    # a few large errors would squeeze the rest into two bins: they share the last one
    shown = max(np.percentile(errors_mm, 99), 1200 * (tolerance_m or 0), 1e-6)
    ax.hist(np.minimum(errors_mm, shown), bins=50, range=(0, shown), color="tab:gray")
    summary = f"median {np.median(errors_mm):.2f} mm, max {errors_mm.max():.2f} mm"
    xlabel = "RMS coding error per window (mm)"
    beyond = int(np.sum(errors_mm > shown))
    if beyond:
        xlabel += f"\nthe last bin holds the {beyond} above {shown:.3g} mm"
    if tolerance_m is not None:
        tol_mm = 1000 * tolerance_m
        ax.axvline(tol_mm, color="black", ls="--", lw=1.2, label=f"tolerance {tol_mm:g} mm")
        ax.legend(fontsize=FONT, loc="upper left")
        above = int(np.sum(errors_mm > tol_mm * (1 + 1e-9)))
        summary += f"; {above} of {len(errors_mm)} above the tolerance"
    ax.set_xlabel(xlabel, fontsize=FONT)
    ax.set_ylabel("windows", fontsize=FONT)
    ax.set_title("\n".join(filter(None, [windows, summary])), fontsize=FONT)
    _style(ax)


def plot_dictionary(dictionary, errors_m, path, windows: str = "", tolerance_m=None):
    """Write :func:`draw_dictionary`'s figure to ``path`` (PNG by default)."""
    return save_figure(draw_dictionary(dictionary, errors_m, windows, tolerance_m), path,
                       tight=True)


# -- stx encode --plot -----------------------------------------------------------------
def draw_reconstruction(original, decoded, title: str = "", window_starts=None,
                        window_duration=None, tolerance_m=None):
    """Original against reconstruction (fig. 5.7) and the error (fig. 5.8).

    A 3-D view of both paths; x, y, z against time; the error (mm) against
    time with the RMS error of each window (and the window boundaries when
    they are few enough to see); the distribution of the error per sample.

    Parameters
    ----------
    original, decoded : CartesianPath
        The coded path and its reconstruction at the same time stamps (s, m).
    window_starts : array-like, optional
        Start times of the skill's windows, seconds; with ``window_duration`` (s).
    tolerance_m : float, optional
        The per-window RMS error the coding aimed at, metres.
    """
    plt = pyplot()
    fig = plt.figure(figsize=(15, 7), layout="constrained")
    grid = fig.add_gridspec(1, 3, width_ratios=[1.25, 1.6, 0.85])
    ax = fig.add_subplot(grid[0], projection="3d")
    _draw_3d(ax, original.frame, [(original.positions, dict(color=FIRST, lw=1)),
                                  (decoded.positions, dict(color=SECOND, lw=1, ls="--"))])
    axes = _time_panels(fig, grid[1], original.frame, extra=1)
    _coordinates(axes, original, color=FIRST, lw=1.2, label="original")
    _coordinates(axes, decoded, color=SECOND, lw=1, ls="--", label="reconstruction")
    error_mm = 1000 * np.linalg.norm(decoded.positions - original.positions, axis=1)
    _draw_error_in_time(axes[3], original.t, error_mm, window_starts, window_duration,
                        tolerance_m)
    ax = fig.add_subplot(grid[2])
    ax.hist(error_mm, bins=60, color="tab:gray")
    ax.set_xlabel("error per sample (mm)", fontsize=FONT)
    ax.set_ylabel("samples", fontsize=FONT)
    ax.set_title(f"RMS {np.sqrt(np.mean(error_mm ** 2)):.2f} mm, max {error_mm.max():.2f} mm",
                 fontsize=FONT)
    _style(ax)
    _legend_above(axes[0], ncols=2)
    fig.suptitle(title, fontsize=FONT + 2)
    return fig


def _draw_error_in_time(ax, t, error_mm, starts, duration, tolerance_m) -> None:
    """Error per sample (mm) against ``t`` (s); with windows their RMS and boundaries."""
    ax.plot(t, error_mm, color="tab:gray", lw=0.7, label="error per sample")
    if starts is not None and duration is not None:
        starts = np.asarray(starts, dtype=float)
        rms = [_rms(error_mm[(t >= s) & (t <= s + duration)]) for s in starts]
        ax.hlines(rms, starts, np.minimum(starts + duration, t[-1]), color="black", lw=1.6,
                  label="RMS per window")
        if len(starts) <= MAX_BOUNDARIES:
            ax.vlines(starts[1:], 0, 1, transform=ax.get_xaxis_transform(), color="tab:purple",
                      lw=0.8, alpha=0.6, label="window boundaries")
    if tolerance_m is not None:
        ax.axhline(1000 * tolerance_m, color="tab:orange", ls="--", lw=1,
                   label=f"tolerance {1000 * tolerance_m:g} mm")
    ax.set_ylim(bottom=0)
    ax.set_ylabel("error (mm)", fontsize=FONT)
    ax.legend(fontsize=FONT - 1, loc="upper right", ncols=2)


def _rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else 0.0


def plot_reconstruction(original, decoded, path, title: str = "", window_starts=None,
                        window_duration=None, tolerance_m=None):
    """Write :func:`draw_reconstruction`'s figure to ``path`` (PNG by default)."""
    fig = draw_reconstruction(original, decoded, title, window_starts, window_duration,
                              tolerance_m)
    return save_figure(fig, path, tight=True)


# -- stx decode --plot -----------------------------------------------------------------
def draw_goal_change(decoded, moved, title: str = "", goal=None, start=None):
    """A skill's DMP reproduction and its generalisation to a moved goal (fig. 5.9).

    Both paths in 3-D and x, y, z (m) against time (s). Each path's start is
    a dot; the requested ``start`` and ``goal`` ((3,) m, or None) are a hollow
    circle and a star. ``moved`` is None when neither was asked for.
    """
    plt = pyplot()
    fig = plt.figure(figsize=(13, 6.2), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=[1.15, 1.4], wspace=0.08)
    ax3 = fig.add_subplot(grid[0], projection="3d")
    axes = _time_panels(fig, grid[1], decoded.frame)
    shown = [(decoded, FIRST, "-", "decoded")]
    if moved is not None:
        shown.append((moved, SECOND, "--", "moved"))
    _draw_3d(ax3, decoded.frame, [(p.positions, dict(color=c, lw=1.2, ls=ls))
                                  for p, c, ls, _ in shown])
    for path, colour, ls, label in shown:
        _coordinates(axes, path, color=colour, lw=1.2, ls=ls, label=label)
        _mark(ax3, axes, decoded.frame, path.t[0], path.positions[0], "o", color=colour, ms=5)
    axes[0].plot([], [], "o", color="black", ms=5, label="start")
    end = (decoded if moved is None else moved).t[[0, -1]]
    for point, t, marker, label in ((start, end[0], "o", "requested start"),
                                    (goal, end[1], "*", "requested goal")):
        if point is not None:
            _mark(ax3, axes, decoded.frame, t, point, marker, color="black", ms=11,
                  mfc="none" if marker == "o" else "black", label=label)
    _legend_above(axes[0], ncols=5)
    fig.suptitle(title, fontsize=FONT + 2)
    return fig


def _mark(ax3, axes, frame, t, point, marker, label=None, **style) -> None:
    """``point`` (3,) m at time ``t`` (s): in the 3-D panel and on each coordinate's axes."""
    ax3.plot(*frame_view(frame).points(np.reshape(point, (1, 3))).T, marker, ls="none",
             **style)
    for axis, ax in enumerate(axes):
        ax.plot([t], [point[axis]], marker, ls="none", label=label if axis == 0 else None,
                **style)


def plot_goal_change(decoded, moved, path, title: str = "", goal=None, start=None):
    """Write :func:`draw_goal_change`'s figure to ``path`` (PNG by default)."""
    return save_figure(draw_goal_change(decoded, moved, title, goal, start), path, tight=True)
