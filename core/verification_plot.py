"""``stx verify --plot``: a program's tool path and its joint speeds against the limits."""

from __future__ import annotations

import numpy as np

from .deviation import dense_joint_path
from .plotting import draw_cell_sides, equal_axes, pyplot, save_figure
from .verification import Verification, segment_speeds


def plot_verification(platform, report: Verification, path, cell=None):
    """Two panels into ``path``: the tool path of the program's joint moves (base frame,
    metres; with a :class:`~stx.core.cell.Cell`, its sides and the stretches outside it
    in red) and each joint's segment speed as a fraction of its limit against time."""
    plt = pyplot()
    trajectory = report.trajectory
    dense, _ = dense_joint_path(trajectory.positions)
    tool = platform.tool_positions(dense)
    fig = plt.figure(figsize=(12, 5))
    left = fig.add_subplot(1, 2, 1, projection="3d")
    left.plot(*tool.T, color="tab:green", lw=1, label="tool path")
    if cell is not None:
        names, depth = cell.depths(platform, dense)
        out = depth.max(axis=1) > 0
        if out.any():
            left.scatter(*tool[out].T, s=3, color="tab:red", label="outside the cell")
    equal_axes(left, tool)
    if cell is not None:
        draw_cell_sides(left, cell.to_dict())
    left.legend(loc="upper left", fontsize=8)
    verdict = "OK" if report.ok else f"{len(report.violations)} violations"
    left.set_title(f"{platform.name}: {len(trajectory)} positions, {verdict}")
    right = fig.add_subplot(1, 2, 2)
    if len(trajectory) > 1:
        middle = (trajectory.t[1:] + trajectory.t[:-1]) / 2
        fraction = segment_speeds(trajectory) / platform.limits.velocity
        for j, name in enumerate(trajectory.joint_names):
            right.plot(middle, fraction[:, j], lw=1, label=name)
    right.axhline(1.0, color="black", ls="--", lw=1, label="limit")
    right.set_xlabel("time (s)")
    right.set_ylabel("speed / limit")
    right.set_ylim(bottom=0.0)
    right.legend(loc="upper right", fontsize=8, ncol=2)
    right.set_title("joint speeds between positions")
    fig.tight_layout()
    return save_figure(fig, path)
