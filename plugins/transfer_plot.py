"""``stx transfer --plot``: the demonstration, the registered target path and the robot's tool path."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_transfer(recording, result, destination) -> Path:
    """Draw the source path (its frame) and, in the target's base frame, the
    registered path against the tool path of the written trajectory (and the
    cell's sides, if the transfer had one); PNG."""
    from stx.core.errors import InputError
    from stx.core.plotting import draw_cell_sides, equal_axes, pyplot, save_figure

    destination = Path(destination)
    if destination.suffix.lower() != ".png":
        raise InputError("the plot must be a .png file", source=destination)
    report = result.report
    platform_tool = result.trajectory.positions
    plt = pyplot()
    fig = plt.figure(figsize=(11, 5))
    left = fig.add_subplot(1, 2, 1, projection="3d")
    src = recording.path.positions
    left.plot(*src.T, color="tab:red", lw=1)
    left.set_title(f"{report['from']}: demonstration")
    right = fig.add_subplot(1, 2, 2, projection="3d")
    right.plot(*result.target_path.positions.T, color="tab:blue", lw=1, label="registered target path")
    tool = result.platform.tool_positions(platform_tool)
    right.plot(*tool.T, color="tab:green", lw=1, ls="--", label="program's tool path")
    if report.get("stop_times"):  # where the program comes to rest on the way
        at = np.searchsorted(result.trajectory.t, report["stop_times"]).clip(0, len(tool) - 1)
        right.scatter(*tool[at].T, s=12, color="tab:red", label=f"at rest ({len(at)})")
    right.set_title(f"{report['to']}: max deviation {1000 * report['max_deviation']:.2f} mm")
    equal_axes(left, src)
    equal_axes(right, result.target_path.positions, tool)
    if "cell" in report:
        draw_cell_sides(right, report["cell"]["cell"])
    right.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, destination)

