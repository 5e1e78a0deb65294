"""``stx verify --plot``: a program's tool path, its joint speeds against the limits and its
joint positions within their ranges."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .deviation import dense_joint_path
from .plotting import draw_cell_sides, equal_axes, joint_traces, pyplot, save_figure
from .verification import Verification, segment_speeds

def plot_verification(platform, report: Verification, path, cell=None, program=None):
    """Three panels into ``path`` (PNG):

    * the tool path of the program's joint moves (base frame, metres); with a
      :class:`~stx.core.cell.Cell`, its sides, and the points (tool, or a joint's
      origin) where the arm leaves it, in red;
    * each joint's speed between consecutive positions as a fraction of its limit;
    * each joint's position within its range (0 at the lower limit, 1 at the upper).

    ``program``, the file verified, names the figure.
    """
    return save_figure(draw_verification(platform, report, cell, program), path)


def draw_verification(platform, report: Verification, cell=None, program=None):
    """The figure of :func:`plot_verification` (a matplotlib Figure, not yet saved)."""
    plt = pyplot()
    trajectory = report.trajectory
    fig = plt.figure(figsize=(14, 6.5))
    grid = fig.add_gridspec(2, 2, width_ratios=(1, 1.25), hspace=0.35, wspace=0.12)
    _tool_path(fig.add_subplot(grid[:, 0], projection="3d"), platform, trajectory, cell)
    speeds, positions = fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    names = list(trajectory.joint_names)
    if len(trajectory) > 1:
        middle = (trajectory.t[1:] + trajectory.t[:-1]) / 2
        joint_traces(speeds, middle, segment_speeds(trajectory) / platform.limits.velocity, names)
    limits = platform.limits
    joint_traces(positions, trajectory.t,
            (trajectory.positions - limits.lower) / (limits.upper - limits.lower), names)
    speeds.axhline(1.0, color="black", ls="--", lw=1, label="limit")
    speeds.set_ylim(0.0, 1.15)
    speeds.set_ylabel("speed / limit")
    speeds.set_title("joint speed between consecutive positions (mean over each segment)",
                     fontsize=9)
    for value in (0.0, 1.0):
        positions.axhline(value, color="black", ls="--", lw=1)
    positions.set_ylim(-0.08, 1.08)
    positions.set_ylabel("position in range")
    positions.set_xlabel("time (s)")
    positions.set_title("joint position: 0 at the lower limit, 1 at the upper", fontsize=9)
    speeds.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    verdict = "OK" if report.ok else f"{len(report.violations)} violations"
    name = Path(program).name if program is not None else "program"
    fig.suptitle(f"{name} on {platform.name}: {len(trajectory)} positions, "
                 f"{trajectory.t[-1] - trajectory.t[0]:.1f} s, {verdict}", fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.9, top=0.9, bottom=0.08)
    return fig


def _tool_path(ax, platform, trajectory, cell) -> None:
    dense, _ = dense_joint_path(trajectory.positions)
    tool = platform.tool_positions(dense)
    ax.plot(*tool.T, color="black", lw=1, label="tool path")
    shown = [tool]
    if cell is not None:
        from .cell import checked_points

        names, depth = cell.depths(platform, dense)
        out = depth > 0                                            # (n, points)
        if out.any():
            _, frames = checked_points(platform)
            origins = platform.fk_all(dense[out.any(axis=1)])[:, frames][..., :3, 3]
            outside = origins[out[out.any(axis=1)]]                # (m, 3)
            which = [names[k] for k in np.flatnonzero(out.any(axis=0))]
            ax.scatter(*outside.T, s=4, color="tab:red",
                       label=f"outside the cell ({', '.join(which)})")
            shown.append(outside)
    equal_axes(ax, *shown)
    if cell is not None:
        draw_cell_sides(ax, cell.to_dict())
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("tool path of the joint moves (base frame)", fontsize=9)
