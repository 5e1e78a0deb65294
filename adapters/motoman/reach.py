"""Reachability of a registered path and fitting it into the workspace (issue 6, req. 3).

::

    report = reach_report(robot, ik_result)                # counts, worst distance
    adjusted, fit = fit_workspace(robot, source_path, source2robot, orientation="free")

Whether a frame is reachable is the IK's verdict (exact). How far outside
the workspace it is comes from the signed distance field of
:mod:`.workspace` (accurate to a few millimetres): of the tool point when
the orientation is free, of the wrist centre when it is given.

:func:`fit_workspace` changes only the registration's scale and translation
(never its rotation): the registered path is shrunk about its centroid by a
factor ``alpha <= 1`` and shifted by ``delta`` (metres) until every point is
inside the workspace by ``margin``; it keeps the largest ``alpha`` for
which some shift works (bisection) and, for that ``alpha``, the shift found
from no shift by minimizing the squared violations (L-BFGS on the distance
field), then scaled back towards no shift as far as the field and the IK
still take it (the optimizer's step may land far deeper inside than the path
needs). The IK checks the result; if it still finds frames out of
reach the margin grows and the fit runs again. The field cannot see whether
the orientation asked for at a point is within the wrist's limits: if the
rounds end with frames the IK still refuses, the IK-verdict search of
:mod:`stx.core.fitting` starts from each round's fit and the largest scale
that the IK serves everywhere wins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stx.core.errors import UnreachableError
from stx.core.fitting import Reach, boundary, fit_by_ik, workspace_centre
from stx.core.path import CartesianPath
from stx.core.sim3 import Sim3

from .closed_form import TWO_PI, HP3JCGeometry, all_branches
from .ik import IKResult, solve_path
from .orientation import target_rotations
from .workspace import signed_distance


@dataclass(frozen=True)
class ReachReport(Reach):
    """How much of a path the arm reaches.

    Attributes: ``frames``; ``unreachable`` frames the IK cannot serve
    (out of reach or beyond a joint limit); ``worst_distance`` metres the
    farthest frame lies outside the workspace (0 when all are inside);
    ``worst_frame`` its index; ``orientation`` the policy.
    """

    worst_frame: int
    orientation: str
    #: unreachable frames whose point lies inside the workspace: the tool
    #: orientation asked for needs a joint beyond its limits
    beyond_limits: int = 0
    #: of those, how many each joint blocks: ``((name, frames), ...)``, most first
    #: (the joints beyond their limits in the branch that misses them least)
    blocking: tuple = ()
    #: unreachable frames outside the workspace of the orientation asked for whose tool
    #: point lies inside the free orientation's workspace (0 when it is ``free``)
    free_inside: int = 0

    def message(self, suggest_fit: bool = True) -> str:
        """What is out of reach and why, with the options that may help."""
        outside = self.unreachable - self.beyond_limits
        parts = []
        if outside:
            parts.append(f"{outside} of {self.frames} points are out of the arm's reach "
                         f"(worst {self.worst_distance * 1000:.1f} mm outside the workspace at "
                         f"frame {self.worst_frame})" + ("; --fit-workspace scales and shifts "
                                                         "the path to fit" if suggest_fit else ""))
            if self.free_inside:
                parts.append(f"{self.free_inside} of them are within the tool's reach with "
                             f"the orientation left to the arm (--orientation free)")
        if self.beyond_limits:
            which = ", ".join(f"{name!r} at {count}" + (" of them" if k == 0 else "")
                              for k, (name, count) in enumerate(self.blocking))
            if self.orientation == "free":  # no orientation to give up: the limits bind
                parts.append(f"{self.beyond_limits} of {self.frames} points are inside the "
                             f"workspace but the IK finds no tool orientation there that keeps "
                             f"the joints within their limits{f' ({which})' if which else ''}"
                             + ("; --fit-workspace scales and shifts the path to where it does"
                                if suggest_fit and not outside else ""))
            else:
                parts.append(f"{self.beyond_limits} of {self.frames} points are inside the "
                             f"workspace but the {self.orientation} tool orientation there "
                             f"needs a joint beyond its limits{f' ({which})' if which else ''}; "
                             "--orientation free leaves the orientation open")
        return "; ".join(parts) or f"all {self.frames} points are reachable"

    def to_dict(self) -> dict:
        return {"frames": self.frames, "unreachable": self.unreachable,
                "reachable_fraction": self.reachable_fraction,
                "worst_distance": self.worst_distance, "worst_frame": self.worst_frame,
                "beyond_limits": self.beyond_limits, "blocking": dict(self.blocking),
                "free_inside": self.free_inside, "orientation": self.orientation}


def _field_points(geom: HP3JCGeometry, positions, rotations, free: bool) -> np.ndarray:
    return positions if free else geom.wrist_centres(positions, rotations)


def reach_report(platform, result: IKResult) -> ReachReport:
    """Reachability of the path an :class:`IKResult` solved."""
    geom = HP3JCGeometry(platform)
    free = result.orientation == "free"
    # only the frames the IK could not serve are measured against the distance field (the
    # others count as inside), so a path the arm reaches never builds the field
    bad = np.flatnonzero(~np.asarray(result.valid, dtype=bool))
    outside = np.zeros(len(result.t))
    if bad.size:
        points = _field_points(geom, result.targets[bad], result.rotations[bad], free)
        outside[bad] = np.maximum(signed_distance(geom, points, free), 0.0)
    worst = int(np.argmax(outside)) if len(outside) else 0
    beyond = (~np.asarray(result.valid, dtype=bool)) & (outside <= 0.0)
    blocking = () if free or not beyond.any() else _blocking_joints(
        geom, result.targets[beyond], result.rotations[beyond], platform.joint_names)
    free_inside = 0
    if not free and (outside > 0.0).any():  # would leaving the orientation open help?
        free_inside = int((signed_distance(geom, result.targets[outside > 0.0], True)
                           <= 0.0).sum())
    return ReachReport(len(result.t), int((~result.valid).sum()), float(outside[worst]),
                       worst, result.orientation, int(beyond.sum()), blocking, free_inside)


def _blocking_joints(geom: HP3JCGeometry, positions, rotations, names) -> tuple:
    """Which joints keep tool poses (positions (m, 3) metres, rotations (m, 3, 3)) out of
    reach: ``((name, frames), ...)``, most first. Per frame, of the branches that reach
    the pose, the one whose joints lie least far beyond their limits (each as a fraction
    of its range; R and T at their best 2*pi equivalent) names the joints beyond."""
    solutions, reach = all_branches(geom, positions, rotations)       # (m, 8, 6), (m, 8)
    lo, hi = geom.lower, geom.upper
    beyond = np.maximum(lo - solutions, 0.0) + np.maximum(solutions - hi, 0.0)
    for j in (3, 5):           # periodic: the 2*pi equivalent nearest to the range
        shifted = solutions[..., j, None] + TWO_PI * np.arange(-2, 3)
        beyond[..., j] = (np.maximum(lo[j] - shifted, 0.0)
                          + np.maximum(shifted - hi[j], 0.0)).min(axis=-1)
    beyond = np.where(reach[..., None], beyond / (hi - lo), np.inf)
    nearest = beyond.sum(axis=2).argmin(axis=1)
    blocked = beyond[np.arange(len(nearest)), nearest] > 0.0              # (m, 6)
    blocked &= reach.any(axis=1)[:, None]
    counts = blocked.sum(axis=0)
    order = np.argsort(-counts, kind="stable")
    return tuple((names[j], int(counts[j])) for j in order if counts[j])


@dataclass(frozen=True, eq=False)
class FitReport:
    """What :func:`fit_workspace` did.

    ``scale_factor`` (alpha, <= 1) shrank the registered path about its
    ``centroid`` (metres, robot frame) and ``shift`` (metres) moved it;
    ``transform`` is the adjusted source-to-robot similarity; ``margin``
    (metres) is how far inside the workspace every point was put;
    ``before`` and ``after`` are the reach reports.
    """

    scale_factor: float
    shift: np.ndarray
    centroid: np.ndarray
    margin: float
    transform: Sim3
    before: ReachReport
    after: ReachReport

    @property
    def changed(self) -> bool:
        return self.scale_factor < 1.0 or bool(np.any(self.shift != 0.0))

    def message(self) -> str:
        if not self.changed:
            return "the path fits the workspace as registered"
        from stx.core.fitting import fit_words

        return (f"fitted the path into the workspace: {fit_words(self.scale_factor, self.shift)} "
                f"({self._before()}; margin {self.margin * 1000:.0f} mm)")

    def _before(self) -> str:
        outside = self.before.unreachable - self.before.beyond_limits
        parts = [f"{outside} points were out of reach, worst "
                 f"{self.before.worst_distance * 1000:.1f} mm"] if outside else []
        if self.before.beyond_limits:
            parts.append(f"{self.before.beyond_limits} needed a joint beyond its limits for the "
                         f"{self.before.orientation} orientation")
        return ", ".join(parts)

    def to_dict(self) -> dict:
        return {"scale_factor": self.scale_factor, "shift": self.shift.tolist(),
                "centroid": self.centroid.tolist(), "margin": self.margin,
                "transform": self.transform.to_dict(), "before": self.before.to_dict(),
                "after": self.after.to_dict()}


#: Bisection steps of the shift towards none (its resolution is 2**-SHIFT_STEPS of it).
SHIFT_STEPS = 12


def _placed(transform: Sim3, alpha: float, centroid, delta) -> Sim3:
    """``transform`` shrunk by ``alpha`` about ``centroid`` and moved by ``delta`` (metres).

    The map of :func:`stx.core.fitting.adjusted`, in the arithmetic this fit has always
    used: the two differ in rounding, and the retimed motion follows the last bit."""
    return Sim3(alpha * transform.scale, transform.rotation,
                alpha * (transform.translation - centroid) + centroid + np.asarray(delta))


def _field_worst(geom, base, offsets, free, alpha, centroid, margin, delta) -> float:
    """Largest violation (metres; <= 0: inside by ``margin`` everywhere) of the path shrunk
    by ``alpha`` about ``centroid`` and moved by ``delta``."""
    shrunk = alpha * (base - centroid) + centroid + offsets
    return float((signed_distance(geom, shrunk + delta, free) + margin).max())


def _least_shift(placed, solve, inside, delta, result):
    """``(shift, Sim3, IKResult)``: ``delta`` (3,) metres scaled down to the least fraction
    at which the field still has the path inside by the margin (``inside(f)``) and the IK
    (``solve(placed(f))``) still reaches every frame, by SHIFT_STEPS bisections;
    ``result`` is the IK's answer at the whole ``delta``.

    The field's shift only has to end where nothing is violated: L-BFGS's first step
    along the gradient may land far inside (CMU 07_05 free: 993 mm up, where 30 mm of
    shift suffice with the margin), and every shift beyond the least moves the motion
    away from where the registration puts it."""
    answers = {1.0: result}

    def fits(f) -> bool:
        if not inside(f):
            return False
        answers[f] = solve(placed(f))
        return answers[f].ok

    f = boundary(fits, 1.0, 0.0, SHIFT_STEPS)
    return f * np.asarray(delta), placed(f), answers[f]


def _shift_for(geom, base, offsets, free, alpha, centroid, margin, delta0):
    """The shift minimizing the squared violations of the path shrunk by ``alpha``;
    returns (shift, largest violation in metres: <= 0 means it fits)."""
    from scipy.optimize import minimize

    shrunk = alpha * (base - centroid) + centroid + offsets

    def objective(delta):
        d, g = signed_distance(geom, shrunk + delta, free, gradient=True)
        v = np.maximum(d + margin, 0.0)
        return float((v ** 2).sum()), 2.0 * (v[:, None] * g).sum(axis=0)

    res = minimize(objective, np.asarray(delta0, dtype=float), jac=True, method="L-BFGS-B",
                   options={"maxiter": 200, "gtol": 1e-12, "ftol": 1e-15})
    return res.x, _field_worst(geom, base, offsets, free, alpha, centroid, margin, res.x)


def _deepest_shift(geom, base, offsets, free, alpha, centroid):
    """A shift that puts the (shrunk) path's centroid at the workspace's deepest point."""
    from .workspace import tool_field, wrist_field

    field = tool_field(geom) if free else wrist_field(geom)
    front = field.values[field.values.shape[0] // 2:]          # r >= 0 half
    i, k = np.unravel_index(int(np.argmin(front)), front.shape)
    r = field.r0 + (i + field.values.shape[0] // 2) * field.cell
    h = field.h0 + k * field.cell
    azimuth = np.arctan2(centroid[1], centroid[0])
    if not geom.lower[0] <= azimuth <= geom.upper[0]:
        azimuth = 0.0
    target = np.array([r * np.cos(azimuth), r * np.sin(azimuth), h + geom.d1])
    return target - (centroid + offsets.mean(axis=0))


def _fit(geom, base, offsets, free, margin):
    centroid = base.mean(axis=0)
    delta, worst = _shift_for(geom, base, offsets, free, 1.0, centroid, margin, np.zeros(3))
    if worst <= 0:
        return 1.0, delta, centroid
    lo, hi, best = 0.0, 1.0, None
    for _ in range(14):
        alpha = (lo + hi) / 2 if best is not None or lo > 0 else 0.05
        starts = [delta, _deepest_shift(geom, base, offsets, free, alpha, centroid)]
        found = None
        for d0 in starts:
            d, w = _shift_for(geom, base, offsets, free, alpha, centroid, margin, d0)
            if w <= 0:
                found = d
                break
        if found is not None:
            lo, best, delta = alpha, (alpha, found), found
        elif best is None and alpha <= 0.05:
            raise UnreachableError(f"no scale and shift fit the path into the workspace with a "
                                   f"{margin * 1000:.0f} mm margin")
        else:
            hi = alpha
    return best[0], best[1], centroid


def fit_workspace(platform, path, transform: Sim3, orientation: str = "free",
                  fixed_rotation=None, margin: float = 0.02, rounds: int = 4, progress=None):
    """Adjust ``transform``'s scale and translation until the path fits the workspace.

    Parameters
    ----------
    platform : MotomanHP3JC
    path : CartesianPath or array (n, 3)
        The path in its source frame (metres).
    transform : Sim3
        The registration source -> HP3JC base frame.
    orientation, fixed_rotation
        The policy the IK will use (:func:`.ik.solve_path`).
    margin : float
        Metres every point is kept inside the workspace; it grows (x1.5 + 5 mm)
        for up to ``rounds`` rounds while the IK still finds unreachable frames.
    progress : callable, optional
        Called with the fraction of the fit done, in [0, 1].

    Returns ``(adjusted Sim3, FitReport)``; raises UnreachableError when no
    fit exists.
    """
    if not isinstance(path, CartesianPath):
        points = np.asarray(path, dtype=float)
        path = CartesianPath(np.arange(len(points), dtype=float), points)
    geom = HP3JCGeometry(platform)
    free = orientation == "free"
    registered = path.transformed(transform, platform.name)
    first = solve_path(platform, registered, orientation, fixed_rotation)
    before = reach_report(platform, first)
    if first.ok:
        return transform, FitReport(1.0, np.zeros(3), registered.positions.mean(axis=0), 0.0,
                                    transform, before, before)
    base = registered.positions
    if free:
        offsets = np.zeros_like(base)
    else:
        rotations = target_rotations(platform, registered, orientation, fixed_rotation)
        offsets = geom.l6 * np.asarray(rotations)[:, :, 2]
    def report(fraction):
        if progress is not None:
            progress(fraction)

    attempts = []
    for done in range(rounds):
        report(done / (rounds + 1))
        alpha, delta, centroid = _fit(geom, base, offsets, free, margin)
        adjusted = _placed(transform, alpha, centroid, delta)
        result = solve_path(platform, path.transformed(adjusted, platform.name), orientation,
                            fixed_rotation)
        if result.ok:
            delta, adjusted, result = _least_shift(
                lambda f: _placed(transform, alpha, centroid, f * delta),
                lambda sim: solve_path(platform, path.transformed(sim, platform.name),
                                       orientation, fixed_rotation),
                lambda f: _field_worst(geom, base, offsets, free, alpha, centroid, margin,
                                       f * delta) <= 0, delta, result)
            report(1.0)
            return adjusted, FitReport(alpha, delta, centroid, margin, adjusted, before,
                                       reach_report(platform, result))
        attempts.append((adjusted, margin))
        margin = margin * 1.5 + 0.005
    # the field knows where the wrist centre reaches, not whether the orientation asked
    # for there is within the wrist's limits: the IK's verdict decides from each attempt
    report(rounds / (rounds + 1))
    fitted = _refine_by_ik(platform, path, attempts, orientation, fixed_rotation)
    if fitted is None:
        after = reach_report(platform, result)
        raise UnreachableError(f"--fit-workspace: no scale and shift found that the arm reaches; "
                               f"after scaling by {alpha:.4f} and shifting, "
                               f"{after.message(suggest_fit=False)}")
    adjusted, margin, result = fitted
    alpha = adjusted.scale / transform.scale
    centroid = base.mean(axis=0)
    # adjusted(x) = alpha (T(x) - centroid) + centroid + shift, as every FitReport
    shift = adjusted.translation - alpha * transform.translation - (1 - alpha) * centroid
    report(1.0)
    return adjusted, FitReport(alpha, shift, centroid, margin, adjusted, before,
                               reach_report(platform, result))


def _refine_by_ik(platform, path, attempts, orientation, fixed_rotation):
    """The largest of the field's fits (``attempts``: (Sim3, margin) pairs) shrunk and
    shifted further until the IK serves every frame (:func:`stx.core.fitting.fit_by_ik`):
    ``(Sim3, margin, IKResult)``, or None if none can be."""
    def solve(moved) -> Reach:
        result = solve_path(platform, moved, orientation, fixed_rotation)
        return Reach(len(moved), int((~result.valid).sum()), 0.0)

    registered = lambda sim: path.transformed(sim, platform.name)  # noqa: E731
    centre = workspace_centre(platform)
    best = None
    for start, margin in attempts:
        try:
            sim, _ = fit_by_ik(solve, registered, start, centre, platform.name,
                               frame_wise=True)
        except UnreachableError:
            continue
        if best is None or sim.scale > best[0].scale:
            best = (sim, margin)
    if best is None:
        return None
    result = solve_path(platform, registered(best[0]), orientation, fixed_rotation)
    return best[0], best[1], result
