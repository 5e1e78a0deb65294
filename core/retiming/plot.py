"""``stx retime --plot``: a retimed motion's joints against every limit it was retimed within."""

from __future__ import annotations

import numpy as np

from ..plotting import joint_traces, pyplot, save_figure
from .check import CHECK_RATE, joint_motion

PANELS = (("position in range", "position: 0 at the lower limit, 1 at the upper"),
          ("velocity / limit", "velocity"),
          ("acceleration / limit", "acceleration"),
          ("jerk / limit", "jerk"))


def plot_retimed(retimed, path, title: str = ""):
    """Write the figure of :func:`draw_retimed` to ``path`` (PNG)."""
    return save_figure(draw_retimed(retimed, title), path)


def draw_retimed(retimed, title: str = ""):
    """Four panels against time, sampled at the check's rate (1 kHz) from the motion
    itself (the spline at s(t), not finite differences of samples): each joint's
    position within its range, and its velocity, acceleration and jerk as signed
    fractions of the limits (lines at +-1), with where it comes to rest on the way.

    ``retimed`` is a :class:`~stx.core.retiming.result.Retimed`.
    """
    plt = pyplot()
    limits = retimed.limits
    t = np.arange(int(np.ceil(retimed.duration * CHECK_RATE)) + 1) / CHECK_RATE
    q, qd, qdd, qddd, _ = joint_motion(retimed.path, retimed.timing, t)
    values = ((q - limits.lower) / (limits.upper - limits.lower), qd / limits.velocity,
              qdd / limits.acceleration, qddd / limits.jerk)
    fig, axes = plt.subplots(4, 1, figsize=(12, 10), sharex=True)
    names = list(retimed.joint_names)
    fractions = retimed.limit_fractions
    for k, (ax, value, (ylabel, name)) in enumerate(zip(axes, values, PANELS)):
        joint_traces(ax, t, value, names)
        bounds = (0.0, 1.0) if k == 0 else (-1.0, 1.0)
        for bound in bounds:
            ax.axhline(bound, color="black", ls="--", lw=1)
        ax.set_ylim(bounds[0] - 0.1, bounds[1] + 0.1)
        ax.set_ylabel(ylabel)
        if k:
            kind = name
            worst = max(names, key=lambda j: fractions[j][kind])
            name += f": at most {100 * fractions[worst][kind]:.1f} % of the limit ({worst})"
        ax.set_title(name, fontsize=9, loc="left")
        for stop in retimed.stop_times:
            ax.axvline(stop, color="tab:gray", lw=0.8, ls=":")
    axes[-1].set_xlabel("time (s)")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.suptitle(title or f"{len(retimed.path.points)} waypoints retimed: "
                 f"{retimed.duration:.2f} s", fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.9, top=0.93, bottom=0.06, hspace=0.3)
    return fig
