"""``stx transfer --plot``: the demonstration, the target path against the program's tool
path, and how far apart they are."""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: Where the tool leaves the path by this much (m) or more, the figure marks it.
EXCURSION_MARKED = 0.005


def plot_transfer(recording, result, destination) -> Path:
    """Draw a transfer into ``destination`` (PNG), three panels:

    * the demonstration in its own frame (a person's upright, y up);
    * in the target's base frame, the target path (registered, or fitted into the
      workspace) against the tool path of the written trajectory, with where it
      comes to rest and the cell's sides, if the transfer had them;
    * the deviation (mm) of the program as written from each target point, against
      the demonstration's time.

    The title names the clip, the chain, the method, the orientation policy and the
    time scale.
    """
    from stx.core.errors import InputError
    from stx.core.plotting import save_figure

    destination = Path(destination)
    if destination.suffix.lower() != ".png":
        raise InputError("the plot must be a .png file", source=destination)
    return save_figure(draw_transfer(recording, result), destination)


def draw_transfer(recording, result):
    """The figure of :func:`plot_transfer` (a matplotlib Figure, not yet saved)."""
    from stx.core.plotting import pyplot

    plt = pyplot()
    fig = plt.figure(figsize=(15, 5.6))
    grid = fig.add_gridspec(1, 3, width_ratios=(1, 1, 0.9), wspace=0.25)
    _demonstration(fig.add_subplot(grid[0], projection="3d"), recording, result.report)
    _target(fig.add_subplot(grid[1], projection="3d"), result)
    _deviation(fig.add_subplot(grid[2]), result)
    fig.suptitle(_title(recording, result.report), fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.8, bottom=0.1)
    return fig


def _title(recording, report) -> str:
    name = Path(recording.source).name if recording.source else "built-in demonstration"
    return (f"{name}: {report['from']} -> {report['to']} via {' -> '.join(report['path'])} "
            f"({report['method']}, orientation {report['orientation']})\n"
            f"{report['frames']} frames, program {report['duration']:.1f} s, "
            f"time scale {report['time_scale']:.2f}, deviation max "
            f"{1000 * report['max_deviation']:.2f} mm, rms {1000 * report['rms_deviation']:.2f} mm")


def _demonstration(ax, recording, report) -> None:
    from stx.core.plotting import equal_axes, frame_view

    view = frame_view(recording.path.frame)
    source = view.points(recording.path.positions)
    ax.plot(*source.T, color="tab:red", lw=1)
    ax.scatter(*source[0], color="tab:red", marker="o", s=25, label="start")
    ax.scatter(*source[-1], color="tab:red", marker="s", s=25, label="end")
    equal_axes(ax, source, labels=view.labels)
    ax.set_title(f"{report['from']}: demonstration ({recording.path.frame} frame)", fontsize=9)
    ax.legend(loc="upper left", fontsize=8)


def _target(ax, result) -> None:
    from stx.core.plotting import draw_cell_sides, equal_axes

    report = result.report
    target = result.target_path.positions
    tool = result.platform.tool_positions(result.trajectory.positions)
    fitted = "fit_workspace" in report
    ax.plot(*target.T, color="tab:blue", lw=2.5, alpha=0.45,
            label="target path, fitted" if fitted else "target path, registered")
    ax.plot(*tool.T, color="black", lw=0.8, label="program's tool path")
    ax.scatter(*tool[0], color="black", marker="o", s=25)
    if report.get("stop_times"):  # where the program comes to rest on the way
        at = np.searchsorted(result.trajectory.t, report["stop_times"]).clip(0, len(tool) - 1)
        ax.scatter(*tool[at].T, s=14, color="tab:red", label=f"at rest ({len(at)})")
    if "goal" in report:
        ax.scatter(*report["goal"], s=90, marker="*", color="tab:orange", edgecolor="black",
                   linewidth=0.5, label="goal")
    excursion = report.get("excursion")
    if excursion and excursion["max"] >= EXCURSION_MARKED:
        # the program's move that leaves the path farthest starts at excursion["t"]
        start = min(np.searchsorted(result.trajectory.t, excursion["t"]), len(tool) - 1)
        ax.scatter(*tool[start], s=40, marker="x", color="tab:orange",
                   label=f"leaves the path by up to {1000 * excursion['max']:.0f} mm "
                         f"(t = {excursion['t']:.1f} s)")
    equal_axes(ax, target, tool, *([np.array([report["goal"]])] if "goal" in report else []))
    if "cell" in report:
        draw_cell_sides(ax, report["cell"]["cell"])
    title = f"{report['to']}: base frame"
    if fitted:
        fit = report["fit_workspace"]
        shift = 1000 * np.asarray(fit.get("shift", (0.0, 0.0, 0.0)), dtype=float)
        title += (f"\nfitted: x{fit.get('scale_factor', 1.0):.3f}, shifted "
                  f"{np.linalg.norm(shift):.0f} mm")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left", fontsize=8)


def _deviation(ax, result) -> None:
    t = result.target_path.t
    if result.deviation is not None:
        ax.plot(t, 1000 * result.deviation, color="tab:purple", lw=1)
    ax.set_xlabel("demonstration time (s)")
    ax.set_ylabel("deviation (mm)")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.set_title("distance of each target point to the program's tool path", fontsize=9)
