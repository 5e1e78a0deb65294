"""Fixed-duration windows: how a path of any length becomes a sequence of codes.

A path is cut into windows of ``duration`` seconds that start every
``hop = duration - overlap`` seconds. Each window is resampled (cubic
spline) to the dictionary's ``samples`` points, evenly spaced from its start
to its end, and expressed relative to its own start (the default) or its
own mean. Past the end of the path the motion continues at its final
velocity (only to fill the last window; decoding stops at the path's end).

Reassembly is the inverse: each decoded window (relative coordinates, in
metres) is placed back at its start time, added to its reference point, and
where two windows overlap they are cross-faded with a raised-cosine weight.

Window-relative times are fractions ``u`` in [0, 1] of the window's duration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..validation import is_real_number

REFERENCES = ("start", "mean")


@dataclass(frozen=True)
class WindowSpec:
    """How a path is windowed.

    Parameters
    ----------
    duration : float
        Window length, seconds (> 0).
    overlap : float
        Seconds shared by consecutive windows, in [0, duration). The hop
        ``duration - overlap`` must be a whole number of the window's sample
        steps, so that the start of a window is one of its predecessor's
        samples.
    samples : int
        Points per resampled window (the dictionary's window length, >= 4).
    reference : {"start", "mean"}
        Windows are expressed relative to their first sample or their mean.
    """

    duration: float = 0.3
    overlap: float = 0.0
    samples: int = 33
    reference: str = "start"

    def __post_init__(self):
        if not (is_real_number(self.duration) and self.duration > 0):
            raise InputError(f"window duration must be a positive number of seconds, "
                             f"got {self.duration!r}")
        if not (is_real_number(self.overlap) and 0 <= self.overlap < self.duration):
            raise InputError(f"window overlap must be in [0, {self.duration:g}) s, "
                             f"got {self.overlap!r}")
        if not isinstance(self.samples, (int, np.integer)) or self.samples < 4:
            raise InputError(f"a window needs at least 4 samples, got {self.samples!r}")
        object.__setattr__(self, "duration", float(self.duration))  # numpy's numbers too
        object.__setattr__(self, "overlap", float(self.overlap))
        object.__setattr__(self, "samples", int(self.samples))
        if self.reference not in REFERENCES:
            raise InputError(f"window reference must be one of {REFERENCES}, "
                             f"got {self.reference!r}")
        steps = self.hop_steps
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise InputError(
                f"a hop of {self.hop:g} s is not a whole number of the window's sample steps "
                f"({self.duration / (self.samples - 1):g} s); choose the overlap as a multiple "
                f"of duration / (samples - 1)")

    @property
    def hop(self) -> float:
        """Seconds between the starts of consecutive windows."""
        return self.duration - self.overlap

    @property
    def hop_steps(self) -> float:
        """The hop in sample steps of a resampled window."""
        return self.hop / self.duration * (self.samples - 1)

    @property
    def fractions(self) -> np.ndarray:
        """Sample positions within a window, fractions of its duration, shape (samples,)."""
        return np.linspace(0.0, 1.0, self.samples)

    def count(self, span: float) -> int:
        """Number of windows that cover ``span`` seconds (at least one)."""
        if span <= self.duration:
            return 1
        return 1 + int(math.ceil((span - self.duration) / self.hop - 1e-9))

    def starts(self, t0: float, span: float) -> np.ndarray:
        """Start times of the windows covering [t0, t0 + span], seconds."""
        return t0 + self.hop * np.arange(self.count(span))

    def to_dict(self) -> dict:
        return {"duration": float(self.duration), "overlap": float(self.overlap),
                "samples": int(self.samples), "reference": self.reference}

    @classmethod
    def from_dict(cls, data: dict) -> "WindowSpec":
        return cls(float(data["duration"]), float(data["overlap"]), int(data["samples"]),
                   str(data["reference"]))


def resample_windows(t, positions, spec: WindowSpec) -> tuple[np.ndarray, np.ndarray]:
    """Cut a path into windows resampled to ``spec.samples`` points.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Increasing time stamps, seconds (n >= 2).
    positions : ndarray, shape (n, 3)
        Metres.

    Returns
    -------
    starts : ndarray, shape (n_windows,)
        Window start times, seconds.
    windows : ndarray, shape (n_windows, samples, 3)
        Absolute positions (metres) at each window's sample times; past the
        end of the path, the final velocity is continued.
    """
    from scipy.interpolate import CubicSpline

    t = np.asarray(t, dtype=float)
    positions = np.asarray(positions, dtype=float)
    if t.size < 2:
        raise InputError(f"a path needs at least 2 samples to be windowed, got {t.size}")
    starts = spec.starts(float(t[0]), float(t[-1] - t[0]))
    times = starts[:, None] + spec.duration * spec.fractions[None, :]
    spline = CubicSpline(t, positions, axis=0)
    flat = times.ravel()
    inside = np.minimum(flat, t[-1])
    # past the end the path continues at its final velocity: a C1 continuation that a
    # window can follow, where holding the last position would put a kink in it
    windows = spline(inside) + np.outer(flat - inside, spline(t[-1], 1))
    return starts, windows.reshape(times.shape + (3,))


def relative(windows: np.ndarray, reference: str) -> tuple[np.ndarray, np.ndarray]:
    """Windows relative to their reference point.

    Parameters
    ----------
    windows : ndarray, shape (n_windows, samples, 3), metres

    Returns
    -------
    shapes : ndarray, shape (n_windows, samples, 3)
    points : ndarray, shape (n_windows, 3)
        The reference points (first sample or mean), metres.
    """
    windows = np.asarray(windows, dtype=float)
    points = windows[:, 0, :] if reference == "start" else windows.mean(axis=1)
    return windows - points[:, None, :], points.copy()


def crossfade_weights(u: np.ndarray, spec: WindowSpec, first: bool, last: bool) -> np.ndarray:
    """Blend weight of a window at fractions ``u`` of its duration, shape like ``u``.

    1 in the window's own part, a raised-cosine ramp over the overlaps; the
    weights of two overlapping windows sum to 1.
    """
    w = np.ones_like(u, dtype=float)
    if spec.overlap <= 0:
        return w
    ramp = spec.overlap / spec.duration
    if not first:
        rising = u < ramp
        w[rising] = 0.5 - 0.5 * np.cos(np.pi * u[rising] / ramp)
    if not last:
        falling = u > 1 - ramp
        w[falling] = 0.5 + 0.5 * np.cos(np.pi * (u[falling] - (1 - ramp)) / ramp)
    return w


def reassemble(t_out, starts, spec: WindowSpec, evaluate) -> np.ndarray:
    """Positions at times ``t_out`` from decoded windows.

    Parameters
    ----------
    t_out : ndarray, shape (m,)
        Seconds, within [starts[0], starts[-1] + duration].
    starts : ndarray, shape (n_windows,)
    spec : WindowSpec
    evaluate : callable
        ``evaluate(k, u)`` gives window ``k``'s absolute positions (metres,
        shape (len(u), 3)) at fractions ``u`` of its duration.

    Returns
    -------
    ndarray, shape (m, 3), metres.
    """
    t_out = np.asarray(t_out, dtype=float)
    n = len(starts)
    total = np.zeros((t_out.size, 3))
    weight = np.zeros(t_out.size)
    eps = 1e-9 * max(1.0, spec.duration)
    for k in range(n):
        lo = np.searchsorted(t_out, starts[k] - eps, side="left")
        hi = np.searchsorted(t_out, starts[k] + spec.duration + eps, side="right")
        if hi <= lo:
            continue
        u = np.clip((t_out[lo:hi] - starts[k]) / spec.duration, 0.0, 1.0)
        w = crossfade_weights(u, spec, first=k == 0, last=k == n - 1)
        total[lo:hi] += w[:, None] * evaluate(k, u)
        weight[lo:hi] += w
    missing = weight <= 0
    if missing.any():
        raise InputError(f"time {t_out[np.argmax(missing)]:.6g} s lies outside the windows "
                         f"({starts[0]:.6g}..{starts[-1] + spec.duration:.6g} s)")
    return total / weight[:, None]
