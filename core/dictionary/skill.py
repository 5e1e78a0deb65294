"""Skills: a path coded as sparse weights over a dictionary, and back.

:func:`encode_path` cuts a :class:`~stx.core.path.CartesianPath` into
windows (:mod:`.windows`), codes each by the Lasso (:mod:`.coding`) against
the dictionary's basis rollouts and quantises the weights to float16.
Windows relative to their start are coded in closed loop: each window is
taken relative to where the *decoded* previous window ended, so rounding
and coding errors never accumulate and no per-window offset is stored.
Windows relative to their mean store that mean (float32).

:func:`decode_skill` rebuilds the path as the weighted combination of the
bases' DMP rollouts (thesis eq. 3.41), optionally with a new start, a new
goal (every basis DMP is moved by the one similarity that maps the skill's
start-to-goal displacement onto the new one, see :mod:`.dmp`) and a time
scale, at the original time stamps or at a given rate.

Stored bytes (:attr:`Skill.payload_bytes`): the support of each window as
packed bits (K bits per window), one float16 per non-zero weight, the start
point (3 float64) or the window means (3 float32 each), and the time base.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..path import CartesianPath
from ..validation import is_real_number
from .coding import SparseCoder
from .windows import WindowSpec, reassemble, resample_windows

#: Time stamps count as uniform when each lies within this fraction of the step, or within
#: TIME_RESOLUTION, of the uniform grid from the first to the last: a path CSV's stamps
#: have 6 decimals (what stx export writes), so a 120 Hz clip's steps differ by 1e-6 s,
#: and storing all its stamps cost 8 bytes a sample for nothing.
UNIFORM_TOLERANCE = 1e-6
TIME_RESOLUTION = 1e-6
DEFAULT_TOLERANCE = 0.001  # metres, when no budget is given
#: Samples a decoded path holds at most: a day at 100 Hz (a 40 s skill stretched 1000
#: times at 10 kHz asked for 403 million, gigabytes).
MAX_DECODED_ROWS = 86400 * 100
#: window durations (s) a tolerance-budgeted encoding chooses from, and the fixed default
WINDOW_CHOICES = (0.2, 0.25, 0.3, 0.4, 0.5)
DEFAULT_WINDOW = 0.3


@dataclass(frozen=True, eq=False)
class Skill:
    """A coded motion.

    Attributes
    ----------
    dictionary_id : str
        Id of the dictionary the codes refer to.
    platform : str
        Source platform (whose dictionary and frame).
    frame : str
        Frame of the decoded path (the source platform's base frame).
    window : WindowSpec
    t0 : float
        First time stamp, seconds.
    n_samples : int
        Samples of the original path.
    dt : float or None
        Sample interval when the original stamps were uniform, seconds.
    times : ndarray or None, shape (n_samples,)
        The original stamps when they were not uniform, seconds.
    support : ndarray of bool, shape (n_windows, n_bases)
    values : ndarray of float16, shape (support.sum(),)
        Non-zero weights, window by window, in basis order.
    anchor : ndarray, shape (3,)
        Start point of the path (metres, float64).
    offsets : ndarray of float32, shape (n_windows, 3) or None
        Window means, for dictionaries relative to the mean.
    budget : dict
        ``{"nnz": k}`` or ``{"tol": metres}``.
    stats : dict
        Facts from encoding (``rmse``, ``max_error`` in metres, ...).
    platform_parameters : dict
        The keyword arguments of the platform model the path was measured with
        (a human arm's ``asf``), when they are not the defaults; JSON values.
    """

    dictionary_id: str
    platform: str
    frame: str
    window: WindowSpec
    t0: float
    n_samples: int
    dt: float | None
    times: np.ndarray | None
    support: np.ndarray
    values: np.ndarray
    anchor: np.ndarray
    offsets: np.ndarray | None = None
    budget: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    platform_parameters: dict = field(default_factory=dict)

    def __post_init__(self):
        support = np.asarray(self.support, dtype=bool)
        values = np.asarray(self.values, dtype=np.float16)
        if support.ndim != 2:
            raise InputError(f"skill support must be 2-D (windows x bases), got {support.shape}")
        if values.shape != (int(support.sum()),):
            raise InputError(f"skill has {int(support.sum())} non-zero weights in its support "
                             f"but {values.size} values")
        if not np.isfinite(values).all():
            raise InputError("skill weights contain NaN or infinite values")
        anchor = np.asarray(self.anchor, dtype=float)
        if anchor.shape != (3,) or not np.isfinite(anchor).all():
            raise InputError(f"skill start point must be 3 finite numbers, got {anchor!r}")
        if self.offsets is not None:
            offsets = np.asarray(self.offsets, dtype=np.float32)
            if offsets.shape != (support.shape[0], 3) or not np.isfinite(offsets).all():
                raise InputError(f"skill window means must be finite, shape "
                                 f"({support.shape[0]}, 3), got {offsets.shape}")
            offsets = offsets.copy()
            offsets.setflags(write=False)
            object.__setattr__(self, "offsets", offsets)
        if self.n_samples < 1:
            raise InputError("a skill needs at least one time stamp")
        if self.times is None and self.n_samples > 1 and not (self.dt and self.dt > 0):
            raise InputError(f"a skill of {self.n_samples} samples needs a positive time step, "
                             f"got dt {self.dt!r}")
        if self.times is not None:
            times = np.array(self.times, dtype=float)
            times.setflags(write=False)
            object.__setattr__(self, "times", times)
        support, values, anchor = support.copy(), values.copy(), anchor.copy()
        for array in (support, values, anchor):  # a skill is a value: read-only copies
            array.setflags(write=False)
        object.__setattr__(self, "support", support)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "anchor", anchor)
        expected = self.window.count(self.duration) if self.n_samples > 1 else 1
        if support.shape[0] != expected:
            raise InputError(f"skill has {support.shape[0]} windows but its {self.duration:.6g} s "
                             f"need {expected} of {self.window.duration:g} s")

    # -- shape and size ---------------------------------------------------------------
    @property
    def n_windows(self) -> int:
        return self.support.shape[0]

    @property
    def n_bases(self) -> int:
        return self.support.shape[1]

    @property
    def nnz(self) -> int:
        return int(self.values.size)

    def original_times(self) -> np.ndarray:
        """The original time stamps, seconds, shape (n_samples,)."""
        if self.times is not None:
            return np.asarray(self.times, dtype=float)
        return self.t0 + self.dt * np.arange(self.n_samples)

    @property
    def duration(self) -> float:
        if self.times is not None:
            return float(self.times[-1] - self.times[0])
        return float(self.dt * (self.n_samples - 1)) if self.dt else 0.0

    def codes(self) -> np.ndarray:
        """Dense weights, shape (n_windows, n_bases), float64 (zeros off the support)."""
        dense = np.zeros(self.support.shape)
        dense[self.support] = self.values.astype(float)
        return dense

    @property
    def payload_bytes(self) -> int:
        """Bytes of the stored numbers (codes, support, start or means, time base)."""
        support_bytes = math.ceil(self.support.size / 8)
        value_bytes = 2 * self.nnz
        point_bytes = 24 if self.offsets is None else 12 * self.n_windows
        time_bytes = 24 if self.times is None else 8 * self.n_samples
        return support_bytes + value_bytes + point_bytes + time_bytes


# -- encoding -------------------------------------------------------------------------
def _time_base(t: np.ndarray):
    """(t0, dt, times): dt when the stamps are uniform, else the stamps themselves."""
    if t.size == 1:
        return float(t[0]), 0.0, None
    dt = float((t[-1] - t[0]) / (t.size - 1))
    grid = t[0] + dt * np.arange(t.size)
    if np.abs(t - grid).max() <= max(UNIFORM_TOLERANCE * dt, TIME_RESOLUTION):
        return float(t[0]), dt, None
    return float(t[0]), None, t.copy()


def _check_budget(nnz, tol, n_bases):
    if nnz is not None and tol is not None:
        raise InputError("give either a number of non-zeros or an error tolerance, not both")
    if nnz is not None:
        if int(nnz) != nnz or nnz < 0:
            raise InputError(f"the number of non-zeros must be a whole number >= 0, got {nnz!r}")
        return int(min(nnz, n_bases)), None
    tol = DEFAULT_TOLERANCE if tol is None else tol
    if not (is_real_number(tol) and tol >= 0):
        raise InputError(f"the error tolerance must be a finite number >= 0 metres, got {tol!r}")
    return None, float(tol)


def encode_path(path: CartesianPath, dictionary, nnz: int | None = None,
                tol: float | None = None, window: float | None = None,
                overlap: float = 0.0, platform: str | None = None) -> "Skill":
    """Code ``path`` on ``dictionary``.

    Parameters
    ----------
    path : CartesianPath
        Metres and seconds, in the dictionary platform's frame.
    dictionary : MotionDictionary
    nnz : int, optional
        At most this many non-zero weights per window.
    tol : float, optional
        Largest RMS error per window, metres (default 1 mm when neither
        budget is given).
    window : float, optional
        Window duration, seconds. Default: with a tolerance, the duration
        among :data:`WINDOW_CHOICES` whose skill meets it in the fewest bytes
        (short windows reach small errors, long ones cost fewer bytes; see
        benchmarks/bench_rate_distortion.py); with ``nnz``,
        :data:`DEFAULT_WINDOW`.
    overlap : float
        Seconds shared by consecutive windows.
    platform : str, optional
        Source platform name (default the dictionary's).

    Returns
    -------
    Skill, with ``stats`` holding the reconstruction ``rmse`` and
    ``max_error`` (metres) at the path's own time stamps.
    """
    if not isinstance(path, CartesianPath):
        raise InputError("encode_path needs a CartesianPath")
    for what, name in (("path is in frame", path.frame), ("platform is", platform)):
        if name and dictionary.platform and name != dictionary.platform:
            raise InputError(f"the {what} {name!r}, but dictionary {dictionary.id} is "
                             f"{dictionary.platform!r}'s")
    nnz, tol = _check_budget(nnz, tol, dictionary.n_bases)
    if len(path) < 2:
        raise InputError(f"a path needs at least 2 samples to be coded, got {len(path)}")
    if window is None and nnz is None:
        skills = []
        for duration in WINDOW_CHOICES:
            try:
                spec = WindowSpec(duration, float(overlap), dictionary.samples,
                                  dictionary.reference)
            except InputError:   # this overlap does not fit that duration's sample steps
                continue
            skills.append(_encode(path, dictionary, None, tol, spec.duration, overlap, platform))
        if not skills:
            raise InputError(f"an overlap of {overlap!r} s fits none of the window durations "
                             f"{', '.join(f'{d:g}' for d in WINDOW_CHOICES)} s; give --window")
        meeting = [s for s in skills if s.stats["rmse"] <= tol]
        if meeting:
            best = min(meeting, key=lambda s: (s.payload_bytes, s.stats["rmse"]))
        else:
            best = min(skills, key=lambda s: (s.stats["rmse"], s.payload_bytes))
        _warn_if_empty(best, path, tol)
        return best
    skill = _encode(path, dictionary, nnz, tol, DEFAULT_WINDOW if window is None else window,
                    overlap, platform)
    _warn_if_empty(skill, path, tol)
    return skill


def _warn_if_empty(skill, path, tol) -> None:
    """A tolerance that leaves a moving path without a single code is most likely
    millimetres given as metres: say so."""
    extent = float(np.ptp(path.positions, axis=0).max())
    if tol is not None and skill.nnz == 0 and extent > 0:
        warnings.warn(f"the tolerance {tol:g} m leaves no codes at all for a path "
                      f"{extent:.3g} m across (RMS error {skill.stats['rmse']:.3g} m): the "
                      "tolerance is in metres", stacklevel=3)


def _encode(path, dictionary, nnz, tol, window, overlap, platform) -> "Skill":
    """One encoding with a fixed window duration (see :func:`encode_path`)."""
    spec = WindowSpec(float(window), float(overlap), dictionary.samples, dictionary.reference)
    starts, windows = resample_windows(path.t, path.positions, spec)
    coder = SparseCoder(dictionary.atoms)
    atoms = dictionary.atoms.reshape(dictionary.n_bases, spec.samples, 3)
    hop_index = int(round(spec.hop_steps))
    support = np.zeros((len(starts), dictionary.n_bases), dtype=bool)
    values = []
    offsets = None if spec.reference == "start" else np.zeros((len(starts), 3), np.float32)
    anchor = np.array(path.positions[0], dtype=float)
    point = anchor.copy()
    for k, target in enumerate(windows):
        if offsets is not None:
            offsets[k] = target.mean(axis=0)
            point = offsets[k].astype(float)
        codes = coder.code((target - point).ravel(), nnz, tol)
        codes = codes.astype(np.float16).astype(float)
        support[k] = codes != 0
        values.append(codes[support[k]])
        if offsets is None:
            # closed loop: the next window starts where this one decodes to
            point = point + codes @ atoms[:, hop_index, :]
    t0, dt, times = _time_base(path.t)
    skill = Skill(dictionary.id, platform or dictionary.platform, path.frame, spec, t0, len(path),
                  dt, times, support, np.concatenate(values).astype(np.float16) if values
                  else np.zeros(0, np.float16), anchor, offsets,
                  {"nnz": nnz} if nnz is not None else {"tol": tol})
    decoded = decode_skill(skill, dictionary)
    error = np.linalg.norm(decoded.positions - path.positions, axis=1)
    stats = {"rmse": float(np.sqrt(np.mean(error ** 2))), "max_error": float(error.max()),
             "windows": skill.n_windows, "nnz": skill.nnz, "payload_bytes": skill.payload_bytes,
             "raw_float32_bytes": 12 * len(path)}
    object.__setattr__(skill, "stats", stats)
    return skill


# -- decoding -------------------------------------------------------------------------
def check_dictionary(skill: Skill, dictionary) -> None:
    """Refuse a dictionary the skill was not coded with (InputError)."""
    if dictionary.platform and skill.platform and dictionary.platform != skill.platform:
        raise InputError(f"dictionary {dictionary.id} is for platform {dictionary.platform!r}, "
                         f"not the skill's {skill.platform!r}")
    if dictionary.id != skill.dictionary_id:
        raise InputError(f"this skill was coded with dictionary {skill.dictionary_id}, not "
                         f"{dictionary.id} ({dictionary.platform}); decoding it with another "
                         "dictionary would give a wrong path")
    if dictionary.n_bases != skill.n_bases or dictionary.samples != skill.window.samples:
        raise InputError(f"skill expects {skill.n_bases} bases of {skill.window.samples} "
                         f"samples, the dictionary has {dictionary.n_bases} of "
                         f"{dictionary.samples}")


#: a new goal turns and scales the path only when the skill's start-to-goal displacement is
#: at least this fraction of its extent (a reach); otherwise (a cyclic motion such as
#: wiping, which ends near where it began) scaling by the ratio of displacements would
#: blow the motion up, so the path is translated and the rest of the goal offset blended in
REACH_FRACTION = 0.5


def _similarity(displacement, new_displacement, extent):
    """The similarity used for a new goal, or None when the skill is not a reach."""
    from .dmp import smallest_rotation

    old, new = np.linalg.norm(displacement), np.linalg.norm(new_displacement)
    if old < REACH_FRACTION * extent or old <= 1e-9 or new <= 1e-9:
        return None
    return (new / old) * smallest_rotation(displacement, new_displacement)


def _window_points(skill, codes, hop_values, start, S, p0):
    """Reference point of every window after the transform (metres, (n_windows, 3)).

    Windows relative to their start chain: each starts where the previous
    one is at the hop. Windows relative to their mean carry their mean.
    """
    if skill.offsets is not None:
        return start + (skill.offsets.astype(float) - p0) @ S.T
    steps = codes @ hop_values.reshape(skill.n_bases, 3)
    return start + np.vstack([np.zeros(3), np.cumsum(steps, axis=0)[:-1]])


def _reassembled(skill, dictionary, codes, S, start, time_scale, t_out):
    """Positions at ``t_out`` (seconds, already time-scaled) for transform ``S`` and ``start``."""
    spec = skill.window
    duration = spec.duration * time_scale
    bases_at = dictionary.rollout_function(None if S is None else S, duration)
    hop_values = bases_at(np.array([spec.hop / spec.duration]))[:, 0, :]
    points = _window_points(skill, codes, hop_values, start, np.eye(3) if S is None else S,
                            skill.anchor)
    scaled = WindowSpec(duration, spec.overlap * time_scale, spec.samples, spec.reference)
    starts = skill.t0 + scaled.hop * np.arange(skill.n_windows)

    def evaluate(k, u):
        return points[k] + np.einsum("i,imj->mj", codes[k], bases_at(u))

    return reassemble(t_out, starts, scaled, evaluate)


def decode_skill(skill: Skill, dictionary, goal=None, start=None, time_scale: float = 1.0,
                 rate: float | None = None) -> CartesianPath:
    """Rebuild a skill's path from the bases' DMP rollouts (eq. 3.41).

    Parameters
    ----------
    skill : Skill
    dictionary : MotionDictionary
        Must be the one the skill was coded with (else InputError).
    goal, start : array-like, shape (3,), optional
        New goal and start, metres. A new start alone translates the path.
        A new goal turns and scales a reach (a skill whose start-to-goal
        displacement is at least :data:`REACH_FRACTION` of its extent) about
        its start, every basis DMP moved by that one similarity, so its shape
        is kept; any other skill is translated and the remaining offset
        blended in along a minimum-jerk ramp, keeping its shape and size.
    time_scale : float
        Multiplies every duration (2 = twice as slow).
    rate : float, optional
        Output sample rate, Hz, from the start, and the end (a shorter last step where the
        duration is no multiple of the period); default the original time stamps (scaled).

    Returns
    -------
    CartesianPath in the skill's frame.
    """
    check_dictionary(skill, dictionary)
    if not (is_real_number(time_scale) and time_scale > 0):
        raise InputError(f"the time scale must be a positive number, got {time_scale!r}")
    if rate is not None and not (is_real_number(rate) and rate > 0):
        raise InputError(f"the output rate must be a positive number of Hz, got {rate!r}")
    rows = skill.n_samples if rate is None else skill.duration * time_scale * rate + 1
    if rows > MAX_DECODED_ROWS:
        raise InputError(f"{skill.duration * time_scale:.6g} s at {rate:g} Hz is {rows:.3g} "
                         f"samples; a decoded path holds at most {MAX_DECODED_ROWS:,}")
    codes = skill.codes()
    p0 = skill.anchor
    if rate is None:
        t_out = skill.t0 + (skill.original_times() - skill.t0) * time_scale
    else:
        span = skill.duration * time_scale
        t_out = skill.t0 + np.arange(int(math.floor(span * rate + 1e-9)) + 1) / rate
        if t_out[-1] < skill.t0 + span - 1e-9:  # the end, where a goal is, is always a sample
            t_out = np.append(t_out, skill.t0 + span)
    S, new_start, ramp_to = None, p0, None
    if goal is not None or start is not None:
        plain = _reassembled(skill, dictionary, codes, None, p0, 1.0, skill.original_times())
        p_end = plain[-1]
        new_start = p0 if start is None else _point(start, "start")
        new_goal = p_end + (new_start - p0) if goal is None else _point(goal, "goal")
        S = _similarity(p_end - p0, new_goal - new_start, float(np.ptp(plain, axis=0).max()))
        if S is None:
            # not a reach: translate it and blend the rest of the goal offset in over the
            # whole motion (minimum-jerk), so its shape and size are kept
            ramp_to = new_goal - (new_start + (p_end - p0))
    positions = _reassembled(skill, dictionary, codes, S, new_start, time_scale, t_out)
    if ramp_to is not None and t_out.size > 1:
        s = (t_out - t_out[0]) / (t_out[-1] - t_out[0])
        positions = positions + np.outer(10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, ramp_to)
    return CartesianPath(t_out, positions, frame=skill.frame)



def _point(value, what):
    p = np.asarray(value, dtype=float).reshape(-1)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise InputError(f"the new {what} must be 3 finite numbers (metres), got {value!r}")
    return p
