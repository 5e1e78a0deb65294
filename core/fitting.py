"""Shrink and shift a registered path until a robot's IK reaches every frame of it.

The search behind ``--fit-workspace`` that needs nothing but the IK's
verdict, which is exact about what the arm reaches with the orientation
asked for: the registered path is shrunk about its centroid by
``alpha <= 1`` and its centroid moved a fraction ``lam`` of the way towards
a ``centre`` of the workspace; for each ``lam`` in :data:`SHIFTS` a
search down :data:`SHRINKS`, refined by bisection, finds the largest
``alpha`` at which the IK reaches every frame, and the largest ``alpha``
wins (then the smallest shift; with several centres, each is tried). At the
largest ``alpha``, a bisection between the first shift that reached it and
the one before finds the least fraction of the way that does. Only the
registration's scale and translation change, never its rotation. With a
``pivot`` (a goal the path must keep) the same search shrinks the path about
that point instead and never shifts it, so the point stays put.

Used by :mod:`stx.plugins.fit` for any controller, and by an adapter whose
own fit (the HP3JC's distance field) cannot see every limit.

Units: metres.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import UnreachableError
from .path import CartesianPath
from .sim3 import Sim3

#: Fractions of the way from the path's centroid to the workspace centre tried.
SHIFTS = (0.0, 0.25, 0.5, 0.75, 1.0)
#: Bisection steps on the shrink factor (its resolution is 2**-STEPS or finer).
STEPS = 8
#: Bisection steps of the least-shift refinement on the whole path, where each question
#: is about every frame (2.7 s for CMU 13_17 on Baxter): the gap's 1/32.
REFINE_STEPS = 5
#: Shrink factors tried for each shift, largest first; the largest that fits is then
#: refined by bisection towards the one before it. With the tool's orientation held,
#: what the arm reaches need not grow as the path shrinks (every orientation of the
#: path must then be taken near one point), so a failure at the smallest does not
#: rule out the others (CMU 13_17 on Baxter with the hand's orientation: 0.80 fits,
#: 2**-STEPS does not; 124_01: 0.955 unmoved, where bisecting from 2**-STEPS found 0.91
#: moved 15 cm). Closely spaced near 1: a held orientation makes the fits patchy.
SHRINKS = (1.0, 0.95, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 2.0 ** -STEPS)
#: The search runs the IK on about this many frames of the path.
SEARCH_FRAMES = 120
#: Potential trajectories (x 50 samples) that locate the workspace centre.
CENTRE_TRAJECTORIES = 500


def fit_words(scale_factor: float, shift) -> str:
    """What a fit did, in words: ``scaled by 0.5218 about its centroid and shifted by
    (-66.4, 24.2, -66.1) mm``, leaving out a part that did nothing (a factor that
    rounds to 1, a shift under 0.05 mm) and never printing -0.0."""
    parts = []
    if round(float(scale_factor), 4) < 1.0:
        parts.append(f"scaled by {scale_factor:.4f} about its centroid")
    mm = [round(float(v) * 1000, 1) + 0.0 for v in shift]
    if any(mm):
        parts.append(f"shifted by ({mm[0]:.1f}, {mm[1]:.1f}, {mm[2]:.1f}) mm")
    return " and ".join(parts) or "moved by less than 0.05 mm"


@dataclass(frozen=True)
class Reach:
    """How much of a path the IK reached: ``frames``, ``unreachable``, ``worst_distance`` (m)."""

    frames: int
    unreachable: int
    worst_distance: float

    @property
    def reachable_fraction(self) -> float:
        return 1.0 - self.unreachable / self.frames if self.frames else 1.0

    @property
    def ok(self) -> bool:
        return self.unreachable == 0

    def to_dict(self) -> dict:
        return {"frames": self.frames, "unreachable": self.unreachable,
                "reachable_fraction": self.reachable_fraction,
                "worst_distance": self.worst_distance}


@dataclass(frozen=True, eq=False)
class IKFit:
    """What :func:`fit_by_ik` did: the path was scaled by ``scale_factor`` about
    ``centroid`` and moved by ``shift`` (m); ``transform`` is the adjusted
    source-to-robot similarity."""

    scale_factor: float
    shift: np.ndarray
    centroid: np.ndarray
    transform: Sim3
    before: Reach
    after: Reach
    #: what the path was fitted into, for the message
    into: str = "the workspace"
    #: the point (3,) metres the path was scaled about and that stayed put, if any
    #: (``shift`` is then what scaling about it implies: (1 - alpha) (pivot - centroid))
    pivot: np.ndarray | None = None
    #: what the pivot is, for the message
    pivot_name: str = "the fixed point"

    def message(self) -> str:
        return (f"fitted the path into {self.into}: {self._words()} "
                f"({self.before.unreachable} points were outside it, worst "
                f"{self.before.worst_distance * 1000:.1f} mm)")

    def _words(self) -> str:
        if self.pivot is None:
            return fit_words(self.scale_factor, self.shift)
        x, y, z = (round(float(v) * 1000, 1) + 0.0 for v in self.pivot)
        return (f"scaled by {self.scale_factor:.4f} about {self.pivot_name} "
                f"({x:.1f}, {y:.1f}, {z:.1f}) mm, which stays put")

    def to_dict(self) -> dict:
        about = {} if self.pivot is None else {"pivot": self.pivot.tolist(),
                                                "pivot_name": self.pivot_name}
        return {"scale_factor": self.scale_factor, "shift": self.shift.tolist(),
                "centroid": self.centroid.tolist(), "transform": self.transform.to_dict(),
                "before": self.before.to_dict(), "after": self.after.to_dict(),
                "method": "ik bisection", **about}


def adjusted(transform: Sim3, alpha: float, centroid, shift) -> Sim3:
    """``x -> alpha (T(x) - centroid) + centroid + shift`` as one similarity."""
    centroid = np.asarray(centroid, dtype=float)
    return Sim3(alpha * transform.scale, transform.rotation,
                alpha * transform.translation + (1 - alpha) * centroid + np.asarray(shift))


def workspace_centre(platform, cell=None) -> np.ndarray:
    """Mean tool point (3,) metres of ``platform``'s potential trajectories (seeded);
    with a :class:`~stx.core.cell.Cell`, of those inside it (UnreachableError if none is)."""
    cloud = platform.potential_trajectories(CENTRE_TRAJECTORIES, 50, seed=0).reshape(-1, 3)
    if cell is not None:
        cloud = cloud[cell.contains(cloud)]
        if not len(cloud):
            raise UnreachableError(f"the cell ({cell.describe()}) holds none of "
                                   f"{platform.name}'s workspace")
    return cloud.mean(axis=0)


def boundary(fits_at, good: float, bad: float, steps: int = STEPS) -> float:
    """Bisection between ``good`` (where ``fits_at`` holds) and ``bad`` (where it does
    not), ``steps`` times: the last value at which it held, within |bad - good| 2**-steps."""
    for _ in range(steps):
        mid = 0.5 * (good + bad)
        if fits_at(mid):
            good = mid
        else:
            bad = mid
    return good


def _largest_shrink(fits_at, top: float = 1.0, floor: float | None = None) -> float | None:
    """The largest of ``top`` and the factors of :data:`SHRINKS` below it at which
    ``fits_at(alpha)`` holds, refined by bisection towards the next larger one (which
    does not); None if none does. With ``floor`` (a factor another shift reached), the
    grid stops at the first factor not above it, whose bisection may still reach
    ``floor``: a smaller factor cannot win. The bisections stay on the same points as
    without ``floor``, so two shifts that reach the same factor tie."""
    grid = [top, *(a for a in SHRINKS if a < top)]
    if floor is not None:
        below = [a for a in grid if a <= floor]
        grid = [a for a in grid if a > floor] + below[:1]
    above = None
    for alpha in grid:
        if fits_at(alpha):
            break
        above = alpha
    else:
        return None
    return alpha if above is None else boundary(fits_at, alpha, above)


def _candidates(fits, transform: Sim3, centroid, towards, every: int, progress=None,
                floor: float | None = None, shifts=SHIFTS) -> list:
    """``[(alpha, |shift|, shift)]``: for each fraction of ``shifts`` of the way
    ``towards`` (3,) metres, the largest shrink factor at which ``fits(sim, every)``
    holds (:func:`_largest_shrink`), where it is no smaller than any found before (nor
    than ``floor``); then, at the largest factor found, also the least fraction that
    takes it, by bisection between the grid's fraction that first reached it and the
    one before (the grid's shift stays a candidate in case the whole path needs more).
    The search ends at the first fraction at which the path fits unshrunk."""
    distance = float(np.linalg.norm(towards))
    found = []
    first = None  # where the largest factor so far was first reached
    for done, lam in enumerate(shifts):
        if progress is not None:
            progress(done / len(shifts))
        shift = lam * towards
        lo = _largest_shrink(lambda alpha: fits(adjusted(transform, alpha, centroid, shift),
                                                every), floor=floor)
        if lo is None or (floor is not None and lo < floor):
            continue
        if not found or lo > floor:
            first = done
        floor = lo
        found.append((lo, lam * distance, shift))
        if lo == 1.0:
            break
    if first:
        least = boundary(lambda x: fits(adjusted(transform, floor, centroid, x * towards),
                                         every), shifts[first], shifts[first - 1])
        found.append((floor, least * distance, least * towards))
    return found


def fit_by_ik(solve: Callable[[CartesianPath], Reach],
              registered: Callable[[Sim3], CartesianPath], transform: Sim3, centre,
              name: str = "the robot", hint: str = "",
              reaches: Callable[[CartesianPath], bool] | None = None,
              before: Reach | None = None, progress=None,
              into: str | None = None, frame_wise: bool = False, pivot=None,
              pivot_name: str = "the fixed point") -> tuple[Sim3, IKFit]:
    """``(adjusted Sim3, IKFit)`` such that ``solve`` reaches every frame of ``registered(T)``.

    Parameters
    ----------
    solve : callable
        ``solve(path)`` runs the IK on a CartesianPath (metres, robot base
        frame) and returns a :class:`Reach`.
    registered : callable
        Maps a source-to-robot Sim3 to the path in the robot's frame.
    transform : Sim3
        The registration to adjust.
    centre : array (3,) or (k, 3)
        A point deep in the workspace (metres) the path may be moved towards,
        or several, each tried in turn (the least-shrunk fit wins, then the
        smallest shift).
    name : str
        The robot, for the error message.
    hint : str
        Appended to the error message (what else the user might change).
    reaches : callable, optional
        ``reaches(path)``: whether ``solve(path)`` would reach every frame, for
        the search's many yes-or-no questions (an IK may stop at the first
        frame it cannot reach); by default ``solve(path).ok``.
    before : Reach, optional
        ``solve(registered(transform))`` when the caller has it already.
    progress : callable, optional
        Called with the fraction of the search done, in [0, 1].
    into : str, optional
        What the path is fitted into, for the messages (default ``"NAME's workspace"``).
    frame_wise : bool
        Whether the IK's verdict on a frame does not depend on the frames before it
        (a closed-form IK): then the subsample's answers hold for its frames, and where
        they find no fit the whole path is not searched as well.
    pivot : array (3,), optional
        A point (metres, robot frame) that must stay put, such as the path's end at
        a goal: the path is then only scaled about it, ``x -> pivot + alpha (T(x) -
        pivot)`` with the largest ``alpha`` in (0, 1] found, never shifted, and
        ``centre`` is not used.
    pivot_name : str
        What ``pivot`` is, for the messages.

    Raises UnreachableError if even the smallest path at ``centre`` (about ``pivot``)
    is out of reach.
    """
    into = into or f"{name}'s workspace"
    if reaches is None:
        def reaches(path) -> bool:
            return solve(path).ok

    asked: dict = {}  # the searches on the subsample and on the whole path ask again

    def fits(sim, every: int) -> bool:
        key = (sim.scale, *sim.translation.tolist(), every)
        if key not in asked:
            path = registered(sim)
            asked[key] = reaches(path.every(every) if every > 1 else path)
        return asked[key]

    as_registered = registered(transform)
    if before is None:
        before = solve(as_registered)
    # the search looks at a subsample (IK of out-of-reach frames is the slow case); its
    # fits are checked on every frame and shrunk further if needed. An IK whose answer
    # depends on the frames before (warm starts, redundancy resolution) may miss frames
    # of the subsample it reaches along the whole path (CMU 14_20 on Baxter with the
    # hand's orientation: nothing fits every 38th frame, the whole path fits at 0.99), so
    # where the subsample finds no fit, the search asks the whole path before giving up
    # (unless ``frame_wise``: the HP3JC's closed form would take 25 s more to fail).
    every = max(1, len(as_registered) // SEARCH_FRAMES)
    centroid = as_registered.positions.mean(axis=0)
    if pivot is None:
        origin, shifts, where = centroid, SHIFTS, "at its centre"
        centres = np.atleast_2d(np.asarray(centre, dtype=float))
    else:
        origin, shifts = np.asarray(pivot, dtype=float), (0.0,)
        centres, where = origin[None], f"about {pivot_name}"
    rounds = (every, 1) if every > 1 and not frame_wise else (every,)
    for r, step in enumerate(rounds):
        part = None if progress is None else (
            lambda f, r=r: progress((r + f) / len(rounds)))
        candidates = _shift_candidates(fits, transform, origin, centres, step, part, shifts)
        best = _verified(fits, transform, origin, candidates)
        if best is not None:
            alpha, shift = best
            sim = adjusted(transform, alpha, origin, shift)
            if progress is not None:
                progress(1.0)
            # the report's shift is about the centroid, as every fit's
            shift = np.asarray(shift, dtype=float) + (1.0 - alpha) * (origin - centroid)
            return sim, IKFit(alpha, shift, centroid, sim, before,
                              Reach(len(as_registered), 0, 0.0), into,
                              None if pivot is None else origin, pivot_name)
    if not candidates:
        raise UnreachableError(f"the path does not fit {into} even shrunk "
                               f"{2 ** STEPS} times {where}{hint}")
    alpha, _, shift = max(candidates, key=lambda c: c[0])
    after = solve(registered(adjusted(transform, alpha, origin, shift)))
    raise UnreachableError(f"the path does not fit {into}: "
                           f"{after.unreachable} of {after.frames} points stay out of reach{hint}")


def _shift_candidates(fits, transform, centroid, centres, every: int, progress=None,
                      shifts=SHIFTS) -> list:
    """:func:`_candidates` towards each of ``centres`` (k, 3) in turn (the fractions
    ``shifts`` of the way), each search only above the best shrink factor found before it."""
    candidates = []
    for k, target in enumerate(centres):
        part = None if progress is None else (
            lambda f, k=k: progress((k + f) / len(centres)))
        floor = max((c[0] for c in candidates), default=None)
        candidates += _candidates(fits, transform, centroid, target - centroid, every, part,
                                  floor, shifts)
    return candidates


def _verified(fits, transform, centroid, candidates):
    """``(alpha, shift)``: the best of ``candidates`` on every frame, or None.

    Largest alpha first, then the smallest shift: each is checked on the whole path;
    where frames between the subsample's stay out of reach, the same search down
    SHRINKS on the whole path below it finds how far that shift must shrink, and the
    best wins. Where the path fits unshrunk at a shift but not at a smaller one in the
    same direction (frames between the subsample's), a bisection on the whole path
    between the two finds the least shift that fits."""
    best, missed = None, []
    for alpha, _, shift in sorted(candidates, key=lambda c: (-c[0], c[1])):
        if best is not None and alpha <= best[0]:
            break
        if not fits(adjusted(transform, alpha, centroid, shift), 1):
            if alpha == 1.0:
                missed.append(np.asarray(shift, dtype=float))
            alpha = _largest_shrink(lambda a: fits(adjusted(transform, a, centroid, shift), 1),
                                    alpha, None if best is None else best[0])
            if alpha is None or (best is not None and alpha <= best[0]):
                continue
        if best is None or alpha > best[0]:
            best = (alpha, shift)
    if best is not None and best[0] == 1.0 and missed:
        return 1.0, _least_shift(fits, transform, centroid, np.asarray(best[1], float), missed)
    return best


def _least_shift(fits, transform, centroid, shift, missed) -> np.ndarray:
    """The least shift (3,) on the segment from the largest of ``missed`` (shifts at
    which the whole path does not fit unshrunk) in the direction of ``shift`` (at which
    it does) to ``shift``, by REFINE_STEPS bisections on the whole path."""
    norm = float(np.linalg.norm(shift))
    along = [m for m in missed if np.linalg.norm(m) < norm and
             np.linalg.norm(np.cross(m, shift)) <= 1e-9 * norm * max(norm, 1e-300)]
    if not along:
        return shift
    start = max(along, key=lambda m: float(np.linalg.norm(m)))
    x = boundary(lambda f: fits(adjusted(transform, 1.0, centroid, start + f * (shift - start)),
                                 1), 1.0, 0.0, REFINE_STEPS)
    return start + x * (shift - start)
